//! Generated worlds: `scenarios generate`, the suite's digest, the movers'
//! keyframes, the labels and the oracle (docs/worlds.md).

use crate::support;

use std::path::{Path, PathBuf};

use iaco_qdwa::grid::Point;
use iaco_qdwa::scenario::parse_scenario;
use iaco_qdwa::sim::Motion;
use iaco_qdwa::worlds::{self, Family, GenSpec, oracle, suite};
use support::bin;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-worlds-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The digest of suite v1's 400 generated files: a change of the generator
/// that moves any byte of any world changes it (then say so in the log and
/// pin the new digest, or add a suite `v2` and keep `v1`).
const V1_DIGEST: u64 = 0x117a_f945_9fb3_2d58;

#[test]
fn suite_v1_regenerates_bit_identically() {
    let worlds = suite::worlds(&suite::V1, None, None).unwrap();
    assert_eq!(worlds.len(), 400);
    assert_eq!(
        worlds::digest(&worlds),
        V1_DIGEST,
        "digest {:016x}",
        worlds::digest(&worlds)
    );
    // Every world loads, as its own file would, and is drivable.
    for w in worlds.iter().step_by(23) {
        let sc = w.scenario().unwrap();
        assert!(oracle::drivable(&sc).drivable, "{}", w.name);
    }
}

#[test]
fn a_world_does_not_depend_on_how_many_are_generated() {
    let spec = suite::spec(&suite::V1.entries[5]).unwrap();
    let third = worlds::generate(&spec, 2).unwrap();
    let again = suite::worlds(&suite::V1, Some(Family::Crowd), Some(3)).unwrap();
    assert_eq!(again[2], third);
    assert_ne!(again[1].toml, third.toml);
}

