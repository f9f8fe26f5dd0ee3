//! The colony on the **field graph**: the paper's ant rules (Eq. 1-8) on the
//! 8-connected cell graph, with each ant guided by a precomputed distance
//! field and the pheromone stored only for the cells ants visit.
//!
//! The cell-graph engine of [`aco`](crate::global::aco) (`graph = "cells"`)
//! is the paper's reading for the paper's maps: its heuristic (Eq. 2, the
//! straight-line distance to the goal) leads ants into every dead end of a
//! large map, and its pheromone matrix and per-iteration weight cache cover
//! every cell. On a 512 x 512 map that is seconds to minutes a plan and
//! paths 1.5-2.9 x the optimum. The field graph (`graph = "field"`) keeps
//! every rule of the paper and changes two things:
//!
//! * **Eq. 2 on the geodesic distance.** `D(j)` is the exact shortest
//!   8-connected (octile, no corner cutting) distance from cell j to the goal,
//!   computed once per plan by Dijkstra's algorithm from the goal
//!   ([`goal_distance_field`]). A move i -> j lengthens the shortest remaining
//!   route by its excess `e_ij = d_ij + D(j) - D(i) >= 0`, and the heuristic
//!   is `eta_ij = 1 / (1 + e_ij)`: 1 on every move of a shortest route,
//!   smaller the more a move costs. Eq. 1 is unchanged,
//!   `p_ij ~ tau_ij^alpha eta_ij^beta`. Cells the goal cannot be reached from
//!   are never entered.
//! * **Pheromone where ants walk.** A cell gets its 8 pheromone values (laid
//!   by the variant's initial rule: uniform `tau0`, Eq. 5 or the elitist
//!   corridor) the first time an ant stands on it. Evaporation (Eq. 3) and the
//!   IACO bounds are applied lazily: a cell's values are brought up to date
//!   when they are read or deposited on, which gives the same values as
//!   evaporating every edge every iteration (clamping a decreasing value at
//!   `tau_min` commutes with the next evaporation), up to rounding.
//!
//! Everything else is the engine's: the tabu list, the stuck rule and step
//! budget, the deposits of Eq. 4 and Eq. 6, Eq. 7-8's adaptive factors, the
//! elitist deposit, the turn penalty and the 2.1.4 pruning of each
//! iteration's shortest distinct walks. One plan costs one Dijkstra over the
//! map plus `ants x iterations` walks whose length is the route's, not the
//! map's; memory is 14 bytes per map cell (move masks, field, row index)
//! plus `20 + 28 k` bytes per visited cell of `k` moves (pheromone, weight,
//! Eq. 2's `ln(1 + e_ij)` and the neighbour's row per move), which an ant's
//! walk and an iteration's weights read instead of the map-sized arrays.

use rand::RngExt;

use crate::error::Result;
use crate::global::aco::{InitialPheromone, Variant};
use crate::global::aco_elitist::corridor_value;
use crate::global::aco_params::{AcoParams, StuckRule};
use crate::global::astar::{MOVE_COST, MoveMasks};
use crate::global::colony::{AntGraph, Walk, run_iterations};
use crate::global::{Plan, iaco, prune};
use crate::grid::{Cell, Grid, MOVES8};
use crate::rng::ProjectRng;

