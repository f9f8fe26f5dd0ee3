//! Classic ant colony optimisation on a grid (paper Section 2, Eq. 1-4), and
//! the colony engine every ACO variant of the crate runs on.
//!
//! Ants walk from the start cell a to the goal cell b over the free cells of
//! the 8-connected grid without corner cutting ([`Grid::neighbours`]), keeping
//! a tabu list of visited cells.
//!
//! * **Eq. 1**: ant k at cell i moves to an allowed j with probability
//!   `tau_ij^alpha eta_ij^beta / sum_s tau_is^alpha eta_is^beta`, drawn by
//!   roulette wheel.
//! * **Eq. 2**: `eta_ij = 1 / d_ij`; a **choice** ([`Heuristic`]): literally the
//!   step length i -> j, or j's distance to the goal. With the goal distance the
//!   goal itself has `eta = 1/0`: an ant next to the goal steps onto it (the
//!   limit of Eq. 1).
//! * **Eq. 3**: `tau_ij(t+1) = (1 - rho) tau_ij(t) + dtau_ij`.
//! * **Eq. 4**: `dtau_ij = sum_k dtau_ij^k`, ant-cycle deposit `Q / L_k` on
//!   every edge of ant k's path (only ants that reached the goal deposit).
//!
//! A stuck ant (no allowed cell) dies or backtracks ([`StuckRule`]); every ant
//! has a step budget, and a goal that no 8-connected path reaches is detected
//! up front, so a run always ends, with `found = false` when no ant arrived.
//!
//! Inner loops are allocation-free: the neighbour lists are precomputed once
//! per plan (flat, CSR), the tabu list is a stamp array, and the weight
//! `tau^alpha eta^beta` of an edge is computed at most once per iteration
//! (as `exp(alpha ln tau + beta ln eta)`, cached with an iteration stamp).

use rand::RngExt;

use crate::error::Result;
use crate::global::aco_params::{AcoParams, ColonyGraph, Heuristic, StuckRule};
use crate::global::colony::{AntGraph, Walk, run_iterations};
use crate::global::pheromone::{PheromoneMatrix, edge_index};
use crate::global::{GlobalPlanner, Plan, check_endpoints, iaco, prune};
use crate::grid::{Cell, Grid, MOVES8};
use crate::rng::ProjectRng;

/// Classic ACO (Eq. 1-4): uniform initial pheromone `tau0`, fixed alpha and
/// beta, ant-cycle deposit, no post-processing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Aco {
    params: AcoParams,
}

impl Aco {
    /// A classic ACO planner; the parameters are validated.
    pub fn new(params: AcoParams) -> Result<Self> {
        params.validate()?;
        Ok(Aco { params })
    }

    /// The parameters.
    pub fn params(&self) -> &AcoParams {
        &self.params
    }
}

impl GlobalPlanner for Aco {
    fn name(&self) -> &'static str {
        "aco"
    }

    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, seed: u64) -> Result<Plan> {
        run_colony(grid, start, goal, seed, &self.params, &Variant::CLASSIC)
    }
}

/// How the initial pheromone is laid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum InitialPheromone {
    /// `tau0` everywhere (classic ACO).
    Uniform,
    /// Eq. 5 (IACO).
    GoalOriented,
    /// The elitist planner's corridor around the straight line a-b.
    Corridor,
}

/// How ants deposit pheromone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum DepositRule {
    /// Eq. 4, ant-cycle `Q / L_k`.
    AntCycle,
    /// Eq. 6, adaptive positive and negative feedback (IACO).
    Adaptive,
}

/// What distinguishes one ACO variant from another; the engine is shared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Variant {
    /// Initial pheromone.
    pub initial: InitialPheromone,
    /// Eq. 7-8 adaptive alpha and beta.
    pub adaptive_factors: bool,
    /// Deposit rule.
    pub deposit: DepositRule,
    /// Clamp the pheromone into `[tau_min, tau_max]` after each update.
    pub bounded: bool,
    /// Extra elitist deposit on the best-so-far path.
    pub elitist: bool,
    /// Turn-penalised heuristic.
    pub turn_penalty: bool,
    /// Greedy line-of-sight pruning (Section 2.1.4): of the `prune_candidates`
    /// shortest distinct walks of every iteration, or of the final best walk
    /// when that is 0.
    pub prune: bool,
}

