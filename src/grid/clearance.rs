//! Exact distances from points and segments to blocked closed squares and to
//! the outside of the map: the one implementation behind the simulator's
//! collision test ([`crate::model::collision`]), the path metrics
//! ([`crate::grid::metrics::min_clearance`]) and the distance field's exact
//! values.

use super::{Cell, Grid, Point};

/// Distance (grid units) from point `p` to the axis-aligned square `[x0, x0+1] x [y0, y0+1]`.
#[inline]
pub fn point_square(px: f64, py: f64, x0: f64, y0: f64) -> f64 {
    let dx = (x0 - px).max(px - (x0 + 1.0)).max(0.0);
    let dy = (y0 - py).max(py - (y0 + 1.0)).max(0.0);
    dx.hypot(dy)
}

/// Whether a disc of `radius` (world metres) centred on one of `points`
/// overlaps one of `cells` of `grid`, closed squares (touching is not
/// overlapping, as for a collision).
pub fn discs_meet_cells(grid: &Grid, cells: &[Cell], points: &[Point], radius: f64) -> bool {
    if cells.is_empty() {
        return false;
    }
    let r = radius / grid.resolution();
    points.iter().any(|&p| {
        let (gx, gy) = grid.world_to_grid(p);
        cells
            .iter()
            .any(|c| point_square(gx, gy, f64::from(c.x), f64::from(c.y)) < r)
    })
}

