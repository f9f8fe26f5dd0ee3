//! Theta*: any-angle A* with line-of-sight parents (Nash, Daniel, Koenig and
//! Felner, "Theta*: Any-Angle Path Planning on Grids", AAAI 2007).
//!
//! The search runs over cell centres and the 8-connected moves of A* (no
//! corner cutting). When a cell `s` is expanded and its neighbour `n` is in
//! line of sight of `s`'s parent (the exact closed-square rule,
//! [`line_of_sight`]), `n` is offered the straight segment from that parent
//! ("path 2"); otherwise the unit move from `s` ("path 1"). The heuristic is
//! the Euclidean distance to the goal. Every segment of the resulting path is
//! free, and its length is never more than the A* (octile) optimum: each
//! relaxation is at most the A* relaxation, and the Euclidean heuristic is at
//! most the octile distance, so the usual A* argument bounds the goal's cost
//! by the octile optimum. Theta* is not always the true any-angle optimum;
//! see [`crate::global::any_angle`] for that.

use crate::error::Result;
use crate::global::astar::{MOVE_COST, MoveMasks, Scratch, heap_key, key_index};
use crate::global::{GlobalPlanner, Plan, check_endpoints};
use crate::grid::{Cell, Grid, line_of_sight};

/// Theta* over cell centres.
#[derive(Debug, Clone, Copy, Default)]
pub struct ThetaStar;

/// The outcome of a Theta* search: the path (empty when none) and the cells
/// expanded, in order.
#[derive(Debug, Clone, Default)]
pub struct ThetaResult {
    /// Waypoints from start to goal; empty when the goal is unreachable.
    pub path: Vec<Cell>,
    /// Cells expanded by the search, in expansion order.
    pub expanded: Vec<Cell>,
}

/// Euclidean distance between two cell centres, `sqrt(dx^2 + dy^2)` of exact
/// integers (correctly rounded, and cheaper than `hypot`).
#[inline]
pub(crate) fn centre_distance(a: Cell, b: Cell) -> f64 {
    let dx = i64::from(a.x - b.x);
    let dy = i64::from(a.y - b.y);
    ((dx * dx + dy * dy) as f64).sqrt()
}

/// Runs Theta* from `start` to `goal`; both must be free cells of `grid`
/// (an endpoint that is not gives an empty path).
pub fn theta_star(grid: &Grid, start: Cell, goal: Cell) -> ThetaResult {
    if grid.is_blocked(start) || grid.is_blocked(goal) {
        return ThetaResult::default();
    }
    let m = MoveMasks::new(grid);
    let mut s = Scratch::new(m.len());
    let found = theta_star_search(grid, &m, &mut s, start, goal);
    let expanded = s.expanded.iter().map(|&i| m.cell(i as usize)).collect();
    let path = if found {
        s.path_to(&m, m.index(goal))
    } else {
        Vec::new()
    };
    ThetaResult { path, expanded }
}

/// The Theta* search itself, on caller-provided state: afterwards `s` holds
/// the cost and parent of every cell the search reached (stamped open or
/// closed), each the cost of a real path of free segments. Returns true when
/// the goal was reached. `start` and `goal` must be free cells of the grid.
pub(crate) fn theta_star_search(
    grid: &Grid,
    m: &MoveMasks,
    s: &mut Scratch,
    start: Cell,
    goal: Cell,
) -> bool {
    s.begin();
    let si = m.index(start);
    let gi = m.index(goal);
    let h = |c: Cell| centre_distance(c, goal);
    s.g[si] = 0.0;
    s.parent[si] = si as u32;
    s.stamp[si] = s.open;
    s.heap.push(heap_key(h(start), 0.0, si));
    while let Some(key) = s.heap.pop() {
        let i = key_index(key);
        if s.is_closed(i) {
            continue;
        }
        s.stamp[i] = s.closed;
        s.expanded.push(i as u32);
        if i == gi {
            return true;
        }
        let p = s.parent[i] as usize;
        let cp = m.cell(p);
        let mut bits = m.mask(i);
        while bits != 0 {
            let k = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let j = (i as isize + m.offset(k)) as usize;
            if s.is_closed(j) {
                continue;
            }
            let cj = m.cell(j);
            let (ng, par) = if p != i && line_of_sight(grid, cp, cj) {
                (s.g[p] + centre_distance(cp, cj), p)
            } else {
                (s.g[i] + MOVE_COST[k], i)
            };
            if !s.is_open(j) || ng < s.g[j] {
                s.g[j] = ng;
                s.parent[j] = par as u32;
                s.stamp[j] = s.open;
                s.heap.push(heap_key(ng + h(cj), ng, j));
            }
        }
    }
    false
}

