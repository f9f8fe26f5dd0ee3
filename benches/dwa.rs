//! DWA control cycles and whole episodes.
//!
//! * `dwa_cycle/paper`: one cycle at the paper's robot (r 0.5 m, v_max 2 m/s,
//!   omega_max pi/4, a_max 0.3, b_max pi/4, dt 0.1) with the default
//!   `[dwa]` sampling, near a wall and three sensed obstacles.
//! * `dwa_cycle/pythonrobotics*`: the configuration of PythonRobotics'
//!   `dynamic_window_approach.py` (v res 0.01, yaw-rate res 0.1 deg/s, dt 0.1,
//!   3 s horizon, its 15 point obstacles, robot radius 1 m, speeds -0.5..1.0,
//!   40 deg/s, 0.2 m/s^2, 40 deg/s^2, `arange` sampling: 4 x 80 = 320 rollouts
//!   of 30 steps, 31 poses with the start): at its start state and mid-run,
//!   with our default clearance cap (3 m, obstacles beyond reach are culled)
//!   and with the cap lifted (every obstacle checked at every pose).
//! * `episode/45s`: a whole 45 s episode (450 steps) with moving obstacles.
//! * `tracker/reference`: building the smooth reference (corner arcs within
//!   clearance, speed profile) of the `dynamic-state1` route (13 waypoints,
//!   38.5 m); `tracker/follow-on` and `tracker/follow-off`: one pure-pursuit
//!   cycle (given its progress sample) on the reference, and 1 m off it,
//!   where every command is checked for a clear stop; `tracker/yield-clear`
//!   and `tracker/yield-none`: one decision of the yielding navigator on the
//!   reference with a mover moving away aside (the tracker's speed is safe
//!   at once) and one head-on 2 m ahead (no speed is: all 9 speeds x 5
//!   manoeuvres are tried).
//!
//! * `replan/episode-never` and `replan/episode-blocked`: the whole
//!   `dynamic-unknown-static` episode with A* and DWA planning once (it
//!   times out at 45 s in front of the first block) and replanning (three
//!   replans, the goal in 44.5 s); `replan/plan`: one replan, A* and the
//!   route making from beside the first block with it on the map.
//!
//! Each runs twice: in wall-clock time (criterion's default) and in the
//! thread's CPU time (`cpu/...`, via `clock_gettime(CLOCK_THREAD_CPUTIME_ID)`),
//! which stays meaningful on a loaded machine where wall time counts the
//! time the thread waits for a core.

use std::hint::black_box;

use criterion::measurement::Measurement;
use criterion::{Criterion, criterion_group, criterion_main};
use iaco_qdwa::grid::{DistanceField, Grid, Point};
use iaco_qdwa::local::dwa::{Dwa, DwaScratch, Evaluation};
use iaco_qdwa::local::dwa_params::BrakingCheck;
use iaco_qdwa::local::tracker::TrackerWorld;
use iaco_qdwa::local::{DwaParams, LocalContext, RobotState, SensedObstacle};
use iaco_qdwa::nav::{Navigator, StraightLine};
use iaco_qdwa::scenario::{RobotSpec, parse_scenario};

#[path = "support/cpu.rs"]
mod cpu;
use cpu::ThreadCpu;

fn paper_robot() -> RobotSpec {
    RobotSpec::paper([0.0, 0.0])
}

fn open_grid(w: usize, h: usize) -> Grid {
    let rows: Vec<String> = (0..h).map(|_| ".".repeat(w)).collect();
    Grid::from_rows(&rows).unwrap()
}

fn bench_cycle<M: Measurement + 'static>(
    c: &mut Criterion<M>,
    name: &str,
    dwa: &Dwa,
    ctx: &LocalContext,
) {
    let mut scratch = DwaScratch::default();
    let mut out = Evaluation::default();
    dwa.evaluate_with(ctx, &mut scratch, &mut out);
    eprintln!(
        "{name}: {} samples, {} admissible",
        out.samples.len(),
        out.samples.iter().filter(|s| s.admissible).count()
    );
    c.bench_function(name, |b| {
        b.iter(|| {
            dwa.evaluate_with(black_box(ctx), &mut scratch, &mut out);
            black_box(out.best)
        })
    });
}

