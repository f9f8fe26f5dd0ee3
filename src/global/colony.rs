//! The iteration loop of the ant colonies, shared by the two colony graphs
//! (`[aco] graph`): the paper's cell graph (`aco.rs`) and the field graph
//! (`aco_field.rs`, `docs/performance.md`). A graph supplies the ant's walk
//! (Eq. 1-2 on its pheromone), the pheromone update (Eq. 3 evaporation, the
//! Eq. 4 / Eq. 6 deposits, the IACO bounds), its line-of-sight pruning and
//! the cells it explored; the loop does the rest in one order for both: the
//! adaptive factors (Eq. 7-8), the walks of an iteration, the iteration's
//! best and mean, the best walk so far, the 2.1.4 pruning of each
//! iteration's shortest distinct walks, the deposit amounts and the plan.

use crate::global::aco::{DepositRule, Variant};
use crate::global::aco_params::AcoParams;
use crate::global::{Plan, iaco};
use crate::grid::{Cell, Grid, path_length};
use crate::rng::{ProjectRng, rng_from_seed};

/// One ant's walk, reused across iterations. The cell graph records cell
/// indices and edges (`8 cell + slot`); the field graph the row of each cell
/// but the goal and each move as `8 rank + slot` (the rank of the move among
/// its cell's moves), and gives the cells by [`AntGraph::walk_cells`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Walk {
    pub cells: Vec<u32>,
    pub edges: Vec<u32>,
    pub rows: Vec<u32>,
    pub moves: Vec<u8>,
    pub length: f64,
    pub arrived: bool,
}

impl Walk {
    /// Empties the walk and puts the ant on `start`.
    pub fn reset(&mut self, start: u32) {
        self.cells.clear();
        self.edges.clear();
        self.rows.clear();
        self.moves.clear();
        self.cells.push(start);
        self.length = 0.0;
        self.arrived = false;
    }
}

