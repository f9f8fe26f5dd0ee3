//! Section 2.1.4 (Figure 1), greedy node pruning: from the start, connect to
//! the farthest later path node in line of sight and drop the nodes between;
//! repeat from that node until the goal. Works on any planner's path.

use crate::grid::{Cell, Grid, line_of_sight};

/// Greedy line-of-sight pruning of `path` (Section 2.1.4).
///
/// From each kept node the farthest later node in line of sight (the exact
/// closed-square rule of [`line_of_sight`]) becomes the next kept node. The
/// first and last nodes are always kept. Where not even the next node is in
/// line of sight (a path that was not free to begin with), that segment is
/// kept as it is, so the result never has fewer free segments than the input.
/// The pruned path is never longer than the input (triangle inequality).
pub fn greedy_los(grid: &Grid, path: &[Cell]) -> Vec<Cell> {
    let mut out = Vec::with_capacity(path.len().min(16));
    greedy_los_into(grid, path, &mut out);
    out
}

/// [`greedy_los`] into a reused buffer (cleared first).
pub fn greedy_los_into(grid: &Grid, path: &[Cell], out: &mut Vec<Cell>) {
    out.clear();
    let Some(&first) = path.first() else {
        return;
    };
    let last = path.len() - 1;
    out.push(first);
    let mut i = 0;
    while i < last {
        let mut next = i + 1;
        for j in (i + 2..=last).rev() {
            if line_of_sight(grid, path[i], path[j]) {
                next = j;
                break;
            }
        }
        out.push(path[next]);
        i = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::path_length;

    #[test]
    fn figure_1_shape() {
        // a at the bottom left, b at the top right, one wall in between.
        let g = Grid::from_rows(&[".....", ".....", "..#..", ".....", "....."]).unwrap();
        let path: Vec<Cell> = [
            (0, 4),
            (1, 4),
            (2, 4),
            (3, 4),
            (4, 4),
            (4, 3),
            (4, 2),
            (4, 1),
            (4, 0),
        ]
        .iter()
        .map(|&(x, y)| Cell::new(x, y))
        .collect();
        let p = greedy_los(&g, &path);
        assert_eq!(p.first(), Some(&Cell::new(0, 4)));
        assert_eq!(p.last(), Some(&Cell::new(4, 0)));
        assert!(path_length(&p) < path_length(&path));
        for w in p.windows(2) {
            assert!(line_of_sight(&g, w[0], w[1]));
        }
        // Straight through is blocked by (2, 2), so one corner stays.
        assert!(p.len() >= 3);
        assert!(greedy_los(&g, &[]).is_empty());
        assert_eq!(greedy_los(&g, &[Cell::new(0, 0)]), vec![Cell::new(0, 0)]);
    }
}