fn paper_cycle<M: Measurement + 'static>(c: &mut Criterion<M>, prefix: &str) {
    let mut rows: Vec<String> = (0..20).map(|_| ".".repeat(30)).collect();
    for row in rows.iter_mut().take(14).skip(6) {
        row.replace_range(15..16, "#");
    }
    let grid = Grid::from_rows(&rows).unwrap();
    let field = DistanceField::new(&grid);
    let robot = paper_robot();
    let sensed = [
        SensedObstacle {
            position: Point::new(13.5, 10.8),
            radius: 0.5,
            velocity: Point::new(0.0, 0.4),
        },
        SensedObstacle {
            position: Point::new(12.0, 7.6),
            radius: 0.5,
            velocity: Point::default(),
        },
        SensedObstacle {
            position: Point::new(12.5, 13.0),
            radius: 0.5,
            velocity: Point::new(0.0, -0.4),
        },
    ];
    let ctx = LocalContext {
        state: RobotState {
            x: 10.0,
            y: 10.0,
            theta: 0.1,
            v: 1.0,
            omega: 0.05,
        },
        local_goal: Point::new(20.0, 10.5),
        final_goal: Point::new(27.5, 17.5),
        grid: &grid,
        field: &field,
        sensed: &sensed,
        robot: &robot,
        dt: 0.1,
        t: 10.0,
    };
    bench_cycle(
        c,
        &format!("{prefix}dwa_cycle/paper"),
        &Dwa::new(DwaParams::default()),
        &ctx,
    );
    bench_cycle(
        c,
        &format!("{prefix}dwa_cycle/paper-braking-check"),
        &Dwa::new(DwaParams {
            braking_check: BrakingCheck::Moving,
            ..DwaParams::default()
        }),
        &ctx,
    );
}

fn pythonrobotics_cycle<M: Measurement + 'static>(c: &mut Criterion<M>, prefix: &str) {
    let deg = std::f64::consts::PI / 180.0;
    let robot = RobotSpec {
        radius: 1.0,
        min_speed: -0.5,
        max_speed: 1.0,
        max_yaw_rate: 40.0 * deg,
        max_accel: 0.2,
        max_yaw_accel: 40.0 * deg,
        start: [0.0, 0.0],
        heading: std::f64::consts::PI / 8.0,
    };
    let params = DwaParams {
        v_resolution: 0.01,
        yaw_rate_resolution: 0.1 * deg,
        predict_time: 3.0,
        rollout_dt: Some(0.1),
        include_window_max: false,
        heading_weight: 0.15,
        clearance_weight: 1.0,
        velocity_weight: 1.0,
        safety_margin: 0.0,
        ..DwaParams::default()
    };
    let ob: [[f64; 2]; 15] = [
        [-1.0, -1.0],
        [0.0, 2.0],
        [4.0, 2.0],
        [5.0, 4.0],
        [5.0, 5.0],
        [5.0, 6.0],
        [5.0, 9.0],
        [8.0, 9.0],
        [7.0, 9.0],
        [8.0, 10.0],
        [9.0, 11.0],
        [12.0, 13.0],
        [12.0, 12.0],
        [15.0, 15.0],
        [13.0, 13.0],
    ];
    let sensed: Vec<SensedObstacle> = ob
        .iter()
        .map(|p| SensedObstacle {
            position: Point::new(p[0], p[1]),
            radius: 0.0,
            velocity: Point::default(),
        })
        .collect();
    // No map in PythonRobotics: an open 40 m x 40 m room around its world.
    let grid = open_grid(40, 40)
        .with_origin(Point::new(-15.0, -15.0))
        .unwrap();
    let field = DistanceField::new(&grid);
    let start = LocalContext {
        state: RobotState {
            x: 0.0,
            y: 0.0,
            theta: std::f64::consts::PI / 8.0,
            v: 0.0,
            omega: 0.0,
        },
        local_goal: Point::new(10.0, 10.0),
        final_goal: Point::new(10.0, 10.0),
        grid: &grid,
        field: &field,
        sensed: &sensed,
        robot: &robot,
        dt: 0.1,
        t: 0.0,
    };
    let mid = LocalContext {
        state: RobotState {
            x: 3.0,
            y: 3.5,
            theta: 0.9,
            v: 0.8,
            omega: 0.1,
        },
        ..start
    };
    let capped = Dwa::new(params.clone());
    let uncapped = Dwa::new(DwaParams {
        clearance_cap: 1e6,
        ..params
    });
    bench_cycle(
        c,
        &format!("{prefix}dwa_cycle/pythonrobotics_start"),
        &capped,
        &start,
    );
    bench_cycle(
        c,
        &format!("{prefix}dwa_cycle/pythonrobotics_mid"),
        &capped,
        &mid,
    );
    bench_cycle(
        c,
        &format!("{prefix}dwa_cycle/pythonrobotics_mid_uncapped"),
        &uncapped,
        &mid,
    );
}

