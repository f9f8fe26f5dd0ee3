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

/// Longest path (in nodes) that [`los_prune`] prunes with [`greedy_los`];
/// longer paths are pruned by [`forward_los_into`]. Greedy pruning tests up
/// to `n^2 / 2` segments on an `n`-node path, each up to `n` cells long: on
/// the 27,000-cell route of a 512 x 512 maze that is minutes. Every path of
/// the paper's maps is far shorter, so their results do not change.
pub const GREEDY_MAX_NODES: usize = 1024;

/// Pruning whose cost stays bounded on long paths: [`greedy_los`] up to
/// [`GREEDY_MAX_NODES`] nodes, [`forward_los_into`] beyond.
pub fn los_prune(grid: &Grid, path: &[Cell]) -> Vec<Cell> {
    if path.len() <= GREEDY_MAX_NODES {
        greedy_los(grid, path)
    } else {
        let mut out = Vec::new();
        forward_los_into(grid, path, &mut out);
        out
    }
}

/// Line-of-sight pruning by galloping search, into a reused buffer (cleared
/// first): from each kept node, the later nodes `i + 2, i + 4, i + 8, ...` are
/// tested while in line of sight, then the gap to the first failure is
/// bisected. Each kept segment is in line of sight (or is a step of the input
/// path), the result is never longer than the input, and it costs
/// `O(log m)` line-of-sight tests per kept segment of `m` nodes instead of
/// [`greedy_los`]'s `O(m)` to `O(n)`; on long walks (the field colony's,
/// hundreds to thousands of cells) that is the difference between
/// microseconds and milliseconds. A node between two visible ones that is
/// not itself visible may end the gallop early, so the result can keep a
/// node that [`greedy_los`] would drop.
pub fn forward_los_into(grid: &Grid, path: &[Cell], out: &mut Vec<Cell>) {
    out.clear();
    let Some(&first) = path.first() else {
        return;
    };
    let last = path.len() - 1;
    out.push(first);
    let mut i = 0;
    while i < last {
        // Largest offset known visible, smallest known not visible.
        let mut good = 1;
        let mut step = 2;
        let mut bad = loop {
            let j = i + step;
            if j > last {
                let span = last - i;
                if good == span || line_of_sight(grid, path[i], path[last]) {
                    good = span;
                    break None;
                }
                break Some(span);
            }
            if line_of_sight(grid, path[i], path[j]) {
                good = step;
                step *= 2;
            } else {
                break Some(step);
            }
        };
        while let Some(b) = bad {
            if b - good <= 1 {
                break;
            }
            let mid = good + (b - good) / 2;
            if line_of_sight(grid, path[i], path[i + mid]) {
                good = mid;
            } else {
                bad = Some(mid);
            }
        }
        i += good;
        out.push(path[i]);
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
        let mut out = Vec::new();
        forward_los_into(&g, &path, &mut out);
        assert_eq!(out.first(), Some(&Cell::new(0, 4)));
        assert_eq!(out.last(), Some(&Cell::new(4, 0)));
        assert!(path_length(&out) < path_length(&path));
        for w in out.windows(2) {
            assert!(line_of_sight(&g, w[0], w[1]));
        }
        forward_los_into(&g, &[Cell::new(0, 0)], &mut out);
        assert_eq!(out, vec![Cell::new(0, 0)]);
        forward_los_into(&g, &[], &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn a_straight_walk_of_any_length_prunes_to_its_ends() {
        let g = Grid::from_rows(&[".".repeat(1100)]).unwrap();
        let walk: Vec<Cell> = (0..1100).map(|x| Cell::new(x, 0)).collect();
        let mut out = Vec::new();
        for n in 2..=40 {
            forward_los_into(&g, &walk[..n], &mut out);
            assert_eq!(out, vec![walk[0], walk[n - 1]], "{n} nodes");
            assert_eq!(los_prune(&g, &walk[..n]), vec![walk[0], walk[n - 1]]);
        }
        // Past GREEDY_MAX_NODES the galloping search prunes it alike.
        assert_eq!(los_prune(&g, &walk), vec![walk[0], walk[1099]]);
    }

    #[test]
    fn the_gallop_keeps_the_nodes_where_the_sight_is_cut() {
        // Up the left column, along the top row and down the right column
        // around a wall: each corner blocks the sight past it.
        let g = Grid::from_rows(&["........", ".######.", ".######."]).unwrap();
        let mut walk = vec![Cell::new(0, 2), Cell::new(0, 1)];
        walk.extend((0..8).map(|x| Cell::new(x, 0)));
        walk.extend([Cell::new(7, 1), Cell::new(7, 2)]);
        let mut out = Vec::new();
        forward_los_into(&g, &walk, &mut out);
        let greedy = greedy_los(&g, &walk);
        for p in [&out, &greedy] {
            assert_eq!((p[0], *p.last().unwrap()), (walk[0], walk[11]));
            for w in p.windows(2) {
                assert!(line_of_sight(&g, w[0], w[1]), "{} -> {}", w[0], w[1]);
            }
            assert!(path_length(p) <= path_length(&walk) + 1e-12);
        }
        assert_eq!(
            greedy,
            vec![
                Cell::new(0, 2),
                Cell::new(0, 0),
                Cell::new(7, 0),
                Cell::new(7, 2)
            ]
        );
        assert_eq!(out, greedy);
    }

    /// A gallop that steps past the last node tests the last node's sight
    /// before taking it: (2, 0) is seen from (0, 0), (2, 1) is not, past the
    /// blocked (1, 1).
    #[test]
    fn a_gallop_past_the_end_keeps_an_unseen_last_node_a_step_away() {
        let g = Grid::from_rows(&["...", ".#."]).unwrap();
        let walk = [(0, 0), (1, 0), (2, 0), (2, 1)].map(|(x, y)| Cell::new(x, y));
        assert!(!line_of_sight(&g, walk[0], walk[3]));
        let mut out = Vec::new();
        forward_los_into(&g, &walk, &mut out);
        assert_eq!(out, vec![walk[0], walk[2], walk[3]]);
        assert_eq!(greedy_los(&g, &walk), out);
    }

    /// A path of at most `GREEDY_MAX_NODES` nodes is pruned greedily, even
    /// where the gallop keeps more: from (0, 0) the node (2, 2) is hidden
    /// behind the blocked (1, 1) and the last node (4, 0) is seen, so the
    /// greedy pruning drops every node between, while the gallop stops at
    /// the hidden node and keeps (0, 1) and (2, 2).
    #[test]
    fn a_short_path_is_pruned_greedily() {
        let g = Grid::from_rows(&[".........", ".#.......", "........."]).unwrap();
        let walk = [(0, 0), (0, 1), (2, 2), (3, 1), (4, 0)].map(|(x, y)| Cell::new(x, y));
        let mut gallop = Vec::new();
        forward_los_into(&g, &walk, &mut gallop);
        assert_eq!(gallop, vec![walk[0], walk[1], walk[2], walk[4]]);
        assert_eq!(greedy_los(&g, &walk), vec![walk[0], walk[4]]);
        assert_eq!(los_prune(&g, &walk), vec![walk[0], walk[4]]);
    }

    /// The gallop doubles its step: from (0, 0) it tests the offsets 2, 4
    /// and 8 and never the node at offset 6, (2, 2), hidden behind the
    /// blocked (1, 1), so it keeps only the ends, as the greedy pruning
    /// does. Steps of 2, 4, 6 would stop at the hidden node and keep (5, 0).
    #[test]
    fn the_gallop_doubles_its_step_past_a_hidden_node() {
        let g = Grid::from_rows(&[".........", ".#.......", "........."]).unwrap();
        let walk = [
            (0, 0),
            (1, 0),
            (2, 0),
            (3, 0),
            (4, 0),
            (5, 0),
            (2, 2),
            (7, 0),
            (8, 0),
        ]
        .map(|(x, y)| Cell::new(x, y));
        assert!(!line_of_sight(&g, walk[0], walk[6]));
        let mut out = Vec::new();
        forward_los_into(&g, &walk, &mut out);
        assert_eq!(out, vec![walk[0], walk[8]]);
        assert_eq!(greedy_los(&g, &walk), out);
    }
}
