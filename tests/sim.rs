//! The simulator and the navigator, checked from the outside: the physics of
//! every trace against the robot's limits and an independent collision test
//! (geometry's distance field, obstacle positions interpolated between the
//! recorded steps), outcomes, determinism and the mode switching of Algorithm 1.

use std::collections::BinaryHeap;
use std::path::Path;

use iaco_qdwa::Result;
use iaco_qdwa::global::{GlobalPlanner, Plan};
use iaco_qdwa::grid::{Cell, DistanceField, Grid, Point};
use iaco_qdwa::local::Dwa;
use iaco_qdwa::nav::{Episode, Navigator, StraightLine};
use iaco_qdwa::scenario::{Scenario, load_scenario};
use iaco_qdwa::sim::{Mode, Outcome};

/// Test-only global planner: 8-connected Dijkstra without corner cutting.
struct Dijkstra;

impl GlobalPlanner for Dijkstra {
    fn name(&self) -> &'static str {
        "test-dijkstra"
    }

    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, _seed: u64) -> Result<Plan> {
        let n = grid.width() * grid.height();
        let mut dist = vec![f64::INFINITY; n];
        let mut prev = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        dist[grid.index(start)] = 0.0;
        heap.push((std::cmp::Reverse(0u64), grid.index(start)));
        while let Some((std::cmp::Reverse(dk), i)) = heap.pop() {
            let d = dk as f64 / 1e9;
            if d > dist[i] + 1e-12 {
                continue;
            }
            let c = grid.cell_of(i);
            for (nb, len) in grid.neighbours(c) {
                let j = grid.index(nb);
                if d + len < dist[j] - 1e-12 {
                    dist[j] = d + len;
                    prev[j] = i;
                    heap.push((std::cmp::Reverse(((d + len) * 1e9) as u64), j));
                }
            }
        }
        let g = grid.index(goal);
        if !dist[g].is_finite() {
            return Ok(Plan::not_found());
        }
        let mut path = vec![goal];
        let mut i = g;
        while prev[i] != usize::MAX {
            i = prev[i];
            path.push(grid.cell_of(i));
        }
        path.reverse();
        Ok(Plan::from_path(path))
    }
}

fn scenario(name: &str) -> Scenario {
    load_scenario(&Path::new("tests/data/sim").join(name)).expect("test scenario loads")
}

fn run(sc: &Scenario, global: Box<dyn GlobalPlanner>, seed: u64) -> Episode {
    Navigator::default()
        .run(sc, global, Box::new(Dwa::new(sc.spec.dwa.clone())), seed)
        .expect("episode runs")
}

/// Every executed command respects the limits and the trace follows Eq. 9-11.
fn check_physics(sc: &Scenario, e: &Episode) {
    let r = &sc.spec.robot;
    let t = &e.trace;
    let dt = sc.spec.sim.dt;
    const EPS: f64 = 1e-9;
    assert!(!t.is_empty());
    assert_eq!((t.v[0], t.omega[0]), (0.0, 0.0));
    for k in 1..t.len() {
        let (v, w) = (t.v[k], t.omega[k]);
        assert!(
            v >= r.min_speed - EPS && v <= r.max_speed + EPS,
            "v {v} at {k}"
        );
        assert!(w.abs() <= r.max_yaw_rate + EPS, "omega {w} at {k}");
        assert!(
            (v - t.v[k - 1]).abs() <= r.max_accel * dt + EPS,
            "accel at {k}"
        );
        assert!(
            (w - t.omega[k - 1]).abs() <= r.max_yaw_accel * dt + EPS,
            "yaw accel at {k}"
        );
        let th = t.theta[k - 1];
        assert!((t.x[k] - (t.x[k - 1] + v * th.cos() * dt)).abs() < 1e-9);
        assert!((t.y[k] - (t.y[k - 1] + v * th.sin() * dt)).abs() < 1e-9);
        assert!((t.theta[k] - (th + w * dt)).abs() < 1e-9);
        assert!((t.t[k] - k as f64 * dt).abs() < 1e-9);
    }
}

