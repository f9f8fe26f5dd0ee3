//! The lidar and its tracker (docs/perception.md): the `[sensing]` keys
//! refused through the CLI, occlusion, tracking figures on a patrol, the
//! same seed giving the same record, and the exact sensor's output unchanged.

use crate::support;

use std::path::Path;

use iaco_qdwa::grid::Point;
use iaco_qdwa::model::Mode;
use iaco_qdwa::perception::LidarParams;
use iaco_qdwa::perception::metrics::evaluate;
use iaco_qdwa::scenario::{Scenario, parse_scenario};
use iaco_qdwa::sim::{LidarSensor, Sensor, Simulator};
use support::bin;

/// A 14 x 8 room, the robot at rest at (2, 4), one mover patrolling x = 6
/// between y = 1.5 and y = 6.5 at 0.5 m/s; `wall` puts a full-height wall
/// at column 4 between them; `sensing` is the `[sensing]` section.
fn room(wall: bool, sensing: &str) -> Scenario {
    let row = if wall {
        "....#........."
    } else {
        ".............."
    };
    let rows: Vec<String> = (0..8).map(|_| format!("\"{row}\"")).collect();
    let text = format!(
        r#"
[map]
rows = [{}]

[robot]
radius = 0.3
start = [2.0, 4.0]

[goal]
position = [12.5, 4.0]

[sensing]
{sensing}

[[obstacles]]
position = [6.0, 1.5]
patrol = [6.0, 6.5]
radius = 0.4
speed = 0.5
"#,
        rows.join(", ")
    );
    parse_scenario(&text, Path::new("room.toml"), Path::new("."), "room").expect("room loads")
}

/// The robot standing still for `steps` steps under the lidar of `sc`: the
/// sensor's record and the trace.
fn stand(
    sc: &Scenario,
    seed: u64,
    steps: usize,
) -> (
    Vec<iaco_qdwa::perception::metrics::PerceptionStep>,
    iaco_qdwa::sim::Trace,
) {
    let params = LidarParams::from_spec(&sc.spec.sensing).unwrap().unwrap();
    let mut sensor = LidarSensor::new(sc, params, seed);
    let mut sim = Simulator::new(sc);
    for _ in 0..steps {
        sensor.sense(&sim);
        sim.step((0.0, 0.0), Mode::Track);
    }
    (sensor.take_record(), sim.into_trace())
}

const QUIET: &str = "range = 6.0\nmodel = \"lidar\"\nnoise_rel = 0.0\nrange_max = 8.0";

#[test]
fn a_patrol_in_view_is_tracked_within_the_targets() {
    let sc = room(false, QUIET);
    let (record, trace) = stand(&sc, 1, 200);
    let m = evaluate(&sc, &trace, &record);
    // Confirmed after three scans (5 Hz): 0.4 s, never later than 1 s.
    let first = record.iter().find(|s| !s.tracks.is_empty()).unwrap();
    assert!(first.t <= 1.0 + 1e-9, "first confirmed at {}", first.t);
    assert!(m.position_rmse_m.unwrap() < 0.10, "{m:?}");
    assert!(m.velocity_rmse_mps.unwrap() < 0.15, "{m:?}");
    assert_eq!(m.false_tracks, 0, "{m:?}");
    // Seen turning at both ends: a reversal hypothesis along the patrol.
    let last = record.last().unwrap();
    let ends = last.tracks[0].turn_back.expect("a reversal hypothesis");
    let (lo, hi) = (ends[0][1].min(ends[1][1]), ends[0][1].max(ends[1][1]));
    assert!((lo - 1.5).abs() < 0.3 && (hi - 6.5).abs() < 0.3, "{ends:?}");
    // The velocity points along the patrol.
    for s in record.iter().skip(20) {
        for t in &s.tracks {
            let v = Point::new(t.velocity[0], t.velocity[1]);
            assert!(v.x.abs() < 0.2, "{t:?} at {}", s.t);
        }
    }
}

#[test]
fn a_wall_hides_the_mover_and_explains_its_own_returns() {
    let sc = room(true, QUIET);
    let (record, _) = stand(&sc, 1, 60);
    assert!(record.iter().all(|s| s.tracks.is_empty()));
    // Every scan's returns stop at the wall (x = 4) or nearer.
    let scans: Vec<_> = record.iter().filter(|s| !s.scan.is_empty()).collect();
    assert_eq!(scans.len(), 30);
    assert!(
        scans
            .iter()
            .all(|s| s.scan.iter().all(|p| p[0] <= 4.0 + 0.05))
    );
}

