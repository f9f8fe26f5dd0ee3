//! Determinism: the same seed gives bit-identical results within one
//! process (every planner's plan, a whole navigation trace), a few pinned
//! results catch accidental behaviour changes, and the experiments'
//! `results.json` does not depend on `--jobs` once the wall-clock fields are
//! removed (compared as serialised bytes).
//!
//! The pins are constants below. When one fails, its message prints the new
//! values ready to paste; update them **only if the behaviour change is
//! intended**.

use crate::support;

use iaco_qdwa::combos::{
    Combo, ComboRun, LocalKind, QdwaSetup, RefineParams, global_planner, run_combo,
};
use iaco_qdwa::experiment::{ExperimentConfig, Results, protocol};
use iaco_qdwa::global::registry::{PlannerParams, planner};
use iaco_qdwa::global::{AcoParams, Plan, PlannerKind, PsoParams};
use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::{read_map, read_scen};
use iaco_qdwa::nav::Navigator;
use iaco_qdwa::sim::Trace;
use support::{data, load};

/// FNV-1a over the cells of a path (x then y, little-endian i32), the path
/// fingerprint of the pins.
fn path_hash(path: &[Cell]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for c in path {
        for b in c.x.to_le_bytes().into_iter().chain(c.y.to_le_bytes()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Two plans are the same bit for bit (f64 compared by `to_bits`, so NaN
/// and -0.0 count too).
fn assert_same_plan(a: &Plan, b: &Plan, what: &str) {
    assert_eq!(a.found, b.found, "{what}: found");
    assert_eq!(a.path, b.path, "{what}: path");
    assert_eq!(a.length.to_bits(), b.length.to_bits(), "{what}: length");
    assert_eq!(a.turns, b.turns, "{what}: turns");
    assert_eq!(a.iterations, b.iterations, "{what}: iterations");
    assert_eq!(a.converged_at, b.converged_at, "{what}: converged_at");
    assert_eq!(
        bits(&a.best_per_iteration),
        bits(&b.best_per_iteration),
        "{what}: best per iteration"
    );
    assert_eq!(
        bits(&a.mean_per_iteration),
        bits(&b.mean_per_iteration),
        "{what}: mean per iteration"
    );
    assert_eq!(a.explored, b.explored, "{what}: explored");
}

fn assert_same_trace(a: &Trace, b: &Trace, what: &str) {
    assert_eq!(a.dt.to_bits(), b.dt.to_bits(), "{what}: dt");
    assert_eq!(a.robot_radius.to_bits(), b.robot_radius.to_bits());
    for (name, x, y) in [
        ("t", &a.t, &b.t),
        ("x", &a.x, &b.x),
        ("y", &a.y, &b.y),
        ("theta", &a.theta, &b.theta),
        ("v", &a.v, &b.v),
        ("omega", &a.omega, &b.omega),
    ] {
        assert_eq!(bits(x), bits(y), "{what}: trace column {name}");
    }
    assert_eq!(a.mode, b.mode, "{what}: modes");
    assert_eq!(a.obstacles.len(), b.obstacles.len());
    for (p, q) in a.obstacles.iter().zip(&b.obstacles) {
        assert_eq!(p.radius.to_bits(), q.radius.to_bits());
        assert_eq!(bits(&p.x), bits(&q.x), "{what}: obstacle x");
        assert_eq!(bits(&p.y), bits(&q.y), "{what}: obstacle y");
    }
}

/// Small colonies and swarms for the repeat test (the pins use the
/// scenario's own parameters).
fn small_params() -> PlannerParams {
    PlannerParams {
        aco: AcoParams {
            ants: 10,
            iterations: 10,
            ..AcoParams::default()
        },
        pso: PsoParams {
            particles: 10,
            iterations: 15,
            ..PsoParams::default()
        },
    }
}

#[test]
fn every_planner_gives_the_same_plan_twice_for_a_seed() {
    let sc = load("static-complex");
    let (start, goal) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
    let maze = read_map(&data("random-32-32-20.map")).expect("map");
    let entry = &read_scen(&data("random-32-32-20-random-1.scen")).expect("scen")[13];
    let params = small_params();
    for kind in PlannerKind::ALL {
        let p = planner(kind, &params).expect("planner");
        for (grid, s, g, name) in [
            (&sc.known, start, goal, "static-complex"),
            (&maze, entry.start, entry.goal, "random-32-32-20"),
        ] {
            for seed in [0u64, 7, u64::MAX] {
                let a = p.plan(grid, s, g, seed).expect("plan");
                let b = p.plan(grid, s, g, seed).expect("plan");
                assert!(a.found, "{kind} on {name}: no path");
                assert_same_plan(&a, &b, &format!("{kind} on {name}, seed {seed}"));
            }
        }
    }
}

fn iaco_qdwa_run(seed: u64) -> ComboRun {
    let sc = load("dynamic-state1-centred");
    run_combo(
        &sc,
        Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
        seed,
        &QdwaSetup::Train(NAV_PIN_TRAIN_EPISODES),
        &Navigator::default(),
        &RefineParams::default(),
    )
    .expect("run")
}

#[test]
fn a_combo_run_is_bit_identical_twice_for_a_seed() {
    let sc = load("dynamic-state1");
    for combo in [
        Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
        Combo::new(PlannerKind::Pso, LocalKind::Dwa),
    ] {
        let run = || {
            run_combo(
                &sc,
                combo,
                11,
                &QdwaSetup::Train(3),
                &Navigator::default(),
                &RefineParams::default(),
            )
            .expect("run")
        };
        let (a, b) = (run(), run());
        let what = combo.name();
        assert_eq!(a.episode.outcome, b.episode.outcome, "{what}: outcome");
        assert_same_plan(&a.episode.plan, &b.episode.plan, &what);
        assert_same_trace(&a.episode.trace, &b.episode.trace, &what);
        let pts = |r: &ComboRun| -> Vec<u64> {
            r.episode
                .global_path
                .iter()
                .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
                .collect()
        };
        assert_eq!(pts(&a), pts(&b), "{what}: global path");
        assert_eq!(a.episode.local_goals, b.episode.local_goals, "{what}");
        assert_eq!(a.train_episodes, b.train_episodes, "{what}");
        assert_eq!(a.train_successes, b.train_successes, "{what}");
        assert_eq!(a.settled_at, b.settled_at, "{what}");
    }
}

// ---------------------------------------------------------------------------
// Pinned results
// ---------------------------------------------------------------------------

/// IACO on the embedded `static-simple` with its `[aco]` parameters, seed 7.
const IACO_STATIC_SIMPLE_SEED7: (f64, u64, usize) = (31.371932189533364, 0xf623563ff7082248, 5);

/// A* on `tests/data/random-32-32-20.map`, line 15 of
/// `random-32-32-20-random-1.scen` (entry 13, 3 27 -> 24 0).
const ASTAR_RANDOM_32_ENTRY13: (f64, u64, usize) = (40.384776310850235, 0x8783a8a855724ca5, 36);

// ----- Navigation pins ------------------------------------------------------
// These move with the path tracker (src/local/tracker.rs, src/nav.rs,
// src/combos.rs) and the dense scenarios. Update them in one go, only if the
// change is intended.

/// Training episodes of the pinned `iaco-qdwa` run (`QdwaSetup::Train`).
const NAV_PIN_TRAIN_EPISODES: usize = 5;
/// `iaco-qdwa` on `dynamic-state1-centred`, seed 5: outcome, steps, final x, final y.
const NAV_PIN_IACO_QDWA_STATE1_SEED5: (&str, usize, f64, f64) =
    ("timeout", 450, 18.01047159415347, 11.899175373280885);
// ----- end of the navigation pins --------------------------------------------

const UPDATE: &str = "update these constants only if the behaviour change is intended";

fn check_plan_pin(name: &str, plan: &Plan, pin: (f64, u64, usize)) {
    let got = (plan.length, path_hash(&plan.path), plan.path.len());
    let ok = (got.0 - pin.0).abs() <= 1e-9 && got.1 == pin.1 && got.2 == pin.2;
    assert!(
        ok,
        "{name} changed: (length, path hash, waypoints) = {pin:?} pinned, now\n    \
         const {name}: (f64, u64, usize) = ({:?}, {:#x}, {});\npath {:?}\n({UPDATE})",
        got.0, got.1, got.2, plan.path
    );
}

#[test]
fn pinned_iaco_on_static_simple() {
    let sc = load("static-simple");
    let p = global_planner(PlannerKind::Iaco, &sc).expect("iaco");
    let plan = p
        .plan(
            &sc.known,
            sc.start_cell().unwrap(),
            sc.goal_cell().unwrap(),
            7,
        )
        .expect("plan");
    check_plan_pin("IACO_STATIC_SIMPLE_SEED7", &plan, IACO_STATIC_SIMPLE_SEED7);
}

#[test]
fn pinned_astar_on_a_movingai_line() {
    let grid: Grid = read_map(&data("random-32-32-20.map")).expect("map");
    let entries = read_scen(&data("random-32-32-20-random-1.scen")).expect("scen");
    let e = &entries[13];
    assert_eq!((e.start, e.goal), (Cell::new(3, 27), Cell::new(24, 0)));
    let p = planner(PlannerKind::Astar, &PlannerParams::default()).expect("astar");
    let plan = p.plan(&grid, e.start, e.goal, 0).expect("plan");
    // The benchmark's own optimum, to its 8 decimals.
    assert!((plan.length - e.optimal).abs() < 1e-7, "{}", plan.length);
    check_plan_pin("ASTAR_RANDOM_32_ENTRY13", &plan, ASTAR_RANDOM_32_ENTRY13);
}

#[test]
fn pinned_iaco_qdwa_on_dynamic_state1() {
    let run = iaco_qdwa_run(5);
    let e = &run.episode;
    let last = e.trace.len() - 1;
    let got = (
        e.outcome.name(),
        e.metrics.steps,
        e.trace.x[last],
        e.trace.y[last],
    );
    let pin = NAV_PIN_IACO_QDWA_STATE1_SEED5;
    let ok = got.0 == pin.0
        && got.1 == pin.1
        && (got.2 - pin.2).abs() <= 1e-9
        && (got.3 - pin.3).abs() <= 1e-9;
    assert!(
        ok,
        "iaco-qdwa on dynamic-state1-centred, seed 5 changed: (outcome, steps, x, y) = {pin:?} \
         pinned, now\n    const NAV_PIN_IACO_QDWA_STATE1_SEED5: (&str, usize, f64, f64) = \
         ({:?}, {}, {:?}, {:?});\n({UPDATE}; the navigation pins move with the path tracker)",
        got.0, got.1, got.2, got.3
    );
}

// ---------------------------------------------------------------------------
// Experiments across jobs
// ---------------------------------------------------------------------------

/// results.json as `write_output` serialises it, without its wall-clock
/// fields (`support::without_timings`).
fn results_without_timings(r: &Results) -> String {
    let v = serde_json::to_value(r).expect("results serialise");
    serde_json::to_string_pretty(&support::without_timings(v)).expect("json")
}

/// `name` with `runs` runs on `jobs` threads and QDWA's training cut short
/// ([`support::SHORT_TRAINING`]): what is compared is the split over the
/// threads, not the training.
fn experiment(name: &str, runs: usize, jobs: usize) -> String {
    let cfg = ExperimentConfig {
        runs: Some(runs),
        seed: 1000,
        jobs,
        progress: None,
        overrides: short_training(),
        compare: Default::default(),
    };
    let run = protocol(name).expect("protocol");
    let out = run(&cfg).expect("experiment runs");
    results_without_timings(&out.results)
}

fn short_training() -> Vec<iaco_qdwa::scenario::overrides::Override> {
    iaco_qdwa::scenario::overrides::parse_all(&support::SHORT_TRAINING).expect("overrides")
}

fn first_difference(a: &str, b: &str) -> String {
    let at = a
        .bytes()
        .zip(b.bytes())
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()));
    let lo = at.saturating_sub(200);
    format!(
        "first difference at byte {at}:\n--- jobs 1\n{}\n--- jobs 2\n{}",
        String::from_utf8_lossy(&a.as_bytes()[lo..(at + 200).min(a.len())]),
        String::from_utf8_lossy(&b.as_bytes()[lo..(at + 200).min(b.len())])
    )
}

#[test]
fn static_results_are_byte_identical_for_one_and_two_jobs() {
    let (one, two) = (experiment("static", 2, 1), experiment("static", 2, 2));
    assert!(one.contains("\"length\""), "{one}");
    assert!(one == two, "{}", first_difference(&one, &two));
}

#[test]
fn compare_results_are_byte_identical_for_one_and_two_jobs() {
    use iaco_qdwa::experiment::compare::{CompareSpec, Phases};
    let run = |jobs| {
        let cfg = ExperimentConfig {
            runs: Some(3),
            seed: 1000,
            jobs,
            progress: None,
            overrides: Vec::new(),
            compare: CompareSpec {
                scenarios: vec!["dynamic-state2".to_string()],
                algorithms: vec!["astar-qdwa".parse().unwrap(), "iaco-dwa".parse().unwrap()],
                avoid: Default::default(),
                replan: iaco_qdwa::nav::Replan::Blocked,
                phases: Phases::Random,
                blocks: 2,
            },
        };
        results_without_timings(
            &protocol("compare").expect("protocol")(&cfg)
                .expect("runs")
                .results,
        )
    };
    let (one, two) = (run(1), run(2));
    assert!(
        one.contains("astar-qdwa") && one.contains("mcnemar_p"),
        "{one}"
    );
    assert!(one == two, "{}", first_difference(&one, &two));
}

#[test]
fn dynamic_results_are_byte_identical_for_one_and_two_jobs() {
    let (one, two) = (experiment("dynamic", 2, 1), experiment("dynamic", 2, 2));
    assert!(one.contains("iaco-qdwa"), "{one}");
    assert!(one == two, "{}", first_difference(&one, &two));
}

/// Rows whose runs are one repeated episode say so; rows of distinct runs
/// (random mover phases) do not.
#[test]
fn repeated_runs_are_flagged_and_distinct_runs_are_not() {
    let cfg = |runs| ExperimentConfig {
        runs: Some(runs),
        seed: 1000,
        jobs: 2,
        progress: None,
        overrides: short_training(),
        compare: Default::default(),
    };
    let notes = |name: &str| -> Vec<String> {
        let out = protocol(name).expect("protocol")(&cfg(3)).expect("runs");
        // The yielding navigator's tables are left out: where the movers
        // never slow it, its runs are one episode whatever their phases.
        out.results
            .tables
            .iter()
            .filter(|t| !t.id.contains("yield"))
            .flat_map(|t| t.notes.clone())
            .filter(|n| n.contains("distinct episode"))
            .collect()
    };
    let fixed = notes("dynamic");
    assert!(
        fixed
            .iter()
            .any(|n| n.starts_with("`aco-dwa`: its 3 runs are 1 distinct")),
        "{fixed:?}"
    );
    let phases = notes("dynamic-phases");
    assert!(
        phases.iter().all(|n| !n.starts_with("`aco-dwa`")),
        "{phases:?}"
    );
}
