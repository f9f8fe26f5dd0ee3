//! The planner combinations of Algorithm 1 (`aco-dwa`, `iaco-dwa`,
//! `aco-qdwa`, `iaco-qdwa`, `pso-dwa`) end to end: mode switching, local
//! goals, tracking-only runs, the clearance of the tracked path, in-run QDWA
//! training and failure classification. (The navigator's own tests with the
//! exact planners are in `tests/sim.rs`.)

use crate::support;

use iaco_qdwa::combos::{
    COMBOS, Combo, FailureCause, LocalKind, QdwaSetup, RefineParams, classify, run_combo, waypoints,
};
use iaco_qdwa::global::PlannerKind;
use iaco_qdwa::grid::Point;
use iaco_qdwa::nav::{Episode, Navigator};
use iaco_qdwa::scenario::Scenario;
use iaco_qdwa::sim::collision::segment_clearance;
use iaco_qdwa::sim::{Mode, Outcome};
use support::load;

fn run(sc: &Scenario, combo: Combo, seed: u64, episodes: usize) -> iaco_qdwa::combos::ComboRun {
    run_combo(
        sc,
        combo,
        seed,
        &QdwaSetup::Train(episodes),
        &Navigator::default(),
        &RefineParams::default(),
    )
    .expect("run")
}

/// Mode of step k (k >= 1) is `avoid` exactly when an unknown circle was
/// within R_s of the robot at step k - 1, where the decision was made.
fn check_modes(sc: &Scenario, e: &Episode) -> (usize, usize) {
    let tr = &e.trace;
    let range = sc.spec.sensing.range;
    let (mut avoid, mut back) = (0, 0);
    for k in 1..tr.len() {
        let p = Point::new(tr.x[k - 1], tr.y[k - 1]);
        let sensed = tr
            .obstacles
            .iter()
            .any(|o| Point::new(o.x[k - 1], o.y[k - 1]).distance(p) - o.radius <= range + 1e-9);
        let want = if sensed { Mode::Avoid } else { Mode::Track };
        assert_eq!(
            tr.mode[k], want,
            "{}: step {k} at t = {:.1}: mode {:?} with an obstacle sensed = {sensed}",
            e.global, tr.t[k], tr.mode[k]
        );
        if tr.mode[k] == Mode::Avoid {
            avoid += 1;
        }
        if k >= 2 && tr.mode[k - 1] == Mode::Avoid && tr.mode[k] == Mode::Track {
            back += 1;
        }
    }
    (avoid, back)
}

fn check_local_goals(e: &Episode) {
    assert!(
        e.local_goals.windows(2).all(|w| w[0] <= w[1]),
        "local goal went back: {:?}",
        e.local_goals
    );
    assert!(
        e.local_goals
            .iter()
            .all(|&g| g >= 1 && g < e.global_path.len())
    );
}

#[test]
fn every_combination_switches_to_avoid_while_an_obstacle_is_sensed_and_back() {
    let sc = iaco_qdwa::scenario::load("tests/data/sim/crossing.toml").expect("crossing loads");
    for combo in COMBOS {
        let r = run(&sc, combo, 7, 5);
        let (avoid, back) = check_modes(&sc, &r.episode);
        assert!(avoid > 0, "{combo}: never avoided the obstacle on its way");
        assert!(back > 0, "{combo}: never went back to tracking");
        assert_eq!(r.episode.outcome, Outcome::Success, "{combo}");
        check_local_goals(&r.episode);
    }
}

#[test]
fn on_the_dense_dynamic_map_modes_follow_sensing_and_goals_never_go_back() {
    let sc = load("dynamic-state2");
    for combo in COMBOS {
        let r = run(&sc, combo, 3, 2);
        check_modes(&sc, &r.episode);
        check_local_goals(&r.episode);
        // The robot sees the first mover long before 45 s.
        assert!(r.episode.trace.mode.contains(&Mode::Avoid), "{combo}");
    }
}

