//! Path metrics: length, turning points, minimum clearance, total heading change,
//! on grid paths (cell centres) and on world-frame polylines (trajectories).

use super::{Cell, DistanceField, Grid, Point};

/// Sum of Euclidean segment lengths between consecutive cell centres, in cells.
/// A path of one cell (start = goal) or none has length `+0.0`.
pub fn path_length(path: &[Cell]) -> f64 {
    sum_lengths(path.windows(2).map(|w| w[0].distance(w[1])))
}

/// The sum of non-negative segment lengths, starting from `+0.0`.
///
/// `Iterator::sum` of `f64` starts from `-0.0` (the IEEE additive identity),
/// so an empty sum is `-0.0`, which JSON prints as `-0.0`. Starting from
/// `+0.0` gives `+0.0` for no segments and the same bits as `sum` otherwise:
/// the first term `d >= +0.0` gives `-0.0 + d = +0.0 + d = d` exactly.
fn sum_lengths(lengths: impl Iterator<Item = f64>) -> f64 {
    lengths.fold(0.0, |acc, d| acc + d)
}

/// Interior vertices where the direction of travel changes. Repeated vertices
/// (zero-length segments) are skipped; a reversal counts as a turn.
pub fn turning_points(path: &[Cell]) -> usize {
    let mut dirs = path.windows(2).filter_map(|w| {
        let dx = i64::from(w[1].x - w[0].x);
        let dy = i64::from(w[1].y - w[0].y);
        (dx != 0 || dy != 0).then_some((dx, dy))
    });
    let Some(mut prev) = dirs.next() else {
        return 0;
    };
    let mut turns = 0;
    for d in dirs {
        // Same direction when parallel (cross product zero) and pointing the same way.
        let parallel = prev.0 * d.1 - prev.1 * d.0 == 0 && prev.0 * d.0 + prev.1 * d.1 > 0;
        if !parallel {
            turns += 1;
        }
        prev = d;
    }
    turns
}

/// Minimum clearance along a grid path, in metres: the exact minimum, over
/// every point of every segment between consecutive cell centres, of the
/// distance to the nearest blocked closed square or the map edge (not a
/// sampling). 0 when a segment meets a blocked square; the clearance of the
/// cell for a one-cell path; `f64::INFINITY` for an empty path.
///
/// `field` must be built from `grid` (it gives the first cell's clearance).
/// A segment that meets a blocked square (the exact test of
/// [`crate::grid::line_of_sight`]) gives 0; otherwise its distance is
/// [`crate::grid::clearance::segment_clearance`], the computation the
/// simulator's collision check uses.
pub fn min_clearance(path: &[Cell], field: &DistanceField, grid: &Grid) -> f64 {
    let Some(&first) = path.first() else {
        return f64::INFINITY;
    };
    let mut best = field.clearance_cell(first);
    for w in path.windows(2) {
        // Meeting a square is decided by the exact integer test, not by
        // floating point in world coordinates.
        if !super::line_of_sight(grid, w[0], w[1]) {
            return 0.0;
        }
        let (a, b) = (grid.cell_to_world(w[0]), grid.cell_to_world(w[1]));
        // A segment is no farther from the blocked set than its end: the
        // end's clearance bounds the scan.
        let limit = best.min(field.clearance_cell(w[1]));
        best = best.min(super::clearance::segment_clearance(grid, a, b, limit));
        if best == 0.0 {
            break;
        }
    }
    best
}

/// The absolute turning angle (radians, in `[0, pi]`) between two directions.
fn turn_angle(d0: (f64, f64), d1: (f64, f64)) -> f64 {
    let cross = d0.0 * d1.1 - d0.1 * d1.0;
    let dot = d0.0 * d1.0 + d0.1 * d1.1;
    cross.atan2(dot).abs()
}