impl Variant {
    /// Classic ACO.
    pub const CLASSIC: Variant = Variant {
        initial: InitialPheromone::Uniform,
        adaptive_factors: false,
        deposit: DepositRule::AntCycle,
        bounded: false,
        elitist: false,
        turn_penalty: false,
        prune: false,
    };
}

/// One directed edge out of a cell.
#[derive(Debug, Clone, Copy)]
struct Arc {
    to: u32,
    /// `edge_index(from, slot)`: the move's slot of `MOVES8` is `edge % 8`.
    edge: u32,
}

/// The `MOVES8` slot of a directed edge ([`edge_index`] is `8 cell + slot`).
#[inline]
fn slot_of(edge: u32) -> usize {
    (edge % 8) as usize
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

/// The colony state of one plan: graph tables, pheromone and reusable buffers.
struct Colony<'a> {
    params: &'a AcoParams,
    start: u32,
    goal: u32,
    arc_start: Vec<u32>,
    arcs: Vec<Arc>,
    /// `ln eta` per arc (Eq. 2); unused for arcs into the goal under the goal heuristic.
    ln_eta: Vec<f64>,
    tau: PheromoneMatrix,
    /// Eq. 1 weight per arc and the iteration it was computed for.
    weight: Vec<(f64, u32)>,
    tabu: Vec<u32>,
    tabu_stamp: u32,
    seen: Vec<bool>,
    /// Turn factor between incoming and outgoing slot, `8 * in + out`.
    turn_factor: [f64; 64],
    /// True when the turn factor applies (aco-elitist).
    turn_penalty: bool,
    /// True for the variants whose pheromone is kept in `[tau_min, tau_max]`.
    bounded: bool,
    budget: usize,
}

impl<'a> Colony<'a> {
    fn new(
        grid: &'a Grid,
        start: Cell,
        goal: Cell,
        params: &'a AcoParams,
        variant: &'a Variant,
    ) -> Self {
        let n = grid.width() * grid.height();
        let mut arc_start = Vec::with_capacity(n + 1);
        let mut arcs = Vec::with_capacity(n * 8);
        let mut ln_eta = Vec::with_capacity(n * 8);
        for i in 0..n {
            arc_start.push(arcs.len() as u32);
            let c = grid.cell_of(i);
            if grid.is_blocked(c) {
                continue;
            }
            // Grid::neighbours decides freedom (no corner cutting).
            for (j, _) in grid.neighbours(c) {
                let Some(slot) = MOVES8.iter().position(|&m| m == (j.x - c.x, j.y - c.y)) else {
                    continue;
                };
                let e = edge_index(i, slot);
                ln_eta.push(match params.heuristic {
                    Heuristic::StepDistance => -c.distance(j).ln(),
                    Heuristic::GoalDistance => {
                        let d = j.distance(goal);
                        if d > 0.0 { -d.ln() } else { 0.0 }
                    }
                });
                arcs.push(Arc {
                    to: grid.index(j) as u32,
                    edge: e as u32,
                });
            }
        }
        arc_start.push(arcs.len() as u32);

        let tau = match variant.initial {
            InitialPheromone::Uniform => PheromoneMatrix::uniform(n, params.tau0),
            InitialPheromone::GoalOriented => iaco::goal_oriented_pheromone(
                grid,
                &arcs_view(&arc_start, &arcs),
                start,
                goal,
                params.tau0,
            ),
            InitialPheromone::Corridor => crate::global::aco_elitist::corridor_pheromone(
                grid,
                &arcs_view(&arc_start, &arcs),
                start,
                goal,
                params.tau0,
            ),
        };

        let mut turn_factor = [1.0; 64];
        if variant.turn_penalty {
            for a in 0..8 {
                for b in 0..8 {
                    turn_factor[8 * a + b] =
                        1.0 / (1.0 + params.turn_penalty * turn_class(a, b) as f64);
                }
            }
        }
        let arcs_len = arcs.len();
        let budget_f = (params.step_budget * n as f64).ceil();
        let budget = if budget_f >= usize::MAX as f64 {
            usize::MAX
        } else {
            budget_f as usize
        };
        Colony {
            params,
            start: grid.index(start) as u32,
            goal: grid.index(goal) as u32,
            arc_start,
            arcs,
            ln_eta,
            tau,
            weight: vec![(0.0, 0); arcs_len],
            tabu: vec![0; n],
            tabu_stamp: 0,
            seen: vec![false; n],
            turn_factor,
            turn_penalty: variant.turn_penalty,
            bounded: variant.bounded,
            budget,
        }
    }

