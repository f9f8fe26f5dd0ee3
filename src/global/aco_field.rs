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
//! map's; memory is a few bytes per cell plus 136 bytes per visited cell.

use std::collections::BinaryHeap;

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
/// symmetric). The heap orders by the distance rounded down to a power-of-two
/// fraction of a cell (2^-17 on a 512 x 512 map, 2^-13 at 2048 x 2048); a cell
/// whose label improves after it was taken is taken again, so the labels are
/// exact whatever the rounding.
pub fn goal_distance_field(masks: &MoveMasks, goal: usize) -> Vec<f64> {
    let n = masks.len();
    let mut d = vec![f64::INFINITY; n];
    if goal >= n || !masks.is_free(goal) {
        return d;
    }
    // Key: the distance in units of 2^-scale cells above the 28 index bits
    // (a grid has at most 2^28 cells); the scale is the finest that fits any
    // distance on this map (at most sqrt 2 per cell) into the other 36 bits.
    // The largest key is the smallest distance (then the largest index).
    let most = (n as f64 * std::f64::consts::SQRT_2).max(1.0);
    let scale = (36.0 - most.log2().ceil()).clamp(0.0, 30.0).exp2();
    let quant = move |dist: f64| -> u64 { (dist * scale) as u64 };
    let key = move |dist: f64, i: usize| -> u64 { !((quant(dist) << 28) | i as u64) };
    let mut heap = BinaryHeap::with_capacity(1024);
    d[goal] = 0.0;
    heap.push(key(0.0, goal));
    while let Some(k) = heap.pop() {
        let k = !k;
        let i = (k & ((1 << 28) - 1)) as usize;
        let di = d[i];
        if quant(di) != k >> 28 {
            continue; // a stale entry
        }
        let mut m = masks.mask(i);
        while m != 0 {
            let s = m.trailing_zeros() as usize;
            m &= m - 1;
            let j = (i as isize + masks.offset(s)) as usize;
            let nd = di + MOVE_COST[s];
            if nd < d[j] {
                d[j] = nd;
                heap.push(key(nd, j));
            }
        }
    }
    d
}

/// A visited cell's pheromone on its 8 out-edges (slots of [`MOVES8`]) and
/// its Eq. 1 weights for one iteration.
#[derive(Debug, Clone)]
struct Row {
    tau: [f64; 8],
    /// Pheromone updates (Eq. 3) applied to `tau`.
    updates: u32,
    weight: [f64; 8],
    /// The iteration `weight` was computed for (0: never).
    weight_stamp: u32,
}

/// No row yet.
const NO_ROW: u32 = u32::MAX;