impl GlobalPlanner for ThetaStar {
    fn name(&self) -> &'static str {
        "theta-star"
    }

    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, _seed: u64) -> Result<Plan> {
        check_endpoints(grid, start, goal)?;
        let r = theta_star(grid, start, goal);
        // An empty path is the "no path" plan.
        let mut plan = Plan::from_path(r.path);
        plan.explored = r.expanded;
        Ok(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_map_is_one_segment() {
        let g = Grid::from_rows(&["......", "......", "......"]).unwrap();
        let p = ThetaStar
            .plan(&g, Cell::new(0, 0), Cell::new(5, 2), 0)
            .unwrap();
        assert_eq!(p.path, vec![Cell::new(0, 0), Cell::new(5, 2)]);
        assert!((p.length - 29f64.sqrt()).abs() < 1e-12);
        assert_eq!(p.turns, 0);
        assert_eq!(ThetaStar.name(), "theta-star");
    }

    #[test]
    fn goes_around_a_wall_with_free_segments() {
        let g = Grid::from_rows(&["......", "..##..", "..##..", "......"]).unwrap();
        let p = ThetaStar
            .plan(&g, Cell::new(0, 1), Cell::new(5, 2), 0)
            .unwrap();
        assert!(p.found);
        for w in p.path.windows(2) {
            assert!(line_of_sight(&g, w[0], w[1]));
        }
        let unreachable = Grid::from_rows(&["..#..", "..#..", "..#.."]).unwrap();
        let p = ThetaStar
            .plan(&unreachable, Cell::new(0, 0), Cell::new(4, 2), 0)
            .unwrap();
        assert!(!p.found && p.path.is_empty());
    }

    /// An offer replaces a cell's cost and parent only when it is strictly
    /// cheaper: around the block at (2, 2) the routes by row 1 and by row 3
    /// cost the same, 4 + sqrt 5, and the search keeps the one offered
    /// first, by row 3 (its expansions and path are deterministic).
    #[test]
    fn of_two_routes_of_equal_cost_the_first_offered_is_kept() {
        let g = Grid::from_rows(&["......", "#.....", "..#...", "#.....", ".##..."]).unwrap();
        let r = theta_star(&g, Cell::new(0, 2), Cell::new(5, 2));
        let cells = |v: &[(i32, i32)]| v.iter().map(|&(x, y)| Cell::new(x, y)).collect::<Vec<_>>();
        assert_eq!(r.path, cells(&[(0, 2), (1, 2), (1, 3), (3, 3), (5, 2)]));
        let len = crate::grid::path_length(&r.path);
        assert!((len - (4.0 + 5f64.sqrt())).abs() < 1e-12, "{len}");
        let mirrored = cells(&[(0, 2), (1, 2), (1, 1), (3, 1), (5, 2)]);
        assert!(mirrored.windows(2).all(|w| line_of_sight(&g, w[0], w[1])));
        assert_eq!(crate::grid::path_length(&mirrored), len);
    }

    #[test]
    fn centre_distance_is_euclidean() {
        assert_eq!(centre_distance(Cell::new(1, 2), Cell::new(4, 6)), 5.0);
        assert_eq!(centre_distance(Cell::new(4, 6), Cell::new(1, 2)), 5.0);
        assert_eq!(centre_distance(Cell::new(-2, 3), Cell::new(3, -9)), 13.0);
        assert_eq!(centre_distance(Cell::new(7, 7), Cell::new(7, 7)), 0.0);
        assert_eq!(
            centre_distance(Cell::new(0, 0), Cell::new(1, 1)),
            2f64.sqrt()
        );
    }

    #[test]
    fn the_euclidean_heuristic_keeps_the_search_on_the_line_of_an_open_map() {
        let rows = vec![".".repeat(12); 12];
        let g = Grid::from_rows(&rows).unwrap();
        let r = theta_star(&g, Cell::new(0, 0), Cell::new(11, 11));
        assert_eq!(r.path, vec![Cell::new(0, 0), Cell::new(11, 11)]);
        // Only the diagonal: an uninformed search expands most of the map.
        assert_eq!(r.expanded.len(), 12, "{:?}", r.expanded);
        assert_eq!(r.expanded.first(), Some(&Cell::new(0, 0)));
        assert_eq!(r.expanded.last(), Some(&Cell::new(11, 11)));
    }

    /// On random maps, every reachable goal: the cost the search holds is the
    /// length of its path of free segments, no longer than the A* (octile)
    /// optimum and no shorter than the exact any-angle optimum.
    #[test]
    fn costs_are_path_lengths_between_the_any_angle_and_the_octile_optimum() {
        use crate::global::any_angle::any_angle;
        use crate::global::astar::Astar;
        use crate::grid::path_length;
        let mut next = crate::grid::test_numbers(0x2545_f491_4f6c_dd1d);
        let (mut goals, mut bent) = (0, 0);
        for _ in 0..6 {
            let mut g = Grid::new(9, 7).unwrap();
            for y in 0..7 {
                for x in 0..9 {
                    g.set_blocked(Cell::new(x, y), next().is_multiple_of(4));
                }
            }
            let start = Cell::new(0, 3);
            g.set_blocked(start, false);
            let m = MoveMasks::new(&g);
            let mut s = Scratch::new(m.len());
            for k in 0..g.width() * g.height() {
                let goal = g.cell_of(k);
                if g.is_blocked(goal) || goal == start {
                    continue;
                }
                let octile = Astar.plan(&g, start, goal, 0).unwrap();
                let found = theta_star_search(&g, &m, &mut s, start, goal);
                assert_eq!(found, octile.found, "{goal}");
                if !found {
                    continue;
                }
                goals += 1;
                let path = s.path_to(&m, m.index(goal));
                let len = path_length(&path);
                bent += usize::from(path.len() > 2);
                assert!(
                    (s.g[m.index(goal)] - len).abs() < 1e-9,
                    "{goal}: {} != {len}",
                    s.g[m.index(goal)]
                );
                assert!(
                    len <= octile.length + 1e-9,
                    "{goal}: {len} > {}",
                    octile.length
                );
                let exact = path_length(&any_angle(&g, start, goal).path);
                assert!(len >= exact - 1e-9, "{goal}: {len} < {exact}");
                assert_eq!((path[0], *path.last().unwrap()), (start, goal));
                for w in path.windows(2) {
                    assert!(
                        line_of_sight(&g, w[0], w[1]),
                        "{goal}: {} -> {}",
                        w[0],
                        w[1]
                    );
                }
            }
        }
        assert!(goals > 100 && bent > 20, "{goals} {bent}");
    }

    /// A blocked start or goal gives no path and no search at all, either
    /// endpoint alone.
    #[test]
    fn a_blocked_endpoint_is_not_searched() {
        let g = Grid::from_rows(&["....", ".#..", "...."]).unwrap();
        let (free, blocked) = (Cell::new(3, 2), Cell::new(1, 1));
        for (start, goal) in [(blocked, free), (free, blocked)] {
            let r = theta_star(&g, start, goal);
            assert!(r.path.is_empty(), "{start} -> {goal}: {:?}", r.path);
            assert!(r.expanded.is_empty(), "{start} -> {goal}: {:?}", r.expanded);
        }
        assert!(!theta_star(&g, Cell::new(0, 0), free).expanded.is_empty());
    }
}
