//! The global planners at real map sizes, in one criterion run: A*,
//! Theta*, the exact any-angle optimum and IACO (default parameters, so the
//! field graph above 64 x 64) on the random maps of `docs/performance.md`
//! (`W x W`, 20 % blocked, seed 2026, corner to corner) at 128 and 512, and
//! on one query of the MovingAI large map brc202d; the exact optimum's
//! previous candidate search (`any_angle_reach`) beside the shadow sweep at
//! 128 (at 512 one plan of it takes minutes); and A* against the
//! `pathfinding` crate on the first 40 queries of brc202d, with the same
//! setup as `benches/astar.rs`.
//!
//! Small samples (10) so that the whole bench runs in a few minutes; each
//! group also runs in the thread's CPU time (`cpu/...`, `support/cpu.rs`),
//! which the load of a shared machine disturbs much less than wall time.
//! The MovingAI groups are skipped, with a message, when
//! `../shared/benchmarks/movingai-large` is absent.
//!
//! `cargo bench --bench scale`

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::measurement::Measurement;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use iaco_qdwa::global::PlannerKind;
use iaco_qdwa::global::any_angle::{any_angle, any_angle_reach};
use iaco_qdwa::global::astar::AstarSearch;
use iaco_qdwa::global::registry::{PlannerParams, planner};
use iaco_qdwa::grid::{Cell, Grid, path_length};
use iaco_qdwa::io::movingai::{ScenEntry, read_scen};
use iaco_qdwa::io::{MapLoadOptions, load_map};

#[path = "support/cpu.rs"]
mod cpu;
use cpu::ThreadCpu;

#[path = "support/scale_maps.rs"]
mod scale_maps;
use scale_maps::random_map;

fn large_maps() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmarks/movingai-large")
}

/// brc202d and the first 40 queries of its `.scen`, when the files are there.
fn brc202d() -> Option<(Grid, Vec<ScenEntry>)> {
    let dir = large_maps();
    let grid = load_map(&dir.join("brc202d.map"), &MapLoadOptions::default()).ok()?;
    let entries = read_scen(&dir.join("brc202d.map.scen")).ok()?;
    Some((grid, entries.into_iter().take(40).collect()))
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

fn small<M: Measurement>(group: &mut BenchmarkGroup<'_, M>) {
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
}

/// One plan per iteration of each planner of `kinds` on `grid`.
fn planners<M: Measurement>(
    group: &mut BenchmarkGroup<'_, M>,
    kinds: &[PlannerKind],
    grid: &Grid,
    start: Cell,
    goal: Cell,
) {
    let params = PlannerParams::default();
    for &kind in kinds {
        let p = planner(kind, &params).expect("planner");
        group.bench_function(kind.name(), |b| {
            b.iter(|| black_box(p.plan(grid, start, goal, 1).expect("plan")))
        });
    }
}

fn scale<M: Measurement + 'static>(c: &mut Criterion<M>, prefix: &str) {
    use PlannerKind::{AnyAngle, Astar, Iaco, ThetaStar};
    for w in [128usize, 512] {
        let grid = random_map(w, 20, 2026);
        let (s, t) = (Cell::new(1, 1), Cell::new(w as i32 - 2, w as i32 - 2));
        let mut group = c.benchmark_group(format!("{prefix}random-{w}"));
        small(&mut group);
        planners(&mut group, &[Astar, ThetaStar, AnyAngle, Iaco], &grid, s, t);
        if w <= 128 {
            // The previous candidate search of the exact optimum, same answer.
            assert_eq!(
                any_angle(&grid, s, t).path,
                any_angle_reach(&grid, s, t).path
            );
            group.bench_function("any-angle-reach", |b| {
                b.iter(|| black_box(any_angle_reach(&grid, s, t)))
            });
        }
        group.finish();
    }
    let Some((grid, entries)) = brc202d() else {
        eprintln!(
            "no MovingAI large maps at {}: brc202d groups skipped",
            large_maps().display()
        );
        return;
    };
    // The last of the first 40 queries, the longest of them.
    let e = entries.last().expect("a query");
    let mut group = c.benchmark_group(format!("{prefix}brc202d-line-{}", e.line));
    small(&mut group);
    planners(
        &mut group,
        &[Astar, ThetaStar, AnyAngle, Iaco],
        &grid,
        e.start,
        e.goal,
    );
    group.finish();

    let mut search = AstarSearch::new(&grid);
    for e in &entries {
        let len = search.search(e.start, e.goal).expect("path");
        assert!((len - e.optimal).abs() < 1e-6, "line {}", e.line);
        assert!((path_length(&search.path()) - e.optimal).abs() < 1e-6);
    }
    let mut group = c.benchmark_group(format!("{prefix}brc202d-40-queries"));
    small(&mut group);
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

fn wall(c: &mut Criterion) {
    scale(c, "");
}

fn cpu_time(c: &mut Criterion<ThreadCpu>) {
    scale(c, "cpu/");
}

criterion_group!(wall_clock, wall);
criterion_group! {
    name = on_cpu;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = cpu_time
}
criterion_main!(wall_clock, on_cpu);