    /// One ant's walk from start to goal (Eq. 1, tabu list, stuck rule, budget).
    ///
    /// The Eq. 1 weight `tau^alpha eta^beta` of an arc is computed once per
    /// iteration `stamp`, as `exp(alpha ln tau + beta ln eta)`, and cached.
    fn walk(&mut self, walk: &mut Walk, rng: &mut ProjectRng, stamp: u32, alpha: f64, beta: f64) {
        self.tabu_stamp = self.tabu_stamp.wrapping_add(1);
        if self.tabu_stamp == 0 {
            self.tabu.fill(0);
            self.tabu_stamp = 1;
        }
        let ts = self.tabu_stamp;
        let (start, goal, budget) = (self.start, self.goal, self.budget);
        let goal_heuristic = self.params.heuristic == Heuristic::GoalDistance;
        let stuck = self.params.stuck;
        let turns = self.turn_penalty;
        // Split borrows: the compiler keeps these in registers.
        let arcs = &self.arcs[..];
        let arc_start = &self.arc_start[..];
        let ln_eta = &self.ln_eta[..];
        let tau = &self.tau;
        let weight = &mut self.weight[..];
        let tabu = &mut self.tabu[..];
        let seen = &mut self.seen[..];
        let turn_factor = &self.turn_factor;

        walk.reset(start);
        tabu[start as usize] = ts;
        seen[start as usize] = true;
        let mut steps = 0usize;
        let mut cur = start;
        let mut cand_arc = [0u32; 8];
        let mut cand_w = [0.0f64; 8];
        while cur != goal {
            if steps >= budget {
                return;
            }
            steps += 1;
            let (lo, hi) = (
                arc_start[cur as usize] as usize,
                arc_start[cur as usize + 1] as usize,
            );
            let prev_slot = walk.edges.last().map(|&e| slot_of(e));
            let mut n = 0usize;
            let mut total = 0.0;
            let mut chosen = None;
            for a in lo..hi {
                let arc = arcs[a];
                if tabu[arc.to as usize] == ts {
                    continue;
                }
                if goal_heuristic && arc.to == goal {
                    chosen = Some(a);
                    break;
                }
                let cached = &mut weight[a];
                if cached.1 != stamp {
                    let t = tau.get(arc.edge as usize);
                    let w = if t > 0.0 {
                        (alpha * t.ln() + beta * ln_eta[a]).exp()
                    } else {
                        0.0
                    };
                    *cached = (if w.is_finite() { w } else { f64::MAX }, stamp);
                }
                let mut w = cached.0;
                if turns && let Some(p) = prev_slot {
                    w *= turn_factor[8 * p + slot_of(arc.edge)];
                }
                total += w;
                // At most 8 arcs leave a cell.
                if n < 8 {
                    cand_arc[n] = a as u32;
                    cand_w[n] = w;
                    n += 1;
                }
            }
            let chosen = match chosen {
                Some(a) => arcs[a],
                None if n == 0 => match stuck {
                    StuckRule::Die => return,
                    StuckRule::Backtrack => {
                        if walk.edges.is_empty() {
                            return;
                        }
                        walk.cells.pop();
                        walk.edges.pop();
                        // The cell we stepped back from stays tabu.
                        cur = *walk.cells.last().unwrap_or(&start);
                        continue;
                    }
                },
                None => arcs[roulette(&cand_arc[..n], &cand_w[..n], total, rng) as usize],
            };
            cur = chosen.to;
            tabu[cur as usize] = ts;
            seen[cur as usize] = true;
            walk.cells.push(cur);
            walk.edges.push(chosen.edge);
        }
        walk.length = walk.edges.iter().map(|&e| move_length(slot_of(e))).sum();
        walk.arrived = true;
    }
}

