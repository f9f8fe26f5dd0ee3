//! Property tests of the grid geometry against brute force: line of sight
//! (exact and floating point), the lattice distance field and its queries,
//! the disc collision rule, inflation and the path metrics.
//!
//! Brute force here means: every blocked square of the map, one by one, with
//! the exact closed-square test [`segment_meets_cell`] or a direct distance.

use iaco_qdwa::grid::{
    Cell, DistanceField, Grid, InflationLayer, MOVES8, Point, inflate, line_of_sight,
    line_of_sight_points, min_clearance, path_length, polyline_heading_change, polyline_length,
    segment_meets_cell, total_heading_change,
};
use proptest::prelude::*;
use proptest::sample::Index;

const CASES: u32 = 256;

/// A random grid up to 12 x 12 with a random obstacle density.
fn grid_strategy() -> impl Strategy<Value = Grid> {
    sized_grid_strategy(1, 0.7)
}

/// A random grid from `min` x `min` up to 12 x 12 with density below `max_density`.
fn sized_grid_strategy(min: usize, max_density: f64) -> impl Strategy<Value = Grid> {
    (min..=12usize, min..=12usize, 0.0f64..max_density)
        .prop_flat_map(|(w, h, density)| {
            (
                Just(w),
                Just(h),
                proptest::collection::vec(proptest::bool::weighted(density), w * h),
            )
        })
        .prop_map(|(w, h, cells)| {
            let mut g = Grid::new(w, h).expect("valid size");
            for (i, &b) in cells.iter().enumerate() {
                let c = g.cell_of(i);
                g.set_blocked(c, b);
            }
            g
        })
}

/// A random grid with a random resolution and origin.
fn placed_grid_strategy() -> impl Strategy<Value = Grid> {
    placed(grid_strategy())
}

/// A random grid placed at a random resolution and origin.
fn placed(grids: impl Strategy<Value = Grid>) -> impl Strategy<Value = Grid> {
    (
        grids,
        prop::sample::select(vec![1.0, 0.5, 0.25, 0.37, 2.0]),
        -5.0f64..5.0,
        -5.0f64..5.0,
    )
        .prop_map(|(g, res, ox, oy)| {
            g.with_resolution(res)
                .and_then(|g| g.with_origin(Point::new(ox, oy)))
                .expect("valid placement")
        })
}

fn blocked_cells(g: &Grid) -> impl Iterator<Item = Cell> + '_ {
    (0..g.width() * g.height())
        .map(|i| g.cell_of(i))
        .filter(|&c| g.is_blocked(c))
}

fn pick_cell(g: &Grid, ix: &Index, iy: &Index) -> Cell {
    Cell::new(ix.index(g.width()) as i32, iy.index(g.height()) as i32)
}

/// Distance in grid units from a point to a closed unit square.
fn point_square(px: f64, py: f64, c: Cell) -> f64 {
    let (x0, y0) = (f64::from(c.x), f64::from(c.y));
    let dx = (x0 - px).max(px - x0 - 1.0).max(0.0);
    let dy = (y0 - py).max(py - y0 - 1.0).max(0.0);
    dx.hypot(dy)
}

/// Brute-force distance in grid units from a point to the blocked set: every
/// blocked square and the map edge; 0 on or outside the edge.
fn brute_distance(g: &Grid, px: f64, py: f64) -> f64 {
    let (w, h) = (g.width() as f64, g.height() as f64);
    if !(px > 0.0 && py > 0.0 && px < w && py < h) {
        return 0.0;
    }
    let mut best = px.min(w - px).min(py).min(h - py);
    for c in blocked_cells(g) {
        best = best.min(point_square(px, py, c));
    }
    best
}

fn point_segment(px: f64, py: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
    let (ux, uy) = (b.0 - a.0, b.1 - a.1);
    let len2 = ux * ux + uy * uy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((px - a.0) * ux + (py - a.1) * uy) / len2).clamp(0.0, 1.0)
    };
    (px - a.0 - t * ux).hypot(py - a.1 - t * uy)
}

/// Distance from a segment to a closed square (0 when they meet, decided
/// exactly from the scaled integer coordinates).
fn segment_square(a: (i64, i64), b: (i64, i64), scale: i64, c: Cell) -> f64 {
    if segment_meets_cell(a, b, scale, c) {
        return 0.0;
    }
    let s = scale as f64;
    let (fa, fb) = (
        (a.0 as f64 / s, a.1 as f64 / s),
        (b.0 as f64 / s, b.1 as f64 / s),
    );
    let (x0, y0) = (f64::from(c.x), f64::from(c.y));
    let mut d = point_square(fa.0, fa.1, c).min(point_square(fb.0, fb.1, c));
    for (px, py) in [
        (x0, y0),
        (x0 + 1.0, y0),
        (x0, y0 + 1.0),
        (x0 + 1.0, y0 + 1.0),
    ] {
        d = d.min(point_segment(px, py, fa, fb));
    }
    d
}