/// The exact shortest 8-connected distance (straight 1, diagonal sqrt 2, no
/// corner cutting) from every cell to `goal`, row-major; `f64::INFINITY` for
/// blocked cells and cells the goal is not reachable from.
///
/// Dijkstra's algorithm from the goal (the moves of [`MoveMasks`] are
/// symmetric) on a bucket queue of unit width (Dial's algorithm): bucket `k`
/// holds the cells whose label lies in `[k, k + 1)`. A move costs at least 1,
/// so a cell of bucket `k` lowers labels only into buckets `k + 1` and
/// `k + 2`: when bucket `k` is taken its labels are final, in any order.
/// Every label is the floating-point fixed point
/// `D(j) = min_i fl(D(i) + d_ij)`, which is unique (the predecessor of a
/// label is strictly smaller), so any exact order of relaxation gives the
/// same bits; `tests/field_graph.rs` checks them against a binary-heap
/// Dijkstra.
pub fn goal_distance_field(masks: &MoveMasks, goal: usize) -> Vec<f64> {
    let n = masks.len();
    let mut d = vec![f64::INFINITY; n];
    if goal >= n || !masks.is_free(goal) {
        return d;
    }
    d[goal] = 0.0;
    // Three buckets in rotation: k, k + 1 and k + 2. A cell is queued in the
    // bucket of its label when that bucket changes; an entry whose cell has
    // since moved to an earlier bucket is stale and skipped.
    let mut buckets: [Vec<u32>; 3] = Default::default();
    buckets[0].push(goal as u32);
    let mut k = 0usize;
    while buckets.iter().any(|b| !b.is_empty()) {
        let current = std::mem::take(&mut buckets[k % 3]);
        for &c in &current {
            let i = c as usize;
            let di = d[i];
            if di as usize != k {
                continue;
            }
            let mut m = masks.mask(i);
            while m != 0 {
                let s = m.trailing_zeros() as usize;
                m &= m - 1;
                let j = (i as isize + masks.offset(s)) as usize;
                let nd = di + MOVE_COST[s];
                let old = d[j];
                if nd < old {
                    d[j] = nd;
                    let b = nd as usize;
                    if !(old.is_finite() && old as usize == b) {
                        buckets[b % 3].push(j as u32);
                    }
                }
            }
        }
        let mut current = current;
        current.clear();
        buckets[k % 3] = current;
        k += 1;
    }
    d
}

/// A visited cell's record. Its `k` moves (the set bits of its move mask,
/// in slot order of [`MOVES8`]) have their pheromone at
/// `pool[3 link .. 3 link + k]`, their Eq. 1 weights for one iteration at
/// `pool[3 link + k .. 3 link + 2 k]`, the logarithm of Eq. 2's denominator,
/// `ln(1 + e_ij)`, at `pool[3 link + 2 k .. 3 link + 3 k]` (infinite for a
/// move into a cell the goal cannot be reached from) and the rows of the
/// cells they lead to at `links[link .. link + k]`. A cell of a one-cell
/// corridor stores 2 moves, not 8.
#[derive(Debug, Clone, Copy)]
struct Row {
    /// Where the row's links start (a grid has at most 2^28 cells of 8
    /// moves: below 2^31).
    link: u32,
    /// The map cell.
    cell: u32,
    /// The number of moves `k`.
    moves: u32,
    /// Pheromone updates (Eq. 3) applied to the row's pheromone.
    updates: u32,
    /// The iteration the weights were computed for (0: never).
    weight_stamp: u32,
}

/// No row yet.
const NO_ROW: u32 = u32::MAX;

/// The rank of move `slot` among the moves of `mask`.
#[inline]
fn rank(mask: u8, slot: usize) -> usize {
    (u32::from(mask) & ((1u32 << slot) - 1)).count_ones() as usize
}

/// True when cell `i` is on the walk's tabu list `tabu`.
#[inline]
fn is_tabu(tabu: &[u64], i: usize) -> bool {
    tabu[i / 64] & (1 << (i % 64)) != 0
}

/// The move of [`MOVES8`] opposite move `slot`.
#[inline]
fn opposite(slot: usize) -> usize {
    slot ^ 2
}

/// The field colony's state for one plan.
///
/// An ant's walk reads the rows of the cells it stands on and their links,
/// laid out in the order cells were first visited, the move mask of its
/// cell and the tabu list (a bit a map cell); the field and
/// `row_of` are read only when a row is made and when an iteration's
/// weights are computed.
struct FieldColony<'a> {
    params: &'a AcoParams,
    variant: &'a Variant,
    masks: MoveMasks,
    /// Index offset of each move of [`MOVES8`].
    offsets: [isize; 8],
    start: usize,
    goal: usize,
    start_cell: Cell,
    goal_cell: Cell,
    field: Vec<f64>,
    /// The row of each map cell, or [`NO_ROW`].
    row_of: Vec<u32>,
    rows: Vec<Row>,
    /// The rows' pheromone values and weights (see [`Row`]).
    pool: Vec<f64>,
    /// The rows' links (see [`Row`]): [`NO_ROW`] for a cell without a row.
    links: Vec<u32>,
    /// The current walk's tabu list, a bit a map cell (512 KB at
    /// 2,048 x 2,048), read at the cells a step can reach without a
    /// dependent load.
    tabu: Vec<u64>,
    /// The cells whose tabu bit the current walk set.
    stood: Vec<u32>,
    /// `(1 - rho)^k` for k = 0..=iterations.
    keep_pow: Vec<f64>,
    /// Rows touched by the current update.
    touched: Vec<u32>,
    turn_factor: [f64; 64],
    budget: usize,
}

