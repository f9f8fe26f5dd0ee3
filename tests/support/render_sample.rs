//! Real-looking render inputs for the render and browser tests: an embedded
//! scenario's map and obstacles, an A* plan on its known map, and a trace
//! made by a small pure-pursuit loop with the scenario's moving obstacles.
//! (The simulator has its own tests; this only has to look like a run.)

#![allow(dead_code)]

use std::path::Path;

use iaco_qdwa::global::PlannerKind;
use iaco_qdwa::global::registry::planner;
use iaco_qdwa::grid::Point;
use iaco_qdwa::model::{Mode, Outcome};
use iaco_qdwa::nav::AvoidPolicy;
use iaco_qdwa::render::{MapData, ObstacleData, PlanFigure, PlanResult, RunFile, TraceData};
use iaco_qdwa::scenario::{Scenario, load_scenario};

/// The scenario file under `scenarios/`.
pub fn scenario(name: &str) -> Scenario {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    load_scenario(&p).expect("embedded scenario loads")
}

/// A run of `name` (`dynamic-state1` has moving obstacles): the A* path on the
/// known map, tracked by pure pursuit at up to 1 m/s; within sensing range of
/// an obstacle the loop is in `avoid` mode and slows down. `collide` stops the
/// run at the first contact with an obstacle and records it.
pub fn sample_run(name: &str, collide: bool) -> RunFile {
    let sc = scenario(name);
    let astar = planner(PlannerKind::Astar, &Default::default()).expect("A* is built in");
    let (s, g) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
    let plan = astar.plan(&sc.known, s, g, 1).expect("A* runs");
    assert!(plan.found, "A* finds a path on {name}");
    let mut path: Vec<Point> = plan
        .path
        .iter()
        .map(|c| sc.known.cell_to_world(*c))
        .collect();
    path[0] = sc.start();
    *path.last_mut().unwrap() = sc.goal();
    let dt = sc.spec.sim.dt;
    let radius = sc.spec.robot.radius;
    let rs = sc.spec.sensing.range;
    let (mut x, mut y, mut th) = (sc.start().x, sc.start().y, sc.spec.robot.heading);
    let (mut v, mut w) = (0.0f64, 0.0f64);
    let mut tr = TraceData {
        dt,
        robot_radius: radius,
        ..TraceData::default()
    };
    let mut obstacles: Vec<ObstacleData> = sc
        .obstacles
        .iter()
        .map(|o| ObstacleData {
            radius: o.radius,
            x: vec![],
            y: vec![],
        })
        .collect();
    let mut target = 1;
    let mut collision = None;
    let mut outcome = Outcome::Timeout;
    let steps = (2.0 * sc.spec.sim.time_limit / dt) as usize;
    for k in 0..=steps {
        let t = k as f64 * dt;
        let obs: Vec<Point> = sc.obstacles.iter().map(|o| o.position_at(t)).collect();
        let near = sc
            .obstacles
            .iter()
            .zip(&obs)
            .map(|(o, p)| ((p.x - x).hypot(p.y - y) - o.radius - radius, p))
            .fold((f64::INFINITY, None), |acc, (d, p)| {
                if d < acc.0 { (d, Some(p)) } else { acc }
            });
        let avoid = near.0 < rs;
        tr.t.push(t);
        tr.x.push(x);
        tr.y.push(y);
        tr.theta.push(th);
        tr.v.push(v);
        tr.omega.push(w);
        tr.mode.push(if avoid { Mode::Avoid } else { Mode::Track });
        for (o, p) in obstacles.iter_mut().zip(&obs) {
            o.x.push(p.x);
            o.y.push(p.y);
        }
        if collide && near.0 <= 0.0 {
            collision = Some([x, y]);
            outcome = Outcome::Collision;
            break;
        }
        if (sc.goal().x - x).hypot(sc.goal().y - y) <= sc.spec.goal.tolerance {
            outcome = Outcome::Success;
            break;
        }
        while target + 1 < path.len() && (path[target].x - x).hypot(path[target].y - y) < 0.8 {
            target += 1;
        }
        let p = path[target];
        let bearing = (p.y - y).atan2(p.x - x);
        let mut err = bearing - th;
        while err > std::f64::consts::PI {
            err -= std::f64::consts::TAU;
        }
        while err < -std::f64::consts::PI {
            err += std::f64::consts::TAU;
        }
        let vmax = if avoid && !collide { 0.6 } else { 1.5 };
        let v_cmd = (vmax * err.cos().max(0.0))
            .min(v + 0.3 * dt)
            .max(v - 0.6 * dt);
        let w_cmd = (2.0 * err).clamp(-0.785, 0.785);
        v = v_cmd;
        w = w_cmd;
        th += w * dt;
        x += v * th.cos() * dt;
        y += v * th.sin() * dt;
    }
    let len: f64 =
        tr.x.windows(2)
            .zip(tr.y.windows(2))
            .map(|(a, b)| (a[1] - a[0]).hypot(b[1] - b[0]))
            .sum();
    let n = tr.t.len();
    RunFile {
        scenario: sc.name.clone(),
        global: "astar".into(),
        local: "dwa".into(),
        avoid: Some(AvoidPolicy::Local),
        seed: 7,
        outcome,
        time_to_goal_s: (outcome == Outcome::Success).then(|| tr.t[n - 1]),
        path_length_m: len,
        global_path_length_m: plan.length * sc.known.resolution(),
        compute_ms: 3.5,
        steps: n - 1,
        global_path: path.iter().map(|p| [p.x, p.y]).collect(),
        plan_path: Vec::new(),
        plan_length_m: None,
        trace: tr,
        obstacles,
        map: Some(MapData::from_grid(&sc.known)),
        unknown_cells: sc
            .unknown_cells
            .iter()
            .map(|c| [c.x as i64, c.y as i64])
            .collect(),
        sensing_range: Some(rs),
        goal: Some([sc.goal().x, sc.goal().y]),
        start: Some([sc.start().x, sc.start().y]),
        collision,
        overrides: Vec::new(),
        replans: Vec::new(),
        recoveries: Vec::new(),
        passage_waits: Vec::new(),
        perception: None,
    }
}

/// A* and Theta* on the arena test map, with what A* explored.
pub fn sample_plans() -> PlanFigure {
    let map_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/random-32-32-20.map");
    let grid = iaco_qdwa::io::load_map(&map_path, &Default::default()).expect("map loads");
    let (s, g) = (
        iaco_qdwa::grid::Cell::new(1, 1),
        iaco_qdwa::grid::Cell::new(30, 30),
    );
    let mut plans = Vec::new();
    for kind in [PlannerKind::Astar, PlannerKind::ThetaStar] {
        let p = planner(kind, &Default::default())
            .unwrap()
            .plan(&grid, s, g, 1)
            .unwrap();
        plans.push(PlanResult {
            time_ms: Some(1.0),
            // Only A*'s explored cells are drawn.
            explored: if kind == PlannerKind::Astar {
                p.explored
                    .iter()
                    .map(|c| [c.x as i64, c.y as i64])
                    .collect()
            } else {
                vec![]
            },
            ..PlanResult::from_plan(kind.name(), &p, s, g)
        });
    }
    PlanFigure {
        title: String::new(),
        map: MapData::from_grid(&grid),
        plans,
    }
}
