//! The known-future yardstick (`combos::known_future_time`): the fastest
//! drive along a run's tracked route by a robot that knows every mover's
//! future. Checks that it bounds what the navigator does in an empty world,
//! that movers only ever cost time, and the facts about the dense scenarios
//! that `docs/experiments.md` builds on: the centred State 1
//! (`dynamic-state1-centred`) cannot be driven along its route within 45 s
//! even knowing the future, because of its third mover alone; the centred
//! State 2 and both states of the default layout can. Also the mover
//! placement rule that gives the default layout (`experiment::placement`),
//! on the embedded layouts and on a small world.

use iaco_qdwa::combos::{
    Combo, QdwaSetup, RefineParams, astar_route, known_future_time, run_combo,
};
use iaco_qdwa::experiment::phases::at_phase;
use iaco_qdwa::experiment::placement::{PlacementRule, place_movers};
use iaco_qdwa::grid::Point;
use iaco_qdwa::nav::Navigator;
use iaco_qdwa::scenario::{self, Scenario};
use iaco_qdwa::sim::Outcome;
use std::sync::OnceLock;

/// An empty-world run: the route `iaco-dwa` tracks (seed 1) and the
/// episode's outcome and time to goal.
type Run = (Vec<Point>, Outcome, Option<f64>);

/// The empty-world run of `name` (`dynamic-state1` or `dynamic-state2`, its
/// movers removed), computed once for all tests.
fn route_of(name: &str) -> Run {
    static RUNS: OnceLock<[Run; 2]> = OnceLock::new();
    let runs = RUNS.get_or_init(|| {
        ["dynamic-state1", "dynamic-state2"].map(|n| {
            let combo: Combo = "iaco-dwa".parse().unwrap();
            let run = run_combo(
                &without_movers(n),
                combo,
                1,
                &QdwaSetup::Train(0),
                &Navigator::default(),
                &RefineParams::default(),
            )
            .unwrap();
            let e = run.episode;
            (e.global_path, e.outcome, e.metrics.time_to_goal_s)
        })
    });
    match name {
        "dynamic-state1" => runs[0].clone(),
        "dynamic-state2" => runs[1].clone(),
        _ => panic!("no run for {name}"),
    }
}

fn without_movers(name: &str) -> Scenario {
    let mut sc = scenario::load(name).unwrap();
    sc.obstacles.clear();
    sc
}

#[test]
fn in_an_empty_world_it_is_no_slower_than_the_tracker_that_drives_the_route() {
    let nav = Navigator::default();
    for name in ["dynamic-state1", "dynamic-state2"] {
        let sc = without_movers(name);
        let (path, outcome, time) = route_of(name);
        assert_eq!(
            outcome,
            Outcome::Success,
            "{name}: the tracker drives the empty route"
        );
        let bound = known_future_time(&sc, &path, &nav)
            .unwrap()
            .expect("an empty route is drivable");
        let time = time.unwrap();
        assert!(
            bound <= time + 1e-9,
            "{name}: yardstick {bound} s > tracker {time} s"
        );
        // It ignores only the turns in place and the heading lag, a few seconds.
        assert!(
            time - bound < 5.0,
            "{name}: yardstick {bound} s, tracker {time} s"
        );
    }
}

#[test]
fn movers_only_ever_cost_time() {
    let nav = Navigator::default();
    let empty = without_movers("dynamic-state2");
    let (path, _, _) = route_of("dynamic-state2");
    let free = known_future_time(&empty, &path, &nav).unwrap().unwrap();
    let full = scenario::load("dynamic-state2").unwrap();
    for k in 0..full.obstacles.len() {
        let mut one = empty.clone();
        one.obstacles = vec![full.obstacles[k].clone()];
        if let Some(t) = known_future_time(&one, &path, &nav).unwrap() {
            assert!(t >= free - 1e-9, "mover {k}: {t} s < {free} s without it");
        }
    }
}

#[test]
fn centred_state_1_cannot_be_driven_along_its_route_and_its_third_mover_alone_blocks_it() {
    let nav = Navigator::default();
    let sc = scenario::load("dynamic-state1-centred").unwrap();
    let (path, _, _) = route_of("dynamic-state1");
    assert_eq!(known_future_time(&sc, &path, &nav).unwrap(), None);
    let mut third = sc.clone();
    third.obstacles = vec![sc.obstacles[2].clone()];
    assert_eq!(
        known_future_time(&third, &path, &nav).unwrap(),
        None,
        "mover 2 alone"
    );
    let mut others = sc.clone();
    others.obstacles.remove(2);
    let t = known_future_time(&others, &path, &nav)
        .unwrap()
        .expect("movers 0 and 1 leave it drivable");
    assert!(t <= sc.spec.sim.time_limit);
}