impl<'a> FieldColony<'a> {
    fn new(
        grid: &Grid,
        start: Cell,
        goal: Cell,
        params: &'a AcoParams,
        variant: &'a Variant,
    ) -> Self {
        let masks = MoveMasks::new(grid);
        let (si, gi) = (masks.index(start), masks.index(goal));
        let field = goal_distance_field(&masks, gi);
        let n = masks.len();
        let keep = 1.0 - params.rho;
        let keep_pow = (0..=params.iterations)
            .scan(1.0f64, |p, k| {
                let v = *p;
                if k < params.iterations {
                    *p *= keep;
                }
                Some(v)
            })
            .collect();
        let mut turn_factor = [1.0; 64];
        if variant.turn_penalty {
            for a in 0..8 {
                for b in 0..8 {
                    turn_factor[8 * a + b] =
                        1.0 / (1.0 + params.turn_penalty * turn_class(a, b) as f64);
                }
            }
        }
        let budget_f = (params.step_budget * n as f64).ceil();
        let budget = if budget_f >= usize::MAX as f64 {
            usize::MAX
        } else {
            budget_f as usize
        };
        let offsets = std::array::from_fn(|k| masks.offset(k));
        FieldColony {
            params,
            variant,
            masks,
            offsets,
            start: si,
            goal: gi,
            start_cell: start,
            goal_cell: goal,
            field,
            row_of: vec![NO_ROW; n],
            rows: Vec::new(),
            pool: Vec::new(),
            links: Vec::new(),
            tabu: vec![0; n.div_ceil(64)],
            stood: Vec::new(),
            keep_pow,
            touched: Vec::new(),
            turn_factor,
            budget,
        }
    }

    /// The initial pheromone of the edge out of cell `i` by move `slot`.
    fn initial(&self, i: usize, slot: usize) -> f64 {
        let tau0 = self.params.tau0;
        let ci = self.masks.cell(i);
        let (dx, dy) = MOVES8[slot];
        let cj = Cell::new(ci.x + dx, ci.y + dy);
        match self.variant.initial {
            InitialPheromone::Uniform => tau0,
            InitialPheromone::GoalOriented => {
                tau0 * iaco::goal_oriented_value(self.start_cell, self.goal_cell, ci, cj)
            }
            InitialPheromone::Corridor => {
                tau0 * corridor_value(self.start_cell, self.goal_cell, cj)
            }
        }
    }

    /// The row of cell `i`, created with the initial pheromone and linked
    /// to its neighbours' rows if needed.
    fn row(&mut self, i: usize) -> usize {
        let r = self.row_of[i];
        if r != NO_ROW {
            return r as usize;
        }
        let r = self.rows.len();
        let base = self.pool.len();
        // Eq. 2's excess is the field's, fixed for the plan: its logarithm
        // is taken once here, not at every iteration's weights.
        let di = self.field[i];
        let mut ln_eta = [0.0f64; 8];
        let mut m = self.masks.mask(i);
        while m != 0 {
            let s = m.trailing_zeros() as usize;
            m &= m - 1;
            let tau = self.initial(i, s);
            let j = (i as isize + self.offsets[s]) as usize;
            let dj = self.field[j];
            ln_eta[self.pool.len() - base] = if dj.is_finite() {
                (1.0 + (MOVE_COST[s] + dj - di).max(0.0)).ln()
            } else {
                f64::INFINITY
            };
            self.pool.push(tau);
            let rj = self.row_of[j];
            self.links.push(rj);
            if rj != NO_ROW {
                // Moves are symmetric: j's row links back to i's.
                let back =
                    self.rows[rj as usize].link as usize + rank(self.masks.mask(j), opposite(s));
                self.links[back] = r as u32;
            }
        }
        let k = self.pool.len() - base;
        self.pool.resize(base + 2 * k, 0.0);
        self.pool.extend_from_slice(&ln_eta[..k]);
        self.rows.push(Row {
            link: (base / 3) as u32,
            cell: i as u32,
            moves: k as u32,
            updates: 0,
            weight_stamp: 0,
        });
        self.row_of[i] = r as u32;
        r
    }

    /// Where row `r`'s values start in `pool`, and its number of moves.
    #[inline]
    fn span(&self, r: usize) -> (usize, usize) {
        let row = &self.rows[r];
        (3 * row.link as usize, row.moves as usize)
    }