/// The first sub-step (of 40 per step) at which the robot disc overlaps a
/// blocked cell of the truth grid (geometry's exact `disc_is_free`) or an
/// obstacle disc, with the obstacles' recorded positions interpolated.
fn first_contact(sc: &Scenario, e: &Episode) -> Option<(usize, usize)> {
    let field = DistanceField::new(&sc.truth);
    let t = &e.trace;
    let r = t.robot_radius;
    const SUB: usize = 40;
    // Within this of touching counts as not touching (interpolation tolerance
    // of a patrol's turn inside a step).
    let slack = 1e-6;
    for k in 1..t.len() {
        for j in 0..=SUB {
            let s = j as f64 / SUB as f64;
            let p = Point::new(
                t.x[k - 1] + (t.x[k] - t.x[k - 1]) * s,
                t.y[k - 1] + (t.y[k] - t.y[k - 1]) * s,
            );
            if !field.disc_is_free(&sc.truth, p, r - slack) {
                return Some((k, j));
            }
            for o in &t.obstacles {
                let q = Point::new(
                    o.x[k - 1] + (o.x[k] - o.x[k - 1]) * s,
                    o.y[k - 1] + (o.y[k] - o.y[k - 1]) * s,
                );
                if p.distance(q) < r + o.radius - slack {
                    return Some((k, j));
                }
            }
        }
    }
    None
}

#[test]
fn commands_respect_the_limits_and_success_is_collision_free() {
    for (name, global) in [
        (
            "open.toml",
            Box::new(StraightLine) as Box<dyn GlobalPlanner>,
        ),
        ("crossing.toml", Box::new(StraightLine)),
        ("patrol.toml", Box::new(Dijkstra)),
    ] {
        let sc = scenario(name);
        let e = run(&sc, global, 1);
        check_physics(&sc, &e);
        assert_eq!(e.outcome, Outcome::Success, "{name}");
        assert_eq!(first_contact(&sc, &e), None, "{name}");
        let last = e.trace.len() - 1;
        let end = Point::new(e.trace.x[last], e.trace.y[last]);
        let prev = Point::new(e.trace.x[last - 1], e.trace.y[last - 1]);
        let near = end.distance(sc.goal()).min(prev.distance(sc.goal()));
        assert!(
            near <= sc.spec.goal.tolerance + 0.2 + 1e-9,
            "{name}: {near}"
        );
        assert_eq!(e.metrics.time_to_goal_s, Some(e.trace.t[last]));
        // Obstacle tracks: one position per trace entry, as the motion says.
        for (track, o) in e.trace.obstacles.iter().zip(&sc.obstacles) {
            assert_eq!(track.x.len(), e.trace.len());
            let p = o.position_at(e.trace.t[last]);
            assert!((track.x[last] - p.x).abs() < 1e-12 && (track.y[last] - p.y).abs() < 1e-12);
        }
    }
}

#[test]
fn collision_is_reported_when_it_happens() {
    let sc = scenario("collide.toml");
    let e = run(&sc, Box::new(StraightLine), 0);
    check_physics(&sc, &e);
    assert_eq!(e.outcome, Outcome::Collision);
    // The independent check finds the contact in the last step, not before.
    let (k, _) = first_contact(&sc, &e).expect("a contact");
    assert_eq!(k, e.trace.len() - 1);
    assert!(e.metrics.time_to_goal_s.is_none());
}

#[test]
fn a_moving_obstacle_driven_into_is_a_collision() {
    // The obstacle patrols straight along the robot's path toward it, faster
    // than the robot can escape with R_s = 0.
    let text = std::fs::read_to_string("tests/data/sim/open.toml").unwrap();
    let text = text.replace("[sim]", "[sensing]\nrange = 0.0\n[[obstacles]]\nposition = [12.0, 6.5]\npatrol = [2.5, 2.5]\nradius = 0.5\nspeed = 1.5\n[sim]");
    let sc =
        iaco_qdwa::scenario::parse_scenario(&text, Path::new("moving.toml"), Path::new("."), "m")
            .unwrap();
    let e = run(&sc, Box::new(StraightLine), 0);
    assert_eq!(e.outcome, Outcome::Collision);
    let (k, _) = first_contact(&sc, &e).expect("a contact");
    assert_eq!(k, e.trace.len() - 1);
}

#[test]
fn same_seed_same_trace() {
    let sc = scenario("patrol.toml");
    let record = |e| iaco_qdwa::pipeline::record::run_file(&sc, &e).unwrap();
    let a = record(run(&sc, Box::new(Dijkstra), 7));
    let b = record(run(&sc, Box::new(Dijkstra), 7));
    assert_eq!(a.trace, b.trace);
    assert_eq!(a.obstacles, b.obstacles);
    assert_eq!(a.global_path, b.global_path);
    assert_eq!(a.outcome, b.outcome);
}

