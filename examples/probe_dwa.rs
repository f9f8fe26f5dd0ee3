//! probe
use iaco_qdwa::experiment::local_planning::run_qdwa;
use iaco_qdwa::grid::{Point, distance::DistanceField};
use iaco_qdwa::local::*;
fn main() {
    let sc = iaco_qdwa::scenario::load("local-20x20").unwrap();
    let d = run_qdwa(&sc, 1, 1).unwrap();
    let tr = &d.episode.trace;
    let k = tr.len() - 1;
    let state = RobotState {
        x: tr.x[k],
        y: tr.y[k],
        theta: tr.theta[k],
        v: tr.v[k],
        omega: tr.omega[k],
    };
    let p = state.position();
    let sensed: Vec<SensedObstacle> = sc
        .obstacles
        .iter()
        .filter(|o| o.position.distance(p) - o.radius <= 3.0)
        .map(|o| SensedObstacle {
            position: o.position,
            radius: o.radius,
            velocity: Point::default(),
        })
        .collect();
    let field = DistanceField::new(&sc.known);
    let ctx = LocalContext {
        state,
        local_goal: sc.goal(),
        final_goal: sc.goal(),
        grid: &sc.known,
        field: &field,
        sensed: &sensed,
        robot: &sc.spec.robot,
        dt: 0.1,
        t: 0.0,
    };
    let e = Dwa::new(sc.spec.dwa.clone()).evaluate(&ctx);
    println!(
        "state {state:?} window {:?} n {} adm {} best {:?}",
        e.window,
        e.samples.len(),
        e.samples.iter().filter(|s| s.admissible).count(),
        e.best.map(|i| e.samples[i])
    );
    for s in e.samples.iter().step_by(e.samples.len() / 10 + 1) {
        println!("{s:?}");
    }
    for o in &sensed {
        println!(
            "obs {:?} clear {:.3}",
            o.position,
            o.position.distance(p) - 1.0
        );
    }
}