const EPISODE: &str = r#"
name = "bench-episode"
[map]
rows = [
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
  "..............................",
]
[robot]
start = [2.5, 2.5]
[goal]
position = [27.5, 17.5]
[sim]
time_limit = 45.0
[[obstacles]]
position = [8.0, 2.0]
patrol = [8.0, 10.0]
speed = 0.4
[[obstacles]]
position = [13.0, 12.0]
patrol = [13.0, 4.0]
speed = 0.4
[[obstacles]]
position = [18.0, 8.0]
patrol = [18.0, 16.0]
speed = 0.4
[[obstacles]]
position = [23.0, 18.0]
patrol = [23.0, 10.0]
speed = 0.4
[[obstacles]]
position = [16.0, 11.0]
[[obstacles]]
position = [21.0, 14.5]
"#;

fn episode<M: Measurement + 'static>(c: &mut Criterion<M>, prefix: &str) {
    let sc = parse_scenario(
        EPISODE,
        std::path::Path::new("bench.toml"),
        std::path::Path::new("."),
        "bench",
    )
    .unwrap();
    // Never reach the goal (tolerance 0): run the full 45 s (450 steps).
    let mut sc_full = sc.clone();
    sc_full.spec.goal.tolerance = 0.0;
    let nav = Navigator::default();
    for (label, s) in [("to goal", &sc), ("full 45 s", &sc_full)] {
        let e = nav
            .run(
                s,
                Box::new(StraightLine),
                Box::new(Dwa::new(s.spec.dwa.clone())),
                0,
            )
            .unwrap();
        eprintln!(
            "episode {label}: {} after {} steps, {} in avoid mode",
            e.outcome.name(),
            e.metrics.steps,
            e.metrics.avoid_steps
        );
    }
    c.bench_function(&format!("{prefix}episode/45s"), |b| {
        b.iter(|| {
            let e = nav
                .run(
                    black_box(&sc_full),
                    Box::new(StraightLine),
                    Box::new(Dwa::new(sc_full.spec.dwa.clone())),
                    0,
                )
                .unwrap();
            black_box(e.metrics.steps)
        })
    });
}

fn tracker<M: Measurement + 'static>(c: &mut Criterion<M>, prefix: &str) {
    use iaco_qdwa::combos::{RefineParams, waypoints};
    use iaco_qdwa::global::PlannerKind;
    use iaco_qdwa::global::registry::{PlannerParams, planner};
    use iaco_qdwa::local::Tracker;
    let sc = iaco_qdwa::scenario::load("dynamic-state1").unwrap();
    let nav = Navigator::default();
    let astar = planner(PlannerKind::Astar, &PlannerParams::default()).unwrap();
    let (plan, _, _) = nav.plan(&sc, astar.as_ref(), 0).unwrap();
    let path = waypoints(&sc, &plan, &nav, &RefineParams::default());
    let field = DistanceField::new(&sc.known);
    let robot = sc.spec.robot.clone();
    let t = Tracker::new(nav.params.tracker.clone());
    let range = sc.spec.sensing.range;
    c.bench_function(&format!("{prefix}tracker/reference"), |b| {
        b.iter(|| black_box(t.reference(black_box(&path), &field, &robot, range).len()))
    });
    let reference = t.reference(&path, &field, &robot, range);
    // Mid-way along the first segment, on the reference and 1 m to its side.
    let (a, z) = (path[0], path[1]);
    let heading = (z.y - a.y).atan2(z.x - a.x);
    let mid = Point::new(0.5 * (a.x + z.x), 0.5 * (a.y + z.y));
    for (label, p) in [
        ("follow-on", mid),
        (
            "follow-off",
            Point::new(mid.x - heading.sin(), mid.y + heading.cos()),
        ),
    ] {
        let state = RobotState {
            x: p.x,
            y: p.y,
            theta: heading,
            v: 0.8,
            omega: 0.0,
        };
        let k = reference.progress(p, 1);
        c.bench_function(&format!("{prefix}tracker/{label}"), |b| {
            b.iter(|| {
                black_box(t.follow(
                    black_box(&state),
                    &reference,
                    k,
                    &TrackerWorld {
                        robot: &robot,
                        grid: &sc.known,
                        field: &field,
                        dt: 0.1,
                    },
                ))
            })
        });
    }
    // One yielding decision on the reference (the tracker's command given):
    // a mover far aside (the tracker's speed is safe at once), and one
    // head-on 2 m ahead (no speed is safe: every candidate is tried).
    use iaco_qdwa::local::yielding::{OnReference, YieldParams, yield_command};
    let state = RobotState {
        x: mid.x,
        y: mid.y,
        theta: heading,
        v: 1.0,
        omega: 0.0,
    };
    let k = reference.progress(mid, 1);
    let ahead = Point::new(mid.x + 2.0 * heading.cos(), mid.y + 2.0 * heading.sin());
    for (label, mover) in [
        (
            "yield-clear",
            SensedObstacle {
                position: Point::new(mid.x - 3.0 * heading.sin(), mid.y + 3.0 * heading.cos()),
                radius: 0.5,
                velocity: Point::new(-0.5 * heading.sin(), 0.5 * heading.cos()),
            },
        ),
        (
            "yield-none",
            SensedObstacle {
                position: ahead,
                radius: 0.5,
                velocity: Point::new(-heading.cos(), -heading.sin()),
            },
        ),
    ] {
        let sensed = [mover];
        let params = YieldParams::default();
        c.bench_function(&format!("{prefix}tracker/{label}"), |b| {
            b.iter(|| {
                black_box(yield_command(
                    &params,
                    (1.0, 0.0),
                    black_box(&state),
                    OnReference {
                        reference: &reference,
                        k,
                        offset: 0.0,
                    },
                    &sensed,
                    &robot,
                    0.1,
                ))
            })
        });
    }
}