/// FNV-1a of a walk's cells, to recognise a walk already pruned.
pub(crate) fn walk_hash(cells: &[u32]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &c in cells {
        for b in c.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h ^ cells.len() as u64
}

/// How many recently pruned walks are remembered (by hash) and not pruned again.
pub(crate) const PRUNED_MEMORY: usize = 64;

/// What a colony graph gives the shared loop.
pub(crate) trait AntGraph {
    /// One ant's walk of iteration `stamp` with the Eq. 7-8 factors.
    fn walk(&mut self, walk: &mut Walk, rng: &mut ProjectRng, stamp: u32, alpha: f64, beta: f64);
    /// Starts pheromone update `stamp` (Eq. 3 where it is applied eagerly).
    fn begin_update(&mut self, stamp: u32);
    /// Deposits `amount` on every edge of a walk, in update `stamp`.
    fn deposit(&mut self, walk: &Walk, amount: f64, stamp: u32);
    /// Ends update `stamp` (the bounds of the bounded variants).
    fn finish_update(&mut self, stamp: u32);
    /// The line-of-sight pruning of a walk's cells into `out` (cleared first).
    fn prune_into(&self, grid: &Grid, cells: &[Cell], out: &mut Vec<Cell>);
    /// The cell indices of a walk, start to end, into `out` (cleared first).
    fn walk_cells(&self, walk: &Walk, out: &mut Vec<u32>);
    /// The cells the colony explored, for `Plan::explored`.
    fn explored(&self, grid: &Grid) -> Vec<Cell>;
}

/// An iteration's arrived walks: the shortest length `L_opt`, the mean
/// `L_ave` and the walk of the shortest (the first of equal lengths).
fn iteration_lengths(walks: &[Walk]) -> (f64, f64, Option<usize>) {
    let (mut l_opt, mut sum, mut arrived) = (f64::INFINITY, 0.0, 0usize);
    let mut best_k = None;
    for (k, w) in walks.iter().enumerate() {
        if w.arrived {
            arrived += 1;
            sum += w.length;
            if w.length < l_opt {
                l_opt = w.length;
                best_k = Some(k);
            }
        }
    }
    let l_ave = if arrived > 0 {
        sum / arrived as f64
    } else {
        f64::INFINITY
    };
    (l_opt, l_ave, best_k)
}

/// The 2.1.4 pruning of each iteration's shortest distinct walks, and the
/// shortest pruned path so far.
struct IterationPruning {
    candidates: usize,
    order: Vec<usize>,
    cells: Vec<u32>,
    raw: Vec<Cell>,
    pruned: Vec<Cell>,
    best: Vec<Cell>,
    best_length: f64,
    /// Hashes of the walks pruned lately, not pruned again.
    hashes: Vec<u64>,
}

impl IterationPruning {
    fn new(candidates: usize) -> Self {
        IterationPruning {
            candidates,
            order: Vec::new(),
            cells: Vec::new(),
            raw: Vec::new(),
            pruned: Vec::new(),
            best: Vec::new(),
            best_length: f64::INFINITY,
            hashes: Vec::with_capacity(PRUNED_MEMORY),
        }
    }

    /// Prunes the iteration's `candidates` shortest walks (each distinct walk
    /// once) and compares them by pruned length; true when one of them is the
    /// shortest pruned path so far.
    fn prune<G: AntGraph>(&mut self, colony: &G, grid: &Grid, walks: &[Walk]) -> bool {
        let mut improved = false;
        self.order.clear();
        self.order
            .extend((0..walks.len()).filter(|&k| walks[k].arrived));
        self.order
            .sort_unstable_by(|&x, &y| walks[x].length.total_cmp(&walks[y].length).then(x.cmp(&y)));
        for &k in self.order.iter().take(self.candidates) {
            // Once the colony has settled, the same walks come back every
            // iteration: prune each distinct walk once.
            colony.walk_cells(&walks[k], &mut self.cells);
            let h = walk_hash(&self.cells);
            if self.hashes.contains(&h) {
                continue;
            }
            if self.hashes.len() == PRUNED_MEMORY {
                self.hashes.remove(0);
            }
            self.hashes.push(h);
            self.raw.clear();
            self.raw
                .extend(self.cells.iter().map(|&i| grid.cell_of(i as usize)));
            colony.prune_into(grid, &self.raw, &mut self.pruned);
            let l = path_length(&self.pruned);
            if l < self.best_length - 1e-9 {
                self.best_length = l;
                self.best.clone_from(&self.pruned);
                improved = true;
            }
        }
        improved
    }
}

/// Eq. 3 and the deposits of Eq. 4 / Eq. 6 (and the elitist deposit on the
/// best walk so far) of update `stamp`.
fn update_pheromone<G: AntGraph>(
    colony: &mut G,
    walks: &[Walk],
    best: Option<&Walk>,
    (l_opt, l_ave): (f64, f64),
    stamp: u32,
    params: &AcoParams,
    variant: &Variant,
) {
    colony.begin_update(stamp);
    for w in walks.iter().filter(|w| w.arrived) {
        let amount = match variant.deposit {
            DepositRule::AntCycle => params.q / w.length,
            DepositRule::Adaptive => iaco::adaptive_deposit(
                w.length,
                l_opt,
                l_ave,
                params.q,
                params.phi,
                params.adaptive_deposit,
            ),
        };
        colony.deposit(w, amount, stamp);
    }
    if variant.elitist
        && let Some(b) = best
    {
        colony.deposit(b, params.elite_weight * params.q / b.length, stamp);
    }
    colony.finish_update(stamp);
}

/// Runs `params.iterations` iterations of `params.ants` ants on `colony`
/// (seeded by `seed`) and returns the plan.
pub(crate) fn run_iterations<G: AntGraph>(
    colony: &mut G,
    grid: &Grid,
    seed: u64,
    params: &AcoParams,
    variant: &Variant,
) -> Plan {
    let mut rng = rng_from_seed(seed);
    let t_max = params.iterations;
    let mut walks = vec![Walk::default(); params.ants];
    let mut best: Option<Walk> = None;
    let mut converged_at = None;
    let mut best_per_iteration = Vec::with_capacity(t_max);
    let mut mean_per_iteration = Vec::with_capacity(t_max);
    let prune_each = variant.prune && params.prune_candidates > 0;
    let mut pruning = IterationPruning::new(params.prune_candidates);
    for t in 1..=t_max {
        let (alpha, beta) = if variant.adaptive_factors {
            (
                iaco::adaptive_alpha(t, t_max, params.alpha),
                iaco::adaptive_beta(t, t_max, params.beta),
            )
        } else {
            (params.alpha, params.beta)
        };
        let stamp = t as u32;
        for w in &mut walks {
            colony.walk(w, &mut rng, stamp, alpha, beta);
        }
        let (l_opt, l_ave, best_k) = iteration_lengths(&walks);
        best_per_iteration.push(l_opt);
        mean_per_iteration.push(l_ave);
        if let Some(k) = best_k
            && best.as_ref().is_none_or(|b| l_opt < b.length - 1e-9)
        {
            match &mut best {
                Some(b) => b.clone_from(&walks[k]),
                None => best = Some(walks[k].clone()),
            }
            if !prune_each {
                converged_at = Some(t);
            }
        }
        if prune_each && pruning.prune(colony, grid, &walks) {
            converged_at = Some(t);
        }
        update_pheromone(
            colony,
            &walks,
            best.as_ref(),
            (l_opt, l_ave),
            stamp,
            params,
            variant,
        );
    }

    let explored = colony.explored(grid);
    let mut plan = match best {
        Some(_) if prune_each => Plan::from_path(pruning.best),
        Some(b) => {
            colony.walk_cells(&b, &mut pruning.cells);
            let cells: Vec<Cell> = pruning
                .cells
                .iter()
                .map(|&i| grid.cell_of(i as usize))
                .collect();
            if variant.prune {
                colony.prune_into(grid, &cells, &mut pruning.pruned);
                Plan::from_path(pruning.pruned)
            } else {
                Plan::from_path(cells)
            }
        }
        None => Plan::not_found(),
    };
    plan.iterations = Some(t_max);
    plan.converged_at = converged_at;
    plan.best_per_iteration = best_per_iteration;
    plan.mean_per_iteration = mean_per_iteration;
    plan.explored = explored;
    plan
}
