//! Path metrics: length, turning points, minimum clearance, total heading change.

use super::Cell;

/// Sum of Euclidean segment lengths between consecutive cell centres, in cells.
pub fn path_length(path: &[Cell]) -> f64 {
    path.windows(2).map(|w| w[0].distance(w[1])).sum()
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

#[cfg(test)]
mod tests {
    use super::*;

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
