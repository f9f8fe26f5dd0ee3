//! Line of sight under the closed-square rule of docs/design.md: a straight segment is
//! free when it meets no blocked cell's closed square; touching an edge or a
//! corner counts as meeting. For unit moves this is octile movement without
//! corner cutting.
//!
//! [`line_of_sight`] works between cell centres in exact integer arithmetic:
//! coordinates are doubled so that centres are odd integers and square corners
//! even ones, and the segment is walked column strip by column strip with exact
//! floor/ceil of rationals. Degenerate cases (a segment through a corner, along
//! a grid line) are therefore decided exactly.

use super::{Cell, Grid};

/// Floor of `a / b` for `b > 0`.
#[inline]
fn floor_div(a: i64, b: i64) -> i64 {
    a.div_euclid(b)
}

/// Ceiling of `a / b` for `b > 0`.
#[inline]
fn ceil_div(a: i64, b: i64) -> i64 {
    -(-a).div_euclid(b)
}

/// True when the straight segment between the centres of `a` and `b` meets no
/// blocked cell (closed squares; cells off the map are blocked).
pub fn line_of_sight(grid: &Grid, a: Cell, b: Cell) -> bool {
    if grid.is_blocked(a) || grid.is_blocked(b) {
        return false;
    }
    let (a, b) = if a.x <= b.x { (a, b) } else { (b, a) };
    // Doubled coordinates: centre of cell x is 2x + 1.
    let ax = 2 * i64::from(a.x) + 1;
    let ay = 2 * i64::from(a.y) + 1;
    let bx = 2 * i64::from(b.x) + 1;
    let by = 2 * i64::from(b.y) + 1;
    let dx = bx - ax;
    let dy = by - ay;
    if dx == 0 {
        let (lo, hi) = if a.y <= b.y { (a.y, b.y) } else { (b.y, a.y) };
        return (lo..=hi).all(|y| !grid.is_blocked(Cell::new(a.x, y)));
    }
    for cx in a.x..=b.x {
        let x0 = ax.max(2 * i64::from(cx));
        let x1 = bx.min(2 * i64::from(cx) + 2);
        // y = ay + (x - ax) * dy / dx, kept as numerators over dx.
        let n0 = ay * dx + (x0 - ax) * dy;
        let n1 = ay * dx + (x1 - ax) * dy;
        let (nlo, nhi) = if n0 <= n1 { (n0, n1) } else { (n1, n0) };
        // Rows whose closed span [2cy, 2cy + 2] meets [nlo/dx, nhi/dx].
        let ylo = ceil_div(nlo - 2 * dx, 2 * dx);
        let yhi = floor_div(nhi, 2 * dx);
        for cy in ylo..=yhi {
            if grid.is_blocked(Cell::new(cx, cy as i32)) {
                return false;
            }
        }
    }
    true
}

/// Exact test: does the segment from `a` to `b` meet the closed square of
/// `cell`? Points are in grid units scaled by `scale` (so `(a.0 / scale,
/// a.1 / scale)`), integers, which makes any rational point expressible.
/// This is the brute-force reference the fast walk is checked against.
pub fn segment_meets_cell(a: (i64, i64), b: (i64, i64), scale: i64, cell: Cell) -> bool {
    let x0 = i64::from(cell.x) * scale;
    let y0 = i64::from(cell.y) * scale;
    let x1 = x0 + scale;
    let y1 = y0 + scale;
    // Separating axes x and y: the bounding boxes must overlap (closed).
    if a.0.max(b.0) < x0 || a.0.min(b.0) > x1 || a.1.max(b.1) < y0 || a.1.min(b.1) > y1 {
        return false;
    }
    // Separating axis normal to the segment: all corners strictly on one side.
    let (ux, uy) = (i128::from(b.0 - a.0), i128::from(b.1 - a.1));
    let side = |px: i64, py: i64| -> i128 { ux * i128::from(py - a.1) - uy * i128::from(px - a.0) };
    let s = [side(x0, y0), side(x1, y0), side(x0, y1), side(x1, y1)];
    !(s.iter().all(|&v| v > 0) || s.iter().all(|&v| v < 0))
}

