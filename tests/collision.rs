//! Collision, from the outside: a step whose swept disc meets a wall or a
//! circle only in the middle of its segment is a collision (both ends are
//! clear); a start whose robot disc overlaps a blocked cell, the map's edge or
//! an obstacle at t = 0 is bad input (exit status 2, naming the file, the
//! field, the distance and what was expected) for every command that loads a
//! scenario; and the failure label of a collision names what was hit.

use crate::support;

use std::path::{Path, PathBuf};

use iaco_qdwa::ErrorKind;
use iaco_qdwa::combos::{FailureCause, classify};
use iaco_qdwa::grid::Point;
use iaco_qdwa::nav::{Navigator, StraightLine};
use iaco_qdwa::scenario::{Scenario, parse_scenario};
use iaco_qdwa::sim::{Mode, Motion, Obstacle, Outcome, Simulator};
use support::bin;

/// A 5 x 5 map with one blocked cell, world x [2, 3], y [3, 4] (row 1 from
/// the top); a fast robot (3 m/s reached in one 1 s step) of radius 0.25 at
/// `start`, heading +x.
fn scenario(start: [f64; 2], obstacles: &str) -> String {
    format!(
        r#"name = "sweep"
[map]
rows = [".....", "..#..", ".....", ".....", "....."]
[robot]
radius = 0.25
start = [{}, {}]
max_speed = 3.0
max_accel = 10.0
[goal]
position = [4.5, 0.5]
tolerance = 0.1
[sim]
dt = 1.0
time_limit = 10.0
{obstacles}"#,
        start[0], start[1]
    )
}

fn parse(text: &str) -> iaco_qdwa::Result<Scenario> {
    parse_scenario(text, Path::new("sweep.toml"), Path::new("."), "sweep")
}

/// One 3 m step along +x from `start`.
fn one_step(sc: &Scenario) -> Option<Outcome> {
    let mut sim = Simulator::new(sc);
    assert_eq!(sim.outcome(), None, "the start is clear");
    let r = sim.step((3.0, 0.0), Mode::Track);
    assert_eq!(r.command, (3.0, 0.0), "the window allows the command");
    r.outcome
}

#[test]
fn a_step_that_meets_a_wall_only_in_its_middle_collides() {
    // Centre from (0.5, 2.85) to (3.5, 2.85): the segment passes 0.15 m
    // below the blocked square (y >= 3), closer than the radius 0.25, only
    // for x in [2, 3]; both ends are at least 0.5 m from it.
    let sc = parse(&scenario([0.5, 2.85], "")).expect("valid");
    assert_eq!(one_step(&sc), Some(Outcome::Collision));
    // 0.25 m below it the disc touches the square: the same step is clear.
    let sc = parse(&scenario([0.5, 2.75], "")).expect("valid");
    assert_eq!(one_step(&sc), None);
}

#[test]
fn a_step_that_meets_a_circle_only_in_its_middle_collides() {
    // A static circle of radius 0.3 at (2, 1.3): 0.45 m from the segment
    // y = 0.85 at x = 2 (closer than 0.25 + 0.3), 1.56 m from its start and
    // 1.56 m from its end.
    let circle = "[[obstacles]]\nposition = [2.0, 1.3]\nradius = 0.3\n";
    let sc = parse(&scenario([0.5, 0.85], circle)).expect("valid");
    assert_eq!(one_step(&sc), Some(Outcome::Collision));
    let far = "[[obstacles]]\nposition = [2.0, 1.5]\nradius = 0.3\n";
    let sc = parse(&scenario([0.5, 0.85], far)).expect("valid");
    assert_eq!(one_step(&sc), None, "0.65 m away is clear");
    // A mover crossing the segment's middle half-way through the step:
    // from (2, 2.85) down to (2, -1.15) at 4 m/s, at (2, 0.85) at t = 0.5 s
    // while the robot centre is there too; at t = 0 and t = 1 it is 2 m away.
    let mover =
        "[[obstacles]]\nposition = [2.0, 2.85]\nradius = 0.1\npatrol = [2.0, -1.15]\nspeed = 4.0\n";
    let sc = parse(&scenario([0.5, 0.85], mover)).expect("valid");
    assert_eq!(one_step(&sc), Some(Outcome::Collision));
}

/// `(text, field, what)`: each start overlaps something at t = 0.
fn overlapping_starts() -> Vec<(String, &'static str)> {
    vec![
        // Inside a circle obstacle.
        (
            scenario(
                [1.0, 1.0],
                "[[obstacles]]\nposition = [1.25, 1.0]\nradius = 0.5\n",
            ),
            "overlaps obstacles[0] (radius 0.5 m) at (1.25, 1) at t = 0: the centres are 0.25 m apart, expected at least 0.75 m",
        ),
        // The disc over a blocked cell (the square's edge 0.125 m away).
        (
            scenario([1.875, 3.5], ""),
            "overlaps a blocked cell or the map's edge: its centre is 0.125 m from the nearest, expected at least 0.25 m (the radius)",
        ),
        // Over the map's edge.
        (
            scenario([0.125, 0.5], ""),
            "overlaps a blocked cell or the map's edge: its centre is 0.125 m from the nearest, expected at least 0.25 m (the radius)",
        ),
        // A patrol that starts on the robot and moves away.
        (
            scenario(
                [4.0, 1.0],
                "[[obstacles]]\nposition = [4.0, 1.25]\nradius = 0.25\npatrol = [4.0, 4.0]\nspeed = 1.0\n",
            ),
            "the centres are 0.25 m apart, expected at least 0.5 m",
        ),
    ]
}

