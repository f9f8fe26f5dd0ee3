//! PSO planning time on a dense 20 x 30 map and on `random-32-32-20` scenario lines.
//!
//! Before timing, prints the path quality of the measured queries: length against
//! the 8-connected (octile) optimum, computed here by Dijkstra, the exact
//! any-angle optimum (`global::any_angle`), and the straight start-goal line.

use std::collections::BinaryHeap;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use iaco_qdwa::global::any_angle::AnyAngle;
use iaco_qdwa::global::{GlobalPlanner, Pso};
use iaco_qdwa::grid::{Cell, Grid};

/// A dense 20 x 30 map (20 rows, 30 columns) in the spirit of the paper's
/// dynamic-scenario map: blocks, bars and a few single cells.
const DENSE: [&str; 20] = [
    "..............................",
    "..##.....#......##.......#....",
    "..##.....#......##.......#....",
    ".........#...........#...#....",
    "....###..#...####....#........",
    "....###......####....#...###..",
    "....###..............#...###..",
    "...........##...........#.....",
    ".#.....#...##....##.....#.....",
    ".#.....#.........##.....#..#..",
    ".#.....#...#..........#....#..",
    "...........#...###....#....#..",
    "..####.....#...###....#.......",
    "..####..............#.....##..",
    "..........##..#.....#.....##..",
    ".....#....##..#.....#.........",
    ".....#........#..####....#....",
    "..#..#..####.........#...#....",
    "..#.....####.........#........",
    "..............................",
];

fn load_map(name: &str) -> Grid {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("benchmark map");
    let rows: Vec<&str> = text
        .lines()
        .skip_while(|l| l.trim() != "map")
        .skip(1)
        .filter(|l| !l.is_empty())
        .collect();
    Grid::from_rows(&rows).expect("benchmark map parses")
}

fn load_scen(name: &str, limit: usize) -> Vec<(Cell, Cell)> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("benchmark scenario");
    text.lines()
        .skip(1)
        .take(limit)
        .map(|l| {
            let f: Vec<i32> = l
                .split('\t')
                .skip(4)
                .take(4)
                .map(|v| v.parse().expect("scenario coordinate"))
                .collect();
            (Cell::new(f[0], f[1]), Cell::new(f[2], f[3]))
        })
        .collect()
}

/// 8-connected shortest path length without corner cutting (Dijkstra).
fn octile_optimum(grid: &Grid, a: Cell, b: Cell) -> f64 {
    #[derive(PartialEq)]
    struct Q(f64, usize);
    impl Eq for Q {}
    impl Ord for Q {
        fn cmp(&self, o: &Self) -> std::cmp::Ordering {
            o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
        }
    }
    impl PartialOrd for Q {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(o))
        }
    }
    let mut dist = vec![f64::INFINITY; grid.width() * grid.height()];
    let mut heap = BinaryHeap::from([Q(0.0, grid.index(a))]);
    dist[grid.index(a)] = 0.0;
    while let Some(Q(d, i)) = heap.pop() {
        if d > dist[i] {
            continue;
        }
        let c = grid.cell_of(i);
        if c == b {
            return d;
        }
        for (n, step) in grid.neighbours(c) {
            let j = grid.index(n);
            if d + step < dist[j] {
                dist[j] = d + step;
                heap.push(Q(d + step, j));
            }
        }
    }
    f64::INFINITY
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn quality(label: &str, grid: &Grid, queries: &[(Cell, Cell)]) {
    let pso = Pso::default();
    let (mut vs_opt, mut vs_line, mut vs_any) = (Vec::new(), Vec::new(), Vec::new());
    for (i, &(s, g)) in queries.iter().enumerate() {
        let plan = pso.plan(grid, s, g, i as u64).expect("valid query");
        assert!(plan.found, "{label}: {s} -> {g} not found");
        let opt = octile_optimum(grid, s, g);
        if opt > 0.0 {
            vs_opt.push(plan.length / opt);
            vs_line.push(plan.length / s.distance(g));
            let any = AnyAngle.plan(grid, s, g, 0).expect("valid query").length;
            vs_any.push(plan.length / any);
        }
    }
    eprintln!(
        "{label}: {} queries, median length / octile optimum {:.4}, / any-angle optimum {:.4}, / straight line {:.4}",
        vs_opt.len(),
        median(vs_opt),
        median(vs_any),
        median(vs_line)
    );
}

fn bench(c: &mut Criterion) {
    let dense = Grid::from_rows(&DENSE).expect("dense map parses");
    let dense_query = [(Cell::new(0, 19), Cell::new(29, 0))];
    let random = load_map("random-32-32-20.map");
    let random_queries = load_scen("random-32-32-20-random-1.scen", 40);
    quality(
        "pso dense-20x30 (seeds 0..20)",
        &dense,
        &[dense_query[0]; 20],
    );
    quality(
        "pso random-32-32-20 (first 40 scen lines)",
        &random,
        &random_queries,
    );

    let pso = Pso::default();
    let mut group = c.benchmark_group("pso");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    group.bench_function("dense-20x30 corner to corner", |b| {
        let (s, g) = dense_query[0];
        b.iter(|| pso.plan(black_box(&dense), s, g, 7).expect("plan"))
    });
    group.bench_function("random-32-32-20 first 40 scen lines", |b| {
        b.iter(|| {
            for (i, &(s, g)) in random_queries.iter().enumerate() {
                black_box(pso.plan(&random, s, g, i as u64).expect("plan"));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