    /// Puts cell `i` on the current walk's tabu list.
    #[inline]
    fn set_tabu(&mut self, i: usize) {
        self.tabu[i / 64] |= 1 << (i % 64);
        self.stood.push(i as u32);
    }

    /// Row `r`'s pheromone, one value a move.
    fn tau_mut(&mut self, r: usize) -> &mut [f64] {
        let (base, k) = self.span(r);
        &mut self.pool[base..base + k]
    }

    /// Applies the updates `row.updates + 1 ..= target` that laid no deposit
    /// on the row: Eq. 3's evaporation, and the clamp for bounded variants.
    fn bring_up_to_date(&mut self, r: usize, target: u32) {
        let (bounded, lo, hi) = (
            self.variant.bounded,
            self.params.tau_min,
            self.params.tau_max,
        );
        let updates = self.rows[r].updates;
        if updates >= target {
            return;
        }
        let keep = self.keep_pow[1];
        let k = (target - updates) as usize;
        let (keep_k, keep_k1) = (self.keep_pow[k], self.keep_pow[k - 1]);
        for t in self.tau_mut(r) {
            if bounded {
                // After one clamped step the value is at most tau_max and
                // only decreases: the later clamps are max(tau_min, .).
                let first = (*t * keep).max(lo).min(hi);
                *t = (first * keep_k1).max(lo);
            } else {
                *t *= keep_k;
            }
        }
        self.rows[r].updates = target;
    }

    /// Where the Eq. 1 weights out of cell `i` (row `r`) in iteration `t`
    /// are in `pool`, one a move of the cell's mask.
    #[inline]
    fn weights(&mut self, r: usize, t: u32, alpha: f64, beta: f64) -> usize {
        if self.rows[r].weight_stamp == t {
            let (base, k) = self.span(r);
            return base + k;
        }
        self.compute_weights(r, t, alpha, beta)
    }

    /// [`FieldColony::weights`] when they are not cached for iteration `t`.
    #[inline(never)]
    fn compute_weights(&mut self, r: usize, t: u32, alpha: f64, beta: f64) -> usize {
        self.bring_up_to_date(r, t - 1);
        let (base, k) = self.span(r);
        let (taus, rest) = self.pool[base..base + 3 * k].split_at_mut(k);
        let (weights, ln_etas) = rest.split_at_mut(k);
        for ((w, &tau), &ln_eta) in weights.iter_mut().zip(&*taus).zip(&*ln_etas) {
            *w = if ln_eta.is_finite() {
                let v = if tau > 0.0 {
                    (alpha * tau.ln() - beta * ln_eta).exp()
                } else {
                    0.0
                };
                // A move with a finite field value always stays a candidate.
                if v.is_finite() {
                    v.max(f64::MIN_POSITIVE)
                } else {
                    f64::MAX
                }
            } else {
                0.0
            };
        }
        self.rows[r].weight_stamp = t;
        base + k
    }

