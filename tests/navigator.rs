//! The default navigator's layers beyond the paper (docs/navigator.md): the
//! robot's map of discs that stand still, replanning round them, and the
//! bounded recoveries recorded in `run.json`.

use std::process::Command;

use iaco_qdwa::grid::clearance::point_segment;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_iaco-qdwa"))
}

fn navigate(args: &[&str]) -> serde_json::Value {
    let out = bin()
        .arg("navigate")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// An unknown U wall of static discs across the route, its mouth toward the
/// robot: the default navigator maps the sensed discs, plans round them and
/// reaches the goal; Algorithm 1, which never maps a disc, does not.
#[test]
fn sensed_static_discs_enter_the_map_and_the_route_goes_round_a_u_wall() {
    let v = navigate(&["tests/data/nav/u-wall.toml"]);
    assert_eq!(v["outcome"], "success", "{}", v["outcome"]);
    let replans = v["replans"].as_array().expect("replans");
    assert!(!replans.is_empty());
    // The last route keeps the robot disc clear of every disc of the wall.
    let last = replans.last().unwrap()["path"].as_array().unwrap();
    let pts: Vec<(f64, f64)> = last
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    let radius = v["trace"]["robot_radius"].as_f64().unwrap();
    let scenario = std::fs::read_to_string("tests/data/nav/u-wall.toml").unwrap();
    let doc: toml::Value = toml::from_str(&scenario).unwrap();
    for o in doc["obstacles"].as_array().unwrap() {
        let c = o["position"].as_array().unwrap();
        let (cx, cy) = (c[0].as_float().unwrap(), c[1].as_float().unwrap());
        let r = o["radius"].as_float().unwrap();
        for w in pts.windows(2) {
            let d = point_segment((cx, cy), w[0], w[1]);
            assert!(
                d >= r + radius - 1e-9,
                "route {d} m from a disc at ({cx}, {cy})"
            );
        }
    }
    let paper = navigate(&["tests/data/nav/u-wall.toml", "--preset", "paper"]);
    assert_ne!(paper["outcome"], "success");
    assert!(paper.get("replans").is_none());
}

/// A goal inside a closed ring of discs: no route exists once the ring is
/// mapped. The recoveries run in their order (replan, back up, rotate,
/// wait), at most `max_sequences` (4) times, each step bounded, and the
/// episode ends at its time limit; `run.json` and the trace record them.
#[test]
fn recoveries_run_in_order_are_bounded_and_recorded() {
    let v = navigate(&["tests/data/nav/enclosed-goal.toml"]);
    assert_eq!(v["outcome"], "timeout");
    let events = v["recoveries"].as_array().expect("recoveries");
    assert!(!events.is_empty());
    let kinds: Vec<&str> = events.iter().map(|e| e["kind"].as_str().unwrap()).collect();
    let order = ["replan", "back_up", "rotate", "wait"];
    for (i, k) in kinds.iter().enumerate() {
        assert_eq!(*k, order[i % 4], "{kinds:?}");
    }
    assert!(kinds.iter().filter(|k| **k == "replan").count() <= 4);
    for e in events {
        let d = e["duration"].as_f64().unwrap();
        let limit = match e["kind"].as_str().unwrap() {
            "replan" => 0.0,
            "back_up" => 1.5,
            "rotate" => 3.0,
            _ => 2.0,
        };
        assert!(d <= limit + 0.1 + 1e-9, "{e}");
    }
    let modes = v["trace"]["mode"].as_array().unwrap();
    assert!(modes.iter().any(|m| m == "recover"));
    // Without the layer (Algorithm 1) there is no record of recoveries.
    let paper = navigate(&["tests/data/nav/enclosed-goal.toml", "--preset", "paper"]);
    assert!(paper.get("recoveries").is_none());
}

/// A recovery's replan changes the route in the middle of a cycle: the
/// local goal and the progress sample are taken again on the new route
/// (an index into the old reference once panicked here).
#[test]
fn a_recovery_replan_mid_cycle_tracks_the_new_route() {
    let v = navigate(&["dynamic-state1", "--set", "nav.avoid=local"]);
    let events = v["recoveries"].as_array().expect("recoveries");
    assert!(events.iter().any(|e| e["kind"] == "replan"));
    assert!(v["replans"].as_array().is_some_and(|r| !r.is_empty()));
    let steps = v["steps"].as_u64().unwrap() as usize;
    assert_eq!(v["trace"]["t"].as_array().unwrap().len(), steps + 1);
}

/// A mover patrols head-on along a one-robot aisle (tests/data/nav/
/// aisle-head-on.toml): with the passage layer the default navigator holds
/// before the aisle while the mover is in it or coming back, then drives
/// through behind it and reaches the goal, the hold recorded in
/// `passage_waits`; without it (the default) the robot drives in and meets
/// the mover.
#[test]
fn a_mover_head_on_in_a_one_robot_aisle_makes_the_robot_wait_never_collide() {
    let file = "tests/data/nav/aisle-head-on.toml";
    let v = navigate(&[file, "--set", "nav.passage.enabled=true"]);
    assert_eq!(v["outcome"], "success", "{}", v["outcome"]);
    let waits = v["passage_waits"].as_array().expect("passage_waits");
    assert!(!waits.is_empty());
    let first = &waits[0];
    assert_eq!(first["kind"], "hold");
    assert!(first["duration"].as_f64().unwrap() > 1.0, "{first}");
    // The robot held before the aisle's entry (x = 4): its disc never
    // entered the aisle while the mover was in it coming toward the robot.
    let t = &v["trace"];
    let xs = t["x"].as_array().unwrap();
    let start = first["t"].as_f64().unwrap();
    let end = start + first["duration"].as_f64().unwrap();
    let dt = t["dt"].as_f64().unwrap();
    let (k0, k1) = ((start / dt).round() as usize, (end / dt).round() as usize);
    let radius = t["robot_radius"].as_f64().unwrap();
    for x in &xs[k0..=k1.min(xs.len() - 1)] {
        assert!(
            x.as_f64().unwrap() + radius < 4.0 + 1e-6,
            "x {x} while held"
        );
    }
    let without = navigate(&[file]);
    assert_eq!(without["outcome"], "collision", "{}", without["outcome"]);
    assert!(without.get("passage_waits").is_none());
}
