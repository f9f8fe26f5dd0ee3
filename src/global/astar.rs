//! A* on the 8-connected grid with the octile heuristic and no corner cutting
//! (Hart, Nilsson and Raphael 1968).
//!
//! A move goes to one of the eight neighbours; a diagonal move needs both
//! cells beside it free, which is the closed-square rule of DESIGN.md for unit
//! moves (see [`Grid::neighbours`]). Straight moves cost 1, diagonal moves
//! `sqrt 2`; the octile distance is an exact, consistent heuristic for this
//! graph, so the first time the goal is expanded its cost is optimal.
//!
//! [`AstarSearch`] is the fast, reusable form: the grid is turned once into a
//! byte per cell holding its passable moves ([`MoveMasks`]), and the per-query
//! arrays (cost, parent, state) are flat, indexed by cell and reused between
//! queries through a generation stamp, so a query touches only the cells it
//! visits. Open cells sit in a binary heap of packed `u128` keys: smallest `f`
//! first, ties broken towards the larger `g` (deeper cells), then the larger
//! index, which makes the search deterministic. Costs are `f64`: every path
//! cost is `a + b sqrt 2` for integers `a, b`, and two different such values
//! on a map of up to 2^28 cells differ by far more than the rounding error of
//! the sums, so the search is exactly optimal.
//!
//! [`Astar`] is the [`GlobalPlanner`]; it builds a search per call.

use std::collections::BinaryHeap;
use std::f64::consts::SQRT_2;

use crate::error::Result;
use crate::global::{GlobalPlanner, Plan, check_endpoints};
use crate::grid::{Cell, Grid, MOVES8};

/// Lengths of the moves of [`MOVES8`]: four straight moves then four diagonals.
pub const MOVE_COST: [f64; 8] = [1.0, 1.0, 1.0, 1.0, SQRT_2, SQRT_2, SQRT_2, SQRT_2];

/// The passable moves of every cell of a grid: bit `k` of a cell's byte is set
/// when move `MOVES8[k]` leaves it to a free cell without cutting a corner.
/// Blocked cells have no moves; moves off the map are never set, so following
/// a set bit never leaves the map.
#[derive(Debug, Clone)]
pub struct MoveMasks {
    width: usize,
    height: usize,
    masks: Vec<u8>,
    free: Vec<bool>,
    offsets: [isize; 8],
}

impl MoveMasks {
    /// The moves of every cell of `grid`.
    pub fn new(grid: &Grid) -> Self {
        let width = grid.width();
        let height = grid.height();
        let mut masks = vec![0u8; width * height];
        for (i, m) in masks.iter_mut().enumerate() {
            let c = grid.cell_of(i);
            if grid.is_blocked(c) {
                continue;
            }
            for (k, &(dx, dy)) in MOVES8.iter().enumerate() {
                let n = Cell::new(c.x + dx, c.y + dy);
                let ok = grid.is_free(n)
                    && (dx == 0
                        || dy == 0
                        || (grid.is_free(Cell::new(c.x + dx, c.y))
                            && grid.is_free(Cell::new(c.x, c.y + dy))));
                if ok {
                    *m |= 1 << k;
                }
            }
        }
        let w = width as isize;
        let mut offsets = [0isize; 8];
        for (o, &(dx, dy)) in offsets.iter_mut().zip(MOVES8.iter()) {
            *o = dx as isize + dy as isize * w;
        }
        MoveMasks {
            width,
            height,
            masks,
            free: grid.blocked_cells().iter().map(|&b| !b).collect(),
            offsets,
        }
    }

    /// Number of columns of the grid.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows of the grid.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of cells of the grid.
    pub fn len(&self) -> usize {
        self.masks.len()
    }

    /// True for a grid without cells (never the case for a [`Grid`]).
    pub fn is_empty(&self) -> bool {
        self.masks.is_empty()
    }

    /// The move byte of cell index `i` (row-major).
    #[inline]
    pub fn mask(&self, i: usize) -> u8 {
        self.masks[i]
    }

    /// True when cell index `i` is free.
    #[inline]
    pub fn is_free(&self, i: usize) -> bool {
        self.free[i]
    }

    /// The index offset of move `k`.
    #[inline]
    pub fn offset(&self, k: usize) -> isize {
        self.offsets[k]
    }

    /// The row-major index of a cell known to be on the map.
    #[inline]
    pub fn index(&self, c: Cell) -> usize {
        c.y as usize * self.width + c.x as usize
    }

    /// The cell of a row-major index.
    #[inline]
    pub fn cell(&self, i: usize) -> Cell {
        Cell::new((i % self.width) as i32, (i / self.width) as i32)
    }
}