    /// One ant's walk from start to goal (Eq. 1, tabu list, stuck rule,
    /// budget), recorded as the row of each cell but the goal and each move
    /// (`Walk::rows`, `Walk::moves`): 5 bytes a step.
    fn walk(&mut self, walk: &mut Walk, rng: &mut ProjectRng, t: u32, alpha: f64, beta: f64) {
        for &c in &self.stood {
            self.tabu[c as usize / 64] = 0;
        }
        self.stood.clear();
        walk.reset(self.start as u32);
        walk.cells.clear();
        let mut cur = self.start;
        let mut cur_r = self.row(cur);
        walk.rows.push(cur_r as u32);
        self.set_tabu(cur);
        let mut steps = 0usize;
        while cur != self.goal {
            if steps >= self.budget {
                return;
            }
            steps += 1;
            let wbase = self.weights(cur_r, t, alpha, beta);
            let lbase = self.rows[cur_r].link as usize;
            // Split borrows: the loop below keeps these in registers.
            let (tabu, offsets, goal) = (&self.tabu[..], &self.offsets, self.goal);
            let weights = &self.pool[wbase..];
            let turns = self.variant.turn_penalty;
            let prev_slot = walk.moves.last().map(|&c| usize::from(c % 8));
            // A candidate is `8 rank + slot`.
            let mut cand = [0u8; 8];
            let mut cw = [0.0f64; 8];
            let (mut n, mut total) = (0usize, 0.0);
            let mut into_goal = None;
            let mut m = self.masks.mask(cur);
            let mut q = 0;
            while m != 0 {
                let s = m.trailing_zeros() as usize;
                m &= m - 1;
                let mut w = weights[q];
                q += 1;
                if w == 0.0 {
                    continue;
                }
                let j = (cur as isize + offsets[s]) as usize;
                if is_tabu(tabu, j) {
                    continue;
                }
                if j == goal {
                    into_goal = Some(8 * (q - 1) + s);
                    break;
                }
                if turns && let Some(p) = prev_slot {
                    w *= self.turn_factor[8 * p + s];
                }
                cand[n] = (8 * (q - 1) + s) as u8;
                cw[n] = w;
                total += w;
                n += 1;
            }
            let chosen = match into_goal {
                Some(c) => c,
                None if n == 0 => match self.params.stuck {
                    StuckRule::Die => return,
                    StuckRule::Backtrack => {
                        if walk.moves.is_empty() {
                            return;
                        }
                        walk.moves.pop();
                        walk.rows.pop();
                        cur_r = *walk.rows.last().unwrap_or(&0) as usize;
                        cur = self.rows[cur_r].cell as usize;
                        continue;
                    }
                },
                None => usize::from(roulette(&cand[..n], &cw[..n], total, rng)),
            };
            let (q, slot) = (chosen / 8, chosen % 8);
            walk.moves.push(chosen as u8);
            let next_r = self.links[lbase + q];
            cur = (cur as isize + self.offsets[slot]) as usize;
            if cur == self.goal {
                break;
            }
            cur_r = if next_r == NO_ROW {
                self.row(cur)
            } else {
                next_r as usize
            };
            walk.rows.push(cur_r as u32);
            self.set_tabu(cur);
        }
        walk.length = walk
            .moves
            .iter()
            .map(|&c| MOVE_COST[usize::from(c % 8)])
            .sum();
        walk.arrived = true;
    }

    /// Adds `amount` to every edge of `walk` in update `t` (evaporating each
    /// row first, once per update).
    fn deposit(&mut self, walk: &Walk, amount: f64, t: u32) {
        let keep = self.keep_pow[1];
        for (&r, &c) in walk.rows.iter().zip(&walk.moves) {
            let r = r as usize;
            if self.rows[r].updates < t {
                self.bring_up_to_date(r, t - 1);
                for v in self.tau_mut(r) {
                    *v *= keep;
                }
                self.rows[r].updates = t;
                self.touched.push(r as u32);
            }
            let base = 3 * self.rows[r].link as usize;
            self.pool[base + usize::from(c / 8)] += amount;
        }
    }

    /// Ends update `t`: the clamp of the bounded variants on the rows that
    /// received deposits (the others are clamped lazily).
    fn finish_update(&mut self) {
        let (lo, hi) = (self.params.tau_min, self.params.tau_max);
        if self.variant.bounded {
            for i in 0..self.touched.len() {
                let r = self.touched[i] as usize;
                for v in self.tau_mut(r) {
                    *v = v.max(lo).min(hi);
                }
            }
        }
        self.touched.clear();
    }
}

/// Turn class (0..=4, in 45 degree steps) between two moves of `MOVES8`.
fn turn_class(a: usize, b: usize) -> usize {
    let ang = |s: usize| f64::from(MOVES8[s].1).atan2(f64::from(MOVES8[s].0));
    let mut d = (ang(a) - ang(b)).abs();
    if d > std::f64::consts::PI {
        d = 2.0 * std::f64::consts::PI - d;
    }
    (d / std::f64::consts::FRAC_PI_4).round() as usize
}

/// Eq. 1, roulette wheel over the candidate slots.
fn roulette(items: &[u8], weights: &[f64], total: f64, rng: &mut ProjectRng) -> u8 {
    if !(total > 0.0 && total.is_finite()) {
        return items[rng.random_range(0..items.len())];
    }
    let mut r = rng.random::<f64>() * total;
    for (&item, &w) in items.iter().zip(weights) {
        if r < w {
            return item;
        }
        r -= w;
    }
    items[items.len() - 1]
}

/// Runs a colony of `variant` on the field graph. The caller has checked the
/// endpoints and the parameters, and that start and goal differ.
pub(crate) fn run_field_colony(
    grid: &Grid,
    start: Cell,
    goal: Cell,
    seed: u64,
    params: &AcoParams,
    variant: &Variant,
) -> Result<Plan> {
    let mut colony = FieldColony::new(grid, start, goal, params, variant);
    if !colony.field[colony.start].is_finite() {
        let mut plan = Plan::not_found();
        plan.iterations = Some(0);
        return Ok(plan);
    }
    Ok(run_iterations(&mut colony, grid, seed, params, variant))
}