/// Borrowed view of the neighbour lists, for the initial-pheromone builders.
pub(crate) struct ArcsView<'a> {
    arc_start: &'a [u32],
    arcs: &'a [Arc],
}

impl ArcsView<'_> {
    /// The (neighbour cell index, edge index) pairs out of cell index `i`.
    pub(crate) fn out_of(&self, i: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let (lo, hi) = (self.arc_start[i] as usize, self.arc_start[i + 1] as usize);
        self.arcs[lo..hi]
            .iter()
            .map(|a| (a.to as usize, a.edge as usize))
    }

    /// Number of cells.
    pub(crate) fn cells(&self) -> usize {
        self.arc_start.len() - 1
    }
}

fn arcs_view<'a>(arc_start: &'a [u32], arcs: &'a [Arc]) -> ArcsView<'a> {
    ArcsView { arc_start, arcs }
}

/// Length of move `slot` of `MOVES8`: 1 straight, sqrt 2 diagonal.
#[inline]
fn move_length(slot: usize) -> f64 {
    if slot < 4 {
        1.0
    } else {
        std::f64::consts::SQRT_2
    }
}

/// Eq. 1, roulette wheel: one of `items` drawn with probability proportional
/// to `weights`; uniform when every weight is zero (pheromone underflow).
fn roulette(items: &[u32], weights: &[f64], total: f64, rng: &mut ProjectRng) -> u32 {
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
    // Rounding left r just above the last weight.
    items[items.len() - 1]
}

/// Runs a colony of `variant` with `params` and returns its plan.
pub(crate) fn run_colony(
    grid: &Grid,
    start: Cell,
    goal: Cell,
    seed: u64,
    params: &AcoParams,
    variant: &Variant,
) -> Result<Plan> {
    check_endpoints(grid, start, goal)?;
    params.validate()?;
    if start == goal {
        let mut plan = Plan::from_path(vec![start]);
        plan.iterations = Some(0);
        plan.explored = vec![start];
        return Ok(plan);
    }
    if params.graph.resolve(grid.width() * grid.height()) == ColonyGraph::Field {
        // Reachability is the distance field's.
        return crate::global::aco_field::run_field_colony(
            grid, start, goal, seed, params, variant,
        );
    }
    if !crate::global::component(grid, start)[grid.index(goal)] {
        let mut plan = Plan::not_found();
        plan.iterations = Some(0);
        return Ok(plan);
    }
    let mut colony = Colony::new(grid, start, goal, params, variant);
    Ok(run_iterations(&mut colony, grid, seed, params, variant))
}

