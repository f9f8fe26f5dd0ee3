//! Every user-settable parameter rejects NaN, +inf, -inf and an out-of-range
//! value at load time, naming the parameter, the value, the valid range and
//! the line (docs/parameters.md lists the ranges). One table drives the
//! scenario cases; a few go through the binary (exit status 2), and so do
//! the numeric command-line options.

use std::path::Path;

use iaco_qdwa::global::{AcoParams, PsoParams};
use iaco_qdwa::grid::inflate::InflationLayer;
use iaco_qdwa::local::yielding::YieldParams;
use iaco_qdwa::local::{DwaParams, QdwaParams, TrackerParams};
use iaco_qdwa::nav::NavParams;
use iaco_qdwa::scenario::{RobotSpec, embedded, parse_scenario};
use iaco_qdwa::{Error, ErrorKind};

use crate::support;
use support::bin;

/// What a key holds, which decides the automatic bad values.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// A float: `nan`, `inf`, `-inf` must be out of range (with the row's range).
    Float,
    /// An integer count: `nan`, `inf`, `-inf` and `-1` are TOML type errors.
    Int,
    /// A point `[x, y]`: a NaN or infinite coordinate is out of range.
    Point,
}
use Kind::{Float, Int, Point};

/// (section, key, kind, range shown for NaN/inf, extra bad values:
/// (TOML value, value shown in the message, range fragment expected)).
type Case = (
    &'static str,
    &'static str,
    Kind,
    &'static str,
    &'static [(&'static str, &'static str, &'static str)],
);

const NON_NEG: &str = "[0, inf)";
const POS: &str = "(0, inf)";
const FINITE: &str = "a finite coordinate";

