//! A* against the `pathfinding` crate's `astar`, side by side, over every
//! line of the MovingAI scenario `maze-128-128-10-even-1.scen`; and the exact
//! any-angle planner on a 20 x 30 map and on the 128 x 128 maze.
//!
//! The benchmark is also an oracle: before timing, every length of our A* is
//! checked against the scenario's optimum (to 1e-6).
//!
//! `pathfinding` runs with integer octile costs (100 straight, 141 diagonal)
//! and a successor closure over the same grid ([`Grid::neighbours`], no corner
//! cutting), the usual way to use it on a grid.
//!
//! The comparison runs twice: in wall time (criterion's default) and in CPU
//! time of the benchmarking thread (`maze-128-all-lines-cpu`), which a loaded
//! machine disturbs much less.
//!
//! Run: `cargo bench --bench astar`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use iaco_qdwa::global::any_angle::any_angle;
use iaco_qdwa::global::astar::AstarSearch;
use iaco_qdwa::grid::{Cell, Grid, path_length};
use iaco_qdwa::io::movingai::{ScenEntry, read_scen};
use iaco_qdwa::io::{MapLoadOptions, load_map};
use rand::RngExt;

#[path = "support/cpu.rs"]
mod cpu;
use cpu::ThreadCpu;

/// The thread's CPU time in nanoseconds, where the platform gives it.
fn thread_cpu_ns() -> Option<u64> {
    cpu::thread_cpu().map(|d| d.as_nanos() as u64)
}

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn maze() -> (Grid, Vec<ScenEntry>) {
    let grid =
        load_map(&data("maze-128-128-10.map"), &MapLoadOptions::default()).expect("maze map");
    let entries = read_scen(&data("maze-128-128-10-even-1.scen")).expect("maze scen");
    (grid, entries)
}

fn pathfinding_astar(grid: &Grid, start: Cell, goal: Cell) -> Option<(Vec<Cell>, u32)> {
    pathfinding::directed::astar::astar(
        &start,
        |&c| {
            grid.neighbours(c)
                .map(|(n, w)| (n, if w > 1.0 { 141u32 } else { 100u32 }))
                .collect::<Vec<_>>()
        },
        |&c| {
            let dx = (c.x - goal.x).unsigned_abs();
            let dy = (c.y - goal.y).unsigned_abs();
            100 * dx.max(dy) + 41 * dx.min(dy)
        },
        |&c| c == goal,
    )
}

/// The side-by-side A* comparison in CPU time.
fn bench_astar_cpu(c: &mut Criterion<ThreadCpu>) {
    let (grid, entries) = maze();
    let mut search = AstarSearch::new(&grid);
    let mut group = c.benchmark_group("maze-128-all-lines-cpu");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    group.bench_function("iaco-qdwa AstarSearch", |b| {
        b.iter(|| {
            let mut total = 0usize;
            for e in &entries {
                if search.search(e.start, e.goal).is_some() {
                    total += black_box(search.path()).len();
                }
            }
            total
        })
    });
    group.bench_function("pathfinding astar", |b| {
        b.iter(|| {
            let mut total = 0usize;
            for e in &entries {
                if let Some((p, _)) = pathfinding_astar(&grid, e.start, e.goal) {
                    total += black_box(p).len();
                }
            }
            total
        })
    });
    group.finish();
}

fn bench_astar(c: &mut Criterion) {
    let (grid, entries) = maze();
    let mut search = AstarSearch::new(&grid);
    let mut pf_off = 0;
    for e in &entries {
        let len = search.search(e.start, e.goal).expect("path");
        assert!(
            (len - e.optimal).abs() < 1e-6,
            "line {}: {len} vs {}",
            e.line,
            e.optimal
        );
        assert!((path_length(&search.path()) - e.optimal).abs() < 1e-6);
        let (p, _) = pathfinding_astar(&grid, e.start, e.goal).expect("pathfinding path");
        if (path_length(&p) - e.optimal).abs() > 1e-6 {
            pf_off += 1;
        }
    }
    eprintln!(
        "{} queries; pathfinding (100/141 costs) missed the optimum on {pf_off} of them",
        entries.len()
    );

    // On a shared machine wall time swings with the load; the CPU time of
    // this thread (`support/cpu.rs`) does much less. Three interleaved rounds.
    for round in 1..=3 {
        let (Some(t0), mut ours) = (thread_cpu_ns(), 0) else {
            break;
        };
        for e in &entries {
            search.search(e.start, e.goal);
            black_box(search.path());
        }
        let t1 = thread_cpu_ns().unwrap_or(t0);
        ours += t1 - t0;
        for e in &entries {
            black_box(pathfinding_astar(&grid, e.start, e.goal));
        }
        let theirs = thread_cpu_ns().unwrap_or(t1) - t1;
        eprintln!(
            "cpu time, round {round}: AstarSearch {:.1} ms, pathfinding {:.1} ms, ratio {:.2}",
            ours as f64 / 1e6,
            theirs as f64 / 1e6,
            theirs as f64 / ours.max(1) as f64
        );
    }

    let mut group = c.benchmark_group("maze-128-all-lines");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    group.bench_function("iaco-qdwa AstarSearch", |b| {
        b.iter(|| {
            let mut total = 0.0;
            for e in &entries {
                if search.search(e.start, e.goal).is_some() {
                    total += black_box(search.path()).len() as f64;
                }
            }
            total
        })
    });
    group.bench_function("pathfinding astar", |b| {
        b.iter(|| {
            let mut total = 0.0;
            for e in &entries {
                if let Some((p, _)) = pathfinding_astar(&grid, e.start, e.goal) {
                    total += black_box(p).len() as f64;
                }
            }
            total
        })
    });
    group.finish();
}

/// A seeded random 30 x 20 map (20 % blocked) with free corners.
fn random_map_20x30() -> Grid {
    let mut rng = iaco_qdwa::rng::rng_from_seed(2024);
    let mut grid = Grid::new(30, 20).expect("size");
    for i in 0..30 * 20 {
        if rng.random::<f64>() < 0.2 {
            grid.set_blocked(grid.cell_of(i), true);
        }
    }
    grid.set_blocked(Cell::new(0, 0), false);
    grid.set_blocked(Cell::new(29, 19), false);
    grid
}

fn bench_any_angle(c: &mut Criterion) {
    let small = random_map_20x30();
    let (maze, entries) = maze();
    let sample: Vec<&ScenEntry> = entries.iter().step_by(214).collect();
    let mut group = c.benchmark_group("any-angle");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    group.bench_function("20x30 corner to corner", |b| {
        b.iter(|| {
            any_angle(&small, Cell::new(0, 0), Cell::new(29, 19))
                .path
                .len()
        })
    });
    group.bench_function(format!("maze-128 {} lines", sample.len()), |b| {
        b.iter(|| {
            sample
                .iter()
                .map(|e| any_angle(&maze, e.start, e.goal).path.len())
                .sum::<usize>()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_astar, bench_any_angle);
criterion_group! {
    name = cpu;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = bench_astar_cpu
}
criterion_main!(benches, cpu);