#[test]
fn no_unknown_obstacles_means_tracking_only() {
    let sc = scenario("open.toml");
    let e = run(&sc, Box::new(StraightLine), 0);
    assert_eq!(e.outcome, Outcome::Success);
    assert!(e.trace.mode.iter().all(|m| *m == Mode::Track));
    assert_eq!(e.metrics.avoid_steps, 0);
}

#[test]
fn avoid_exactly_while_an_obstacle_is_within_sensing_range() {
    for (name, global) in [
        (
            "crossing.toml",
            Box::new(StraightLine) as Box<dyn GlobalPlanner>,
        ),
        ("patrol.toml", Box::new(Dijkstra)),
    ] {
        let sc = scenario(name);
        let e = run(&sc, global, 3);
        let t = &e.trace;
        let rs = sc.spec.sensing.range;
        let mut switches = 0;
        for k in 1..t.len() {
            // mode[k] was decided at entry k - 1.
            let p = Point::new(t.x[k - 1], t.y[k - 1]);
            let circle = sc
                .obstacles
                .iter()
                .any(|o| p.distance(o.position_at(t.t[k - 1])) - o.radius <= rs);
            let (gx, gy) = sc.truth.world_to_grid(p);
            let cell = sc.unknown_cells.iter().any(|c| {
                let dx = (c.x as f64 - gx).max(gx - (c.x + 1) as f64).max(0.0);
                let dy = (c.y as f64 - gy).max(gy - (c.y + 1) as f64).max(0.0);
                dx.hypot(dy) * sc.truth.resolution() <= rs
            });
            let expected = if circle || cell {
                Mode::Avoid
            } else {
                Mode::Track
            };
            assert_eq!(t.mode[k], expected, "{name} step {k}");
            if t.mode[k] != t.mode[k - 1] && k > 1 {
                switches += 1;
            }
        }
        // It entered avoid mode and came back to tracking.
        assert!(switches >= 2, "{name}: {switches} switches");
        assert!(t.mode.contains(&Mode::Avoid));
        assert_eq!(*t.mode.last().unwrap(), Mode::Track, "{name}");
    }
}

#[test]
fn never_targets_a_passed_waypoint() {
    let sc = scenario("patrol.toml");
    let e = run(&sc, Box::new(Dijkstra), 5);
    assert!(e.global_path.len() >= 3, "{:?}", e.global_path);
    assert_eq!(e.local_goals.len(), e.trace.len() - 1);
    assert!(e.local_goals.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(*e.local_goals.last().unwrap(), e.global_path.len() - 1);
    // At each decision the targeted waypoint is not behind the robot: the
    // robot is not past the perpendicular through it (unless it is the goal).
    let t = &e.trace;
    for (k, &i) in e.local_goals.iter().enumerate() {
        if i + 1 == e.global_path.len() {
            continue;
        }
        let (a, b) = (e.global_path[i - 1], e.global_path[i]);
        let p = Point::new(t.x[k], t.y[k]);
        let beyond = (p.x - b.x) * (b.x - a.x) + (p.y - b.y) * (b.y - a.y);
        assert!(beyond <= 0.0, "step {k} targets passed waypoint {i}");
    }
}

#[test]
fn no_path_when_the_planner_finds_none() {
    let sc = scenario("patrol.toml");
    let e = run(&sc, Box::new(StraightLine), 0);
    assert_eq!(e.outcome, Outcome::NoPath);
    assert_eq!(e.trace.len(), 1);
    assert!(e.global_path.is_empty());
}

#[test]
fn the_escape_rule_gets_past_an_obstacle_straight_ahead() {
    // An obstacle exactly on the line to the goal: DWA's local minimum.
    let sc = scenario("head-on.toml");
    let e = run(&sc, Box::new(StraightLine), 0);
    check_physics(&sc, &e);
    assert_eq!(e.outcome, Outcome::Success);
    assert_eq!(first_contact(&sc, &e), None);
    // Without it the robot creeps toward the obstacle until the time limit.
    let mut params = sc.spec.dwa.clone();
    params.stuck_window = 0;
    let e = Navigator::default()
        .run(&sc, Box::new(StraightLine), Box::new(Dwa::new(params)), 0)
        .unwrap();
    assert_eq!(e.outcome, Outcome::Timeout);
    assert_eq!(first_contact(&sc, &e), None);
}
