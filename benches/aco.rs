//! Criterion benchmarks of the ant colony planners with the default
//! parameters: one full plan per sample. The target is `iaco` on the paper's
//! complex 20 x 30 map (`static-complex`) at most 10 ms per plan.
//!
//! Each map has two groups: wall time (`<map>`) and the bench thread's
//! on-CPU time (`<map>-cpu`, `support/cpu.rs`), which does
//! not grow when other processes share the cores.
//!
//! `cargo bench --bench aco`

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use iaco_qdwa::global::{Aco, AcoElitist, AcoParams, GlobalPlanner, Iaco};
use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::{read_map, read_scen};

#[path = "support/cpu.rs"]
mod cpu;
use cpu::cpu_timed;

/// The maps to plan on: the paper's two static maps (embedded scenarios) and
/// the random 32 x 32 benchmark map (first scen query).
fn maps() -> Vec<(String, Grid, Cell, Cell)> {
    let mut out = Vec::new();
    for name in ["static-complex", "static-simple"] {
        let sc = iaco_qdwa::scenario::load(name).expect("embedded scenario");
        let (s, g) = (
            sc.start_cell().expect("start"),
            sc.goal_cell().expect("goal"),
        );
        out.push((name.to_string(), sc.known.clone(), s, g));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let g = read_map(&dir.join("random-32-32-20.map")).expect("random map");
    let q = read_scen(&dir.join("random-32-32-20-random-1.scen")).expect("random scen");
    out.push(("random-32-32-20".to_string(), g, q[0].start, q[0].goal));
    out
}

fn bench(c: &mut Criterion) {
    let p = AcoParams::default();
    let planners: Vec<Box<dyn GlobalPlanner>> = vec![
        Box::new(Aco::new(p.clone()).expect("params")),
        Box::new(AcoElitist::new(p.clone()).expect("params")),
        Box::new(Iaco::new(p).expect("params")),
    ];
    for (name, grid, start, goal) in maps() {
        let mut group = c.benchmark_group(name.as_str());
        group.sample_size(20);
        for planner in &planners {
            let mut seed = 0u64;
            group.bench_function(planner.name(), |b| {
                b.iter(|| {
                    seed += 1;
                    black_box(planner.plan(&grid, start, goal, seed).expect("plan"))
                })
            });
        }
        group.finish();
        // The same plans timed by on-CPU time of the thread (robust to load).
        let mut group = c.benchmark_group(format!("{name}-cpu"));
        group.sample_size(20);
        for planner in &planners {
            let mut seed = 0u64;
            group.bench_function(planner.name(), |b| {
                b.iter_custom(|iters| {
                    cpu_timed(iters, || {
                        seed += 1;
                        black_box(planner.plan(&grid, start, goal, seed).expect("plan"));
                    })
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