#[test]
fn the_same_seed_gives_the_same_record() {
    let sc = room(false, "model = \"lidar\"\ndropout = 0.1");
    let a = stand(&sc, 7, 40).0;
    let b = stand(&sc, 7, 40).0;
    let c = stand(&sc, 8, 40).0;
    assert_eq!(a, b);
    assert_ne!(a, c);
}

/// `navigate` on `args` with `--set` overrides: its exit status and stderr.
fn navigate(sets: &[&str]) -> (Option<i32>, String, String) {
    let mut cmd = bin();
    cmd.args([
        "navigate",
        "dynamic-state1",
        "--global",
        "astar",
        "--local",
        "dwa",
    ]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_lidar_keys_exit_2_naming_the_field_and_the_range() {
    for (set, field, range) in [
        ("sensing.beams=0", "sensing.beams", "[1, 100000]"),
        ("sensing.fov_deg=0", "sensing.fov_deg", "(0, 360]"),
        ("sensing.fov_deg=361", "sensing.fov_deg", "(0, 360]"),
        ("sensing.noise_std=-0.1", "sensing.noise_std", "[0, inf)"),
        ("sensing.noise_std=nan", "sensing.noise_std", "[0, inf)"),
        ("sensing.dropout=1", "sensing.dropout", "[0, 1)"),
        ("sensing.dropout=-0.5", "sensing.dropout", "[0, 1)"),
        (
            "sensing.point_radius=-0.01",
            "sensing.point_radius",
            "[0, 1]",
        ),
        ("sensing.point_radius=1.5", "sensing.point_radius", "[0, 1]"),
        ("sensing.point_radius=nan", "sensing.point_radius", "[0, 1]"),
        (
            "sensing.preset=lds-99",
            "sensing.preset",
            "\"hokuyo-ust-10lx\"",
        ),
        ("sensing.range_max=0.1", "sensing.range_max", "range_min"),
    ] {
        let (code, _, err) = navigate(&["sensing.model=lidar", set]);
        assert_eq!(code, Some(2), "{set}: {err}");
        assert!(err.contains(field) && err.contains(range), "{set}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{set}: {err}");
    }
    let (code, _, err) = navigate(&["sensing.model=sonar"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("sensing.model") && err.contains("\"lidar\""),
        "{err}"
    );
    // A lidar key without the lidar.
    let (code, _, err) = navigate(&["sensing.beams=90"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("sensing.beams") && err.contains("model"),
        "{err}"
    );
}

#[test]
fn a_scenario_file_with_a_bad_lidar_key_names_its_line() {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-lidar-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "[map]\nrows = [\"....\", \"....\"]\n\n[robot]\nradius = 0.2\nstart = [0.5, 0.5]\n\n\
         [goal]\nposition = [3.5, 1.5]\n\n[sensing]\nmodel = \"lidar\"\nfov_deg = 400.0\n",
    )
    .unwrap();
    let out = bin().arg("navigate").arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.toml:13:"), "{err}");
    assert!(
        err.contains("sensing.fov_deg") && err.contains("(0, 360]"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn navigate_reports_perception_with_the_lidar_only() {
    let (code, exact, _) = navigate(&[]);
    assert_eq!(code, Some(0));
    assert!(!exact.contains("perception"), "{exact}");
    let mut cmd = bin();
    cmd.args([
        "navigate",
        "dynamic-state2",
        "--global",
        "astar",
        "--local",
        "dwa",
    ])
    .args(["--set", "sensing.model=lidar", "--json"]);
    let out = cmd.output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let p = &v["perception"];
    assert_eq!(p["model"], "lidar");
    assert_eq!(p["preset"], "lds-01");
    assert_eq!(p["lidar"]["beams"], 360);
    let steps = p["steps"].as_array().unwrap();
    // One entry per decision (and one more when the local planner
    // observes the last step).
    let n = v["steps"].as_u64().unwrap() as usize;
    assert!(
        steps.len() == n || steps.len() == n + 1,
        "{} vs {n}",
        steps.len()
    );
    assert!(
        steps
            .iter()
            .any(|s| !s["tracks"].as_array().unwrap().is_empty())
    );
    for key in [
        "position_rmse_m",
        "velocity_rmse_mps",
        "max_untracked_s",
        "scans",
    ] {
        assert!(p["metrics"].get(key).is_some(), "{key}");
    }
    let (code, text, _) = navigate(&["sensing.model=lidar"]);
    assert_eq!(code, Some(0));
    assert!(
        text.contains("  perception      lidar lds-01: position RMSE"),
        "{text}"
    );
}