impl AntGraph for Colony<'_> {
    fn walk(&mut self, walk: &mut Walk, rng: &mut ProjectRng, stamp: u32, alpha: f64, beta: f64) {
        Colony::walk(self, walk, rng, stamp, alpha, beta);
    }

    fn begin_update(&mut self, _stamp: u32) {
        self.tau.evaporate(self.params.rho);
    }

    fn deposit(&mut self, walk: &Walk, amount: f64, _stamp: u32) {
        self.tau.deposit(&walk.edges, amount);
    }

    fn finish_update(&mut self, _stamp: u32) {
        if self.bounded {
            self.tau.clamp(self.params.tau_min, self.params.tau_max);
        }
    }

    fn prune_into(&self, grid: &Grid, cells: &[Cell], out: &mut Vec<Cell>) {
        prune::greedy_los_into(grid, cells, out);
    }

    fn walk_cells(&self, walk: &Walk, out: &mut Vec<u32>) {
        out.clone_from(&walk.cells);
    }

    fn explored(&self, grid: &Grid) -> Vec<Cell> {
        self.seen
            .iter()
            .enumerate()
            .filter(|&(_, &s)| s)
            .map(|(i, _)| grid.cell_of(i))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::rng_from_seed;

    #[test]
    fn turn_classes() {
        assert_eq!(turn_class(0, 0), 0);
        assert_eq!(turn_class(0, 4), 1);
        assert_eq!(turn_class(0, 1), 2);
        assert_eq!(turn_class(0, 2), 4);
        assert_eq!(turn_class(4, 6), 4);
        assert_eq!(turn_class(4, 7), 2);
    }

    #[test]
    fn roulette_is_proportional() {
        let mut rng = rng_from_seed(1);
        let ones = (0..4000)
            .filter(|_| roulette(&[0, 1], &[1.0, 3.0], 4.0, &mut rng) == 1)
            .count();
        assert!((2800..3200).contains(&ones), "{ones}");
        // Zero weights fall back to a uniform draw.
        let ones = (0..1000)
            .filter(|_| roulette(&[0, 1], &[0.0, 0.0], 0.0, &mut rng) == 1)
            .count();
        assert!((400..600).contains(&ones), "{ones}");
    }

    #[test]
    fn roulette_is_proportional_past_the_first_two_items() {
        // With two items the last one takes whatever is left; a third item
        // checks that each weight passed is taken off the draw.
        let mut rng = rng_from_seed(2);
        let mut counts = [0usize; 3];
        for _ in 0..4000 {
            counts[roulette(&[0, 1, 2], &[1.0, 1.0, 2.0], 4.0, &mut rng) as usize] += 1;
        }
        assert!((850..1150).contains(&counts[0]), "{counts:?}");
        assert!((850..1150).contains(&counts[1]), "{counts:?}");
        assert!((1800..2200).contains(&counts[2]), "{counts:?}");
    }

    #[test]
    fn a_draw_past_the_last_weight_takes_the_last_item() {
        // Rounding can leave the draw above the sum of the weights; the
        // wheel then ends on its last item. A total twice the weights' sum
        // reaches that end in about half the draws.
        let mut rng = rng_from_seed(3);
        let ones = (0..1000)
            .filter(|_| roulette(&[0, 1], &[1.0, 1.0], 4.0, &mut rng) == 1)
            .count();
        assert!((700..800).contains(&ones), "{ones}");
    }

    #[test]
    fn classic_finds_a_grid_path() {
        let g = Grid::from_rows(&["......", ".####.", "......"]).unwrap();
        let p = Aco::default()
            .plan(&g, Cell::new(0, 1), Cell::new(5, 1), 3)
            .unwrap();
        assert!(p.found);
        assert_eq!(p.path.first(), Some(&Cell::new(0, 1)));
        assert_eq!(p.path.last(), Some(&Cell::new(5, 1)));
        for w in p.path.windows(2) {
            assert!(g.neighbours(w[0]).any(|(c, _)| c == w[1]));
        }
        assert_eq!(p.iterations, Some(100));
        assert_eq!(p.best_per_iteration.len(), 100);
        assert!(p.converged_at.is_some());
    }

    #[test]
    fn the_planner_keeps_its_parameters() {
        let p = AcoParams {
            ants: 7,
            rho: 0.25,
            ..AcoParams::default()
        };
        assert_eq!(Aco::new(p.clone()).unwrap().params(), &p);
        // The name the reports and the CLI's planner list carry.
        assert_eq!(Aco::new(p).unwrap().name(), "aco");
    }

    #[test]
    fn turn_classes_are_the_angle_between_the_moves() {
        for (a, &(ax, ay)) in MOVES8.iter().enumerate() {
            for (b, &(bx, by)) in MOVES8.iter().enumerate() {
                let (ax, ay) = (f64::from(ax), f64::from(ay));
                let (bx, by) = (f64::from(bx), f64::from(by));
                let cos = (ax * bx + ay * by) / (ax.hypot(ay) * bx.hypot(by));
                let want = (cos.clamp(-1.0, 1.0).acos() / std::f64::consts::FRAC_PI_4).round();
                assert_eq!(turn_class(a, b), want as usize, "{a} -> {b}");
            }
        }
    }

    fn slot(m: (i32, i32)) -> usize {
        MOVES8.iter().position(|&k| k == m).unwrap()
    }

    #[test]
    fn the_arcs_out_of_a_cell_are_its_free_moves() {
        let g = Grid::from_rows(&["...", ".#.", "..."]).unwrap();
        let p = AcoParams::default();
        let c = Colony::new(&g, Cell::new(0, 0), Cell::new(2, 2), &p, &Variant::CLASSIC);
        let view = arcs_view(&c.arc_start, &c.arcs);
        assert_eq!(view.cells(), 9);
        for i in 0..9 {
            let cell = g.cell_of(i);
            let mut got: Vec<(usize, usize)> = view.out_of(i).collect();
            let mut want: Vec<(usize, usize)> = g
                .neighbours(cell)
                .filter(|_| g.is_free(cell))
                .map(|(n, _)| {
                    (
                        g.index(n),
                        edge_index(i, slot((n.x - cell.x, n.y - cell.y))),
                    )
                })
                .collect();
            got.sort_unstable();
            want.sort_unstable();
            assert_eq!(got, want, "{cell}");
        }
    }

    #[test]
    fn a_walk_is_measured_and_cut_at_the_step_budget() {
        let g = Grid::from_rows(&["......", "......"]).unwrap();
        let p = AcoParams::default();
        let mut c = Colony::new(&g, Cell::new(0, 0), Cell::new(5, 1), &p, &Variant::CLASSIC);
        let mut rng = rng_from_seed(4);
        let mut w = Walk::default();
        for k in 1..20 {
            c.walk(&mut w, &mut rng, k, p.alpha, p.beta);
            assert!(w.arrived);
            let cells: Vec<Cell> = w.cells.iter().map(|&i| g.cell_of(i as usize)).collect();
            let length: f64 = cells.windows(2).map(|s| s[0].distance(s[1])).sum();
            assert!((w.length - length).abs() < 1e-12, "{cells:?}: {}", w.length);
            assert!(w.length >= 4.0 + std::f64::consts::SQRT_2 - 1e-12);
        }
        // Three steps cannot reach a goal five columns away.
        c.budget = 3;
        for k in 20..30 {
            c.walk(&mut w, &mut rng, k, p.alpha, p.beta);
            assert!(!w.arrived);
            assert!(w.edges.len() <= 3, "{}", w.edges.len());
        }
    }

    /// An arc without pheromone is never taken, even when alpha = 0 makes
    /// every other arc's pheromone irrelevant.
    #[test]
    fn an_arc_without_pheromone_is_never_taken() {
        let g = Grid::from_rows(&["...", "...", "..."]).unwrap();
        let p = AcoParams {
            alpha: 0.0,
            ..AcoParams::default()
        };
        let mut c = Colony::new(&g, Cell::new(0, 0), Cell::new(2, 2), &p, &Variant::CLASSIC);
        for m in [(0, 1), (1, 1)] {
            c.tau.set(edge_index(0, slot(m)), 0.0);
        }
        let mut rng = rng_from_seed(5);
        let mut w = Walk::default();
        for k in 1..40 {
            c.walk(&mut w, &mut rng, k, p.alpha, p.beta);
            assert_eq!(g.cell_of(w.cells[1] as usize), Cell::new(1, 0));
        }
    }

    /// With a heavy turn penalty the elitist planner's ants go straight
    /// until a wall turns them: few turns a walk.
    #[test]
    fn the_turn_penalty_keeps_ants_straight() {
        let g = Grid::new(9, 5).unwrap();
        let p = AcoParams {
            turn_penalty: 1e6,
            ..AcoParams::default()
        };
        let v = Variant {
            turn_penalty: true,
            ..Variant::CLASSIC
        };
        let mut c = Colony::new(&g, Cell::new(0, 2), Cell::new(8, 2), &p, &v);
        let mut rng = rng_from_seed(6);
        let mut w = Walk::default();
        let mut turns = 0;
        for k in 1..=50 {
            c.walk(&mut w, &mut rng, k, p.alpha, p.beta);
            turns += w
                .edges
                .windows(2)
                .filter(|e| slot_of(e[0]) != slot_of(e[1]))
                .count();
        }
        assert!(turns <= 50 * 3, "{turns} turns in 50 walks");
    }

    /// Eq. 1 weighs an arc by `tau^alpha`: at alpha = 2 (beta = 0, so the
    /// heuristic drops out) an arc with twice the pheromone of the other is
    /// taken four times as often, not twice.
    #[test]
    fn alpha_is_the_exponent_of_the_pheromone() {
        let g = Grid::from_rows(&["...", "...", "..."]).unwrap();
        let p = AcoParams {
            alpha: 2.0,
            beta: 0.0,
            ..AcoParams::default()
        };
        let mut c = Colony::new(&g, Cell::new(0, 0), Cell::new(2, 2), &p, &Variant::CLASSIC);
        c.tau.set(edge_index(0, slot((1, 0))), 1.0);
        c.tau.set(edge_index(0, slot((0, 1))), 2.0);
        c.tau.set(edge_index(0, slot((1, 1))), 0.0);
        let mut rng = rng_from_seed(22);
        let mut w = Walk::default();
        let mut down = 0;
        for k in 1..=2000 {
            c.walk(&mut w, &mut rng, k, p.alpha, p.beta);
            if g.cell_of(w.cells[1] as usize) == Cell::new(0, 1) {
                down += 1;
            }
        }
        // 4 / 5 of 2000 is 1600 (seeds 20 to 25 gave 1569 to 1616); tau^1
        // would give 2 / 3, 1333.
        assert!((1480..1720).contains(&down), "{down}");
    }

    /// The colony's deposit adds the amount to every edge of the walk and
    /// to no other.
    #[test]
    fn a_deposit_adds_to_the_edges_of_the_walk() {
        let g = Grid::from_rows(&["....", "....", "...."]).unwrap();
        let p = AcoParams::default();
        let mut c = Colony::new(&g, Cell::new(0, 0), Cell::new(3, 2), &p, &Variant::CLASSIC);
        let mut rng = rng_from_seed(8);
        let mut w = Walk::default();
        c.walk(&mut w, &mut rng, 1, p.alpha, p.beta);
        assert!(w.arrived && !w.edges.is_empty());
        let before: Vec<f64> = (0..c.tau.len()).map(|e| c.tau.get(e)).collect();
        AntGraph::deposit(&mut c, &w, 0.5, 1);
        for (e, &b) in before.iter().enumerate() {
            let want = if w.edges.contains(&(e as u32)) {
                b + 0.5
            } else {
                b
            };
            assert_eq!(c.tau.get(e), want, "edge {e}");
        }
    }

    /// An ant with no untried way on is stuck: it steps back under the
    /// default rule and dies under `die`; either way, on a row cut by a
    /// wall, the walk ends short of the goal.
    #[test]
    fn a_stuck_ant_ends_its_walk_short_of_the_goal() {
        let g = Grid::from_rows(&["...#.."]).unwrap();
        for stuck in [StuckRule::Backtrack, StuckRule::Die] {
            let p = AcoParams {
                stuck,
                ..AcoParams::default()
            };
            let mut c = Colony::new(&g, Cell::new(0, 0), Cell::new(5, 0), &p, &Variant::CLASSIC);
            let mut rng = rng_from_seed(3);
            let mut w = Walk::default();
            c.walk(&mut w, &mut rng, 1, p.alpha, p.beta);
            assert!(!w.arrived, "{stuck:?}");
        }
    }

    /// A bounded colony's update ends with every pheromone in `[tau_min,
    /// tau_max]`; an unbounded one's keeps what the deposit gave.
    #[test]
    fn a_bounded_colony_clamps_the_pheromone_after_its_update() {
        let g = Grid::from_rows(&["....", "....", "...."]).unwrap();
        let p = AcoParams::default();
        let bounded = Variant {
            bounded: true,
            ..Variant::CLASSIC
        };
        for (variant, clamped) in [(bounded, true), (Variant::CLASSIC, false)] {
            let mut c = Colony::new(&g, Cell::new(0, 0), Cell::new(3, 2), &p, &variant);
            let mut rng = rng_from_seed(8);
            let mut w = Walk::default();
            c.walk(&mut w, &mut rng, 1, p.alpha, p.beta);
            assert!(w.arrived);
            let big = 10.0 * p.tau_max;
            AntGraph::deposit(&mut c, &w, big, 1);
            AntGraph::finish_update(&mut c, 1);
            let (lo, hi) = c.tau.min_max();
            if clamped {
                assert!(lo >= p.tau_min && hi <= p.tau_max, "{lo} {hi}");
            } else {
                assert!(hi > big, "{hi}");
            }
        }
    }

    /// Under the goal heuristic an ant next to the goal steps into it
    /// whatever the pheromone of that arc; under the step heuristic it
    /// draws among its arcs as anywhere else, and with almost no pheromone
    /// on the arc into the goal it goes elsewhere first.
    #[test]
    fn under_the_goal_heuristic_a_neighbour_of_the_goal_steps_into_it() {
        let g = Grid::new(3, 3).unwrap();
        let (start, goal) = (Cell::new(1, 1), Cell::new(2, 1));
        for heuristic in [Heuristic::GoalDistance, Heuristic::StepDistance] {
            let p = AcoParams {
                heuristic,
                ..AcoParams::default()
            };
            let mut c = Colony::new(&g, start, goal, &p, &Variant::CLASSIC);
            c.tau
                .set(edge_index(g.index(start), slot((1, 0))), 1e-6 * p.tau0);
            let mut rng = rng_from_seed(9);
            let mut w = Walk::default();
            let mut direct = 0;
            for k in 1..=50 {
                c.walk(&mut w, &mut rng, k, p.alpha, p.beta);
                assert!(w.arrived, "{heuristic:?}");
                direct += usize::from(w.edges.len() == 1);
            }
            if heuristic == Heuristic::GoalDistance {
                assert_eq!(direct, 50);
            } else {
                assert!(direct < 5, "{direct} of 50 walks went straight in");
            }
        }
    }

    /// Eq. 1 weighs an arc by `eta^beta`: under the step heuristic
    /// (`eta` 1 for a straight step, `1 / sqrt 2` for a diagonal) at beta = 4
    /// (alpha = 0, so the pheromone drops out) the diagonal out of a corner
    /// is taken in `(1/4) / (2 + 1/4) = 1/9` of the walks; `eta^1` would
    /// give 0.26.
    #[test]
    fn beta_is_the_exponent_of_the_heuristic() {
        let g = Grid::new(3, 3).unwrap();
        let p = AcoParams {
            heuristic: Heuristic::StepDistance,
            alpha: 0.0,
            beta: 4.0,
            ..AcoParams::default()
        };
        let mut c = Colony::new(&g, Cell::new(0, 0), Cell::new(2, 2), &p, &Variant::CLASSIC);
        let mut rng = rng_from_seed(23);
        let mut w = Walk::default();
        let mut diagonal = 0;
        for k in 1..=1000 {
            c.walk(&mut w, &mut rng, k, p.alpha, p.beta);
            diagonal += usize::from(g.cell_of(w.cells[1] as usize) == Cell::new(1, 1));
        }
        // 1/9 of 1000 is 111; 0.26 would be 261.
        assert!((70..160).contains(&diagonal), "{diagonal}");
    }

    /// A pruning colony's plan is its best walk pruned by line of sight,
    /// whether it prunes the shortest walks of every iteration or only the
    /// final best: on an open map, the segment from start to goal.
    #[test]
    fn a_pruning_colony_plans_the_pruned_walk() {
        let g = Grid::new(6, 4).unwrap();
        let v = Variant {
            prune: true,
            ..Variant::CLASSIC
        };
        for prune_candidates in [0, 3] {
            let p = AcoParams {
                ants: 5,
                iterations: 3,
                prune_candidates,
                ..AcoParams::default()
            };
            let plan = run_colony(&g, Cell::new(0, 0), Cell::new(5, 3), 7, &p, &v).unwrap();
            assert_eq!(
                plan.path,
                vec![Cell::new(0, 0), Cell::new(5, 3)],
                "{prune_candidates}"
            );
        }
    }

    /// An update begins with Eq. 3's evaporation: every edge keeps `1 - rho`
    /// of its pheromone, whatever its value, before any deposit.
    #[test]
    fn an_update_begins_by_evaporating_every_edge() {
        let g = Grid::from_rows(&["....", "....", "...."]).unwrap();
        let p = AcoParams {
            rho: 0.25,
            ..AcoParams::default()
        };
        let mut c = Colony::new(&g, Cell::new(0, 0), Cell::new(3, 2), &p, &Variant::CLASSIC);
        for e in 0..c.tau.len() {
            c.tau.set(e, 1.0 + e as f64);
        }
        AntGraph::begin_update(&mut c, 1);
        for e in 0..c.tau.len() {
            assert_eq!(c.tau.get(e), 0.75 * (1.0 + e as f64), "edge {e}");
        }
    }
}