#[test]
fn without_unknown_obstacles_every_combination_only_tracks_and_arrives() {
    let sc = iaco_qdwa::scenario::load("tests/data/hybrid/walls.toml").expect("walls loads");
    assert!(sc.obstacles.is_empty() && sc.unknown_cells.is_empty());
    for combo in COMBOS {
        let r = run(&sc, combo, 11, 3);
        let e = &r.episode;
        assert_eq!(e.outcome, Outcome::Success, "{combo}: {:?}", e.outcome);
        assert!(
            e.trace.mode.iter().all(|m| *m == Mode::Track),
            "{combo}: left track mode with nothing to sense"
        );
        assert_eq!(e.metrics.avoid_steps, 0);
        check_local_goals(e);
        let t = e.metrics.time_to_goal_s.expect("time to goal");
        assert!(t > 0.0 && t <= sc.spec.sim.time_limit);
        assert!(
            e.metrics.path_length_m
                >= sc.start().distance(sc.goal()) - sc.spec.goal.tolerance - 1e-9
        );
    }
}

#[test]
fn without_movers_the_dense_map_is_tracked_without_touching_a_wall() {
    let mut sc = load("dynamic-state1");
    sc.obstacles.clear();
    for combo in COMBOS {
        let r = run(&sc, combo, 11, 1);
        let e = &r.episode;
        assert!(e.trace.mode.iter().all(|m| *m == Mode::Track), "{combo}");
        assert_ne!(
            e.outcome,
            Outcome::Collision,
            "{combo}: hit a wall while tracking"
        );
        check_local_goals(e);
    }
}

#[test]
fn the_tracked_path_keeps_the_robot_off_the_walls() {
    let sc = load("dynamic-state1");
    let nav = Navigator::default();
    let r = sc.spec.robot.radius;
    let global = iaco_qdwa::combos::global_planner(PlannerKind::Iaco, &sc).unwrap();
    let (plan, _, _) = nav.plan(&sc, global.as_ref(), 5).unwrap();
    // IACO's any-angle path grazes block corners: closer than the robot radius.
    let raw = waypoints(
        &sc,
        &plan,
        &nav,
        &RefineParams {
            enabled: false,
            ..RefineParams::default()
        },
    );
    let worst = |p: &[Point]| {
        p.windows(2)
            .map(|w| segment_clearance(&sc.known, w[0], w[1], 2.0))
            .fold(f64::INFINITY, f64::min)
    };
    assert!(
        worst(&raw) < r,
        "the unrefined path already keeps {}",
        worst(&raw)
    );
    for kind in [PlannerKind::Aco, PlannerKind::Iaco, PlannerKind::Pso] {
        let global = iaco_qdwa::combos::global_planner(kind, &sc).unwrap();
        let (plan, _, _) = nav.plan(&sc, global.as_ref(), 5).unwrap();
        let path = waypoints(&sc, &plan, &nav, &RefineParams::default());
        assert_eq!(path.first(), Some(&sc.start()));
        assert_eq!(path.last(), Some(&sc.goal()));
        assert!(
            worst(&path) >= r,
            "{kind}: clearance {} < radius {r}",
            worst(&path)
        );
    }
}

#[test]
fn qdwa_is_trained_inside_the_run_and_the_run_is_deterministic() {
    let sc = load("dynamic-state1");
    let combo: Combo = "iaco-qdwa".parse().unwrap();
    assert_eq!(combo.local, LocalKind::Qdwa);
    let a = run(&sc, combo, 21, 4);
    let b = run(&sc, combo, 21, 4);
    assert!(a.train_episodes >= 1 && a.train_episodes <= 4);
    assert_eq!(a.episode.trace, b.episode.trace);
    assert_eq!(a.episode.outcome, b.episode.outcome);
    let dwa = run(&sc, "iaco-dwa".parse().unwrap(), 21, 4);
    assert_eq!(dwa.train_episodes, 0);
    assert_eq!(dwa.train_ms, 0.0);
    // Same seed, same global path for both local planners.
    assert_eq!(dwa.episode.global_path, a.episode.global_path);
}