/// Sum of the absolute turning angles of a direction sequence, skipping
/// zero-length steps.
fn heading_change(dirs: impl Iterator<Item = (f64, f64)>) -> f64 {
    let mut dirs = dirs.filter(|&(dx, dy)| dx != 0.0 || dy != 0.0);
    let Some(mut prev) = dirs.next() else {
        return 0.0;
    };
    let mut total = 0.0;
    for d in dirs {
        total += turn_angle(prev, d);
        prev = d;
    }
    total
}

/// Sum of the absolute turning angles (radians) at the interior vertices of a
/// grid path; repeated vertices are skipped and a reversal counts `pi`. The
/// y-down grid frame gives the same absolute angles as the world frame.
pub fn total_heading_change(path: &[Cell]) -> f64 {
    heading_change(
        path.windows(2)
            .map(|w| (f64::from(w[1].x - w[0].x), f64::from(w[1].y - w[0].y))),
    )
}

/// Length of a world-frame polyline (a trajectory), metres.
/// A polyline of one point or none has length `+0.0`.
pub fn polyline_length(points: &[Point]) -> f64 {
    sum_lengths(points.windows(2).map(|w| w[0].distance(w[1])))
}

/// Sum of the absolute turning angles (radians) of a world-frame polyline.
/// Steps of exactly zero length (a robot standing or turning in place) are
/// skipped, so only the shape of the path counts.
pub fn polyline_heading_change(points: &[Point]) -> f64 {
    heading_change(
        points
            .windows(2)
            .map(|w| (w[1].x - w[0].x, w[1].y - w[0].y)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn heading_change_of_grid_paths() {
        let p = [
            Cell::new(0, 0),
            Cell::new(1, 1),
            Cell::new(2, 2),
            Cell::new(2, 3),
            Cell::new(2, 5),
        ];
        assert!((total_heading_change(&p) - FRAC_PI_4).abs() < 1e-12);
        // A square loop: four right angles, the last one back to the start heading.
        let sq = [
            Cell::new(0, 0),
            Cell::new(1, 0),
            Cell::new(1, 1),
            Cell::new(0, 1),
            Cell::new(0, 0),
            Cell::new(1, 0),
        ];
        assert!((total_heading_change(&sq) - 4.0 * FRAC_PI_2).abs() < 1e-12);
        // A reversal with a repeated vertex in between.
        let rev = [
            Cell::new(0, 0),
            Cell::new(2, 0),
            Cell::new(2, 0),
            Cell::new(1, 0),
        ];
        assert!((total_heading_change(&rev) - PI).abs() < 1e-12);
        assert_eq!(total_heading_change(&p[..2]), 0.0);
        assert_eq!(total_heading_change(&[]), 0.0);
        // Zig-zag left then right: both count positively.
        let z = [
            Cell::new(0, 0),
            Cell::new(1, 0),
            Cell::new(2, 1),
            Cell::new(3, 1),
        ];
        assert!((total_heading_change(&z) - 2.0 * FRAC_PI_4).abs() < 1e-12);
    }

    /// No segment: `+0.0`, not the `-0.0` of an empty `Iterator::sum`
    /// (`plan` printed `"length":-0.0` for start = goal); with segments the
    /// same bits as `sum`.
    #[test]
    fn empty_lengths_are_positive_zero() {
        let zero = 0.0f64.to_bits();
        assert_eq!(path_length(&[]).to_bits(), zero);
        assert_eq!(path_length(&[Cell::new(2, 3)]).to_bits(), zero);
        assert_eq!(polyline_length(&[]).to_bits(), zero);
        assert_eq!(polyline_length(&[Point::new(1.0, 2.0)]).to_bits(), zero);
        let c = Cell::new(4, 4);
        assert_eq!(path_length(&[c, c]).to_bits(), zero);
        let paths: [&[Cell]; 3] = [
            &[
                Cell::new(0, 0),
                Cell::new(1, 1),
                Cell::new(1, 1),
                Cell::new(4, 3),
            ],
            &[c, c, Cell::new(5, 4)],
            &[Cell::new(0, 0), Cell::new(7, 2), Cell::new(3, 9)],
        ];
        for p in paths {
            let std_sum: f64 = p.windows(2).map(|w| w[0].distance(w[1])).sum();
            assert_eq!(path_length(p).to_bits(), std_sum.to_bits(), "{p:?}");
        }
    }

    #[test]
    fn polyline_metrics() {
        let pts = [
            Point::new(0.0, 0.0),
            Point::new(3.0, 4.0),
            Point::new(3.0, 4.0),
            Point::new(3.0, 10.0),
        ];
        assert!((polyline_length(&pts) - 11.0).abs() < 1e-12);
        let turn = (3.0f64).atan2(4.0);
        assert!((polyline_heading_change(&pts) - turn).abs() < 1e-12);
        assert_eq!(polyline_length(&pts[..1]), 0.0);
        assert_eq!(polyline_heading_change(&[]), 0.0);
    }

    #[test]
    fn min_clearance_exact_cases() {
        let g = Grid::from_rows(&["......", "......", "...#..", "......", "......"]).unwrap();
        let f = DistanceField::new(&g);
        // Straight along row 1: centre line y = 1.5, square top y = 2: 0.5, and the
        // map edge y = 0 is 1.5 away.
        let path = [Cell::new(0, 1), Cell::new(5, 1)];
        // ... but the endpoints are 0.5 from the side edges too.
        assert_eq!(min_clearance(&path, &f, &g), 0.5);
        let path = [Cell::new(1, 1), Cell::new(4, 1)];
        assert_eq!(min_clearance(&path, &f, &g), 0.5);
        // Diagonal (1, 0) -> (4, 3) passes the corner (3, 2)? Centres (1.5, 0.5) to
        // (4.5, 3.5): the line y = x - 1 meets the corner (3, 2): clearance 0.
        let path = [Cell::new(1, 0), Cell::new(4, 3)];
        assert_eq!(min_clearance(&path, &f, &g), 0.0);
        // A skew segment whose nearest obstacle point is the corner (4, 5) of the
        // blocked square of (4, 4) on an 8 x 8 map, not an endpoint or the edge.
        let mut g8 = Grid::new(8, 8).unwrap();
        g8.set_blocked(Cell::new(4, 4), true);
        let f8 = DistanceField::new(&g8);
        let path = [Cell::new(2, 2), Cell::new(3, 6)];
        let want = crate::grid::clearance::point_segment((4.0, 5.0), (2.5, 2.5), (3.5, 6.5));
        assert!(want < 0.85 && want > 0.84);
        assert!((min_clearance(&path, &f8, &g8) - want).abs() < 1e-12);
        assert_eq!(
            min_clearance(&[Cell::new(2, 2)], &f, &g),
            f.clearance_cell(Cell::new(2, 2))
        );
        assert_eq!(min_clearance(&[], &f, &g), f64::INFINITY);
        // A path through the blocked cell.
        assert_eq!(
            min_clearance(&[Cell::new(0, 2), Cell::new(5, 2)], &f, &g),
            0.0
        );
        // Metres follow the resolution.
        let g2 = g.clone().with_resolution(0.25).unwrap();
        let f2 = DistanceField::new(&g2);
        assert_eq!(
            min_clearance(&[Cell::new(1, 1), Cell::new(4, 1)], &f2, &g2),
            0.125
        );
    }

    #[test]
    fn length_and_turns() {
        let p = [
            Cell::new(0, 0),
            Cell::new(1, 1),
            Cell::new(2, 2),
            Cell::new(2, 3),
            Cell::new(2, 5),
        ];
        assert!((path_length(&p) - (2.0 * std::f64::consts::SQRT_2 + 3.0)).abs() < 1e-12);
        assert_eq!(turning_points(&p), 1);
        assert_eq!(turning_points(&p[..1]), 0);
        assert_eq!(
            turning_points(&[Cell::new(0, 0), Cell::new(1, 0), Cell::new(0, 0)]),
            1
        );
    }
}