/// Line of sight between two arbitrary points in grid units (y down), in floating
/// point. Touching a blocked square counts as meeting it, and so may passing
/// within `1e-9` cells of one (measured along a column, or across a column line
/// at the segment's ends): the answer errs on the safe side, never further than
/// that. Points off the map (or on its edge) are blocked.
pub fn line_of_sight_points(grid: &Grid, a: (f64, f64), b: (f64, f64)) -> bool {
    const EPS: f64 = 1e-9;
    if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
        return false;
    }
    let (a, b) = if a.0 <= b.0 { (a, b) } else { (b, a) };
    let cx0 = (a.0 - EPS).floor() as i64;
    let cx1 = (b.0 + EPS).floor() as i64;
    let dx = b.0 - a.0;
    let dy = b.1 - a.1;
    for cx in cx0..=cx1 {
        // The part of the segment over this column's closed strip, clamped to
        // the segment: the strips of `cx0` and `cx1` may lie up to EPS beyond
        // an end, and extrapolating the line there would reach rows far from a
        // steep segment.
        let xs = a.0.max(cx as f64).min(b.0);
        let xe = b.0.min(cx as f64 + 1.0).max(a.0);
        let (y0, y1) = if dx.abs() < 1e-300 {
            (a.1, b.1)
        } else {
            (a.1 + (xs - a.0) * dy / dx, a.1 + (xe - a.0) * dy / dx)
        };
        let (lo, hi) = if y0 <= y1 { (y0, y1) } else { (y1, y0) };
        let ry0 = (lo - EPS).floor() as i64;
        let ry1 = (hi + EPS).floor() as i64;
        for cy in ry0..=ry1 {
            if cx < i64::from(i32::MIN)
                || cx > i64::from(i32::MAX)
                || cy < i64::from(i32::MIN)
                || cy > i64::from(i32::MAX)
            {
                return false;
            }
            if grid.is_blocked(Cell::new(cx as i32, cy as i32)) {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_touch_blocks() {
        // Diagonal through the corner shared by (1,0) and (0,1).
        let g = Grid::from_rows(&[".#", ".."]).unwrap();
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(1, 1)));
        let g = Grid::from_rows(&["..", ".."]).unwrap();
        assert!(line_of_sight(&g, Cell::new(0, 0), Cell::new(1, 1)));
        // A segment (0,0)->(2,2) passes exactly through corners (1,1) and (2,2).
        let g = Grid::from_rows(&["...", "...", "#.."]).unwrap();
        assert!(line_of_sight(&g, Cell::new(0, 0), Cell::new(2, 2)));
        let g = Grid::from_rows(&["..#", "...", "..."]).unwrap();
        assert!(line_of_sight(&g, Cell::new(0, 0), Cell::new(2, 2)));
        let g = Grid::from_rows(&["...", "..#", "..."]).unwrap();
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(2, 2)));
    }

    #[test]
    fn knight_move_meets_both_cells_it_crosses() {
        // (0,0) -> (2,1): passes the point (1, 1) exactly (doubled (2,2))? No: it crosses
        // x = 1 at y = 0.75 and x = 2 at y = 1.25, so it meets (1,0) and (1,1).
        let g = Grid::from_rows(&["...", ".#."]).unwrap();
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(2, 1)));
        let g = Grid::from_rows(&[".#.", "..."]).unwrap();
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(2, 1)));
        let g = Grid::from_rows(&["...", "#.."]).unwrap();
        assert!(line_of_sight(&g, Cell::new(0, 0), Cell::new(2, 1)));
    }

    #[test]
    fn brute_force_reference_on_touching_cases() {
        // Segment along the grid line y = 1 from x = 0 to x = 2 touches rows 0 and 1.
        assert!(segment_meets_cell((0, 1), (2, 1), 1, Cell::new(1, 0)));
        assert!(segment_meets_cell((0, 1), (2, 1), 1, Cell::new(1, 1)));
        assert!(!segment_meets_cell((0, 1), (2, 1), 1, Cell::new(1, 2)));
        // Through a corner only.
        assert!(segment_meets_cell((0, 0), (2, 2), 1, Cell::new(1, 0)));
        assert!(!segment_meets_cell((0, 0), (2, 2), 1, Cell::new(2, 0)));
        assert!(segment_meets_cell((0, 2), (2, 0), 1, Cell::new(1, 1)));
        // Touching a side from outside, at an end of the segment: each of
        // the four sides of the square [1, 2] x [1, 2].
        for (a, b) in [
            ((2, 1), (4, 1)),
            ((-1, 2), (1, 2)),
            ((1, 2), (1, 4)),
            ((2, -1), (2, 1)),
        ] {
            assert!(segment_meets_cell(a, b, 1, Cell::new(1, 1)), "{a:?} {b:?}");
        }
        assert!(!segment_meets_cell((3, 1), (4, 1), 1, Cell::new(1, 1)));
    }

    #[test]
    fn float_version_does_not_extrapolate_past_an_end() {
        // A steep segment ending 1e-10 short of the column line x = 3: the strip
        // of column 3 is visited (within EPS) but the segment stays 2e-5 below
        // the blocked cell (3, 1), far more than EPS.
        let g = Grid::from_rows(&["....", "...#"]).unwrap();
        let b = (3.0 - 1e-10, 1.0 - 2e-5);
        let a = (b.0 - 1e-6, 0.5);
        assert!(line_of_sight_points(&g, a, b));
        assert!(line_of_sight_points(&g, b, a));
        // Touching it (within EPS) still blocks.
        assert!(!line_of_sight_points(&g, a, (3.0 - 1e-10, 1.0)));
    }

    #[test]
    fn float_version_agrees_on_centres() {
        let g = Grid::from_rows(&["....", ".#..", "...."]).unwrap();
        for a in 0..12 {
            for b in 0..12 {
                let ca = g.cell_of(a);
                let cb = g.cell_of(b);
                if g.is_blocked(ca) || g.is_blocked(cb) {
                    continue;
                }
                let exact = line_of_sight(&g, ca, cb);
                let float = line_of_sight_points(&g, ca.centre(), cb.centre());
                assert_eq!(exact, float, "{ca} -> {cb}");
            }
        }
    }

    /// Both walks against the exact per-cell test on random small grids
    /// (every pair of cells, both directions), so a wrong bound or sign in
    /// either walk fails here, next to it, and not only in the property
    /// tests of `tests/geometry.rs`.
    #[test]
    fn both_walks_agree_with_the_exact_cell_test_on_random_grids() {
        let mut next = crate::grid::test_numbers(0x2545_f491_4f6c_dd1d);
        let (mut free, mut blocked) = (0usize, 0usize);
        for _ in 0..60 {
            let (w, h) = (1 + next() % 6, 1 + next() % 6);
            let mut g = Grid::new(w as usize, h as usize).unwrap();
            for y in 0..h as i32 {
                for x in 0..w as i32 {
                    g.set_blocked(Cell::new(x, y), next().is_multiple_of(4));
                }
            }
            let n = (w * h) as usize;
            for i in 0..n {
                for j in 0..n {
                    let (a, b) = (g.cell_of(i), g.cell_of(j));
                    let (pa, pb) = (
                        (2 * i64::from(a.x) + 1, 2 * i64::from(a.y) + 1),
                        (2 * i64::from(b.x) + 1, 2 * i64::from(b.y) + 1),
                    );
                    let expected = (0..n).all(|k| {
                        let c = g.cell_of(k);
                        !(g.is_blocked(c) && segment_meets_cell(pa, pb, 2, c))
                    });
                    assert_eq!(line_of_sight(&g, a, b), expected, "{a} -> {b}");
                    let float = line_of_sight_points(&g, a.centre(), b.centre());
                    assert_eq!(float, expected, "points {a} -> {b}");
                    if expected {
                        free += 1;
                    } else {
                        blocked += 1;
                    }
                }
            }
        }
        // Both answers occur often.
        assert!(
            free > 500 && blocked > 500,
            "{free} free, {blocked} blocked"
        );
    }

    #[test]
    fn divisions_round_towards_their_side() {
        assert_eq!(floor_div(7, 2), 3);
        assert_eq!(floor_div(-7, 2), -4);
        assert_eq!(floor_div(-8, 2), -4);
        assert_eq!(ceil_div(7, 2), 4);
        assert_eq!(ceil_div(-7, 2), -3);
        assert_eq!(ceil_div(8, 2), 4);
    }

    #[test]
    fn off_map_and_blocked_ends_and_non_finite_points_are_blocked() {
        let g = Grid::from_rows(&["...", ".#.", "..."]).unwrap();
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(1, 1)));
        assert!(!line_of_sight(&g, Cell::new(1, 1), Cell::new(0, 0)));
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(-1, 0)));
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(0, 3)));
        // Vertical segments: along a free column, and through the block.
        assert!(line_of_sight(&g, Cell::new(0, 0), Cell::new(0, 2)));
        assert!(line_of_sight(&g, Cell::new(0, 2), Cell::new(0, 0)));
        assert!(!line_of_sight(&g, Cell::new(1, 0), Cell::new(1, 2)));
        assert!(!line_of_sight(&g, Cell::new(1, 2), Cell::new(1, 0)));
        assert!(!line_of_sight_points(&g, (0.5, 0.5), (f64::NAN, 0.5)));
        assert!(!line_of_sight_points(&g, (0.5, 0.5), (0.5, f64::INFINITY)));
        assert!(
            !line_of_sight_points(&g, (0.5, 0.5), (-0.5, 0.5)),
            "off the map"
        );
        assert!(line_of_sight_points(&g, (0.5, 0.5), (0.5, 2.5)));
        assert!(!line_of_sight_points(&g, (1.5, 0.5), (1.5, 2.5)));
    }

    /// A segment 2^32 rows above or below the map is off it (blocked), even
    /// where its rows taken modulo 2^32 would be free rows of the map.
    #[test]
    fn rows_beyond_i32_are_off_the_map() {
        let g = Grid::new(4, 6).unwrap();
        let wrap = 4_294_967_296.0;
        for shift in [-wrap, wrap] {
            let (a, b) = ((0.5, shift + 3.5), (2.5, shift + 3.6));
            assert!(!line_of_sight_points(&g, a, b), "{shift}");
        }
        assert!(line_of_sight_points(&g, (0.5, 3.5), (2.5, 3.6)));
    }

    /// Columns beyond `i32`, on either side, are off the map too: a segment
    /// 2^32 columns left or right of the map, whose columns taken modulo 2^32
    /// would be free columns of it.
    #[test]
    fn columns_beyond_i32_are_off_the_map() {
        let g = Grid::new(4, 6).unwrap();
        let wrap = 4_294_967_296.0;
        for shift in [-wrap, wrap] {
            let (a, b) = ((shift + 0.5, 3.5), (shift + 2.5, 3.6));
            assert!(!line_of_sight_points(&g, a, b), "{shift}");
        }
        assert!(line_of_sight_points(&g, (0.5, 3.5), (2.5, 3.6)));
    }
}
