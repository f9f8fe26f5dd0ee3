//! Speed of the grid geometry on the MovingAI maps in `tests/data`: building
//! the distance field, the clearance queries, the disc collision check and
//! line of sight.

use criterion::{Criterion, criterion_group, criterion_main};
use iaco_qdwa::grid::{Cell, DistanceField, Grid, Point, line_of_sight, line_of_sight_points};
use iaco_qdwa::rng::rng_from_seed;
use rand::RngExt;
use std::hint::black_box;

/// Reads a MovingAI `.map` file: four header lines, then the rows.
fn load_map(name: &str) -> Grid {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("benchmark map present");
    let rows: Vec<&str> = text.lines().skip(4).filter(|l| !l.is_empty()).collect();
    Grid::from_rows(&rows).expect("valid benchmark map")
}

/// Random world points strictly inside the map.
fn random_points(g: &Grid, n: usize, seed: u64) -> Vec<Point> {
    let mut rng = rng_from_seed(seed);
    let (w, h) = (g.width() as f64, g.height() as f64);
    (0..n)
        .map(|_| g.grid_to_world(rng.random::<f64>() * w, rng.random::<f64>() * h))
        .collect()
}

fn free_cells(g: &Grid) -> Vec<Cell> {
    (0..g.width() * g.height())
        .map(|i| g.cell_of(i))
        .filter(|&c| g.is_free(c))
        .collect()
}

fn bench(c: &mut Criterion) {
    for name in ["maze-128-128-10.map", "random-32-32-20.map"] {
        let g = load_map(name);
        let field = DistanceField::new(&g);
        let pts = random_points(&g, 1024, 7);
        c.bench_function(&format!("{name}/distance_field_new"), |b| {
            b.iter(|| DistanceField::new(black_box(&g)))
        });
        c.bench_function(&format!("{name}/clearance_x1024"), |b| {
            b.iter(|| {
                pts.iter()
                    .map(|&p| field.clearance(black_box(p)))
                    .sum::<f64>()
            })
        });
        c.bench_function(&format!("{name}/clearance_exact_x1024"), |b| {
            b.iter(|| {
                pts.iter()
                    .map(|&p| field.clearance_exact(black_box(p)))
                    .sum::<f64>()
            })
        });
        c.bench_function(&format!("{name}/disc_is_free_r0.5_x1024"), |b| {
            b.iter(|| {
                pts.iter()
                    .filter(|&&p| field.disc_is_free(&g, black_box(p), 0.5))
                    .count()
            })
        });
        let free = free_cells(&g);
        let mut rng = rng_from_seed(11);
        let pairs: Vec<(Cell, Cell)> = (0..1024)
            .map(|_| {
                (
                    free[rng.random_range(0..free.len())],
                    free[rng.random_range(0..free.len())],
                )
            })
            .collect();
        c.bench_function(&format!("{name}/line_of_sight_x1024"), |b| {
            b.iter(|| {
                pairs
                    .iter()
                    .filter(|&&(a, z)| line_of_sight(&g, black_box(a), z))
                    .count()
            })
        });
        c.bench_function(&format!("{name}/line_of_sight_points_x1024"), |b| {
            b.iter(|| {
                pairs
                    .iter()
                    .filter(|&&(a, z)| line_of_sight_points(&g, black_box(a.centre()), z.centre()))
                    .count()
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