#[rustfmt::skip]
const CASES: &[Case] = &[
    ("map", "resolution", Float, POS, &[("0.0", "0", POS), ("-1.0", "-1", POS)]),
    ("map", "origin", Point, FINITE, &[]),
    ("robot", "radius", Float, NON_NEG, &[("-0.5", "-0.5", NON_NEG)]),
    ("robot", "min_speed", Float, "at most max_speed = 2", &[("2.5", "2.5", "at most max_speed = 2")]),
    ("robot", "max_speed", Float, POS, &[("0.0", "0", POS)]),
    ("robot", "max_yaw_rate", Float, POS, &[("-1.0", "-1", POS)]),
    ("robot", "max_accel", Float, POS, &[("0.0", "0", POS)]),
    ("robot", "max_yaw_accel", Float, POS, &[("0.0", "0", POS)]),
    ("robot", "start", Point, FINITE, &[]),
    ("robot", "heading", Float, "a finite angle", &[]),
    ("goal", "position", Point, FINITE, &[]),
    ("goal", "tolerance", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("sensing", "range", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("sim", "dt", Float, POS, &[("0.0", "0", POS)]),
    ("sim", "time_limit", Float, POS, &[("0.01", "0.01", "[dt, 10,000,000 dt] = [0.1, 1000000] s"), ("2e6", "2000000", "20000000 steps")]),
    ("obstacles", "position", Point, FINITE, &[]),
    ("obstacles", "radius", Float, NON_NEG, &[("-0.5", "-0.5", NON_NEG)]),
    ("obstacles", "patrol", Point, FINITE, &[]),
    ("obstacles", "speed", Float, NON_NEG, &[("-0.5", "-0.5", NON_NEG)]),
    ("dwa", "v_resolution", Float, POS, &[("0.0", "0", POS), ("1e-300", "1e-300", "[0.00012, inf) m/s: at most 500 samples across this robot's widest window of 0.06 m/s")]),
    ("dwa", "yaw_rate_resolution", Float, POS, &[("-0.01", "-0.01", POS), ("1e-300", "1e-300", "at most 500 samples")]),
    ("dwa", "predict_time", Float, POS, &[("0.0", "0", POS), ("1e4", "10000", "(0, 1000] s: at most 10000 rollout steps")]),
    ("dwa", "rollout_dt", Float, "(0, predict_time]", &[("0.0", "0", "(0, predict_time]"), ("3.0", "3", "(0, predict_time]"), ("1e-5", "0.00001", "[predict_time / 10000, predict_time]")]),
    ("dwa", "heading_weight", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("dwa", "clearance_weight", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("dwa", "velocity_weight", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("dwa", "clearance_cap", Float, POS, &[("0.0", "0", POS)]),
    ("dwa", "safety_margin", Float, NON_NEG, &[("-0.01", "-0.01", NON_NEG)]),
    ("dwa", "goal_reach_radius", Float, NON_NEG, &[("-0.3", "-0.3", NON_NEG)]),
    ("dwa", "stuck_speed", Float, NON_NEG, &[("-0.05", "-0.05", NON_NEG)]),
    ("dwa", "stuck_distance", Float, NON_NEG, &[("-0.2", "-0.2", NON_NEG)]),
    ("dwa", "stuck_cycles", Int, "", &[("0", "0", "[1, 1000000]"), ("1000001", "1000001", "[1, 1000000]")]),
    ("dwa", "stuck_window", Int, "", &[("1000001", "1000001", "[0, 1000000]")]),
    ("dwa", "escape_cycles", Int, "", &[("1000001", "1000001", "[0, 1000000]")]),
    ("qdwa", "learning_rate", Float, "(0, 1)", &[("0.0", "0", "(0, 1)"), ("1.0", "1", "(0, 1)")]),
    ("qdwa", "discount", Float, "[0, 1)", &[("1.0", "1", "[0, 1)"), ("-0.1", "-0.1", "[0, 1)")]),
    ("qdwa", "k1", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("qdwa", "k2", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("qdwa", "k3", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("qdwa", "k4", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("qdwa", "k5", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("qdwa", "kt", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("qdwa", "sigma", Float, NON_NEG, &[("-1.0", "-1", NON_NEG)]),
    ("qdwa", "d_safe", Float, NON_NEG, &[("-0.5", "-0.5", NON_NEG)]),
    ("qdwa", "q_weight", Float, NON_NEG, &[("-0.003", "-0.003", NON_NEG)]),
    ("qdwa", "epsilon", Float, "[epsilon_min, epsilon_max] = [0.01, 0.3]", &[("0.5", "0.5", "[epsilon_min, epsilon_max] = [0.01, 0.3]"), ("0.001", "0.001", "[0.01, 0.3]")]),
    ("qdwa", "epsilon_min", Float, "[0, 1]", &[("-0.1", "-0.1", "[0, 1]"), ("1.5", "1.5", "[0, 1]")]),
    ("qdwa", "epsilon_max", Float, "[epsilon_min = 0.01, 1]", &[("0.001", "0.001", "[epsilon_min = 0.01, 1]"), ("1.5", "1.5", "[epsilon_min = 0.01, 1]")]),
    ("qdwa", "epsilon_increase", Float, NON_NEG, &[("-0.05", "-0.05", NON_NEG)]),
    ("qdwa", "epsilon_decrease", Float, NON_NEG, &[("-0.02", "-0.02", NON_NEG)]),
    ("qdwa", "initial_bias", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("qdwa", "goal_distance_max", Float, POS, &[("0.0", "0", POS)]),
    ("qdwa", "obstacle_distance_max", Float, POS, &[("0.0", "0", POS)]),
    ("qdwa", "average_window", Int, "", &[("0", "0", "[1, 100000]"), ("100001", "100001", "[1, 100000]")]),
    ("qdwa", "settle_tolerance", Float, NON_NEG, &[("-0.05", "-0.05", NON_NEG)]),
    ("qdwa", "max_steps", Int, "", &[("10000001", "10000001", "[0, 10000000]")]),
    ("aco", "ants", Int, "", &[("0", "0", "[1, 100000]"), ("100001", "100001", "[1, 100000]")]),
    ("aco", "iterations", Int, "", &[("0", "0", "[1, 1000000]"), ("1000001", "1000001", "[1, 1000000]")]),
    ("aco", "alpha", Float, "[0, 100]", &[("-1.0", "-1", "[0, 100]"), ("101.0", "101", "[0, 100]")]),
    ("aco", "beta", Float, "[0, 100]", &[("-1.0", "-1", "[0, 100]"), ("101.0", "101", "[0, 100]")]),
    ("aco", "rho", Float, "(0, 1)", &[("0.0", "0", "(0, 1)"), ("1.0", "1", "(0, 1)")]),
    ("aco", "q", Float, POS, &[("0.0", "0", POS)]),
    ("aco", "tau0", Float, POS, &[("0.0", "0", POS)]),
    ("aco", "phi", Float, "[0, 1e6]", &[("-1.0", "-1", "[0, 1e6]"), ("2e6", "2000000", "[0, 1e6]")]),
    ("aco", "tau_min", Float, POS, &[("0.0", "0", POS)]),
    ("aco", "tau_max", Float, POS, &[("0.001", "0.001", "[tau_min = 0.01, inf)")]),
    ("aco", "step_budget", Float, "[1, 1e6]", &[("0.5", "0.5", "[1, 1e6]"), ("2e6", "2000000", "[1, 1e6]")]),
    ("aco", "elite_weight", Float, "[0, 1e6]", &[("-1.0", "-1", "[0, 1e6]"), ("2e6", "2000000", "[0, 1e6]")]),
    ("aco", "turn_penalty", Float, "[0, 1e6]", &[("-1.0", "-1", "[0, 1e6]"), ("2e6", "2000000", "[0, 1e6]")]),
    ("aco", "prune_candidates", Int, "", &[("100001", "100001", "[0, 100000]")]),
    ("pso", "particles", Int, "", &[("0", "0", "[1, 100000]"), ("100001", "100001", "[1, 100000]")]),
    ("pso", "iterations", Int, "", &[("0", "0", "[1, 1000000]"), ("1000001", "1000001", "[1, 1000000]")]),
    ("pso", "waypoints", Int, "", &[("0", "0", "[1, 64]"), ("65", "65", "[1, 64]")]),
    ("pso", "w_max", Float, "[0, 2]", &[("-0.1", "-0.1", "[0, 2]"), ("2.5", "2.5", "[0, 2]")]),
    ("pso", "w_min", Float, "[0, 2]", &[("-0.1", "-0.1", "[0, 2]"), ("0.95", "0.95", "[0, w_max = 0.9]")]),
    ("pso", "c1", Float, "[0, 10]", &[("-1.0", "-1", "[0, 10]"), ("11.0", "11", "[0, 10]")]),
    ("pso", "c2", Float, "[0, 10]", &[("-1.0", "-1", "[0, 10]"), ("11.0", "11", "[0, 10]")]),
    ("pso", "v_max", Float, "(0, 1]", &[("0.0", "0", "(0, 1]"), ("1.5", "1.5", "(0, 1]")]),
    ("pso", "collision_penalty", Float, "(0, 1e6]", &[("0.0", "0", "(0, 1e6]"), ("2e6", "2000000", "(0, 1e6]")]),
    ("pso", "stagnation", Int, "", &[("0", "0", "[1, 1000000]"), ("1000001", "1000001", "[1, 1000000]")]),
    ("pso", "reinit_fraction", Float, "[0, 1]", &[("-0.1", "-0.1", "[0, 1]"), ("1.5", "1.5", "[0, 1]")]),
    ("pso", "finalists", Int, "", &[("100001", "100001", "[0, 100000]")]),
    ("nav", "prune_margin", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav", "prune_window", Int, "", &[("0", "0", "[1, 100000]"), ("100001", "100001", "[1, 100000]")]),
    ("nav", "plan_margin", Float, "finite (negative disables inflation)", &[]),
    ("nav.refine", "margin", Float, "[0, 10]", &[("-0.1", "-0.1", "[0, 10]"), ("11.0", "11", "[0, 10]")]),
    ("nav.refine", "corridor", Float, "[0.001, 100]", &[("0.0", "0", "[0.001, 100]"), ("101.0", "101", "[0.001, 100]")]),
    ("nav.refine", "step", Float, "[0.01, 10]", &[("0.001", "0.001", "[0.01, 10]"), ("11.0", "11", "[0.01, 10]")]),
    ("nav.refine", "finer", Int, "", &[("5", "5", "[0, 4]")]),
    ("nav.map", "still_speed", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.map", "still_time", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.map", "match_distance", Float, POS, &[("0.0", "0", POS)]),
    ("nav.map", "shorter_fraction", Float, "(0, 1]", &[("0.0", "0", "(0, 1]"), ("1.5", "1.5", "(0, 1]")]),
    ("nav.recovery", "window", Float, POS, &[("0.0", "0", POS)]),
    ("nav.recovery", "progress", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.recovery", "backup_time", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.recovery", "backup_speed", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.recovery", "rotate_time", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.recovery", "wait_time", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.recovery", "max_sequences", Int, "", &[("1001", "1001", "[0, 1000]")]),
    ("nav.passage", "margin", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.passage", "extension", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.passage", "lookahead", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.passage", "crossing_speed", Float, "(0, 1]", &[("0.0", "0", "(0, 1]"), ("1.5", "1.5", "(0, 1]")]),
    ("nav.passage", "max_wait", Float, NON_NEG, &[("-0.1", "-0.1", NON_NEG)]),
    ("nav.passage", "detour", Float, "[1, inf)", &[("0.5", "0.5", "[1, inf)")]),
];

/// Keys whose ranges are checked beyond the table: arrays of counts or points.
#[rustfmt::skip]
const ARRAY_CASES: &[(&str, &str, &str, &str, &str)] = &[
    // (section, key = value, field named, value shown, range fragment)
    ("qdwa", "bins = [8, 0, 8, 5, 5]", "qdwa.bins[1]", "0", "an integer in [1, inf)"),
    ("qdwa", "bins = [1000, 1000, 1000, 1, 1]", "qdwa.bins", "1000000000", "a product of at most 10000000 states"),
    ("obstacles", "waypoints = [[6.0, 6.0], [nan, 2.0]]", "obstacles[0].waypoints", "NaN", FINITE),
    ("obstacles", "waypoints = [[inf, 6.0]]", "obstacles[0].waypoints", "inf", FINITE),
];

/// The valid base scenario: every section written, so a key can be added to any.
const SECTIONS: &[(&str, &[&str])] = &[
    (
        "map",
        &[
            "resolution = 1.0",
            "origin = [0.0, 0.0]",
            "rows = [\n  \"..........\",\n  \"..........\",\n  \"..........\",\n  \"..........\",\n  \"..........\",\n  \"..........\",\n  \"..........\",\n  \"..........\",\n  \"..........\",\n  \"..........\",\n]",
        ],
    ),
    ("robot", &["start = [0.5, 0.5]"]),
    ("goal", &["position = [8.5, 8.5]"]),
    ("sensing", &[]),
    ("sim", &[]),
    ("dwa", &[]),
    ("qdwa", &[]),
    ("aco", &[]),
    ("pso", &[]),
    ("nav", &[]),
    ("nav.refine", &[]),
    ("nav.map", &[]),
    ("nav.recovery", &[]),
    ("nav.passage", &[]),
    (
        "[obstacles]",
        &["position = [5.0, 5.0]", "patrol = [5.0, 7.0]"],
    ),
];

/// The base scenario with `line` (`key = value`) set in `section` (replacing
/// the key where the base has it); also the 1-based line it is on.
fn scenario_with(section: &str, line: &str) -> (String, usize) {
    let key = line.split('=').next().unwrap_or("").trim();
    let mut text = String::from("name = \"params\"\n");
    let mut at = 0;
    for (name, lines) in SECTIONS {
        let plain = name.trim_matches(|c| c == '[' || c == ']');
        text.push_str(&format!("\n[{name}]\n"));
        let here = plain == section;
        for l in lines.iter() {
            let k = l.split('=').next().unwrap_or("").trim();
            // `waypoints` and `patrol` exclude each other.
            if here && (k == key || (key == "waypoints" && k == "patrol")) {
                continue;
            }
            text.push_str(l);
            text.push('\n');
        }
        if here {
            at = text.lines().count() + 1;
            text.push_str(line);
            text.push('\n');
        }
    }
    assert!(at > 0, "no section {section}");
    (text, at)
}

fn parse(text: &str) -> Result<iaco_qdwa::scenario::Scenario, Error> {
    parse_scenario(text, Path::new("params.toml"), Path::new("."), "params")
}

/// The dotted field of a key as errors name it.
fn field(section: &str, key: &str) -> String {
    if section == "obstacles" {
        format!("obstacles[0].{key}")
    } else {
        format!("{section}.{key}")
    }
}

/// Asserts a rejection names the file, line, field, value and range.
fn assert_rejects(section: &str, line: &str, field: &str, shown: &str, range: &str) {
    let (text, at) = scenario_with(section, line);
    let e = match parse(&text) {
        Ok(_) => panic!("[{section}] {line} was accepted"),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert_eq!(e.kind(), ErrorKind::BadInput, "{msg}");
    assert_eq!(e.field(), Some(field), "[{section}] {line}: {msg}");
    assert_eq!(e.line(), Some(at), "[{section}] {line}: {msg}");
    assert!(
        msg.starts_with(&format!(
            "params.toml:{at}: {field}: {shown} is out of range, expected "
        )),
        "[{section}] {line}: {msg}"
    );
    assert!(
        msg.contains(range),
        "[{section}] {line}: {msg} lacks {range:?}"
    );
}

#[test]
fn the_base_scenario_is_valid() {
    for (section, _, _, _, _) in CASES {
        let (text, _) = scenario_with(section, "# nothing");
        parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    }
}

#[test]
fn every_parameter_rejects_nan_infinities_and_out_of_range_values() {
    let mut checked = 0;
    for &(section, key, kind, range, extra) in CASES {
        let f = field(section, key);
        match kind {
            Float => {
                for (v, shown) in [("nan", "NaN"), ("inf", "inf"), ("-inf", "-inf")] {
                    assert_rejects(section, &format!("{key} = {v}"), &f, shown, range);
                    checked += 1;
                }
            }
            Point => {
                for (v, shown) in [
                    ("[nan, 1.0]", "NaN"),
                    ("[1.0, inf]", "inf"),
                    ("[-inf, 1.0]", "-inf"),
                ] {
                    assert_rejects(section, &format!("{key} = {v}"), &f, shown, range);
                    checked += 1;
                }
            }
            Int => {
                // Not integers: the TOML reader refuses them, naming key and line.
                for v in ["nan", "inf", "-inf", "-1", "2.5"] {
                    let (text, at) = scenario_with(section, &format!("{key} = {v}"));
                    let e = parse(&text).err().unwrap_or_else(|| panic!("{key} = {v}"));
                    assert_eq!(e.kind(), ErrorKind::BadInput);
                    assert_eq!(e.field(), Some(f.as_str()), "{key} = {v}: {e}");
                    assert_eq!(e.line(), Some(at), "{key} = {v}: {e}");
                    assert!(e.message().contains("invalid"), "{key} = {v}: {e}");
                    assert!(
                        e.message().contains("expected a non-negative integer"),
                        "{key} = {v}: {e}"
                    );
                    checked += 1;
                }
            }
        }
        for &(v, shown, r) in extra {
            assert_rejects(section, &format!("{key} = {v}"), &f, shown, r);
            checked += 1;
        }
        if kind == Int {
            assert!(
                !extra.is_empty(),
                "{f}: an integer needs an out-of-range case"
            );
        }
    }
    for &(section, line, f, shown, range) in ARRAY_CASES {
        assert_rejects(section, line, f, shown, range);
        checked += 1;
    }
    eprintln!("{checked} rejection cases");
    assert!(checked > 300, "{checked} cases");
}

#[test]
fn values_at_the_ends_of_the_ranges_are_accepted() {
    #[rustfmt::skip]
    let ok: &[(&str, &str)] = &[
        ("robot", "min_speed = 2.0"), ("robot", "radius = 0.0"), ("sim", "time_limit = 0.1"),
        ("sim", "time_limit = 1e6"), ("dwa", "v_resolution = 0.00012"),
        ("dwa", "predict_time = 1000.0"), ("dwa", "rollout_dt = 2.0"),
        ("dwa", "stuck_window = 0"), ("qdwa", "max_steps = 10000000"),
        ("qdwa", "epsilon = 0.3"), ("aco", "alpha = 100.0"), ("aco", "prune_candidates = 0"),
        ("pso", "waypoints = 64"), ("pso", "v_max = 1.0"), ("pso", "finalists = 0"),
        ("qdwa", "bins = [10, 10, 10, 100, 100]"),
    ];
    for (section, line) in ok {
        let (text, _) = scenario_with(section, line);
        parse(&text).unwrap_or_else(|e| panic!("[{section}] {line}: {e}"));
    }
}

#[test]
fn embedded_scenarios_and_every_default_validate() {
    for e in embedded::list() {
        let sc = e.load().unwrap_or_else(|err| panic!("{}: {err}", e.name));
        sc.spec
            .dwa
            .check_window(&sc.spec.robot, sc.spec.sim.dt)
            .unwrap();
    }
    DwaParams::default().validate().unwrap();
    DwaParams::default()
        .check_window(&RobotSpec::paper([0.5, 0.5]), 0.1)
        .unwrap();
    QdwaParams::default().validate().unwrap();
    AcoParams::default().validate().unwrap();
    PsoParams::default().validate().unwrap();
    NavParams::default().validate().unwrap();
    TrackerParams::default().validate().unwrap();
    InflationLayer::default().validate().unwrap();
    // The base scenario of this file, with every section's defaults.
    let (text, _) = scenario_with("dwa", "# defaults");
    parse(&text).unwrap();
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-params-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the binary; asserts exit status 2 and that stderr holds every fragment.
fn assert_exit2(args: &[&str], cwd: &Path, fragments: &[&str]) {
    let out = bin().args(args).current_dir(cwd).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    for f in fragments {
        assert!(stderr.contains(f), "{args:?}: {stderr} lacks {f:?}");
    }
}

#[test]
fn the_binary_rejects_bad_scenario_parameters_with_exit_2() {
    let dir = temp_dir("cli");
    let cases: &[(&str, &str, &str)] = &[
        (
            "dwa",
            "v_resolution = 1e-300",
            "dwa.v_resolution: 1e-300 is out of range, expected [",
        ),
        (
            "qdwa",
            "learning_rate = nan",
            "qdwa.learning_rate: NaN is out of range, expected (0, 1)",
        ),
        (
            "aco",
            "ants = 0",
            "aco.ants: 0 is out of range, expected an integer in [1, 100000]",
        ),
        (
            "sim",
            "dt = inf",
            "sim.dt: inf is out of range, expected (0, inf)",
        ),
        (
            "obstacles",
            "speed = -inf",
            "obstacles[0].speed: -inf is out of range, expected [0, inf)",
        ),
    ];
    for (i, (section, line, expected)) in cases.iter().enumerate() {
        let (text, at) = scenario_with(section, line);
        let name = format!("bad{i}.toml");
        std::fs::write(dir.join(&name), text).unwrap();
        let located = format!("{name}:{at}: {expected}");
        assert_exit2(&["scenarios", "--check", &name], &dir, &[&located]);
        // The same file is refused by the commands that run it, before running.
        assert_exit2(&["navigate", &name, "--out", "nav"], &dir, &[&located]);
        assert!(!dir.join("nav").exists(), "nothing written for {line}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_binary_rejects_bad_numeric_options_with_exit_2() {
    let dir = temp_dir("flags");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let map = data.join("arena.map");
    let scen = data.join("arena.map.scen");
    let (map, scen) = (map.to_str().unwrap(), scen.to_str().unwrap());
    #[rustfmt::skip]
    let cases: &[(&[&str], &[&str])] = &[
        (&["experiment", "static", "--runs", "0"], &["--runs: 0 is out of range", "[1, 100000]"]),
        (&["experiment", "static", "--runs", "100001"], &["--runs: 100001 is out of range", "[1, 100000]"]),
        (&["experiment", "static", "--jobs", "0"], &["--jobs: 0 is out of range", "[1, 1024]"]),
        (&["experiment", "static", "--jobs", "1025"], &["--jobs: 1025 is out of range", "[1, 1024]"]),
        (&["experiment", "static", "--seed=-1"], &["--seed", "-1"]),
        (&["experiment", "static", "--runs", "nan"], &["--runs", "nan"]),
        (&["navigate", "local-20x20", "--train-episodes", "100001"], &["--train-episodes: 100001 is out of range", "[0, 100000]"]),
        (&["navigate", "local-20x20", "--seed", "18446744073709551616"], &["--seed"]),
        (&["train", "local-20x20", "--episodes", "0", "--out", "q.bin"], &["--episodes: 0 is out of range", "[1, 100000]"]),
        (&["train", "local-20x20", "--episodes", "100001", "--out", "q.bin"], &["--episodes: 100001 is out of range", "[1, 100000]"]),
        (&["plan", "--map", map, "--planner", "astar", "--scen", scen, "--limit", "0"], &["--limit: 0 is out of range", "[1, inf)"]),
        (&["plan", "--map", map, "--planner", "astar", "--scen", scen, "--limit=-3"], &["--limit", "-3"]),
    ];
    for (args, fragments) in cases {
        assert_exit2(args, &dir, fragments);
    }
    // Nothing was written by any refused command.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The keys of the table under the heading of `section` in docs/parameters.md.
fn documented_keys(section: &str) -> Vec<String> {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/parameters.md"))
            .expect("docs/parameters.md");
    let header = if section == "obstacles" {
        "`[[obstacles]]`".to_string()
    } else {
        format!("`[{section}]`")
    };
    let mut inside = false;
    let mut keys = Vec::new();
    for line in doc.lines() {
        if line.starts_with("## ") || line.starts_with("### ") {
            inside = line.contains(&header);
        } else if inside
            && let Some(rest) = line.strip_prefix("| `")
            && let Some((key, _)) = rest.split_once('`')
        {
            keys.push(key.to_string());
        }
    }
    keys
}

/// Every key a section serialises is documented, and every numeric or array
/// key has rejection cases in the tables above: a new parameter cannot be
/// added without its range being documented and tested.
#[test]
fn every_parameter_is_documented_and_has_cases() {
    use iaco_qdwa::scenario::{GoalSpec, ObstacleSpec, SensingSpec, SimSpec};
    let obstacle = ObstacleSpec {
        position: [1.0, 1.0],
        radius: 0.5,
        patrol: Some([2.0, 2.0]),
        waypoints: None,
        track: None,
        speed: 0.5,
    };
    let sections: Vec<(&str, toml::Value)> = vec![
        (
            "robot",
            toml::Value::try_from(RobotSpec::paper([0.5, 0.5])).unwrap(),
        ),
        (
            "goal",
            toml::Value::try_from(GoalSpec {
                position: [1.0, 1.0],
                tolerance: 0.5,
            })
            .unwrap(),
        ),
        (
            "sensing",
            toml::Value::try_from(SensingSpec::default()).unwrap(),
        ),
        ("sim", toml::Value::try_from(SimSpec::default()).unwrap()),
        ("obstacles", toml::Value::try_from(obstacle).unwrap()),
        (
            "dwa",
            toml::Value::try_from(DwaParams {
                rollout_dt: Some(0.1),
                ..DwaParams::default()
            })
            .unwrap(),
        ),
        (
            "qdwa",
            toml::Value::try_from(QdwaParams::default()).unwrap(),
        ),
        ("aco", toml::Value::try_from(AcoParams::default()).unwrap()),
        ("pso", toml::Value::try_from(PsoParams::default()).unwrap()),
        ("nav", toml::Value::try_from(NavParams::default()).unwrap()),
        (
            "nav.refine",
            toml::Value::try_from(NavParams::default().refine).unwrap(),
        ),
        (
            "nav.map",
            toml::Value::try_from(NavParams::default().map).unwrap(),
        ),
        (
            "nav.recovery",
            toml::Value::try_from(NavParams::default().recovery).unwrap(),
        ),
        (
            "nav.passage",
            toml::Value::try_from(NavParams::default().passage).unwrap(),
        ),
    ];
    let mut keys = 0;
    for (section, value) in sections {
        let documented = documented_keys(section);
        let table = value.as_table().expect("a table");
        for (key, v) in table {
            keys += 1;
            assert!(
                documented.contains(key),
                "{section}.{key} is not in docs/parameters.md"
            );
            let numeric = v.is_float() || v.is_integer() || v.is_array();
            let cased = CASES.iter().any(|c| c.0 == section && c.1 == key)
                || ARRAY_CASES
                    .iter()
                    .any(|c| c.0 == section && c.1.starts_with(&format!("{key} =")));
            assert!(!numeric || cased, "{section}.{key} has no rejection cases");
        }
    }
    // waypoints is not serialised by the obstacle above, but has cases.
    assert!(documented_keys("obstacles").contains(&"waypoints".to_string()));
    for key in ["resolution", "origin", "rows", "file", "unknown_is_free"] {
        assert!(
            documented_keys("map").contains(&key.to_string()),
            "map.{key}"
        );
    }
    assert!(keys >= 90, "{keys} keys");
}

/// The library-only parameter structs reject NaN, infinities and values
/// outside their documented ranges, naming the parameter.
#[test]
fn library_only_parameters_are_validated() {
    use iaco_qdwa::nav::NavParams;
    use iaco_qdwa::pipeline::RefineParams;
    assert!(NavParams::default().validate().is_ok());
    assert!(RefineParams::default().validate().is_ok());
    let nav_cases: Vec<(&str, NavParams)> = vec![
        (
            "plan_margin",
            NavParams {
                plan_margin: f64::NAN,
                ..NavParams::default()
            },
        ),
        (
            "plan_margin",
            NavParams {
                plan_margin: f64::INFINITY,
                ..NavParams::default()
            },
        ),
        (
            "prune_window",
            NavParams {
                prune_window: 0,
                ..NavParams::default()
            },
        ),
        (
            "prune_window",
            NavParams {
                prune_window: 1 << 40,
                ..NavParams::default()
            },
        ),
        (
            "prune_margin",
            NavParams {
                prune_margin: -1.0,
                ..NavParams::default()
            },
        ),
    ];
    for (name, p) in nav_cases {
        let e = p.validate().expect_err(name);
        assert!(e.to_string().contains(name), "{name}: {e}");
    }
    let mut t = NavParams::default();
    t.tracker.arc_margin = f64::NAN;
    assert!(t.validate().unwrap_err().to_string().contains("arc_margin"));
    for (name, y) in [
        (
            "hold",
            YieldParams {
                hold: f64::NAN,
                ..YieldParams::default()
            },
        ),
        (
            "hold",
            YieldParams {
                hold: 61.0,
                ..YieldParams::default()
            },
        ),
        (
            "margin",
            YieldParams {
                margin: -0.1,
                ..YieldParams::default()
            },
        ),
    ] {
        let t = NavParams {
            yielding: y,
            ..NavParams::default()
        };
        let e = t.validate().unwrap_err().to_string();
        assert!(e.contains(name) && e.contains("yielding"), "{name}: {e}");
    }
    for (name, p) in [
        (
            "margin",
            RefineParams {
                margin: f64::NAN,
                ..RefineParams::default()
            },
        ),
        (
            "corridor",
            RefineParams {
                corridor: 0.0,
                ..RefineParams::default()
            },
        ),
        (
            "step",
            RefineParams {
                step: 1e-300,
                ..RefineParams::default()
            },
        ),
        (
            "step",
            RefineParams {
                step: f64::INFINITY,
                ..RefineParams::default()
            },
        ),
    ] {
        let e = p.validate().expect_err(name);
        assert!(e.to_string().contains(name), "{name}: {e}");
    }
}

// ---------------------------------------------------------------------------
// The "default" column of docs/parameters.md against the code.

/// A documented default that is a plain value.
#[derive(Debug, Clone, PartialEq)]
enum DocValue {
    /// A decimal number and its number of decimals (`None`: an exponent form,
    /// compared exactly).
    Number(f64, Option<usize>),
    /// A multiple or fraction of pi (`pi`, `pi/4`, `2 pi`), compared exactly.
    Pi(f64),
    /// `true` or `false`.
    Bool(bool),
    /// A back-quoted enum name, e.g. `` `constant-velocity` ``.
    Name(String),
    /// `[a, b, ...]` of numbers.
    Array(Vec<DocValue>),
}

/// What a non-plain default says, and what it lets the test check.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phrase {
    /// "required" / "—": no default at all; nothing to compare.
    NoDefault,
    /// "none": the key is absent (or null) in the serialised defaults.
    Absent,
    /// "empty": the resolved value is the empty string.
    Empty,
    /// "see below": a nested struct with its own table.
    Nested,
    /// "the file's stem": the resolved name is the stem given to the parser.
    FileStem,
    /// `` `sim.dt` ``: falls back to another parameter, so it is not serialised.
    FallsBack,
}

/// Every non-plain default the tables use. A default that is neither one of
/// these nor a parseable plain value fails the check, so no row is skipped
/// without being listed here.
const PHRASES: &[(&str, Phrase)] = &[
    ("required", Phrase::NoDefault),
    ("—", Phrase::NoDefault),
    ("none", Phrase::Absent),
    ("empty", Phrase::Empty),
    ("see below", Phrase::Nested),
    ("the file's stem", Phrase::FileStem),
    ("`sim.dt`", Phrase::FallsBack),
];

/// A plain number: `10`, `0.785`, `-1.5`, `1e6`.
fn parse_number(s: &str) -> Option<DocValue> {
    let s = s.trim();
    let v: f64 = s.parse().ok()?;
    if !v.is_finite() || s.chars().any(|c| c.is_ascii_alphabetic() && c != 'e') {
        return None;
    }
    if s.contains(['e', 'E']) {
        return Some(DocValue::Number(v, None));
    }
    let decimals = s.split_once('.').map_or(0, |(_, frac)| frac.len());
    Some(DocValue::Number(v, Some(decimals)))
}

/// `pi`, `pi/4`, `2 pi`, `2*pi`, `3 pi/4`.
fn parse_pi(s: &str) -> Option<DocValue> {
    let compact: String = s.chars().filter(|c| !c.is_whitespace()).collect();
    let (coef, rest) = compact.split_once("pi")?;
    let coef = coef.strip_suffix('*').unwrap_or(coef);
    let k: f64 = if coef.is_empty() {
        1.0
    } else {
        coef.parse().ok()?
    };
    let d: f64 = match rest {
        "" => 1.0,
        r => r.strip_prefix('/')?.parse().ok()?,
    };
    (k.is_finite() && d.is_finite() && d != 0.0).then(|| DocValue::Pi(k * std::f64::consts::PI / d))
}

/// A plain documented default, or why it cannot be read.
fn parse_plain(cell: &str) -> Result<DocValue, String> {
    let s = cell.trim();
    match s {
        "true" => return Ok(DocValue::Bool(true)),
        "false" => return Ok(DocValue::Bool(false)),
        _ => {}
    }
    if let Some(inner) = s.strip_prefix('`').and_then(|r| r.strip_suffix('`')) {
        let ok = !inner.is_empty()
            && inner
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_');
        return if ok {
            Ok(DocValue::Name(inner.to_string()))
        } else {
            Err(format!("{s:?} is not a kebab-case or snake_case name"))
        };
    }
    if let Some(inner) = s.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
        return inner
            .split(',')
            .map(|x| {
                parse_number(x)
                    .or_else(|| parse_pi(x))
                    .ok_or_else(|| format!("{x:?} in {s:?} is not a number"))
            })
            .collect::<Result<Vec<_>, _>>()
            .map(DocValue::Array);
    }
    parse_number(s)
        .or_else(|| parse_pi(s))
        .ok_or_else(|| format!("{s:?} is not a number, pi form, boolean, `name` or array"))
}

/// Whether `c`, the code's value, has no short decimal form (more than six
/// decimals, like pi/4), so the doc may give it rounded.
fn needs_rounding(c: f64) -> bool {
    let shortest = format!("{c}");
    shortest
        .split_once('.')
        .is_some_and(|(_, frac)| frac.len() > 6)
}

/// Compares a documented plain default with the serialised value; `Err` says
/// how they differ. A number matches when equal (relative 1e-12), or when the
/// code's value has no short decimal form and the doc gives it rounded to its
/// number of decimals (at least 2), e.g. "0.785" for pi/4.
fn compare(doc: &DocValue, code: &serde_json::Value) -> Result<(), String> {
    use serde_json::Value;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0);
    match (doc, code) {
        (DocValue::Number(d, decimals), Value::Number(n)) => {
            let c = n.as_f64().ok_or("not an f64")?;
            if close(*d, c) {
                return Ok(());
            }
            match decimals {
                Some(k) if *k >= 2 && needs_rounding(c) => {
                    let rounded: f64 = format!("{c:.k$}").parse().map_err(|_| "rounding")?;
                    if close(rounded, *d) {
                        Ok(())
                    } else {
                        Err(format!("code {c} rounds to {rounded}, doc says {d}"))
                    }
                }
                _ => Err(format!("code {c}, doc {d}")),
            }
        }
        (DocValue::Pi(d), Value::Number(n)) => {
            let c = n.as_f64().ok_or("not an f64")?;
            if close(*d, c) {
                Ok(())
            } else {
                Err(format!("code {c}, doc {d}"))
            }
        }
        (DocValue::Bool(d), Value::Bool(c)) if d == c => Ok(()),
        (DocValue::Name(d), Value::String(c)) if d == c => Ok(()),
        (DocValue::Array(d), Value::Array(c)) => {
            if d.len() != c.len() {
                return Err(format!("code has {} elements, doc {}", c.len(), d.len()));
            }
            for (i, (d, c)) in d.iter().zip(c).enumerate() {
                compare(d, c).map_err(|e| format!("[{i}]: {e}"))?;
            }
            Ok(())
        }
        _ => Err(format!("code {code}, doc {doc:?}")),
    }
}

/// One table of docs/parameters.md with a `default` column: its heading and
/// its rows (key, default cell).
struct DocTable {
    heading: String,
    rows: Vec<(String, String)>,
}

/// Every table of docs/parameters.md whose header starts
/// `| parameter | default |` (the command-line table has other columns).
fn default_tables() -> Vec<DocTable> {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/parameters.md"))
            .expect("docs/parameters.md");
    let mut heading = String::new();
    let mut tables: Vec<DocTable> = Vec::new();
    let mut inside = false;
    for line in doc.lines() {
        if line.starts_with('#') {
            heading = line.trim_start_matches('#').trim().to_string();
            inside = false;
        } else if line.starts_with("| parameter | default |") {
            tables.push(DocTable {
                heading: heading.clone(),
                rows: Vec::new(),
            });
            inside = true;
        } else if inside && line.starts_with("|---") {
        } else if inside && line.starts_with('|') {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            // "", key, default, ...
            let key = cells.get(1).copied().unwrap_or("");
            let key = key
                .strip_prefix('`')
                .and_then(|k| k.strip_suffix('`'))
                .unwrap_or_else(|| panic!("{heading}: row key {key:?} is not `quoted`"));
            let default = cells
                .get(2)
                .unwrap_or_else(|| panic!("{heading}: {key} has no default cell"));
            if let Some(t) = tables.last_mut() {
                t.rows.push((key.to_string(), default.to_string()));
            }
        } else {
            inside = false;
        }
    }
    tables
}

/// The documented default of every parameter-struct row of
/// docs/parameters.md matches what the code's defaults serialise to (with
/// serde_json): for the scenario sections both the struct's `Default` (where
/// it has one) and the section a file gets when it omits the key; for the
/// library-only structs their `Default`. Every serialised key has a row, every
/// row with a plain default has a serialised key, and every other row's
/// default is one of the listed phrases, checked as far as it says anything.
#[test]
fn every_documented_default_matches_the_code() {
    use iaco_qdwa::pipeline::RefineParams;
    use serde_json::{Value, json};

    let stem = "defaults";
    // No `name` and no `description`: the resolved ones are the defaults.
    let text = "[map]\nrows = [\"....\", \"....\", \"....\", \"....\"]\n\
        [robot]\nstart = [0.5, 0.5]\n\
        [goal]\nposition = [3.5, 3.5]\n\
        [[obstacles]]\nposition = [2.5, 0.5]\n";
    let sc = parse_scenario(text, Path::new("defaults.toml"), Path::new("."), stem)
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    let spec = &sc.spec;
    let origin = sc.known.origin();
    let RefineParams {
        enabled,
        margin,
        corridor,
        step,
        finer,
    } = RefineParams::default();
    // (heading fragment, the serialised defaults it documents: (what, value)).
    let sources: Vec<(&str, Vec<(&str, Value)>)> = vec![
        (
            "Top level",
            vec![(
                "the resolved scenario",
                json!({"name": sc.name, "description": sc.description}),
            )],
        ),
        (
            "`[map]`",
            vec![(
                "the resolved map",
                json!({
                    "resolution": sc.known.resolution(),
                    "origin": [origin.x, origin.y],
                    "unknown_is_free": spec.map.unknown_is_free,
                }),
            )],
        ),
        (
            "`[robot]`",
            vec![
                ("the file's [robot]", to(&spec.robot)),
                ("RobotSpec::paper", to(&RobotSpec::paper([0.5, 0.5]))),
            ],
        ),
        ("`[goal]`", vec![("the file's [goal]", to(&spec.goal))]),
        (
            "`[sensing]`",
            vec![
                ("the file's [sensing]", to(&spec.sensing)),
                (
                    "SensingSpec::default",
                    to(&iaco_qdwa::scenario::SensingSpec::default()),
                ),
            ],
        ),
        (
            "`[sim]`",
            vec![
                ("the file's [sim]", to(&spec.sim)),
                (
                    "SimSpec::default",
                    to(&iaco_qdwa::scenario::SimSpec::default()),
                ),
            ],
        ),
        (
            "`[[obstacles]]`",
            vec![("the file's [[obstacles]]", to(&spec.obstacles[0]))],
        ),
        (
            "`[dwa]`",
            vec![
                ("the file's [dwa]", to(&spec.dwa)),
                ("DwaParams::default", to(&DwaParams::default())),
            ],
        ),
        (
            "`[qdwa]`",
            vec![
                ("the file's [qdwa]", to(&spec.qdwa)),
                ("QdwaParams::default", to(&QdwaParams::default())),
            ],
        ),
        (
            "`[aco]`",
            vec![
                ("the file's [aco]", to(&spec.aco)),
                ("AcoParams::default", to(&AcoParams::default())),
            ],
        ),
        (
            "`[pso]`",
            vec![
                ("the file's [pso]", to(&spec.pso)),
                ("PsoParams::default", to(&PsoParams::default())),
            ],
        ),
        (
            "`nav::NavParams`",
            vec![("NavParams::default", to(&NavParams::default()))],
        ),
        (
            "`local::TrackerParams`",
            vec![
                ("TrackerParams::default", to(&TrackerParams::default())),
                (
                    "NavParams::default().tracker",
                    to(&NavParams::default().tracker),
                ),
            ],
        ),
        (
            "`nav::map::MapParams`",
            vec![
                (
                    "MapParams::default",
                    to(&iaco_qdwa::nav::map::MapParams::default()),
                ),
                ("NavParams::default().map", to(&NavParams::default().map)),
            ],
        ),
        (
            "`nav::recovery::RecoveryParams`",
            vec![
                (
                    "RecoveryParams::default",
                    to(&iaco_qdwa::nav::recovery::RecoveryParams::default()),
                ),
                (
                    "NavParams::default().recovery",
                    to(&NavParams::default().recovery),
                ),
            ],
        ),
        (
            "`nav::passage::PassageParams`",
            vec![
                (
                    "PassageParams::default",
                    to(&iaco_qdwa::nav::passage::PassageParams::default()),
                ),
                (
                    "NavParams::default().passage",
                    to(&NavParams::default().passage),
                ),
            ],
        ),
        (
            "`local::yielding::YieldParams`",
            vec![
                ("YieldParams::default", to(&YieldParams::default())),
                (
                    "NavParams::default().yielding",
                    to(&NavParams::default().yielding),
                ),
            ],
        ),
        (
            "`pipeline::RefineParams`",
            // The destructuring above breaks the build when a field is added.
            vec![(
                "RefineParams::default",
                json!({"enabled": enabled, "margin": margin, "corridor": corridor, "step": step, "finer": finer}),
            )],
        ),
        (
            "`grid::inflate::InflationLayer`",
            vec![("InflationLayer::default", to(&InflationLayer::default()))],
        ),
    ];

    let tables = default_tables();
    let mut failures: Vec<String> = Vec::new();
    let mut compared = 0; // (row, source) pairs compared as plain values
    let mut plain_rows = 0;
    let mut phrase_rows: Vec<String> = Vec::new();
    for t in &tables {
        let matching: Vec<_> = sources
            .iter()
            .filter(|(h, _)| t.heading.contains(h))
            .collect();
        let [(_, values)] = matching.as_slice() else {
            failures.push(format!(
                "table under {:?} matches {} struct sources, expected 1",
                t.heading,
                matching.len()
            ));
            continue;
        };
        for (what, value) in values {
            let obj = value
                .as_object()
                .unwrap_or_else(|| panic!("{what} is not an object"));
            for key in obj.keys() {
                if !t.rows.iter().any(|(k, _)| k == key) {
                    failures.push(format!("{}: {what} has {key}, not documented", t.heading));
                }
            }
        }
        for (key, cell) in &t.rows {
            let at = format!("{} {key} (doc default {cell:?})", t.heading);
            if let Some(&(_, phrase)) = PHRASES.iter().find(|(p, _)| p == cell) {
                phrase_rows.push(format!("{key}: {cell}"));
                for (what, value) in values {
                    let v = value.get(key);
                    let ok = match phrase {
                        Phrase::NoDefault => true,
                        Phrase::Absent | Phrase::FallsBack => v.is_none_or(Value::is_null),
                        Phrase::Empty => v == Some(&json!("")),
                        Phrase::Nested => v.is_some_and(Value::is_object),
                        Phrase::FileStem => v == Some(&json!(stem)),
                    };
                    if !ok {
                        failures.push(format!("{at}: {what} has {v:?}"));
                    }
                }
                continue;
            }
            let doc = match parse_plain(cell) {
                Ok(d) => d,
                Err(e) => {
                    failures.push(format!("{at}: not a plain value ({e}) and not in PHRASES"));
                    continue;
                }
            };
            plain_rows += 1;
            for (what, value) in values {
                match value.get(key) {
                    None => failures.push(format!("{at}: {what} does not serialise {key}")),
                    Some(v) => {
                        compared += 1;
                        if let Err(e) = compare(&doc, v) {
                            failures.push(format!("{at}: {what}: {e}"));
                        }
                    }
                }
            }
        }
    }
    for (h, _) in &sources {
        let n = tables.iter().filter(|t| t.heading.contains(h)).count();
        if n != 1 {
            failures.push(format!("{n} tables under a heading with {h}, expected 1"));
        }
    }
    eprintln!(
        "{} tables; {plain_rows} rows with plain defaults, {compared} comparisons; {} rows \
         with phrases: {}",
        tables.len(),
        phrase_rows.len(),
        phrase_rows.join(", ")
    );
    assert!(
        failures.is_empty(),
        "docs/parameters.md defaults:\n{}",
        failures.join("\n")
    );
    assert!(
        plain_rows >= 100 && compared >= 150,
        "{plain_rows} rows, {compared} comparisons"
    );
}

/// The serde_json value of a parameter struct.
fn to<T: serde::Serialize>(v: &T) -> serde_json::Value {
    serde_json::to_value(v).expect("serialisable")
}

/// The default-value parser reads the forms the doc uses and refuses others,
/// and the comparison tolerates rounding only of values without a short form.
#[test]
fn the_default_parser_and_comparison_can_fail() {
    use serde_json::json;
    let quarter_pi = std::f64::consts::FRAC_PI_4;
    assert_eq!(parse_plain("pi/4"), Ok(DocValue::Pi(quarter_pi)));
    assert_eq!(parse_plain("10"), Ok(DocValue::Number(10.0, Some(0))));
    assert_eq!(parse_plain("0.785"), Ok(DocValue::Number(0.785, Some(3))));
    assert_eq!(
        parse_plain("`min-max`"),
        Ok(DocValue::Name("min-max".into()))
    );
    assert!(parse_plain("[8, 15, 8]").is_ok());
    for bad in [
        "ten",
        "0.1 m",
        "`Min Max`",
        "[1, x]",
        "pi/0",
        "nan",
        "inf",
        "",
    ] {
        assert!(parse_plain(bad).is_err(), "{bad:?} parsed");
    }
    let ok = |d: &str, c: serde_json::Value| compare(&parse_plain(d).unwrap(), &c);
    assert!(ok("pi/4", json!(quarter_pi)).is_ok());
    assert!(ok("0.785", json!(quarter_pi)).is_ok());
    assert!(ok("0.79", json!(quarter_pi)).is_ok());
    assert!(ok("0.786", json!(quarter_pi)).is_err());
    assert!(
        ok("0.8", json!(quarter_pi)).is_err(),
        "one decimal is too coarse"
    );
    assert!(ok("pi/4", json!(0.785)).is_err());
    assert!(ok("10", json!(10.3)).is_err());
    assert!(ok("0.30", json!(0.304)).is_err(), "0.304 has a short form");
    assert!(ok("10", json!(10)).is_ok());
    assert!(ok("1.0", json!(1)).is_ok());
    assert!(ok("true", json!(false)).is_err());
    assert!(ok("true", json!(1)).is_err());
    assert!(ok("`sum`", json!("raw")).is_err());
    assert!(ok("[8, 15]", json!([8, 16])).is_err());
    assert!(ok("[8, 15]", json!([8, 15, 1])).is_err());
    assert!(ok("[0, 0]", json!([0.0, 0.0])).is_ok());
}