/// The field colony's state for one plan.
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
    row_of: Vec<u32>,
    rows: Vec<Row>,
    /// `(1 - rho)^k` for k = 0..=iterations.
    keep_pow: Vec<f64>,
    tabu: Vec<u32>,
    tabu_stamp: u32,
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
            keep_pow,
            tabu: vec![0; n],
            tabu_stamp: 0,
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

    /// The row of cell `i`, created with the initial pheromone if needed.
    fn row(&mut self, i: usize) -> usize {
        let r = self.row_of[i];
        if r != NO_ROW {
            return r as usize;
        }
        let mut tau = [0.0; 8];
        let mut m = self.masks.mask(i);
        while m != 0 {
            let s = m.trailing_zeros() as usize;
            m &= m - 1;
            tau[s] = self.initial(i, s);
        }
        let r = self.rows.len();
        self.rows.push(Row {
            tau,
            updates: 0,
            weight: [0.0; 8],
            weight_stamp: 0,
        });
        self.row_of[i] = r as u32;
        r
    }

    /// Applies the updates `row.updates + 1 ..= target` that laid no deposit
    /// on the row: Eq. 3's evaporation, and the clamp for bounded variants.
    fn bring_up_to_date(&mut self, r: usize, target: u32) {
        let (bounded, lo, hi) = (
            self.variant.bounded,
            self.params.tau_min,
            self.params.tau_max,
        );
        let keep = self.keep_pow[1];
        let row = &mut self.rows[r];
        if row.updates >= target {
            return;
        }
        let k = (target - row.updates) as usize;
        for t in &mut row.tau {
            if bounded {
                // After one clamped step the value is at most tau_max and
                // only decreases: the later clamps are max(tau_min, .).
                let first = (*t * keep).max(lo).min(hi);
                *t = (first * self.keep_pow[k - 1]).max(lo);
            } else {
                *t *= self.keep_pow[k];
            }
        }
        row.updates = target;
    }

    /// The Eq. 1 weights out of cell `i` in iteration `t`.
    #[inline]
    fn weights(&mut self, i: usize, t: u32, alpha: f64, beta: f64) -> [f64; 8] {
        let r = self.row_of[i];
        if r != NO_ROW && self.rows[r as usize].weight_stamp == t {
            return self.rows[r as usize].weight;
        }
        self.compute_weights(i, t, alpha, beta)
    }

    /// [`FieldColony::weights`] when they are not cached for iteration `t`.
    #[inline(never)]
    fn compute_weights(&mut self, i: usize, t: u32, alpha: f64, beta: f64) -> [f64; 8] {
        let r = self.row(i);
        self.bring_up_to_date(r, t - 1);
        let di = self.field[i];
        let mut w = [0.0; 8];
        let mut m = self.masks.mask(i);
        while m != 0 {
            let s = m.trailing_zeros() as usize;
            m &= m - 1;
            let j = (i as isize + self.masks.offset(s)) as usize;
            let dj = self.field[j];
            if !dj.is_finite() {
                continue;
            }
            let excess = (MOVE_COST[s] + dj - di).max(0.0);
            let tau = self.rows[r].tau[s];
            let v = if tau > 0.0 {
                (alpha * tau.ln() - beta * (1.0 + excess).ln()).exp()
            } else {
                0.0
            };
            // A move with a finite field value always stays a candidate.
            w[s] = if v.is_finite() {
                v.max(f64::MIN_POSITIVE)
            } else {
                f64::MAX
            };
        }
        let row = &mut self.rows[r];
        row.weight = w;
        row.weight_stamp = t;
        w
    }

    /// One ant's walk from start to goal (Eq. 1, tabu list, stuck rule, budget).
    fn walk(&mut self, walk: &mut Walk, rng: &mut ProjectRng, t: u32, alpha: f64, beta: f64) {
        self.tabu_stamp = self.tabu_stamp.wrapping_add(1);
        if self.tabu_stamp == 0 {
            self.tabu.fill(0);
            self.tabu_stamp = 1;
        }
        let ts = self.tabu_stamp;
        walk.cells.clear();
        walk.edges.clear();
        walk.length = 0.0;
        walk.arrived = false;
        walk.cells.push(self.start as u32);
        self.tabu[self.start] = ts;
        let mut cur = self.start;
        let mut steps = 0usize;
        while cur != self.goal {
            if steps >= self.budget {
                return;
            }
            steps += 1;
            let weights = self.weights(cur, t, alpha, beta);
            // Split borrows: the loop below keeps these in registers.
            let (tabu, offsets, goal) = (&self.tabu[..], &self.offsets, self.goal);
            let turns = self.variant.turn_penalty;
            let prev_slot = walk.edges.last().map(|&e| (e % 8) as usize);
            let mut cand = [0u8; 8];
            let mut cw = [0.0f64; 8];
            let (mut n, mut total) = (0usize, 0.0);
            let mut into_goal = None;
            let mut m = self.masks.mask(cur);
            while m != 0 {
                let s = m.trailing_zeros() as usize;
                m &= m - 1;
                let mut w = weights[s];
                if w == 0.0 {
                    continue;
                }
                let j = (cur as isize + offsets[s]) as usize;
                if tabu[j] == ts {
                    continue;
                }
                if j == goal {
                    into_goal = Some(s);
                    break;
                }
                if turns && let Some(p) = prev_slot {
                    w *= self.turn_factor[8 * p + s];
                }
                cand[n] = s as u8;
                cw[n] = w;
                total += w;
                n += 1;
            }
            let slot = match into_goal {
                Some(s) => s,
                None if n == 0 => match self.params.stuck {
                    StuckRule::Die => return,
                    StuckRule::Backtrack => {
                        if walk.edges.is_empty() {
                            return;
                        }
                        walk.cells.pop();
                        walk.edges.pop();
                        cur = *walk.cells.last().unwrap_or(&(self.start as u32)) as usize;
                        continue;
                    }
                },
                None => usize::from(roulette(&cand[..n], &cw[..n], total, rng)),
            };
            walk.edges.push((cur * 8 + slot) as u32);
            cur = (cur as isize + self.masks.offset(slot)) as usize;
            self.tabu[cur] = ts;
            walk.cells.push(cur as u32);
        }
        walk.length = walk
            .edges
            .iter()
            .map(|&e| MOVE_COST[(e % 8) as usize])
            .sum();
        walk.arrived = true;
    }

    /// Adds `amount` to every edge of `edges` in update `t` (evaporating each
    /// row first, once per update).
    fn deposit(&mut self, edges: &[u32], amount: f64, t: u32) {
        let keep = self.keep_pow[1];
        for &e in edges {
            let (cell, slot) = ((e / 8) as usize, (e % 8) as usize);
            let r = self.row(cell);
            if self.rows[r].updates < t {
                self.bring_up_to_date(r, t - 1);
                let row = &mut self.rows[r];
                for v in &mut row.tau {
                    *v *= keep;
                }
                row.updates = t;
                self.touched.push(r as u32);
            }
            self.rows[r].tau[slot] += amount;
        }
    }

    /// Ends update `t`: the clamp of the bounded variants on the rows that
    /// received deposits (the others are clamped lazily).
    fn finish_update(&mut self) {
        let (lo, hi) = (self.params.tau_min, self.params.tau_max);
        for &r in &self.touched {
            if self.variant.bounded {
                for v in &mut self.rows[r as usize].tau {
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

    fn deposit(&mut self, edges: &[u32], amount: f64, stamp: u32) {
        FieldColony::deposit(self, edges, amount, stamp);
    }

    fn finish_update(&mut self, _stamp: u32) {
        FieldColony::finish_update(self);
    }

    fn prune_into(&self, grid: &Grid, cells: &[Cell], out: &mut Vec<Cell>) {
        prune::forward_los_into(grid, cells, out);
    }

    fn explored(&self, grid: &Grid) -> Vec<Cell> {
        let mut explored: Vec<usize> = (0..self.row_of.len())
            .filter(|&i| self.row_of[i] != NO_ROW)
            .collect();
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
        let mut dense = c.rows[r].tau;
        for _ in 0..5 {
            for v in &mut dense {
                *v = (*v * (1.0 - params.rho))
                    .max(params.tau_min)
                    .min(params.tau_max);
            }
        }
        c.bring_up_to_date(r, 5);
        for (a, b) in c.rows[r].tau.iter().zip(dense) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }
}
