//! Speed of the lidar and its tracker on the paper's dense map
//! (dynamic-state1, its three movers): one 360-beam scan (target <= 50 us),
//! and one whole lidar perception (scan, map test, clustering, circle fits,
//! association and the Kalman updates; the difference of the two is the
//! pipeline after the scan).
//!
//! `cycle/...`: the whole control cycle, the time of a whole episode of the
//! default navigator's layers (`--preset default`'s `[nav]`) with A* and
//! DWA on dynamic-state1 divided by its cycles (A*'s one plan and the
//! replans included), with the lidar (scan, clustering, tracking, the map
//! layers, the local planner) and with the exact sensor beside it (target
//! <= 1 ms a cycle with the lidar).

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use iaco_qdwa::grid::Point;
use iaco_qdwa::model::Mode;
use iaco_qdwa::perception::LidarParams;
use iaco_qdwa::perception::lidar::Lidar;
use iaco_qdwa::sim::{LidarSensor, Sensor, Simulator};
use std::hint::black_box;
use std::time::{Duration, Instant};

fn bench(c: &mut Criterion) {
    let mut sc = iaco_qdwa::scenario::load("dynamic-state1").expect("embedded scenario");
    sc.spec.sensing.model = Some("lidar".into());
    // A free spot between the second and third movers, both in view.
    let at = Point::new(22.5, 11.5);
    assert!(
        sc.truth
            .world_to_cell(at)
            .is_some_and(|cell| sc.truth.is_free(cell))
    );
    sc.spec.robot.start = [at.x, at.y];
    let params = LidarParams::from_spec(&sc.spec.sensing).unwrap().unwrap();
    let t = 2.0;
    let discs = iaco_qdwa::perception::lidar::discs_at(&sc.obstacles, t, params.point_radius);
    let mut lidar = Lidar::new(params, iaco_qdwa::rng::rng_from_seed(1));
    let probe = lidar.scan(&sc.truth, &discs, at, 0.0);
    eprintln!(
        "scan from {at:?}: {} returns, {} free cells",
        probe.returns.len(),
        probe.free.len()
    );
    c.bench_function("lidar/scan_360_dynamic_state1", |b| {
        b.iter(|| lidar.scan(black_box(&sc.truth), black_box(&discs), at, 0.0))
    });
    // The sensor after ten scans (2 s) of the standing robot, at a scan.
    let mut sensor = LidarSensor::new(&sc, params, 1);
    let mut sim = Simulator::new(&sc);
    while sim.time() < t - 1e-9 {
        sensor.sense(&sim);
        sim.step((0.0, 0.0), Mode::Track);
    }
    let _ = sensor.take_record();
    let tracks = sensor.clone().sense(&sim).tracks.len();
    eprintln!("confirmed tracks at t = {t}: {tracks}");
    c.bench_function("lidar/perceive_one_scan_dynamic_state1", |b| {
        b.iter_batched(
            || sensor.clone(),
            |mut s| s.sense(black_box(&sim)),
            BatchSize::SmallInput,
        )
    });
}

fn cycle(c: &mut Criterion) {
    use iaco_qdwa::global::astar::Astar;
    use iaco_qdwa::local::dwa::Dwa;
    let base = iaco_qdwa::scenario::load("dynamic-state1").expect("embedded scenario");
    let mut nav_params = base.spec.nav.clone();
    iaco_qdwa::pipeline::Preset::Default.apply(&mut nav_params);
    let nav = iaco_qdwa::nav::Navigator::new(nav_params).expect("default navigator");
    for model in ["lidar", "exact"] {
        let mut sc = base.clone();
        sc.spec.sensing.model = Some(model.into());
        let run = || {
            nav.run(
                &sc,
                Box::new(Astar),
                Box::new(Dwa::new(sc.spec.dwa.clone())),
                1,
            )
            .expect("an episode")
        };
        let e = run();
        let steps = e.metrics.steps.max(1);
        eprintln!("cycle/{model}: {} after {steps} cycles", e.outcome.name());
        c.bench_function(&format!("cycle/{model}_dynamic_state1"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let t0 = Instant::now();
                    black_box(run());
                    total += t0.elapsed();
                }
                total / steps as u32
            })
        });
    }
}

criterion_group!(benches, bench, cycle);
criterion_main!(benches);