fn replan<M: Measurement + 'static>(c: &mut Criterion<M>, prefix: &str) {
    use iaco_qdwa::combos::{Combo, LocalKind, QdwaSetup, RefineParams, replanner_of, run_combo};
    use iaco_qdwa::global::PlannerKind;
    use iaco_qdwa::nav::{NavParams, Replan};
    let sc = iaco_qdwa::scenario::load("dynamic-unknown-static").unwrap();
    let combo = Combo::new(PlannerKind::Astar, LocalKind::Dwa);
    let refine = RefineParams::default();
    let navs = [
        ("never", Navigator::default()),
        (
            "blocked",
            Navigator {
                params: NavParams {
                    replan: Replan::Blocked,
                    ..NavParams::default()
                },
            },
        ),
    ];
    for (label, nav) in &navs {
        let run = |sc| run_combo(sc, combo, 3, &QdwaSetup::Train(0), nav, &refine).unwrap();
        let e = run(&sc).episode;
        eprintln!(
            "replan {label}: {} after {} steps, {} replans",
            e.outcome.name(),
            e.metrics.steps,
            e.replans.len()
        );
        c.bench_function(&format!("{prefix}replan/episode-{label}"), |b| {
            b.iter(|| black_box(run(black_box(&sc)).episode.metrics.steps))
        });
    }
    // One replan from beside the first block, with it on the robot's map.
    let mut now = sc.clone();
    let block = sc.unknown_cells[0];
    let centre = sc.known.cell_to_world(block);
    now.known.set_blocked(block, true);
    now.spec.robot.start = [centre.x + 1.0, centre.y - 1.5];
    let astar = iaco_qdwa::combos::global_planner(PlannerKind::Astar, &sc).unwrap();
    let nav = &navs[1].1;
    let replanner = replanner_of(astar.as_ref(), nav, &refine);
    let (route, _) = replanner(&now, 0).unwrap();
    assert!(route.len() >= 2, "a route from beside the block");
    c.bench_function(&format!("{prefix}replan/plan"), |b| {
        b.iter(|| black_box(replanner(black_box(&now), 0).unwrap().0.len()))
    });
}

fn wall(c: &mut Criterion) {
    paper_cycle(c, "");
    pythonrobotics_cycle(c, "");
    episode(c, "");
    tracker(c, "");
    replan(c, "");
}

fn cpu(c: &mut Criterion<ThreadCpu>) {
    paper_cycle(c, "cpu/");
    pythonrobotics_cycle(c, "cpu/");
    episode(c, "cpu/");
    tracker(c, "cpu/");
    replan(c, "cpu/");
}

criterion_group!(wall_clock, wall);
criterion_group! {
    name = cpu_time;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = cpu
}
criterion_main!(wall_clock, cpu_time);