fn doubled_centre(c: Cell) -> (i64, i64) {
    (2 * i64::from(c.x) + 1, 2 * i64::from(c.y) + 1)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(CASES))]

    /// Exact line of sight between centres equals "no blocked square meets the segment".
    #[test]
    fn line_of_sight_matches_brute_force(
        g in grid_strategy(),
        ax in any::<Index>(), ay in any::<Index>(), bx in any::<Index>(), by in any::<Index>(),
    ) {
        let (a, b) = (pick_cell(&g, &ax, &ay), pick_cell(&g, &bx, &by));
        let brute = !blocked_cells(&g)
            .any(|c| segment_meets_cell(doubled_centre(a), doubled_centre(b), 2, c));
        prop_assert_eq!(line_of_sight(&g, a, b), brute, "{} -> {}\n{:?}", a, b, g.to_rows());
        prop_assert_eq!(line_of_sight(&g, b, a), brute);
        // The float version agrees exactly on centres (every touching case is
        // decided within its 1e-9 margin, and free segments keep a margin of at
        // least 1 / (2 * 17) cells on maps this small).
        prop_assert_eq!(line_of_sight_points(&g, a.centre(), b.centre()), brute);
    }

    /// Floating-point line of sight between rational points errs only on the
    /// safe side, and only within 1e-9 of touching.
    #[test]
    fn line_of_sight_points_is_safe(
        g in grid_strategy(),
        ax in -8i64..=104, ay in -8i64..=104, bx in -8i64..=104, by in -8i64..=104,
    ) {
        const SCALE: i64 = 8;
        let (w, h) = (g.width() as i64 * SCALE, g.height() as i64 * SCALE);
        let inside = |x: i64, y: i64| x > 0 && y > 0 && x < w && y < h;
        let (a, b) = ((ax, ay), (bx, by));
        let off_map = !inside(ax, ay) || !inside(bx, by);
        let meets = off_map || blocked_cells(&g).any(|c| segment_meets_cell(a, b, SCALE, c));
        let s = SCALE as f64;
        let (fa, fb) = ((ax as f64 / s, ay as f64 / s), (bx as f64 / s, by as f64 / s));
        let float = line_of_sight_points(&g, fa, fb);
        if meets {
            prop_assert!(!float, "{:?} -> {:?} meets a blocked square\n{:?}", fa, fb, g.to_rows());
        } else {
            let (wf, hf) = (g.width() as f64, g.height() as f64);
            let edge = [fa, fb]
                .iter()
                .map(|p| p.0.min(wf - p.0).min(p.1).min(hf - p.1))
                .fold(f64::INFINITY, f64::min);
            let margin = blocked_cells(&g)
                .map(|c| segment_square(a, b, SCALE, c))
                .fold(edge, f64::min);
            if margin > 1e-7 {
                prop_assert!(float, "{:?} -> {:?} is {} from obstacles\n{:?}", fa, fb, margin, g.to_rows());
            }
        }
    }

    /// The lattice transform is exact at every lattice point (integer squared
    /// distances), and `clearance_cell` is its value at the centres.
    #[test]
    fn lattice_distances_match_brute_force(g in placed_grid_strategy()) {
        let f = DistanceField::new(&g);
        let (lw, lh) = (2 * g.width() + 1, 2 * g.height() + 1);
        for j in 0..lh {
            for i in 0..lw {
                let (i2, j2) = (i as i64, j as i64);
                let (w2, h2) = (2 * g.width() as i64, 2 * g.height() as i64);
                let mut best = i2.min(w2 - i2).min(j2).min(h2 - j2).pow(2);
                for c in blocked_cells(&g) {
                    let (x0, y0) = (2 * i64::from(c.x), 2 * i64::from(c.y));
                    let dx = (x0 - i2).max(i2 - x0 - 2).max(0);
                    let dy = (y0 - j2).max(j2 - y0 - 2).max(0);
                    best = best.min(dx * dx + dy * dy);
                }
                prop_assert_eq!(f.lattice_squared(i, j).map(i64::from), Some(best), "({}, {})", i, j);
            }
        }
        prop_assert_eq!(f.lattice_squared(lw, 0), None);
        for idx in 0..g.width() * g.height() {
            let c = g.cell_of(idx);
            let (cx, cy) = c.centre();
            let want = brute_distance(&g, cx, cy) * g.resolution();
            prop_assert!((f.clearance_cell(c) - want).abs() <= 1e-12 * (1.0 + want));
        }
    }

    /// `clearance_exact` equals the brute-force distance at arbitrary points
    /// (on and off the map, and at lattice points); the bilinear `clearance`
    /// stays within sqrt(2)/4 cells of it.
    #[test]
    fn clearance_queries_match_brute_force(
        g in placed_grid_strategy(),
        pts in proptest::collection::vec((-0.5f64..1.05, -0.5f64..1.05), 16),
        lattice in proptest::collection::vec((any::<Index>(), any::<Index>()), 8),
    ) {
        let f = DistanceField::new(&g);
        let res = g.resolution();
        let bound = std::f64::consts::SQRT_2 / 4.0 * res;
        let mut grid_points: Vec<(f64, f64)> = pts
            .iter()
            .map(|&(u, v)| (u * g.width() as f64, v * g.height() as f64))
            .collect();
        let lattice_points: Vec<(f64, f64)> = lattice
            .iter()
            .map(|(i, j)| {
                (0.5 * i.index(2 * g.width() + 1) as f64, 0.5 * j.index(2 * g.height() + 1) as f64)
            })
            .collect();
        for &(gx, gy) in &lattice_points {
            // The interpolation is exact at lattice points (up to the rounding of
            // the world conversion).
            let p = g.grid_to_world(gx, gy);
            let want = brute_distance(&g, gx, gy) * res;
            prop_assert!((f.clearance(p) - want).abs() <= 1e-9, "{:?}: {} vs {}", p, f.clearance(p), want);
        }
        grid_points.extend(lattice_points);
        for (gx, gy) in grid_points {
            let want = brute_distance(&g, gx, gy);
            prop_assert!(
                (f.clearance_exact_grid(gx, gy) - want).abs() <= 1e-9,
                "grid ({}, {}): {} vs {}", gx, gy, f.clearance_exact_grid(gx, gy), want
            );
            // Through the world frame (the conversion itself rounds).
            let p = g.grid_to_world(gx, gy);
            let (rx, ry) = g.world_to_grid(p);
            let want = brute_distance(&g, rx, ry) * res;
            let exact = f.clearance_exact(p);
            prop_assert!((exact - want).abs() <= 1e-9, "{:?}: {} vs {}", p, exact, want);
            let fast = f.clearance(p);
            prop_assert!((fast - exact).abs() <= bound + 1e-9, "{:?}: {} vs {}", p, fast, exact);
        }
    }

    /// `disc_is_free` is "distance >= radius and the centre not in the blocked
    /// set", asserted away from ties.
    #[test]
    fn disc_rule_matches_brute_force(
        g in placed_grid_strategy(),
        u in -0.1f64..1.1, v in -0.1f64..1.1, r in prop_oneof![Just(0.0), 0.0f64..3.0],
    ) {
        let f = DistanceField::new(&g);
        let (gx, gy) = (u * g.width() as f64, v * g.height() as f64);
        let p = g.grid_to_world(gx, gy);
        let (rx, ry) = g.world_to_grid(p);
        let d = brute_distance(&g, rx, ry);
        let free = f.disc_is_free(&g, p, r * g.resolution());
        if d == 0.0 || d < r - 1e-9 {
            prop_assert!(!free, "d = {}, r = {}", d, r);
        } else if d > r + 1e-9 {
            prop_assert!(free, "d = {}, r = {}", d, r);
        }
        // The exact scan without the lattice shortcut says the same.
        let mut other = Grid::new(g.width(), g.height()).unwrap();
        for c in blocked_cells(&g) {
            other.set_blocked(c, true);
        }
        let other = other.with_resolution(g.resolution()).unwrap().with_origin(g.origin()).unwrap();
        let elsewhere = Grid::new(1, 1).unwrap().with_origin(Point::new(1e6, 0.0)).unwrap();
        let unplaced = DistanceField::new(&elsewhere);
        prop_assert_eq!(unplaced.disc_is_free(&other, p, r * g.resolution()), free);
    }

    /// Inflation blocks exactly the cells whose centre is closer than the radius.
    #[test]
    fn inflation_matches_brute_force(g in placed_grid_strategy(), r in 0.0f64..3.0) {
        let out = inflate(&g, r * g.resolution()).unwrap();
        for idx in 0..g.width() * g.height() {
            let c = g.cell_of(idx);
            let (cx, cy) = c.centre();
            let d = brute_distance(&g, cx, cy);
            if (d - r).abs() > 1e-9 {
                prop_assert_eq!(out.is_blocked(c), g.is_blocked(c) || d < r, "{} at {}", c, d);
            }
        }
    }

    /// The cost layer is the documented profile of the brute-force clearance.
    #[test]
    fn cost_layer_matches_brute_force(
        g in placed_grid_strategy(),
        inscribed in 0.0f64..2.0, extra in 0.0f64..2.0, k in 0.0f64..10.0,
    ) {
        let res = g.resolution();
        let layer = InflationLayer {
            inscribed_radius: inscribed * res,
            inflation_radius: (inscribed + extra) * res,
            cost_scaling_factor: k / res,
        };
        let costs = layer.costs(&DistanceField::new(&g)).unwrap();
        for idx in 0..g.width() * g.height() {
            let c = g.cell_of(idx);
            let (cx, cy) = c.centre();
            let d = brute_distance(&g, cx, cy);
            let got = costs.get(c).unwrap();
            if g.is_blocked(c) {
                prop_assert_eq!(got, 254);
            } else if d < inscribed - 1e-9 {
                prop_assert_eq!(got, 253);
            } else if d > inscribed + 1e-9 && d < inscribed + extra - 1e-9 {
                let want = 252.0 * (-k * (d - inscribed)).exp();
                prop_assert!((f64::from(got) - want).abs() <= 1.0, "{} at {}: {} vs {}", c, d, got, want);
            } else if d > inscribed + extra + 1e-9 {
                prop_assert_eq!(got, 0);
            }
        }
    }

    /// `min_clearance` equals the brute-force minimum over all blocked squares
    /// and the edge; it bounds the exact clearance of points sampled along the
    /// path from below, tightly; and a one-segment path has clearance > 0 exactly
    /// when it has line of sight.
    #[test]
    fn min_clearance_matches_brute_force(
        g in prop_oneof![placed_grid_strategy(), placed(sized_grid_strategy(5, 0.15))],
        picks in proptest::collection::vec((any::<Index>(), any::<Index>()), 1..5),
        runs in proptest::collection::vec((0usize..8, 1i32..10), 1..4),
        straight in any::<bool>(),
    ) {
        let f = DistanceField::new(&g);
        let path: Vec<Cell> = if straight {
            // Straight runs in the eight directions: axis-parallel and diagonal
            // segments passing right beside obstacles are the delicate cases.
            let mut c = pick_cell(&g, &picks[0].0, &picks[0].1);
            let mut path = vec![c];
            for &(dir, len) in &runs {
                let (dx, dy) = MOVES8[dir];
                let mut n = 0;
                while n < len && g.contains(Cell::new(c.x + dx, c.y + dy)) {
                    c = Cell::new(c.x + dx, c.y + dy);
                    n += 1;
                }
                path.push(c);
            }
            path
        } else {
            picks.iter().map(|(x, y)| pick_cell(&g, x, y)).collect()
        };
        let got = min_clearance(&path, &f, &g);
        let res = g.resolution();
        let mut want = f64::INFINITY;
        for &c in &path {
            let (cx, cy) = c.centre();
            want = want.min(brute_distance(&g, cx, cy));
        }
        for pair in path.windows(2) {
            for c in blocked_cells(&g) {
                want = want.min(segment_square(doubled_centre(pair[0]), doubled_centre(pair[1]), 2, c));
            }
        }
        prop_assert!((got - want * res).abs() <= 1e-9, "{:?}: {} vs {}", path, got, want * res);
        // Sampling: no sample is nearer than the minimum; the nearest sample is
        // within half a sample step of it.
        const STEPS: usize = 64;
        let mut sampled = f64::INFINITY;
        let mut step = 0.0f64;
        for pair in path.windows(2) {
            let (a, b) = (pair[0].centre(), pair[1].centre());
            step = step.max(pair[0].distance(pair[1]) / STEPS as f64);
            for k in 0..=STEPS {
                let t = k as f64 / STEPS as f64;
                let d = brute_distance(&g, a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                prop_assert!(d * res >= got - 1e-9);
                sampled = sampled.min(d);
            }
        }
        if path.len() > 1 {
            prop_assert!(sampled * res <= got + 0.5 * step * res + 1e-9);
        }
        if path.len() == 2 {
            prop_assert_eq!(line_of_sight(&g, path[0], path[1]), got > 0.0);
        }
    }

    /// Grid and world-frame metrics agree: lengths scale with the resolution and
    /// absolute turning angles survive the y flip.
    #[test]
    fn grid_and_world_metrics_agree(
        g in placed_grid_strategy(),
        picks in proptest::collection::vec((any::<Index>(), any::<Index>()), 0..8),
    ) {
        let path: Vec<Cell> = picks.iter().map(|(x, y)| pick_cell(&g, x, y)).collect();
        let world: Vec<Point> = path.iter().map(|&c| g.cell_to_world(c)).collect();
        let res = g.resolution();
        prop_assert!((polyline_length(&world) - path_length(&path) * res).abs() <= 1e-9);
        let turn = total_heading_change(&path);
        prop_assert!((polyline_heading_change(&world) - turn).abs() <= 1e-9);
        prop_assert!(turn >= 0.0 && turn <= std::f64::consts::PI * path.len().saturating_sub(2) as f64 + 1e-12);
    }
}