fn generate(dir: &Path, args: &[&str]) -> std::process::Output {
    bin()
        .args(["scenarios", "generate", "--out"])
        .arg(dir)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn every_family_writes_files_that_check_and_navigate_loads() {
    let map = support::data("arena.map");
    for family in Family::ALL {
        let dir = temp(family.name());
        let mut args = vec!["--family", family.name(), "--count", "2", "--seed", "7"];
        if family == Family::Movingai {
            args.extend(["--map", map.to_str().unwrap()]);
        }
        let o = generate(&dir, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        for i in 0..2 {
            let file = dir.join(format!("{}-7-{i:03}.toml", family.name()));
            let o = bin()
                .arg("scenarios")
                .arg("--check")
                .arg(&file)
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let text = String::from_utf8_lossy(&o.stdout);
            assert!(text.starts_with("ok: "), "{text}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    // navigate runs one (a second of it).
    let dir = temp("navigate");
    assert!(
        generate(&dir, &["--family", "crowd", "--count", "1"])
            .status
            .success()
    );
    let o = bin()
        .arg("navigate")
        .arg(dir.join("crowd-1-000.toml"))
        .args([
            "--global",
            "astar",
            "--local",
            "dwa",
            "--set",
            "sim.time_limit=1",
        ])
        .output()
        .unwrap();
    assert!(o.status.success() || o.status.code() == Some(1), "{o:?}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("outcome"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_2_with_one_message_and_writes_nothing() {
    let bad_map = temp("bad-map.map");
    std::fs::write(&bad_map, "type octile\nheight 2\nwidth x\nmap\n..\n..\n").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--family".into(),
                "forest".into(),
                "--count".into(),
                "3".into(),
            ],
            "unknown family \"forest\"",
        ),
        (
            vec![
                "--family".into(),
                "open".into(),
                "--count".into(),
                "0".into(),
            ],
            "--count",
        ),
        (
            vec![
                "--family".into(),
                "blocks".into(),
                "--count".into(),
                "2".into(),
                "--density".into(),
                "0.6".into(),
            ],
            "[0.1, 0.35]",
        ),
        (
            vec![
                "--family".into(),
                "rooms".into(),
                "--count".into(),
                "2".into(),
                "--density".into(),
                "0.2".into(),
            ],
            "no density parameter",
        ),
        (
            vec![
                "--family".into(),
                "movingai".into(),
                "--count".into(),
                "2".into(),
            ],
            "--map",
        ),
        (
            vec![
                "--family".into(),
                "movingai".into(),
                "--count".into(),
                "2".into(),
                "--map".into(),
                bad_map.display().to_string(),
            ],
            "width",
        ),
        (
            vec![
                "--family".into(),
                "movingai".into(),
                "--count".into(),
                "2".into(),
                "--map".into(),
                "/no/such.map".into(),
            ],
            "such.map",
        ),
    ];
    for (args, want) in cases {
        let dir = temp("refused");
        let o = generate(&dir, &args.iter().map(String::as_str).collect::<Vec<_>>());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!dir.exists(), "{args:?} wrote {}", dir.display());
    }
    let _ = std::fs::remove_file(&bad_map);
}

const CORRIDOR: &str = r#"
[map]
resolution = 0.5
rows = [
  "@@@@@@@@@@@@@@@@@@@@@@@@@@",
  "@@@@@@@@@@@@@@@@@@@@@@@@@@",
  "..........................",
  "..........................",
  "@@@@@@@@@@@@@@@@@@@@@@@@@@",
  "@@@@@@@@@@@@@@@@@@@@@@@@@@",
]
[robot]
radius = 0.3
max_speed = 1.0
start = [0.75, 1.5]
[goal]
position = [12.25, 1.5]
tolerance = 0.5
[sim]
time_limit = 40.0
"#;

fn corridor(extra: &str) -> iaco_qdwa::scenario::Scenario {
    parse_scenario(
        &format!("{CORRIDOR}{extra}"),
        Path::new("corridor.toml"),
        Path::new("."),
        "corridor",
    )
    .unwrap()
}

#[test]
fn the_oracle_drives_at_the_speed_limit_and_waits_for_a_mover() {
    // An empty corridor: the lattice route at 1 m/s, 11 m to the goal disc.
    let free = corridor("");
    let labels = oracle::label(&free).unwrap();
    assert!(labels.drivable);
    let t = labels.oracle_s.unwrap();
    assert!((t - 11.0).abs() < 0.3, "{t}");
    // A mover standing in the corridor from 0 to 20 s, then leaving it
    // (up through the wall, as unknown obstacles may): the robot waits.
    let blocked = corridor(
        "[[obstacles]]\nposition = [6.5, 1.5]\nradius = 0.4\ntrack = [[20.0, 6.5, 1.5], [21.0, 6.5, 4.0]]\n",
    );
    let (t, _) = oracle::oracle_time(&blocked).unwrap();
    let t = t.unwrap();
    assert!(t > 20.0 && t < 27.0, "{t}");
    // Standing there until after the time limit: drivable (it moves, so
    // it is no static obstacle), not winnable.
    let stuck = corridor(
        "[[obstacles]]\nposition = [6.5, 1.5]\nradius = 0.4\ntrack = [[45.0, 6.5, 1.5], [46.0, 6.5, 4.0]]\n",
    );
    let labels = oracle::label(&stuck).unwrap();
    assert!(labels.drivable);
    assert_eq!(labels.oracle_s, None);
    // A static disc closing the corridor: not drivable.
    let closed = corridor("[[obstacles]]\nposition = [6.5, 1.5]\nradius = 0.4\nspeed = 0.0\n");
    assert!(!oracle::drivable(&closed).drivable);
}

#[test]
fn a_track_goes_through_its_keyframes_and_bad_ones_are_refused() {
    let sc = corridor(
        "[[obstacles]]\nposition = [6.5, 1.5]\nradius = 0.2\ntrack = [[2.0, 8.5, 1.5], [3.0, 8.5, 1.5], [4.0, 6.5, 1.5]]\n",
    );
    let o = &sc.obstacles[0];
    assert!(matches!(o.motion, Motion::Track { .. }));
    assert!(o.position_at(1.0).distance(Point::new(7.5, 1.5)) < 1e-12);
    assert!(o.position_at(2.5).distance(Point::new(8.5, 1.5)) < 1e-12);
    assert!(o.position_at(100.0).distance(Point::new(6.5, 1.5)) < 1e-12);
    for (extra, want) in [
        (
            "track = [[2.0, 8.5, 1.5], [1.0, 8.5, 1.5]]",
            "keyframe 1: time 1 s",
        ),
        ("track = [[2.0, 8.5]]", "three numbers [t, x, y]"),
        ("track = []", "empty"),
        (
            "track = [[2.0, 8.5, 1.5]]\npatrol = [1.0, 1.5]",
            "not several",
        ),
    ] {
        let text = format!("{CORRIDOR}[[obstacles]]\nposition = [6.5, 1.5]\n{extra}\n");
        let e = parse_scenario(&text, Path::new("c.toml"), Path::new("."), "c").unwrap_err();
        assert!(e.to_string().contains(want), "{extra}: {e}");
        assert!(
            e.to_string().contains("obstacles[0].track") || e.to_string().contains("track"),
            "{e}"
        );
    }
}

#[test]
fn the_density_is_checked_against_the_family() {
    assert!(GenSpec::new(Family::Open, 1, Some(5.0), None).is_ok());
    let e = GenSpec::new(Family::Open, 1, Some(20.0), None).unwrap_err();
    assert_eq!(e.field(), Some("--density"));
    let spec = GenSpec::new(Family::Blocks, 3, Some(0.3), None).unwrap();
    let w = worlds::generate(&spec, 0).unwrap();
    let sc = w.scenario().unwrap();
    let share = sc.truth.count_blocked() as f64 / (sc.truth.width() * sc.truth.height()) as f64;
    assert!((0.3..0.45).contains(&share), "{share}");
}