/// A heap key: the largest key is the smallest `f`, then the largest `g`,
/// then the largest index. `f` and `g` are non-negative finite floats, whose
/// bit patterns order like the numbers; `g` keeps its upper 32 bits, which is
/// enough for tie-breaking (it never decides correctness).
#[inline]
pub(crate) fn heap_key(f: f64, g: f64, index: usize) -> u128 {
    (u128::from(!f.to_bits()) << 64)
        | (u128::from(g.to_bits() >> 32) << 32)
        | (index as u128 & 0xFFFF_FFFF)
}

/// The cell index of a heap key.
#[inline]
pub(crate) fn key_index(key: u128) -> usize {
    (key & 0xFFFF_FFFF) as usize
}

/// Reusable per-cell search state with generation stamps: a cell is "new" in
/// this query unless its stamp is the query's open or closed stamp, so the
/// arrays need no clearing between queries.
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    pub g: Vec<f64>,
    pub parent: Vec<u32>,
    pub stamp: Vec<u32>,
    pub open: u32,
    pub closed: u32,
    pub heap: BinaryHeap<u128>,
    pub expanded: Vec<u32>,
}

impl Scratch {
    pub fn new(cells: usize) -> Self {
        Scratch {
            g: vec![0.0; cells],
            parent: vec![0; cells],
            stamp: vec![0; cells],
            open: 0,
            closed: 1,
            heap: BinaryHeap::new(),
            expanded: Vec::new(),
        }
    }

    /// Starts a new query: fresh stamps, empty heap and expansion list.
    pub fn begin(&mut self) {
        if self.closed >= u32::MAX - 2 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.open = 0;
            self.closed = 1;
        }
        self.open = self.closed + 1;
        self.closed = self.open + 1;
        self.heap.clear();
        self.expanded.clear();
    }

    #[inline]
    pub fn is_closed(&self, i: usize) -> bool {
        self.stamp[i] == self.closed
    }

    #[inline]
    pub fn is_open(&self, i: usize) -> bool {
        self.stamp[i] == self.open
    }

    /// The parent chain from `goal` back to the first cell, reversed into a path.
    pub fn path_to(&self, masks: &MoveMasks, goal: usize) -> Vec<Cell> {
        let mut path = vec![masks.cell(goal)];
        let mut i = goal;
        // A parent chain is at most one entry per cell long; the bound guards
        // against a corrupted chain looping.
        for _ in 0..masks.len() {
            let p = self.parent[i] as usize;
            if p == i {
                break;
            }
            path.push(masks.cell(p));
            i = p;
        }
        path.reverse();
        path
    }
}

/// Octile distance between `(x, y)` and `(gx, gy)`.
#[inline]
fn octile(x: i64, y: i64, gx: i64, gy: i64) -> f64 {
    let dx = (x - gx).abs();
    let dy = (y - gy).abs();
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    hi as f64 + (SQRT_2 - 1.0) * lo as f64
}

/// A reusable A* search over one grid: build once, query many times.
#[derive(Debug, Clone)]
pub struct AstarSearch {
    masks: MoveMasks,
    scratch: Scratch,
    goal: usize,
    found: bool,
}

impl AstarSearch {
    /// A search over `grid` (precomputes the passable moves of every cell).
    pub fn new(grid: &Grid) -> Self {
        let masks = MoveMasks::new(grid);
        let scratch = Scratch::new(masks.len());
        AstarSearch {
            masks,
            scratch,
            goal: 0,
            found: false,
        }
    }

    /// The passable moves of the grid.
    pub fn masks(&self) -> &MoveMasks {
        &self.masks
    }

    /// Runs a query and returns the optimal length, or `None` when the goal is
    /// unreachable. `start` and `goal` must be free cells of the grid (see
    /// [`check_endpoints`]); a blocked or outside endpoint gives `None`.
    /// The path is then available from [`AstarSearch::path`].
    pub fn search(&mut self, start: Cell, goal: Cell) -> Option<f64> {
        self.found = false;
        let m = &self.masks;
        let s = &mut self.scratch;
        s.begin();
        let inside =
            |c: Cell| c.x >= 0 && c.y >= 0 && (c.x as usize) < m.width && (c.y as usize) < m.height;
        if !inside(start) || !inside(goal) {
            return None;
        }
        let si = m.index(start);
        let gi = m.index(goal);
        if !m.free[si] || !m.free[gi] {
            return None;
        }
        if si == gi {
            s.parent[si] = si as u32;
            s.stamp[si] = s.closed;
            s.expanded.push(si as u32);
            self.goal = gi;
            self.found = true;
            return Some(0.0);
        }
        let (gx, gy) = (i64::from(goal.x), i64::from(goal.y));
        let w = m.width;
        s.g[si] = 0.0;
        s.parent[si] = si as u32;
        s.stamp[si] = s.open;
        s.heap.push(heap_key(
            octile(i64::from(start.x), i64::from(start.y), gx, gy),
            0.0,
            si,
        ));
        while let Some(key) = s.heap.pop() {
            let i = key_index(key);
            if s.stamp[i] == s.closed {
                continue;
            }
            s.stamp[i] = s.closed;
            s.expanded.push(i as u32);
            if i == gi {
                self.goal = gi;
                self.found = true;
                return Some(s.g[i]);
            }
            let g = s.g[i];
            let x = (i % w) as i64;
            let y = (i / w) as i64;
            let mut bits = m.masks[i];
            while bits != 0 {
                let k = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let j = (i as isize + m.offsets[k]) as usize;
                let st = s.stamp[j];
                if st == s.closed {
                    continue;
                }
                let ng = g + MOVE_COST[k];
                if st != s.open || ng < s.g[j] {
                    s.g[j] = ng;
                    s.parent[j] = i as u32;
                    s.stamp[j] = s.open;
                    let (dx, dy) = MOVES8[k];
                    let h = octile(x + i64::from(dx), y + i64::from(dy), gx, gy);
                    s.heap.push(heap_key(ng + h, ng, j));
                }
            }
        }
        None
    }

