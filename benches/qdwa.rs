//! One control cycle of DWA and of QDWA on the same context, side by side:
//! the robot of `local-20x20` at speed among three sensed obstacles. The
//! target is a QDWA cycle at most 1.5 x a DWA cycle (QDWA runs DWA's cycle
//! and then scores its samples against the Q-table row).
//!
//! Also one Eq. 23 update (`observe`) and the Q-table file round trip.
//!
//! Run: `cargo bench --bench qdwa`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use iaco_qdwa::grid::Point;
use iaco_qdwa::grid::distance::DistanceField;
use iaco_qdwa::local::qdwa::{Mode, QdwaPlanner};
use iaco_qdwa::local::qdwa_params::Coupling;
use iaco_qdwa::local::qtable::QTable;
use iaco_qdwa::local::{Dwa, LocalContext, LocalPlanner, RobotState, SensedObstacle};

fn bench(c: &mut Criterion) {
    let sc = iaco_qdwa::scenario::load("local-20x20").expect("embedded scenario");
    let field = DistanceField::new(&sc.known);
    let state = RobotState {
        x: 6.0,
        y: 6.5,
        theta: 0.7,
        v: 1.0,
        omega: 0.1,
    };
    let sensed: Vec<SensedObstacle> = sc
        .obstacles
        .iter()
        .filter(|o| o.position.distance(state.position()) - o.radius <= sc.spec.sensing.range)
        .map(|o| SensedObstacle {
            position: o.position,
            radius: o.radius,
            velocity: Point::default(),
        })
        .collect();
    assert!(!sensed.is_empty());
    let ctx = LocalContext {
        state,
        local_goal: sc.goal(),
        final_goal: sc.goal(),
        grid: &sc.known,
        field: &field,
        sensed: &sensed,
        robot: &sc.spec.robot,
        dt: sc.spec.sim.dt,
        t: 0.0,
    };
    let mut after = ctx;
    after.state.x += 0.1;
    let table = QdwaPlanner::initial_table(&sc.spec.qdwa, &sc.spec.robot).expect("table");

    let mut g = c.benchmark_group("control_cycle");
    g.measurement_time(Duration::from_secs(4));
    let mut dwa = Dwa::new(sc.spec.dwa.clone());
    g.bench_function("dwa", |b| {
        b.iter(|| black_box(dwa.control(black_box(&ctx))))
    });
    for coupling in [Coupling::Scored, Coupling::Projected, Coupling::Gated] {
        let mut params = sc.spec.qdwa.clone();
        params.coupling = coupling;
        let mut q = QdwaPlanner::new(
            Dwa::new(sc.spec.dwa.clone()),
            params,
            table.clone(),
            Mode::Frozen,
            1,
        )
        .expect("planner");
        g.bench_function(format!("qdwa-{}", coupling.name()), |b| {
            b.iter(|| black_box(q.control(black_box(&ctx))))
        });
    }
    let mut q = QdwaPlanner::new(
        Dwa::new(sc.spec.dwa.clone()),
        sc.spec.qdwa.clone(),
        table.clone(),
        Mode::Learning,
        1,
    )
    .expect("planner");
    g.bench_function("qdwa-scored-learning-control+observe", |b| {
        b.iter(|| {
            let cmd = q.control(black_box(&ctx));
            q.observe(&ctx, cmd, &after);
            black_box(cmd)
        })
    });
    g.finish();

    let bytes = table.to_bytes();
    c.bench_function("qtable_from_bytes_24000x9", |b| {
        b.iter(|| black_box(QTable::from_bytes(black_box(&bytes)).expect("table")))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