#[test]
fn centred_state_2_and_the_rule_layouts_can_be_driven_within_the_limit() {
    let nav = Navigator::default();
    let (path, _, _) = route_of("dynamic-state2");
    for name in ["dynamic-state2-centred", "dynamic-state1", "dynamic-state2"] {
        let sc = scenario::load(name).unwrap();
        let t = known_future_time(&sc, &path, &nav)
            .unwrap()
            .expect("drivable");
        assert!(t <= sc.spec.sim.time_limit, "{name}: {t}");
    }
    // The routes of the two states are the same (same map, same planner seed).
    let (path1, _, _) = route_of("dynamic-state1");
    assert_eq!(path, path1);
}

/// The embedded rule layouts keep to the placement rule of
/// docs/scenarios.md: each mover alone stays within its budget at a quarter
/// of the rule's 24 phases (every sixth; `examples/place_movers.rs` checks all
/// 24), while the centred patrol it replaced exceeds it at some phase.
#[test]
fn the_rule_layouts_movers_each_cost_at_most_a_third_of_the_slack() {
    let nav = Navigator::default();
    // The rule's route: the A* route of `scenarios --check`.
    let empty = without_movers("dynamic-state1");
    let path = astar_route(&empty, &nav).unwrap().unwrap();
    let t_empty = known_future_time(&empty, &path, &nav).unwrap().unwrap();
    let limit = empty.spec.sim.time_limit;
    let budget = t_empty + (limit - t_empty) / 3.0;
    let time_alone = |o: &iaco_qdwa::sim::Obstacle, j: usize| {
        let iaco_qdwa::sim::Motion::Patrol { a, b, .. } = o.motion else {
            panic!("a patrol");
        };
        let mut one = empty.clone();
        one.obstacles = vec![at_phase(o, j as f64 * 2.0 * a.distance(b) / 24.0)];
        known_future_time(&one, &path, &nav).unwrap()
    };
    for (placed, centred) in [
        ("dynamic-state1", "dynamic-state1-centred"),
        ("dynamic-state2", "dynamic-state2-centred"),
    ] {
        let placed = scenario::load(placed).unwrap();
        let centred = scenario::load(centred).unwrap();
        for (k, (o, c)) in placed.obstacles.iter().zip(&centred.obstacles).enumerate() {
            for j in (0..24).step_by(6) {
                let t = time_alone(o, j).unwrap_or(f64::INFINITY);
                assert!(
                    t <= budget,
                    "{} mover {k} phase {j}: {t} > {budget}",
                    placed.name
                );
            }
            assert!(
                (0..24).any(|j| time_alone(c, j).is_none_or(|t| t > budget)),
                "{} mover {k}: the centred patrol is admissible",
                centred.name
            );
        }
    }
}