/// Distance from point `q` to the segment `a b`.
#[inline]
pub fn point_segment(q: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let u = if l2 > 0.0 {
        (((q.0 - a.0) * dx + (q.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q.0 - a.0 - u * dx).hypot(q.1 - a.1 - u * dy)
}

/// True when segment `a b` meets the closed unit square at `(x0, y0)`.
fn segment_meets_square(a: (f64, f64), b: (f64, f64), x0: f64, y0: f64) -> bool {
    let (x1, y1) = (x0 + 1.0, y0 + 1.0);
    if a.0.max(b.0) < x0 || a.0.min(b.0) > x1 || a.1.max(b.1) < y0 || a.1.min(b.1) > y1 {
        return false;
    }
    let (ux, uy) = (b.0 - a.0, b.1 - a.1);
    let side = |px: f64, py: f64| ux * (py - a.1) - uy * (px - a.0);
    let s = [side(x0, y0), side(x1, y0), side(x0, y1), side(x1, y1)];
    !(s.iter().all(|&v| v > 0.0) || s.iter().all(|&v| v < 0.0))
}

/// Distance (grid units) from segment `a b` to the unit square at `(x0, y0)`:
/// 0 when they meet, else the smallest of the endpoint-to-square and
/// corner-to-segment distances (exact for two disjoint convex sets in 2D).
pub fn segment_square(a: (f64, f64), b: (f64, f64), x0: f64, y0: f64) -> f64 {
    if segment_meets_square(a, b, x0, y0) {
        return 0.0;
    }
    let mut d = point_square(a.0, a.1, x0, y0).min(point_square(b.0, b.1, x0, y0));
    for (cx, cy) in [
        (x0, y0),
        (x0 + 1.0, y0),
        (x0, y0 + 1.0),
        (x0 + 1.0, y0 + 1.0),
    ] {
        d = d.min(point_segment((cx, cy), a, b));
    }
    d
}

/// Clearance of the world segment `a b` from the blocked squares of `grid`
/// ([`segment_clearance`]) and from `discs` (centre, radius; metres): the
/// smaller of the two, capped at `limit`. With no discs it is
/// [`segment_clearance`].
pub fn segment_clearance_discs(
    grid: &Grid,
    discs: &[(Point, f64)],
    a: Point,
    b: Point,
    limit: f64,
) -> f64 {
    let d = segment_clearance(grid, a, b, limit);
    discs
        .iter()
        .map(|&(c, r)| (world_point_segment(c, a, b) - r).max(0.0))
        .fold(d, f64::min)
}

/// Distance in metres from the world point `p` to the segment `a b`.
pub fn world_point_segment(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let l2 = dx * dx + dy * dy;
    let u = if l2 > 0.0 {
        (((p.x - a.x) * dx + (p.y - a.y) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(Point::new(a.x + u * dx, a.y + u * dy))
}

/// Smallest distance in **metres** from the world segment `a b` to a blocked
/// closed square of `grid` or to the outside of the map, looking no further
/// than `limit` metres (the result is `min(distance, limit)`). A point is
/// the degenerate segment `a = b`.
pub fn segment_clearance(grid: &Grid, a: Point, b: Point, limit: f64) -> f64 {
    let res = grid.resolution();
    let ga = grid.world_to_grid(a);
    let gb = grid.world_to_grid(b);
    if !(ga.0.is_finite() && ga.1.is_finite() && gb.0.is_finite() && gb.1.is_finite()) {
        return 0.0;
    }
    let (w, h) = (grid.width() as f64, grid.height() as f64);
    // The outside: the inside distance to the boundary is linear along the
    // segment per side, so its minimum is at an endpoint.
    let edge = |g: (f64, f64)| g.0.min(w - g.0).min(g.1).min(h - g.1);
    let mut best = (edge(ga).min(edge(gb)).max(0.0) * res).min(limit.max(0.0));
    if best <= 0.0 {
        return 0.0;
    }
    let reach = best / res;
    let x_lo = (ga.0.min(gb.0) - reach).floor().max(0.0) as i64;
    let x_hi = (ga.0.max(gb.0) + reach).floor().min(w - 1.0) as i64;
    let y_lo = (ga.1.min(gb.1) - reach).floor().max(0.0) as i64;
    let y_hi = (ga.1.max(gb.1) + reach).floor().min(h - 1.0) as i64;
    for y in y_lo..=y_hi {
        for x in x_lo..=x_hi {
            if !grid.is_blocked(Cell::new(x as i32, y as i32)) {
                continue;
            }
            let (x0, y0) = (x as f64, y as f64);
            // Quick reject on the bounding boxes.
            let bx = (x0 - ga.0.max(gb.0))
                .max(ga.0.min(gb.0) - (x0 + 1.0))
                .max(0.0);
            let by = (y0 - ga.1.max(gb.1))
                .max(ga.1.min(gb.1) - (y0 + 1.0))
                .max(0.0);
            if bx.hypot(by) * res >= best {
                continue;
            }
            let d = segment_square(ga, gb, x0, y0) * res;
            if d < best {
                best = d;
                if best <= 0.0 {
                    return 0.0;
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_is_measured_to_the_nearest_point_of_the_segment() {
        let (a, b) = (Point::new(0.0, 0.0), Point::new(2.0, 0.0));
        // Beside the middle, beyond each end, and on it.
        assert!((world_point_segment(Point::new(1.0, 1.0), a, b) - 1.0).abs() < 1e-12);
        assert!((world_point_segment(Point::new(3.0, 0.0), a, b) - 1.0).abs() < 1e-12);
        assert!((world_point_segment(Point::new(-3.0, 4.0), a, b) - 5.0).abs() < 1e-12);
        assert_eq!(world_point_segment(Point::new(0.5, 0.0), a, b), 0.0);
        // Beside the middle of a longer one (its squared length 16, not 8).
        let e = Point::new(4.0, 0.0);
        assert!((world_point_segment(Point::new(2.0, 1.0), a, e) - 1.0).abs() < 1e-12);
        // A slanted segment and a degenerate one.
        let (c, d) = (Point::new(0.0, 0.0), Point::new(3.0, 4.0));
        assert!((world_point_segment(Point::new(4.0, -3.0), c, d) - 5.0).abs() < 1e-12);
        // One metre off its middle (1.5, 2), across it; and the same moved
        // by (1, 1).
        assert!((world_point_segment(Point::new(2.3, 1.4), c, d) - 1.0).abs() < 1e-12);
        let (f, g) = (Point::new(1.0, 1.0), Point::new(4.0, 5.0));
        assert!((world_point_segment(Point::new(3.3, 2.4), f, g) - 1.0).abs() < 1e-12);
        assert!((world_point_segment(Point::new(1.0, 1.0), c, c) - 2f64.sqrt()).abs() < 1e-12);
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn a_point_is_measured_to_the_nearest_point_of_a_closed_square() {
        assert_eq!(point_square(0.5, 0.5, 0.0, 0.0), 0.0);
        assert_eq!(point_square(1.0, 0.3, 0.0, 0.0), 0.0);
        assert!(close(point_square(2.5, 0.5, 0.0, 0.0), 1.5));
        assert!(close(point_square(0.5, -2.0, 0.0, 0.0), 2.0));
        assert!(close(point_square(-3.0, 6.0, 0.0, 1.0), 5.0));
        assert!(close(point_square(7.0, 9.0, 3.0, 4.0), 5.0));
    }

    #[test]
    fn grid_point_to_segment_distances() {
        let (a, b) = ((1.0, 1.0), (5.0, 1.0));
        assert!(close(point_segment((3.0, 3.0), a, b), 2.0));
        assert!(close(point_segment((8.0, 5.0), a, b), 5.0));
        assert!(close(point_segment((-2.0, -3.0), a, b), 5.0));
        assert!(close(point_segment((4.0, 1.0), a, b), 0.0));
        // Slanted, off its middle (2.5, 3) by 1 across it; degenerate.
        let (c, d) = ((1.0, 1.0), (4.0, 5.0));
        assert!(close(point_segment((3.3, 2.4), c, d), 1.0));
        assert!(close(point_segment((4.0, 5.0), c, c), 5.0));
    }

    #[test]
    fn segments_meet_closed_squares_and_are_measured_to_them() {
        // Across the square, along its top edge (closed: touching meets),
        // through one corner only, and a diagonal 0.1 / sqrt 2 short of a
        // corner with overlapping bounding boxes.
        assert_eq!(segment_square((-1.0, 0.5), (2.0, 0.5), 0.0, 0.0), 0.0);
        assert_eq!(segment_square((-1.0, 1.0), (3.0, 1.0), 0.0, 0.0), 0.0);
        assert_eq!(segment_square((-0.5, 2.5), (2.5, -0.5), 0.0, 0.0), 0.0);
        assert_eq!(segment_square((2.5, -0.5), (-0.5, 2.5), 0.0, 0.0), 0.0);
        let near = segment_square((-0.5, 2.6), (2.6, -0.5), 0.0, 0.0);
        assert!(close(near, 0.1 / 2f64.sqrt()), "{near}");
        // A shallow segment from (0.5, 2) passes 1/6 below the square
        // (2, 3)'s corner (3, 3), within its bounding box, and crosses the
        // square (2, 2).
        assert!(!segment_meets_square((0.5, 2.0), (3.5, 3.0), 2.0, 3.0));
        assert!(segment_meets_square((0.5, 2.0), (3.5, 3.0), 2.0, 2.0));
        let near = segment_square((2.6, -0.5), (-0.5, 2.6), 0.0, 0.0);
        assert!(close(near, 0.1 / 2f64.sqrt()), "{near}");
        // Beside each side, parallel; and ends short of the square.
        assert!(close(
            segment_square((-1.0, 3.0), (4.0, 3.0), 1.0, 1.0),
            1.0
        ));
        assert!(close(
            segment_square((-1.0, -1.5), (4.0, -1.5), 1.0, 1.0),
            2.5
        ));
        assert!(close(
            segment_square((4.0, -1.0), (4.0, 5.0), 1.0, 1.0),
            2.0
        ));
        assert!(close(
            segment_square((-0.5, 5.0), (-0.5, -1.0), 1.0, 1.0),
            1.5
        ));
        assert!(close(
            segment_square((-3.0, 1.5), (0.0, 1.5), 1.0, 1.0),
            1.0
        ));
        assert!(close(segment_square((5.0, 1.5), (2.5, 1.5), 1.0, 1.0), 0.5));
        assert!(close(
            segment_square((1.5, 4.0), (1.5, 2.25), 1.0, 1.0),
            0.25
        ));
        assert!(close(
            segment_square((1.5, -4.0), (1.5, 0.0), 1.0, 1.0),
            1.0
        ));
    }

    /// `segment_clearance` against a dense sampling of the segment on random
    /// maps (the distance is 1-Lipschitz along the segment, so 400 samples
    /// bound the sampling error by half their spacing).
    #[test]
    fn segment_clearance_agrees_with_a_sampled_reference_on_random_maps() {
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (res, limit) = (0.5, 0.4);
        let (mut hits, mut capped, mut between) = (0, 0, 0);
        for _ in 0..120 {
            let mut g = Grid::new(7, 6).unwrap().with_resolution(res).unwrap();
            for y in 0..6 {
                for x in 0..7 {
                    g.set_blocked(Cell::new(x, y), next() < 0.1);
                }
            }
            let a = Point::new(next() * 3.5, next() * 3.0);
            let b = Point::new(a.x + next() - 0.5, a.y + next() - 0.5);
            let (ga, gb) = (g.world_to_grid(a), g.world_to_grid(b));
            let samples = 400;
            let mut reference = f64::INFINITY;
            for k in 0..=samples {
                let t = f64::from(k) / f64::from(samples);
                let q = (ga.0 + t * (gb.0 - ga.0), ga.1 + t * (gb.1 - ga.1));
                reference = reference.min(q.0).min(7.0 - q.0).min(q.1).min(6.0 - q.1);
                for c in (0..42).map(|i| g.cell_of(i)).filter(|&c| g.is_blocked(c)) {
                    reference =
                        reference.min(point_square(q.0, q.1, f64::from(c.x), f64::from(c.y)));
                }
            }
            let reference = (reference.max(0.0) * res).min(limit);
            let spacing = (gb.0 - ga.0).hypot(gb.1 - ga.1) * res / f64::from(samples);
            let got = segment_clearance(&g, a, b, limit);
            assert!(
                got <= reference + 1e-12 && got >= reference - spacing,
                "{a:?} -> {b:?}: {got} against {reference}"
            );
            assert!(close(got, segment_clearance(&g, b, a, limit)));
            match got {
                0.0 => hits += 1,
                d if d == limit => capped += 1,
                _ => between += 1,
            }
        }
        assert!(
            hits > 10 && capped > 5 && between > 20,
            "{hits} {capped} {between}"
        );
    }

    #[test]
    fn clearance_counts_the_outside_of_the_map_and_the_discs() {
        let g = Grid::from_rows(&["....", "....", "...#"]).unwrap();
        // A point 0.5 from the left edge, level with the blocked cell's row
        // and 2 from its left side; the limit caps.
        let p = Point::new(0.5, 0.5);
        assert!(close(segment_clearance(&g, p, p, 9.0), 0.5));
        assert!(close(segment_clearance(&g, p, p, 0.25), 0.25));
        assert_eq!(segment_clearance(&g, p, p, -1.0), 0.0);
        let q = Point::new(1.5, 1.5);
        assert!(close(segment_clearance(&g, q, q, 9.0), 1.5));
        let r = Point::new(2.0, 0.5);
        assert!(close(segment_clearance(&g, q, r, 9.0), 0.5));
        assert_eq!(segment_clearance(&g, Point::new(-1.0, 1.0), q, 9.0), 0.0);
        assert_eq!(
            segment_clearance(&g, Point::new(f64::NAN, 1.0), q, 9.0),
            0.0
        );
        // A disc of radius 0.25 centred 1 m from the segment leaves 0.75;
        // a disc far away leaves the map's clearance.
        let disc = (Point::new(1.5, 2.5), 0.25);
        let s = segment_clearance_discs(&g, &[disc], q, q, 9.0);
        assert!(close(s, 0.75), "{s}");
        let far = (Point::new(30.0, 1.5), 1.0);
        assert!(close(segment_clearance_discs(&g, &[far], q, q, 9.0), 1.5));
        assert_eq!(segment_clearance_discs(&g, &[(q, 0.5)], q, q, 9.0), 0.0);
    }

    #[test]
    fn discs_meet_the_cells_they_overlap_and_not_those_they_touch() {
        let g = Grid::new(6, 4).unwrap().with_resolution(0.5).unwrap();
        let cells = [Cell::new(3, 1)];
        // Cell (3, 1) spans x in [1.5, 2] m and y in [1, 1.5] m (y up).
        let beside = [Point::new(1.0, 1.25)];
        assert!(discs_meet_cells(&g, &cells, &beside, 0.51));
        assert!(!discs_meet_cells(&g, &cells, &beside, 0.5));
        assert!(!discs_meet_cells(&g, &cells, &beside, 0.49));
        assert!(!discs_meet_cells(&g, &[], &beside, 10.0));
        let both = [Point::new(0.2, 0.2), Point::new(2.25, 1.25)];
        assert!(discs_meet_cells(&g, &cells, &both, 0.3));
        assert!(!discs_meet_cells(&g, &cells, &both[..1], 0.3));
    }

    /// A diagonal segment whose bounding box holds the squares beside it
    /// meets neither: the side of each corner is a cross product, whose sign
    /// a product of the two offsets would not give (its corners on the
    /// segment's row and column read 0 or the wrong sign).
    #[test]
    fn a_diagonal_passes_the_squares_beside_it_in_its_bounding_box() {
        let (a, b) = ((0.5, 0.5), (3.5, 3.5));
        for (x0, y0) in [(2.0, 0.0), (0.0, 2.0)] {
            assert!(!segment_meets_square(a, b, x0, y0), "({x0}, {y0})");
            let d = segment_square(a, b, x0, y0);
            assert!(close(d, 0.5f64.sqrt()), "({x0}, {y0}): {d}");
        }
        assert!(segment_meets_square(a, b, 1.0, 1.0));
        assert!(segment_meets_square(b, a, 2.0, 1.0));
    }

    /// A segment that ends on a side of the closed square meets it, on each
    /// of the four sides: the bounding-box reject is strict (an extent that
    /// ends exactly at the side is not short of it). Along the left side,
    /// the segment is at distance 0 from the square.
    #[test]
    fn a_segment_ending_on_a_side_meets_the_closed_square() {
        let sides = [
            ((-1.0, 0.5), (0.0, 0.5)),
            ((2.0, 0.5), (1.0, 0.5)),
            ((0.5, -1.0), (0.5, 0.0)),
            ((0.5, 2.0), (0.5, 1.0)),
        ];
        for (a, b) in sides {
            assert!(segment_meets_square(a, b, 0.0, 0.0), "{a:?} {b:?}");
            assert!(segment_meets_square(b, a, 0.0, 0.0), "{b:?} {a:?}");
            assert_eq!(segment_square(a, b, 0.0, 0.0), 0.0);
        }
        assert!(segment_meets_square((0.0, -1.0), (0.0, 2.0), 0.0, 0.0));
        assert!(!segment_meets_square((-1.0, 0.5), (-1e-9, 0.5), 0.0, 0.0));
    }
}
