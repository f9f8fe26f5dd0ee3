//! The known-future yardstick (`combos::known_future_time`): one search per
//! sample along the route `iaco-dwa` tracks on the dense dynamic map, for
//! `dynamic-state2` as written (a drive is found, 37.8 s) and
//! `dynamic-state1` as written (none: the whole 45 s is searched), in wall
//! time and in the thread's CPU time (`cpu/...`). `docs/experiments.md`
//! quotes its cost per distinct (world, route).
//!
//! `cargo bench --bench yardstick`

use std::hint::black_box;

use criterion::measurement::Measurement;
use criterion::{Criterion, criterion_group, criterion_main};
use iaco_qdwa::combos::{Combo, QdwaSetup, RefineParams, known_future_time, run_combo};
use iaco_qdwa::nav::Navigator;

#[path = "support/cpu.rs"]
mod cpu;
use cpu::ThreadCpu;

fn yardstick<M: Measurement + 'static>(c: &mut Criterion<M>, prefix: &str) {
    let nav = Navigator::default();
    let combo: Combo = "iaco-dwa".parse().expect("combo");
    let mut group = c.benchmark_group(format!("{prefix}yardstick"));
    group.sample_size(10);
    for name in ["dynamic-state2", "dynamic-state1"] {
        let sc = iaco_qdwa::scenario::load(name).expect("embedded scenario");
        let run = run_combo(
            &sc,
            combo,
            1,
            &QdwaSetup::Train(0),
            &nav,
            &RefineParams::default(),
        )
        .expect("run");
        let path = run.episode.global_path;
        eprintln!(
            "{name}: yardstick {:?}",
            known_future_time(&sc, &path, &nav).expect("search")
        );
        group.bench_function(name, |b| {
            b.iter(|| black_box(known_future_time(&sc, &path, &nav).expect("search")))
        });
    }
    group.finish();
}

fn wall(c: &mut Criterion) {
    yardstick(c, "");
}

fn cpu_time(c: &mut Criterion<ThreadCpu>) {
    yardstick(c, "cpu/");
}

criterion_group!(wall_clock, wall);
criterion_group! {
    name = on_cpu;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = cpu_time
}
criterion_main!(wall_clock, on_cpu);