#[test]
fn failures_are_classified() {
    let sc = load("dynamic-state1");
    for combo in COMBOS {
        let r = run(&sc, combo, 1001, 2);
        let c = classify(&sc, &r.episode);
        match r.episode.outcome {
            Outcome::Success => assert_eq!(c, None),
            Outcome::Collision => assert!(
                matches!(
                    c,
                    Some(
                        FailureCause::MoverWhileAvoiding
                            | FailureCause::MoverWhileTracking
                            | FailureCause::WallWhileAvoiding
                            | FailureCause::WallWhileTracking
                            | FailureCause::UnknownStatic
                    )
                ),
                "{combo}: {c:?}"
            ),
            Outcome::Timeout => assert!(matches!(
                c,
                Some(FailureCause::TimeoutStuck | FailureCause::TimeoutSlow)
            )),
            Outcome::NoPath => assert_eq!(c, Some(FailureCause::NoPath)),
        }
        if let Some(FailureCause::MoverWhileAvoiding) = c {
            // The robot disc is within reach of some mover at the last step.
            let tr = &r.episode.trace;
            let n = tr.len() - 1;
            let p = Point::new(tr.x[n], tr.y[n]);
            assert!(tr.obstacles.iter().any(|o| {
                Point::new(o.x[n], o.y[n]).distance(p) < sc.spec.robot.radius + o.radius + 0.3
            }));
        }
    }
    // A blocked goal region: no path.
    let mut blocked = load("dynamic-state1");
    let g = blocked.goal_cell().unwrap();
    for c in [
        (-1, 0),
        (1, 0),
        (0, -1),
        (0, 1),
        (-1, -1),
        (1, 1),
        (-1, 1),
        (1, -1),
    ] {
        let cell = iaco_qdwa::grid::Cell::new(g.x + c.0, g.y + c.1);
        if blocked.known.contains(cell) {
            blocked.known.set_blocked(cell, true);
        }
    }
    let r = run(&blocked, COMBOS[0], 1, 1);
    assert_eq!(r.episode.outcome, Outcome::NoPath);
    assert_eq!(classify(&blocked, &r.episode), Some(FailureCause::NoPath));
}

fn replanning() -> Navigator {
    Navigator::new(iaco_qdwa::nav::NavParams {
        replan: iaco_qdwa::nav::Replan::Blocked,
        ..Default::default()
    })
    .expect("valid")
}

/// Beyond the paper: with `replan = "blocked"` the unknown blocks of
/// `dynamic-unknown-static` are mapped and planned round, every route
/// planned again starts where the robot was and keeps its disc off every
/// cell mapped by then, the run only tracks (cells on the map do not hand
/// the cycle to the local planner) and reaches the goal; planning once
/// (Algorithm 1) the same combination does not.
#[test]
fn replanning_routes_round_the_unknown_blocks_that_planning_once_cannot_pass() {
    let sc = load("dynamic-unknown-static");
    let combos = [
        Combo::new(PlannerKind::Astar, LocalKind::Dwa),
        Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
    ];
    for combo in combos {
        let once = run(&sc, combo, 3, 0);
        assert_ne!(once.episode.outcome, Outcome::Success, "{combo}");
        assert!(once.episode.replans.is_empty());
        let r = run_combo(
            &sc,
            combo,
            3,
            &QdwaSetup::Train(0),
            &replanning(),
            &RefineParams::default(),
        )
        .expect("run");
        let e = &r.episode;
        assert_eq!(e.outcome, Outcome::Success, "{combo}");
        assert!(!e.replans.is_empty(), "{combo}");
        assert_eq!(e.metrics.replans, e.replans.len());
        assert!(e.trace.mode.iter().all(|m| *m == Mode::Track), "{combo}");
        let truth = &sc.truth;
        let mut last_step = 0;
        for p in &e.replans {
            assert!(p.step >= last_step);
            last_step = p.step;
            let at = Point::new(e.trace.x[p.step], e.trace.y[p.step]);
            let first = Point::new(p.path[0][0], p.path[0][1]);
            assert!(
                first.distance(at) < 1e-9,
                "{combo}: starts at {first:?}, robot at {at:?}"
            );
            let last = p.path.last().unwrap();
            assert!(Point::new(last[0], last[1]).distance(sc.goal()) < 1e-9);
            // The mapped cells are those within R_s of the robot so far.
            let mapped: Vec<_> = sc
                .unknown_cells
                .iter()
                .filter(|c| {
                    (0..=p.step).any(|k| {
                        let q = Point::new(e.trace.x[k], e.trace.y[k]);
                        let centre = truth.cell_to_world(**c);
                        let dx = ((q.x - centre.x).abs() - 0.5).max(0.0);
                        let dy = ((q.y - centre.y).abs() - 0.5).max(0.0);
                        dx.hypot(dy) <= sc.spec.sensing.range
                    })
                })
                .copied()
                .collect();
            assert!(!mapped.is_empty());
            let mut grid = sc.known.clone();
            for c in &mapped {
                grid.set_blocked(*c, true);
            }
            for w in p.path.windows(2) {
                let (a, b) = (Point::new(w[0][0], w[0][1]), Point::new(w[1][0], w[1][1]));
                assert!(
                    segment_clearance(&grid, a, b, 10.0) >= sc.spec.robot.radius - 1e-9,
                    "{combo}: replanned segment {a:?}-{b:?} meets a mapped cell"
                );
            }
        }
        check_local_goals_between_replans(e);
    }
}