#[test]
fn a_start_that_overlaps_something_is_bad_input() {
    for (text, what) in overlapping_starts() {
        let e = parse(&text).expect_err(what);
        assert_eq!(e.kind(), ErrorKind::BadInput);
        assert_eq!(e.field(), Some("robot.start"), "{e}");
        assert_eq!(e.file(), Some(Path::new("sweep.toml")), "{e}");
        assert_eq!(e.line(), Some(6), "the line of `start`: {e}");
        assert!(e.message().contains(what), "{e}");
    }
    // Touching is allowed, as in the simulator: the disc at exactly its
    // radius from the square, from the edge and from a circle.
    for text in [
        scenario([1.75, 3.5], ""),
        scenario([0.25, 0.5], ""),
        scenario(
            [1.0, 1.0],
            "[[obstacles]]\nposition = [1.75, 1.0]\nradius = 0.5\n",
        ),
    ] {
        let sc = parse(&text).expect("touching is not overlapping");
        assert_eq!(Simulator::new(&sc).outcome(), None);
    }
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-collision-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Every command that loads a scenario refuses an overlapping start with
/// exit status 2 and one line naming the file, the line and the field, and
/// writes nothing.
#[test]
fn every_command_refuses_an_overlapping_start() {
    let (text, what) = &overlapping_starts()[0];
    let path = tmp("inside-circle.toml");
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let out_dir = tmp("out");
    let o = out_dir.to_str().unwrap();
    let table = tmp("table.qt");
    let t = table.to_str().unwrap();
    let commands: Vec<Vec<&str>> = vec![
        vec!["scenarios", "--check", p],
        vec!["navigate", p],
        vec!["navigate", p, "--local", "qdwa"],
        vec!["train", p, "--episodes", "1", "--out", t],
        vec![
            "experiment",
            "compare",
            "--scenario",
            p,
            "--runs",
            "1",
            "--out",
            o,
        ],
    ];
    for args in commands {
        let out = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        let loc = format!("{p}:6: robot.start: ");
        assert!(err.contains(&loc), "{args:?}: expected {loc:?} in {err}");
        assert!(err.contains(what), "{args:?}: {err}");
        assert!(!out_dir.exists(), "{args:?} wrote {}", out_dir.display());
        assert!(!table.exists(), "{args:?} wrote {}", table.display());
    }
    let _ = std::fs::remove_file(&path);
}

/// `--set` goes through the same check: moving the start into the wall is
/// refused like a file that says so.
#[test]
fn an_override_that_moves_the_start_into_a_wall_is_refused() {
    let path = tmp("clear.toml");
    std::fs::write(&path, scenario([0.5, 0.5], "")).unwrap();
    let out = bin()
        .arg("navigate")
        .arg(&path)
        .args(["--set", "robot.start=[1.875, 3.5]"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("robot.start"), "{err}");
    assert!(err.contains("expected at least 0.25 m"), "{err}");
    let _ = std::fs::remove_file(&path);
}

/// A collision at step 0 (a scenario changed after loading, as an experiment
/// may) is labelled by what was hit: a circle is not a wall.
#[test]
fn a_collision_at_step_0_names_the_circle_it_hit() {
    let run = |sc: &Scenario| {
        let local =
            iaco_qdwa::combos::local_planner(iaco_qdwa::combos::LocalKind::Dwa, sc, None, 0)
                .expect("dwa");
        Navigator::default()
            .run(sc, Box::new(StraightLine), local, 0)
            .expect("runs")
    };
    let mut sc = parse(&scenario([1.0, 1.0], "")).expect("valid");
    sc.obstacles.push(Obstacle {
        position: Point::new(1.25, 1.0),
        radius: 0.5,
        motion: Motion::Static,
    });
    let ep = run(&sc);
    assert_eq!(ep.outcome, Outcome::Collision);
    assert_eq!(ep.trace.len(), 1, "at step 0");
    assert_eq!(classify(&sc, &ep), Some(FailureCause::UnknownStatic));
    // A mover on the start: a mover, not a wall.
    sc.obstacles[0].motion = Motion::Patrol {
        a: Point::new(1.25, 1.0),
        b: Point::new(1.25, 4.0),
        speed: 1.0,
    };
    let ep = run(&sc);
    assert_eq!(classify(&sc, &ep), Some(FailureCause::MoverWhileTracking));
    // No circle: the map's edge it stands over.
    sc.obstacles.clear();
    sc.spec.robot.start = [0.125, 0.5];
    let ep = run(&sc);
    assert_eq!(ep.outcome, Outcome::Collision);
    assert_eq!(classify(&sc, &ep), Some(FailureCause::WallWhileTracking));
}

/// `dt` above `time_limit`: the message computes the number of steps.
#[test]
fn a_time_limit_below_dt_reports_its_fraction_of_a_step() {
    let text = scenario([0.5, 0.5], "").replace("time_limit = 10.0", "time_limit = 0.6");
    let e = parse(&text).expect_err("under one step");
    assert_eq!(e.field(), Some("sim.time_limit"));
    assert!(
        e.message()
            .contains("time_limit 0.6 s / dt 1 s = 0.6 steps"),
        "{e}"
    );
    assert!(
        e.message()
            .contains("[dt, 10,000,000 dt] = [1, 10000000] s"),
        "{e}"
    );
}
