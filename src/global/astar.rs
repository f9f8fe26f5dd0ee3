//! A* on the 8-connected grid with the octile heuristic and no corner cutting
//! (Hart, Nilsson and Raphael 1968).
//!
//! A move goes to one of the eight neighbours; a diagonal move needs both
//! cells beside it free, which is the closed-square rule of docs/design.md for unit
//! moves (see [`Grid::neighbours`]). Straight moves cost 1, diagonal moves
//! `sqrt 2`; the octile distance is an exact, consistent heuristic for this
//! graph, so the first time the goal is expanded its cost is optimal.
//!
//! [`AstarSearch`] is the fast, reusable form:
//!
//! - the grid is turned once into a byte per cell holding its passable moves
//!   ([`MoveMasks`]), so the inner loop has no bounds or corner tests;
//! - the per-cell state (cost, parent and the move that reached it, a stamp)
//!   is one flat array reused between queries through a generation stamp, so
//!   a query touches only the cells it visits;
//! - moves into the parent or into a cell the parent reaches by one move are
//!   skipped: such a relaxation can never improve (see `SKIP`);
//! - a child whose `f` equals the current minimum goes on a stack served
//!   first (ties, depth first); the others go to a ring of `f` buckets, 1/64
//!   cell wide, each sorted when it becomes the current one (`RingQueue`):
//!   the open `f` values of a consistent heuristic with moves
//!   of at most `sqrt 2` always lie within `2 sqrt 2` of the minimum.
//!
//! Costs are `f64`. Every path cost is `a + b sqrt 2` for integers `a, b`;
//! two different such values differ by about `1 / (4 sqrt 2 n)` or more for
//! paths of `n` cells, far more than the rounding of the sums for paths up to
//! about `10^5` cells, so the search is exactly optimal (integer costs such
//! as 100/141 are not: they can prefer a path that is in fact longer).
//! Ties are broken by cell index, so the search is deterministic.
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
        let blocked = grid.blocked_cells();
        // The free cells with a border of blocked ones, so that every
        // neighbour of a map cell is an entry: no bounds or corner tests.
        let pw = width + 2;
        let mut pad = vec![false; pw * (height + 2)];
        for (row, cells) in pad[pw..]
            .chunks_exact_mut(pw)
            .zip(blocked.chunks_exact(width))
        {
            for (p, &b) in row[1..=width].iter_mut().zip(cells) {
                *p = !b;
            }
        }
        let po: [isize; 8] = std::array::from_fn(|k| {
            let (dx, dy) = MOVES8[k];
            dx as isize + dy as isize * pw as isize
        });
        let mut masks = vec![0u8; width * height];
        for (y, row) in masks.chunks_exact_mut(width).enumerate() {
            for (x, m) in row.iter_mut().enumerate() {
                let p = (y + 1) * pw + x + 1;
                if !pad[p] {
                    continue;
                }
                let free = |k: usize| u8::from(pad[(p as isize + po[k]) as usize]);
                // MOVES8: east, south, west, north, then the diagonals
                // between east and south, west and south, west and north,
                // east and north; a diagonal needs both straight cells free.
                let (e, s, w, n) = (free(0), free(1), free(2), free(3));
                *m = e
                    | s << 1
                    | w << 2
                    | n << 3
                    | (free(4) & e & s) << 4
                    | (free(5) & w & s) << 5
                    | (free(6) & w & n) << 6
                    | (free(7) & e & n) << 7;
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
            free: blocked.iter().map(|&b| !b).collect(),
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

/// Relative tolerance under which two `f` values count as equal (a tie).
/// Distinct path costs `a + b sqrt 2` differ by far more on maps whose paths
/// are shorter than about 10^5 cells; rounding of the sums stays far below it.
/// Taking a tie for a difference only costs speed, never optimality.
const TIE_TOLERANCE: f64 = 1e-12;

/// Octile distance between `(x, y)` and `(gx, gy)`.
#[inline]
fn octile(x: i64, y: i64, gx: i64, gy: i64) -> f64 {
    let dx = (x - gx).abs();
    let dy = (y - gy).abs();
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    hi as f64 + (SQRT_2 - 1.0) * lo as f64
}

/// Bits of [`Node::parent`] that hold the parent index (maps have at most
/// `2^28` cells, [`crate::grid::MAX_CELLS`]); the top four hold the move that
/// reached the cell, [`NO_MOVE`] for the start.
const PARENT_MASK: u32 = (1 << 28) - 1;
/// The "move" of the start cell, which has no parent.
const NO_MOVE: u32 = 8;

/// `SKIP[k][mask]`: the moves from a cell reached by move `k` from a parent
/// whose move byte is `mask` that can never be the last move of a shortest
/// path, because the parent reaches their target more cheaply another way:
///
/// - the parent itself, or a cell the parent reaches by one move (at most
///   `sqrt 2`, less than the two moves of at least 2 through this cell);
/// - after a diagonal entry, the cell two straight steps from the parent
///   beside this one (cost 2, less than the two diagonals `2 sqrt 2`; the
///   middle cell is free, as the diagonal entry did not cut a corner).
///
/// This cell's cost and the parent's are optimal when it is expanded, so
/// A* stays exact: the last move of some shortest path to every cell is kept.
const SKIP: [[u8; 256]; 8] = skip_table();

const fn skip_table() -> [[u8; 256]; 8] {
    let mut t = [[0u8; 256]; 8];
    let mut k_in = 0;
    while k_in < 8 {
        let (ax, ay) = MOVES8[k_in];
        let mut mask = 0;
        while mask < 256 {
            let mut skip = 0u8;
            let mut k = 0;
            while k < 8 {
                let (bx, by) = MOVES8[k];
                let (nx, ny) = (ax + bx, ay + by);
                // Two straight steps from the parent through a cell other
                // than this one (cost 2) beat two diagonals (cost 2 sqrt 2).
                let detour = ((nx == 0 && ny.abs() == 2) || (ny == 0 && nx.abs() == 2))
                    && ax != 0
                    && ay != 0;
                if nx == 0 && ny == 0 {
                    skip |= 1 << k;
                } else if detour {
                    let (hx, hy) = (nx / 2, ny / 2);
                    let mut m = 0;
                    while m < 8 {
                        if MOVES8[m].0 == hx && MOVES8[m].1 == hy && (mask >> m) & 1 == 1 {
                            skip |= 1 << k;
                        }
                        m += 1;
                    }
                } else if nx.abs() <= 1 && ny.abs() <= 1 {
                    let mut m = 0;
                    while m < 8 {
                        if MOVES8[m].0 == nx && MOVES8[m].1 == ny && (mask >> m) & 1 == 1 {
                            skip |= 1 << k;
                        }
                        m += 1;
                    }
                }
                k += 1;
            }
            t[k_in][mask] = skip;
            mask += 1;
        }
        k_in += 1;
    }
    t
}

/// Buckets per cell of `f` in [`RingQueue`].
const BUCKETS_PER_CELL: f64 = 64.0;
/// Buckets in the ring of [`RingQueue`]: more than the `f` range of the open
/// list (`2 sqrt 2` cells, see there) times [`BUCKETS_PER_CELL`].
const RING: usize = 256;

/// The open list of [`AstarSearch`]: a ring of `f` buckets (1/64 cell wide),
/// the current one sorted.
///
/// With a consistent heuristic the `f` taken from the open list never
/// decreases, and a cell pushed while expanding a cell of `f = F` has
/// `f <= F + 2 max(move) = F + 2 sqrt 2` (the move adds its cost to `g` and at
/// most its cost to `h`). So every open `f` lies in `[F, F + 2 sqrt 2]`,
/// which spans 182 buckets, fewer than the ring's 256: bucket numbers never
/// alias. Within the current bucket the cells leave in order of `f` (to
/// about `4e-12` cells, see [`RingQueue::push`]) then of index, as from one
/// binary heap: a bucket is sorted when it becomes the current one and served
/// from its end, and the few cells pushed into the current bucket after that
/// (an `f` within 1/64 cell of the minimum, not equal to it) wait in a small
/// heap beside it; a pop takes the larger key of the two. Sorting a bucket
/// once costs less than a heap's sift at every pop, and the keys leave in
/// the same order.
#[derive(Debug, Clone)]
struct RingQueue {
    buckets: Vec<Vec<u64>>,
    /// The current bucket, sorted ascending: its largest key is last.
    sorted: Vec<u64>,
    /// Keys pushed into the current bucket after it was sorted.
    late: BinaryHeap<u64>,
    /// Bit `r` is set when ring slot `r` holds a key: the next bucket is
    /// found by a bit scan, not by testing every empty slot.
    occupied: [u64; RING / 64],
    current_bucket: u64,
    pending: usize,
}

impl RingQueue {
    fn new() -> Self {
        RingQueue {
            buckets: vec![Vec::new(); RING],
            sorted: Vec::new(),
            late: BinaryHeap::new(),
            occupied: [0; RING / 64],
            current_bucket: 0,
            pending: 0,
        }
    }

    /// The bucket of `f >= 0` (the conversion through `i64` is the same
    /// truncation as to `u64` for such values, and cheaper).
    #[inline(always)]
    fn bucket_of(f: f64) -> u64 {
        (f * BUCKETS_PER_CELL) as i64 as u64
    }

    /// Empties the queue and starts its buckets at `f`.
    fn reset(&mut self, f: f64) {
        if self.pending > 0 {
            self.buckets.iter_mut().for_each(Vec::clear);
        }
        self.occupied = [0; RING / 64];
        self.sorted.clear();
        self.late.clear();
        self.pending = 0;
        self.current_bucket = Self::bucket_of(f);
    }

    /// Queues cell `index` at `f`. The key is the position of `f` inside
    /// its bucket in units of `2^-32` bucket (about `4e-12` cells, far finer
    /// than the gap between two distinct path costs), inverted so that the
    /// largest key is the smallest `f`, then the cell index (ties in `f`).
    #[inline(always)]
    fn push(&mut self, f: f64, index: usize) {
        let scaled = f * BUCKETS_PER_CELL;
        let bi = scaled as i64;
        let b = bi as u64;
        // `bi as f64` is `b as f64` (b < 2^53) without the unsigned conversion.
        if b <= self.current_bucket {
            // At or (by rounding only) below the current bucket.
            let frac = if b == self.current_bucket {
                scaled - bi as f64
            } else {
                0.0
            };
            self.late.push(Self::key(frac, index));
        } else {
            let r = (b % RING as u64) as usize;
            self.buckets[r].push(Self::key(scaled - bi as f64, index));
            self.occupied[r / 64] |= 1 << (r % 64);
            self.pending += 1;
        }
    }

    /// The key of a cell at `frac` (in `[0, 1)`) of its bucket.
    #[inline(always)]
    fn key(frac: f64, index: usize) -> u64 {
        let q = ((frac * 4_294_967_296.0) as i64 as u64).min(u64::from(u32::MAX));
        ((u64::from(u32::MAX) - q) << 32) | (index as u64 & 0xFFFF_FFFF)
    }

    /// The cell index with the smallest `f`, or `None` when empty.
    #[inline(always)]
    fn pop(&mut self) -> Option<usize> {
        loop {
            let key = match (self.sorted.last(), self.late.peek()) {
                (Some(&a), Some(&b)) if b > a => self.late.pop(),
                (Some(_), _) => self.sorted.pop(),
                (None, Some(_)) => self.late.pop(),
                (None, None) => None,
            };
            if let Some(k) = key {
                return Some((k & 0xFFFF_FFFF) as usize);
            }
            if !self.advance() {
                return None;
            }
        }
    }

    /// Makes the next non-empty bucket the current one (the current one is
    /// empty); false when no cell is queued.
    #[inline(never)]
    fn advance(&mut self) -> bool {
        if self.pending == 0 {
            return false;
        }
        // The first occupied slot after the current one, in ring order
        // (the current slot last): the five words from the current one's,
        // the first shifted past the current slot, the last whole.
        let cur = (self.current_bucket % RING as u64) as usize;
        let mut pos = (cur + 1) % RING;
        for _ in 0..=RING / 64 {
            let word = self.occupied[pos / 64] >> (pos % 64);
            if word != 0 {
                let r = pos + word.trailing_zeros() as usize;
                let ahead = (r + RING - cur - 1) % RING + 1;
                self.current_bucket += ahead as u64;
                self.occupied[r / 64] &= !(1 << (r % 64));
                self.pending -= self.buckets[r].len();
                // `sorted` is empty: it takes the bucket and hands its
                // buffer to the bucket.
                std::mem::swap(&mut self.sorted, &mut self.buckets[r]);
                self.sorted.sort_unstable();
                return true;
            }
            pos = (pos / 64 + 1) * 64 % RING;
        }
        // Not reachable while `pending` counts the bucket contents.
        false
    }
}

/// A reusable A* search over one grid: build once, query many times.
#[derive(Debug, Clone)]
pub struct AstarSearch {
    masks: MoveMasks,
    nodes: Vec<Node>,
    open_stamp: u32,
    closed_stamp: u32,
    open: RingQueue,
    lane: Vec<u32>,
    expanded: Vec<u32>,
    goal: usize,
    found: bool,
}

/// The search state of one cell, kept together so that one access brings all
/// of it: cost, parent index and the stamp of the query that last touched it.
#[derive(Debug, Clone, Copy, Default)]
struct Node {
    g: f64,
    parent: u32,
    stamp: u32,
}

impl AstarSearch {
    /// A search over `grid` (precomputes the passable moves of every cell).
    pub fn new(grid: &Grid) -> Self {
        let masks = MoveMasks::new(grid);
        let nodes = vec![Node::default(); masks.len()];
        AstarSearch {
            masks,
            nodes,
            open_stamp: 0,
            closed_stamp: 1,
            open: RingQueue::new(),
            lane: Vec::new(),
            expanded: Vec::new(),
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
        if self.closed_stamp >= u32::MAX - 2 {
            self.nodes.iter_mut().for_each(|n| n.stamp = 0);
            self.closed_stamp = 1;
        }
        self.open_stamp = self.closed_stamp + 1;
        self.closed_stamp = self.open_stamp + 1;
        let (open_stamp, closed_stamp) = (self.open_stamp, self.closed_stamp);
        self.lane.clear();
        self.expanded.clear();
        let m = &self.masks;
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
        let nodes = &mut self.nodes;
        nodes[si] = Node {
            g: 0.0,
            parent: si as u32 | (NO_MOVE << 28),
            stamp: open_stamp,
        };
        let (gx, gy) = (i64::from(goal.x), i64::from(goal.y));
        let w = m.width as u32;
        let f0 = octile(i64::from(start.x), i64::from(start.y), gx, gy);
        let open = &mut self.open;
        let lane = &mut self.lane;
        let expanded = &mut self.expanded;
        open.reset(f0);
        open.push(f0, si);
        // `level` is the f of the last cell taken from the open list. A child
        // whose f equals it (up to rounding) is a minimum of the open list
        // too, so it goes on the `lane` stack, which is served first: cheaper
        // than the queue, and depth-first among ties.
        let mut level = f0;
        let mut from_queue = false;
        loop {
            let i = if let Some(i) = lane.pop() {
                i as usize
            } else if let Some(i) = open.pop() {
                if nodes[i].stamp == closed_stamp {
                    continue;
                }
                from_queue = true;
                i
            } else {
                break;
            };
            let node = &mut nodes[i];
            if node.stamp == closed_stamp {
                continue;
            }
            let x = i64::from(i as u32 % w);
            let y = i64::from(i as u32 / w);
            if from_queue {
                level = node.g + octile(x, y, gx, gy);
                from_queue = false;
            }
            node.stamp = closed_stamp;
            let g = node.g;
            let via = (node.parent >> 28) as usize;
            let parent = (node.parent & PARENT_MASK) as usize;
            expanded.push(i as u32);
            if i == gi {
                self.goal = gi;
                self.found = true;
                return Some(g);
            }
            let tie = level + TIE_TOLERANCE * (1.0 + level);
            let mut bits = m.masks[i];
            if via < 8 {
                bits &= !SKIP[via][m.masks[parent] as usize];
            }
            while bits != 0 {
                let k = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let j = (i as isize + m.offsets[k]) as usize;
                let n = &mut nodes[j];
                // The cost to beat: g when open, -1 when closed (never beaten),
                // infinity when not seen in this query. Selects, not branches.
                let seen = if n.stamp == closed_stamp {
                    -1.0
                } else {
                    f64::INFINITY
                };
                let to_beat = if n.stamp == open_stamp { n.g } else { seen };
                let ng = g + MOVE_COST[k];
                if ng < to_beat {
                    *n = Node {
                        g: ng,
                        parent: i as u32 | ((k as u32) << 28),
                        stamp: open_stamp,
                    };
                    let (dx, dy) = MOVES8[k];
                    let f = ng + octile(x + i64::from(dx), y + i64::from(dy), gx, gy);
                    if f <= tie {
                        lane.push(j as u32);
                    } else {
                        open.push(f, j);
                    }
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
        let mut path = vec![self.masks.cell(self.goal)];
        let mut i = self.goal;
        // A parent chain has at most one entry per cell; the bound guards
        // against a loop.
        for _ in 0..self.nodes.len() {
            let p = (self.nodes[i].parent & PARENT_MASK) as usize;
            if p == i {
                break;
            }
            path.push(self.masks.cell(p));
            i = p;
        }
        path.reverse();
        path
    }

    /// The cells expanded by the last search, in expansion order.
    pub fn expanded(&self) -> impl ExactSizeIterator<Item = Cell> + '_ {
        self.expanded.iter().map(|&i| self.masks.cell(i as usize))
    }

    /// Number of cells expanded by the last search.
    pub fn expanded_count(&self) -> usize {
        self.expanded.len()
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

    /// The registry and the records know the planner by this name.
    #[test]
    fn the_planner_is_named_astar() {
        assert_eq!(Astar.name(), "astar");
    }

    /// On an open map many cells share a bucket of the queue (ties of f):
    /// every one is still expanded in its turn, and the path is the octile
    /// optimum, corner to corner both ways.
    #[test]
    fn an_open_map_of_many_ties_is_searched_to_its_optimum() {
        let rows = vec![".".repeat(40); 30];
        let g = Grid::from_rows(&rows).unwrap();
        for (s, t) in [
            (Cell::new(0, 0), Cell::new(39, 29)),
            (Cell::new(39, 0), Cell::new(0, 29)),
            (Cell::new(0, 15), Cell::new(39, 14)),
        ] {
            let p = Astar.plan(&g, s, t, 0).unwrap();
            assert!(p.found, "{s:?} -> {t:?}");
            let (dx, dy) = ((t.x - s.x).abs() as f64, (t.y - s.y).abs() as f64);
            let octile = dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy);
            assert!((p.length - octile).abs() < 1e-9, "{} vs {octile}", p.length);
        }
    }

    /// From inside a cup that opens away from the goal the search floods
    /// the cup through many buckets of rising f before it gets out: the
    /// goal is still found, by a path no shorter than going round the cup
    /// and as long as the same search finds from the goal.
    #[test]
    fn a_search_out_of_a_cup_goes_through_many_buckets() {
        let mut rows = vec![".".repeat(60); 40];
        for (y, row) in rows.iter_mut().enumerate() {
            let mut r: Vec<u8> = row.clone().into_bytes();
            if y == 5 || y == 34 {
                r[10..=45].fill(b'#');
            } else if (5..=34).contains(&y) {
                r[45] = b'#';
            }
            *row = String::from_utf8(r).unwrap();
        }
        let g = Grid::from_rows(&rows).unwrap();
        let (inside, outside) = (Cell::new(40, 20), Cell::new(55, 20));
        let there = Astar.plan(&g, inside, outside, 0).unwrap();
        let back = Astar.plan(&g, outside, inside, 0).unwrap();
        assert!(there.found && back.found);
        // Out through the mouth (x <= 9: at least 31), past the cup's far
        // wall (x >= 46: 37 more) and to the goal from a row outside the
        // cup (16 more); the search from the goal agrees.
        assert!(there.length > 84.0, "{}", there.length);
        assert!((there.length - back.length).abs() < 1e-9);
        assert!(there.explored.len() > 500, "{}", there.explored.len());
    }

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

    /// An endpoint just past the last row or column, or before the first,
    /// is not a cell of the grid: no path.
    #[test]
    fn search_of_an_endpoint_off_the_grid_is_none() {
        let g = Grid::new(3, 3).unwrap();
        let mut s = AstarSearch::new(&g);
        let inside = Cell::new(1, 1);
        for off in [
            Cell::new(0, 3),
            Cell::new(3, 0),
            Cell::new(2, 3),
            Cell::new(-1, 0),
            Cell::new(0, -1),
        ] {
            assert_eq!(s.search(inside, off), None, "{off}");
            assert_eq!(s.search(off, inside), None, "{off}");
            assert!(s.path().is_empty());
        }
        assert!(s.search(inside, Cell::new(2, 2)).is_some());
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

    /// The largest key is the smallest `f`, then the largest `g`, then the
    /// largest index, and the index reads back.
    #[test]
    fn heap_keys_order_by_f_then_g_then_index() {
        let k = heap_key(2.5, 1.25, 42);
        assert_eq!(key_index(k), 42);
        assert!(heap_key(2.0, 1.25, 42) > k && heap_key(3.0, 1.25, 42) < k);
        assert!(heap_key(2.5, 1.5, 42) > k && heap_key(2.5, 1.0, 42) < k);
        assert!(heap_key(2.5, 1.25, 43) > k && heap_key(2.5, 1.25, 41) < k);
        assert!(heap_key(2.0, 0.0, 0) > heap_key(2.5, 2.0, 99));
    }

    /// Children whose `f` equals the last one taken are served first,
    /// depth-first: on an open map the search expands only its path's
    /// cells, and of the equal-cost paths keeps the one found first.
    #[test]
    fn ties_are_served_depth_first_and_the_first_path_found_is_kept() {
        let g = Grid::new(12, 9).unwrap();
        let mut s = AstarSearch::new(&g);
        // (start, goal, diagonal steps first, then straight ones)
        for (a, b, diagonals) in [
            ((0, 0), (11, 5), 5),
            ((2, 7), (9, 1), 6),
            ((0, 4), (11, 4), 0),
            ((3, 3), (5, 4), 1),
        ] {
            let (a, b) = (Cell::new(a.0, a.1), Cell::new(b.0, b.1));
            let d = s.search(a, b).unwrap();
            let (dx, dy) = ((b.x - a.x).signum(), (b.y - a.y).signum());
            let want: Vec<Cell> = (0..=diagonals)
                .map(|k| Cell::new(a.x + k * dx, a.y + k * dy))
                .chain((diagonals + 1..=(b.x - a.x).abs()).map(|k| Cell::new(a.x + k * dx, b.y)))
                .collect();
            assert_eq!(s.path(), want, "{a} -> {b}");
            assert_eq!(s.expanded_count(), want.len(), "{a} -> {b}");
            let straight = f64::from((b.x - a.x).abs() - diagonals);
            assert!((d - (straight + f64::from(diagonals) * SQRT_2)).abs() < 1e-12);
        }
    }

    #[test]
    fn move_masks_keep_the_grid_size() {
        let m = MoveMasks::new(&Grid::new(7, 5).unwrap());
        assert_eq!((m.width(), m.height(), m.len()), (7, 5, 35));
        assert_eq!(m.index(Cell::new(3, 2)), 17);
        assert_eq!(m.cell(17), Cell::new(3, 2));
    }

    /// Every cell's move byte holds exactly the moves of
    /// [`Grid::neighbours`] (no corner cutting, nothing off the map), on
    /// seeded random maps of 1 x 1 to 9 x 7 cells.
    #[test]
    fn move_masks_are_the_grids_neighbours() {
        use rand::RngExt;
        let mut rng = crate::rng::rng_from_seed(24);
        for (w, h) in [(1, 1), (1, 5), (6, 1), (2, 2), (9, 7), (7, 9), (5, 5)] {
            for _ in 0..20 {
                let mut g = Grid::new(w, h).unwrap();
                for i in 0..w * h {
                    if rng.random::<f64>() < 0.3 {
                        g.set_blocked(g.cell_of(i), true);
                    }
                }
                let m = MoveMasks::new(&g);
                for i in 0..w * h {
                    let c = g.cell_of(i);
                    let mut want = 0u8;
                    if g.is_free(c) {
                        for (n, _) in g.neighbours(c) {
                            let k = MOVES8
                                .iter()
                                .position(|&(dx, dy)| (c.x + dx, c.y + dy) == (n.x, n.y))
                                .unwrap();
                            want |= 1 << k;
                        }
                    }
                    assert_eq!(m.mask(i), want, "{w} x {h}, cell {c}");
                    assert_eq!(m.is_free(i), g.is_free(c));
                }
            }
        }
    }

    #[test]
    fn a_new_query_forgets_the_open_and_closed_cells_of_the_last() {
        let mut s = Scratch::new(4);
        s.begin();
        s.stamp[1] = s.closed;
        s.stamp[2] = s.open;
        assert!(s.is_closed(1) && !s.is_open(1));
        assert!(s.is_open(2) && !s.is_closed(2));
        s.begin();
        for i in 0..4 {
            assert!(!s.is_closed(i) && !s.is_open(i), "{i}");
        }
    }

    #[test]
    fn octile_is_the_open_grid_distance() {
        assert!((octile(0, 0, 3, 2) - (1.0 + 2.0 * SQRT_2)).abs() < 1e-12);
        assert_eq!(octile(5, 1, 1, 1), 4.0);
        assert_eq!(octile(2, 7, 2, 7), 0.0);
        let g = Grid::new(6, 5).unwrap();
        let mut s = AstarSearch::new(&g);
        for (x, y) in [(0, 0), (5, 4), (2, 4), (5, 1)] {
            let d = s.search(Cell::new(x, y), Cell::new(1, 1)).unwrap();
            assert!(
                (d - octile(x.into(), y.into(), 1, 1)).abs() < 1e-12,
                "({x}, {y})"
            );
        }
    }

    /// The queue pops the smallest `f` first inside a later bucket as in
    /// the current one, whatever the order of the pushes and the indices.
    #[test]
    fn the_ring_queue_pops_in_order_of_f_inside_a_bucket() {
        let mut q = RingQueue::new();
        q.reset(0.0);
        // 1.001 and 1.003 share bucket 64; 0.0001 and 0.0002 bucket 0.
        q.push(1.001, 5);
        q.push(1.003, 7);
        q.push(0.0002, 3);
        q.push(0.0001, 9);
        let order: Vec<usize> = std::iter::from_fn(|| q.pop()).collect();
        assert_eq!(order, vec![9, 3, 5, 7]);
    }

    /// Pushes and pops as A* makes them (every `f` pushed lies within
    /// `2 sqrt 2` of the last popped one), through many turns of the ring:
    /// the keys leave in the order of one heap over (bucket, key), whether
    /// they wait in a later bucket or join the current one.
    #[test]
    fn the_ring_queue_pops_as_one_heap_across_buckets_and_turns() {
        use rand::RngExt;
        use std::cmp::Reverse;
        let mut rng = crate::rng::rng_from_seed(7);
        let mut q = RingQueue::new();
        let mut reference = BinaryHeap::new();
        let start = 0.3;
        q.reset(start);
        let mut floor = start;
        let mut pushed = 0usize;
        let mut popped = 0usize;
        while popped < 20_000 {
            for _ in 0..rng.random_range(0..4) {
                // Exact ties with the floor now and then.
                let f = if rng.random::<f64>() < 0.1 {
                    floor
                } else {
                    floor + rng.random::<f64>() * 2.0 * SQRT_2
                };
                let index = rng.random_range(0..1000usize);
                q.push(f, index);
                let scaled = f * BUCKETS_PER_CELL;
                let b = scaled as u64;
                reference.push((
                    Reverse(b),
                    RingQueue::key(scaled - b as f64, index),
                    f.to_bits(),
                ));
                pushed += 1;
            }
            let got = q.pop();
            let want = reference.pop();
            assert_eq!(
                got,
                want.map(|(_, k, _)| (k & 0xFFFF_FFFF) as usize),
                "pop {popped}"
            );
            if let Some((_, _, f)) = want {
                floor = f64::from_bits(f);
                popped += 1;
            } else {
                floor += 1.0;
                q.reset(floor);
            }
        }
        assert!(
            floor > 20.0,
            "{floor}: the ring (4 cells) turned fewer times than meant"
        );
        assert!(pushed >= popped);
    }

    /// A diagonal then a straight step, beside a blocked cell that forbids
    /// the diagonal of the other order (a corner cut): the only shortest path.
    #[test]
    fn a_diagonal_then_a_straight_step_past_a_blocked_corner() {
        let g = Grid::from_rows(&["...", "...", "#.."]).unwrap();
        let p = Astar.plan(&g, Cell::new(0, 0), Cell::new(1, 2), 0).unwrap();
        assert!((p.length - (1.0 + SQRT_2)).abs() < 1e-12, "{}", p.length);
        assert_eq!(
            p.path,
            vec![Cell::new(0, 0), Cell::new(1, 1), Cell::new(1, 2)]
        );
        let g = Grid::from_rows(&["..#", "...", "..."]).unwrap();
        let p = Astar.plan(&g, Cell::new(0, 0), Cell::new(2, 1), 0).unwrap();
        assert!((p.length - (1.0 + SQRT_2)).abs() < 1e-12, "{}", p.length);
    }

    /// The moves `SKIP` drops after entering a cell by a move from a parent
    /// with a given move byte: back to the parent, onto a cell the parent
    /// reaches in one move, and after a diagonal entry onto the cell two
    /// straight steps from the parent past a middle cell the parent reaches;
    /// nothing else. (Moves: 0 east, 1 south, 2 west, 3 north, 4 (1, 1),
    /// 5 (-1, 1), 6 (-1, -1), 7 (1, -1).)
    #[test]
    fn the_skip_table_drops_the_moves_the_parent_makes_shorter() {
        let bits = |ks: &[usize]| ks.iter().fold(0u8, |b, &k| b | 1 << k);
        // Entered east: back west, and south, north and the two diagonals
        // west, onto the parent's neighbours; no detour after a straight entry.
        assert_eq!(SKIP[0][0xFF], bits(&[1, 2, 3, 5, 6]));
        // Entered by (1, 1): back, west and north onto the parent's south and
        // east neighbours, and the detours (1, -1) to (2, 0) and (-1, 1) to
        // (0, 2) of the parent.
        assert_eq!(SKIP[4][0xFF], bits(&[2, 3, 5, 6, 7]));
        // The parent moves only east: the detour through its east neighbour
        // and the step onto it stay dropped, the others are taken.
        assert_eq!(SKIP[4][usize::from(bits(&[0]))], bits(&[3, 6, 7]));
        // Entered by (1, -1): back, south and west onto the parent's east
        // and north neighbours, and the detours (1, 1) to (2, 0) and
        // (-1, -1) to (0, -2).
        assert_eq!(SKIP[7][0xFF], bits(&[1, 2, 4, 5, 6]));
        // A parent without moves leaves only the way back dropped.
        for (k_in, back) in [
            (0, 2),
            (1, 3),
            (2, 0),
            (3, 1),
            (4, 6),
            (5, 7),
            (6, 4),
            (7, 5),
        ] {
            assert_eq!(SKIP[k_in][0], 1 << back, "entry {k_in}");
        }
    }
}