impl AntGraph for FieldColony<'_> {
    fn walk(&mut self, walk: &mut Walk, rng: &mut ProjectRng, stamp: u32, alpha: f64, beta: f64) {
        FieldColony::walk(self, walk, rng, stamp, alpha, beta);
    }

    fn begin_update(&mut self, _stamp: u32) {
        // Eq. 3 is applied lazily, when a row is read or deposited on.
    }

    fn deposit(&mut self, walk: &Walk, amount: f64, stamp: u32) {
        FieldColony::deposit(self, walk, amount, stamp);
    }

    fn finish_update(&mut self, _stamp: u32) {
        FieldColony::finish_update(self);
    }

    fn prune_into(&self, grid: &Grid, cells: &[Cell], out: &mut Vec<Cell>) {
        prune::forward_los_into(grid, cells, out);
    }

    fn walk_cells(&self, walk: &Walk, out: &mut Vec<u32>) {
        out.clear();
        out.extend(walk.rows.iter().map(|&r| self.rows[r as usize].cell));
        if walk.arrived {
            out.push(self.goal as u32);
        }
    }

    fn explored(&self, grid: &Grid) -> Vec<Cell> {
        // The cells an ant weighed its moves on: a row made when an ant
        // stepped on its cell and ran out of budget there does not count.
        let weighed = |i: usize| {
            let r = self.row_of[i];
            r != NO_ROW && self.rows[r as usize].weight_stamp != 0
        };
        let mut explored: Vec<usize> = (0..self.row_of.len()).filter(|&i| weighed(i)).collect();
        explored.push(self.goal);
        explored.sort_unstable();
        explored.dedup();
        explored.into_iter().map(|i| grid.cell_of(i)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_is_the_octile_distance_around_walls() {
        let g = Grid::from_rows(&["....", ".##.", "....", "#..."]).unwrap();
        let m = MoveMasks::new(&g);
        let d = goal_distance_field(&m, m.index(Cell::new(0, 0)));
        assert_eq!(d[m.index(Cell::new(0, 0))], 0.0);
        assert_eq!(d[m.index(Cell::new(3, 0))], 3.0);
        // (0, 2): down two cells.
        assert_eq!(d[m.index(Cell::new(0, 2))], 2.0);
        // (2, 2): down the left column and along row 2 (no diagonal may cut
        // a wall cell): 4.
        assert_eq!(d[m.index(Cell::new(2, 2))], 4.0);
        assert!(d[m.index(Cell::new(1, 1))].is_infinite());
        assert!(d[m.index(Cell::new(0, 3))].is_infinite());
        // (1, 3): (0,2) -> (1,3) cuts the blocked (0,3): 2 + 1 + 1.
        assert_eq!(d[m.index(Cell::new(1, 3))], 4.0);
    }

    #[test]
    fn field_is_exact_on_long_routes() {
        // A 70,000-cell corridor: distances far beyond 2^16 cells stay exact.
        let g = Grid::new(70_000, 1).unwrap();
        let m = MoveMasks::new(&g);
        let d = goal_distance_field(&m, 0);
        assert_eq!(d[69_999], 69_999.0);
        assert!(d.iter().enumerate().all(|(i, &v)| v == i as f64));
    }

    #[test]
    fn lazy_evaporation_matches_the_dense_update() {
        // One row evaporated lazily over 5 updates equals 5 dense clamped steps.
        let params = AcoParams {
            tau0: 20.0,
            ..AcoParams::default()
        };
        let g = Grid::from_rows(&["...", "...", "..."]).unwrap();
        let variant = crate::global::iaco::IACO;
        let mut c = FieldColony::new(&g, Cell::new(0, 0), Cell::new(2, 2), &params, &variant);
        let r = c.row(c.start);
        let mut dense = c.tau_mut(r).to_vec();
        for _ in 0..5 {
            for v in &mut dense {
                *v = (*v * (1.0 - params.rho))
                    .max(params.tau_min)
                    .min(params.tau_max);
            }
        }
        c.bring_up_to_date(r, 5);
        for (a, b) in c.tau_mut(r).iter().zip(dense) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }
}