/// The rule itself on a small world: a mover patrolling across a corridor's
/// route is moved along its lane to the nearest patrol that is admissible;
/// every nearer candidate is over the budget.
#[test]
fn the_placement_rule_moves_a_blocking_mover_to_the_nearest_admissible_patrol() {
    let text = r#"
name = "placement"
[map]
rows = ["............", "............", "............", "............", "............", "............", "............", "............", "............", "............", "............"]
[robot]
start = [0.5, 5.5]
[goal]
position = [11.5, 5.5]
[sensing]
range = 4.0
[sim]
time_limit = 16.0
[[obstacles]]
position = [6.0, 4.0]
patrol = [6.0, 7.0]
speed = 0.5
"#;
    let sc = scenario::parse_scenario(
        text,
        std::path::Path::new("placement.toml"),
        std::path::Path::new("."),
        "placement",
    )
    .unwrap();
    let placed = place_movers(&sc, &PlacementRule::default()).unwrap();
    assert_eq!(placed.movers.len(), 1);
    let m = &placed.movers[0];
    assert!(m.admissible, "{m:?}");
    let (last, rest) = m.tried.split_last().unwrap();
    assert!(last.1.is_some_and(|t| t <= placed.budget), "{m:?}");
    assert!(rest.iter().all(|c| c.1.is_none()), "{m:?}");
    // Nearest first, and the centred patrol blocks the corridor.
    assert_eq!(m.tried[0].0, 0.0);
    assert!(m.tried.windows(2).all(|w| w[0].0.abs() <= w[1].0.abs()));
    assert!(last.0.abs() > 0.0);
    // The chosen patrol is the given one shifted along its lane, and the
    // returned scenario carries it.
    assert_eq!(m.chosen.0.x, 6.0);
    assert!(((m.chosen.1.y - m.chosen.0.y) - 3.0).abs() < 1e-12);
    assert_eq!(placed.scenario.obstacles[0].position, m.chosen.0);
    // Independently: the chosen patrol alone at all 24 phases is within
    // the budget.
    let nav = Navigator::default();
    let route = astar_route(&sc, &nav).unwrap().unwrap();
    assert_eq!(route, placed.route);
    let mover = &placed.scenario.obstacles[0];
    let mut one = placed.scenario.clone();
    for j in 0..24 {
        one.obstacles = vec![at_phase(mover, j as f64 * 6.0 / 24.0)];
        let t = known_future_time(&one, &route, &nav).unwrap().unwrap();
        assert!(t <= placed.budget, "phase {j}: {t}");
    }
    // Bad rule settings are bad input.
    for rule in [
        PlacementRule {
            phases: 0,
            ..PlacementRule::default()
        },
        PlacementRule {
            step: f64::NAN,
            ..PlacementRule::default()
        },
        PlacementRule {
            share: -1.0,
            ..PlacementRule::default()
        },
    ] {
        assert!(place_movers(&sc, &rule).is_err());
    }
}

mod search {
    //! The search itself on random open-field routes and movers: it never
    //! panics, its times are within the limit, and adding an obstacle never
    //! makes the drive faster.

    use iaco_qdwa::grid::{DistanceField, Grid, Point};
    use iaco_qdwa::local::Reference;
    use iaco_qdwa::local::reference::ReferenceSpec;
    use iaco_qdwa::local::speed_plan::{SpeedPlanSpec, fastest_time};
    use iaco_qdwa::scenario::RobotSpec;
    use iaco_qdwa::sim::{Motion, Obstacle};
    use proptest::prelude::*;

    fn obstacle() -> impl Strategy<Value = Obstacle> {
        (
            0.5f64..29.5,
            0.5f64..19.5,
            0.0f64..1.0,
            prop_oneof![
                Just(None),
                (0.5f64..29.5, 0.5f64..19.5, 0.1f64..1.5).prop_map(Some)
            ],
        )
            .prop_map(|(x, y, r, motion)| match motion {
                None => Obstacle::fixed(Point::new(x, y), r),
                Some((bx, by, speed)) => Obstacle {
                    position: Point::new(x, y),
                    radius: r,
                    motion: Motion::Patrol {
                        a: Point::new(x, y),
                        b: Point::new(bx, by),
                        speed,
                    },
                },
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn bounded_and_monotone(
            pts in proptest::collection::vec((1.0f64..29.0, 1.0f64..19.0), 2..5),
            obstacles in proptest::collection::vec(obstacle(), 0..4),
            cruise in 0.2f64..2.0,
            limit in 1.0f64..40.0,
            tolerance in 0.0f64..1.0,
        ) {
            let grid = Grid::new(30, 20).unwrap();
            let field = DistanceField::new(&grid);
            let robot = RobotSpec::paper([pts[0].0, pts[0].1]);
            let path: Vec<Point> = pts.iter().map(|&(x, y)| Point::new(x, y)).collect();
            let reference = Reference::new(
                &path,
                &field,
                &robot,
                ReferenceSpec { cruise, arc_margin: 0.1, goal_speed: 0.3 },
            );
            let spec = SpeedPlanSpec {
                dt: 0.1,
                accel: robot.max_accel,
                radius: robot.radius,
                margin: 0.0,
                goal_tolerance: tolerance,
                time_limit: limit,
                cell: iaco_qdwa::combos::YARDSTICK_CELL,
            };
            let free = fastest_time(&reference, &[], &spec).unwrap();
            let with = fastest_time(&reference, &obstacles, &spec).unwrap();
            for t in [free, with].into_iter().flatten() {
                prop_assert!((0.0..=limit + 1e-9).contains(&t), "{t} outside [0, {limit}]");
            }
            if let Some(t) = with {
                let f = free.expect("a drive with obstacles is also one without");
                prop_assert!(t >= f - 1e-9, "{t} < {f} without obstacles");
            }
        }
    }
}