/// Local goals never go back between two replans.
fn check_local_goals_between_replans(e: &Episode) {
    let mut cuts: Vec<usize> = e.replans.iter().map(|p| p.step).collect();
    cuts.push(usize::MAX);
    let mut from = 0;
    for &cut in &cuts {
        let part = &e.local_goals[from.min(e.local_goals.len())..cut.min(e.local_goals.len())];
        assert!(part.windows(2).all(|w| w[0] <= w[1]), "{part:?}");
        from = cut;
    }
}

/// Where no unknown cell is ever sensed, replanning changes nothing: the
/// runs are bit-identical to Algorithm 1's.
#[test]
fn replanning_changes_nothing_without_unknown_cells() {
    let sc = load("dynamic-state2");
    for combo in [
        Combo::new(PlannerKind::Aco, LocalKind::Dwa),
        Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
    ] {
        let once = run(&sc, combo, 5, 0).episode;
        let again = run_combo(
            &sc,
            combo,
            5,
            &QdwaSetup::Train(0),
            &replanning(),
            &RefineParams::default(),
        )
        .expect("run")
        .episode;
        assert!(again.replans.is_empty());
        assert_eq!(once.outcome, again.outcome);
        assert_eq!(once.trace.x, again.trace.x, "{combo}");
        assert_eq!(once.trace.y, again.trace.y);
        assert_eq!(once.trace.mode, again.trace.mode);
    }
}

/// Replanning round random unknown blocks (`experiment compare
/// --unknown-blocks`) never drives the robot into a wall or a block: the
/// three route-making defects replanning exposed (an off-centre start
/// moving a long segment through a block, a start beside a wall refused by
/// the inflated map, no margin in the planner's corridor) showed as such
/// collisions on these worlds (with all three back, a run here collides
/// with a wall while tracking).
#[test]
fn replanning_round_random_blocks_never_collides() {
    use iaco_qdwa::experiment::compare::{block_sites, random_blocks, with_blocks};
    for name in ["static-simple", "dynamic-unknown-static"] {
        let sc = load(name);
        let sites = block_sites(&sc).expect("sites");
        for i in 0..8u64 {
            let cells = random_blocks(&sc, &sites, 3, 1000 + i).expect("blocks");
            let world = with_blocks(&sc, &cells);
            let e = run_combo(
                &world,
                Combo::new(PlannerKind::Astar, LocalKind::Dwa),
                i,
                &QdwaSetup::Train(0),
                &replanning(),
                &RefineParams::default(),
            )
            .expect("run")
            .episode;
            assert_ne!(
                e.outcome,
                Outcome::Collision,
                "{name}, blocks {cells:?}: {:?}",
                classify(&world, &e)
            );
        }
    }
}