    /// The path of the last successful [`AstarSearch::search`], start first;
    /// empty when it found none.
    pub fn path(&self) -> Vec<Cell> {
        if !self.found {
            return Vec::new();
        }
        self.scratch.path_to(&self.masks, self.goal)
    }

    /// The cells expanded by the last search, in expansion order.
    pub fn expanded(&self) -> impl ExactSizeIterator<Item = Cell> + '_ {
        self.scratch
            .expanded
            .iter()
            .map(|&i| self.masks.cell(i as usize))
    }

    /// Number of cells expanded by the last search.
    pub fn expanded_count(&self) -> usize {
        self.scratch.expanded.len()
    }
}

/// A* with the octile heuristic on the 8-connected grid, without corner cutting.
#[derive(Debug, Clone, Copy, Default)]
pub struct Astar;

impl GlobalPlanner for Astar {
    fn name(&self) -> &'static str {
        "astar"
    }

    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, _seed: u64) -> Result<Plan> {
        check_endpoints(grid, start, goal)?;
        let mut search = AstarSearch::new(grid);
        let found = search.search(start, goal).is_some();
        let mut plan = if found {
            Plan::from_path(search.path())
        } else {
            Plan::not_found()
        };
        plan.explored = search.expanded().collect();
        Ok(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_diagonal_and_detour() {
        let g = Grid::from_rows(&["....", "....", "...."]).unwrap();
        let p = Astar.plan(&g, Cell::new(0, 0), Cell::new(3, 2), 0).unwrap();
        assert!((p.length - (1.0 + 2.0 * SQRT_2)).abs() < 1e-12);
        // A wall with a gap at the bottom: no corner cutting around it.
        let g = Grid::from_rows(&[".#..", ".#..", "...."]).unwrap();
        let p = Astar.plan(&g, Cell::new(0, 0), Cell::new(2, 0), 0).unwrap();
        // Every diagonal past the wall would cut the corner of (1, 1): down 2,
        // right 2, up 2.
        assert!(p.found);
        assert_eq!(p.path.first(), Some(&Cell::new(0, 0)));
        assert_eq!(p.path.last(), Some(&Cell::new(2, 0)));
        for w in p.path.windows(2) {
            assert!(
                g.neighbours(w[0]).any(|(c, _)| c == w[1]),
                "{} -> {}",
                w[0],
                w[1]
            );
        }
        assert!((p.length - 6.0).abs() < 1e-12, "{}", p.length);
    }

    #[test]
    fn unreachable_and_same_cell() {
        let g = Grid::from_rows(&[".#.", "##.", "..."]).unwrap();
        let p = Astar.plan(&g, Cell::new(0, 0), Cell::new(2, 2), 0).unwrap();
        assert!(!p.found);
        assert!(p.path.is_empty());
        let p = Astar.plan(&g, Cell::new(0, 0), Cell::new(0, 0), 0).unwrap();
        assert!(p.found);
        assert_eq!(p.path, vec![Cell::new(0, 0)]);
        assert_eq!(p.length, 0.0);
        assert!(Astar.plan(&g, Cell::new(1, 0), Cell::new(2, 2), 0).is_err());
        assert!(Astar.plan(&g, Cell::new(0, 0), Cell::new(3, 2), 0).is_err());
    }

    #[test]
    fn search_is_reusable() {
        let g = Grid::from_rows(&["......", ".####.", "......"]).unwrap();
        let mut s = AstarSearch::new(&g);
        let a = s.search(Cell::new(0, 0), Cell::new(5, 2));
        let b = s.search(Cell::new(5, 2), Cell::new(0, 0));
        let c = s.search(Cell::new(0, 0), Cell::new(5, 2));
        assert_eq!(a, c);
        assert_eq!(a, b);
        assert!((a.unwrap() - 7.0).abs() < 1e-12);
        assert_eq!(s.path().len(), 8);
    }
}
