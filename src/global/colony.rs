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

#[cfg(test)]
mod tests {
    use super::*;

    /// An iteration's shortest walk is the first of equal lengths; walks
    /// that did not arrive count in neither the shortest nor the mean.
    #[test]
    fn the_iteration_best_is_the_first_of_equal_lengths() {
        let walk = |length: f64, arrived: bool| Walk {
            length,
            arrived,
            ..Walk::default()
        };
        let walks = [
            walk(1.0, false),
            walk(7.0, true),
            walk(5.0, true),
            walk(5.0, true),
            walk(9.0, true),
        ];
        let (l_opt, l_ave, best) = iteration_lengths(&walks);
        assert_eq!((l_opt, best), (5.0, Some(2)));
        assert_eq!(l_ave, (7.0 + 5.0 + 5.0 + 9.0) / 4.0);
        assert_eq!(iteration_lengths(&[walk(3.0, false)]).2, None);
    }

    /// A colony graph whose ants walk scripted lengths: ant `k` of iteration
    /// `t` walks `lengths[t - 1][k]` cells along row 0 (`INFINITY`: it does
    /// not arrive). It records the factors, the deposits and the updates.
    struct Scripted {
        lengths: Vec<Vec<f64>>,
        stamp: u32,
        ant: usize,
        factors: Vec<(u32, f64, f64)>,
        deposits: Vec<(u32, f64, f64)>,
        updates: Vec<(bool, u32)>,
    }

    impl Scripted {
        fn new(lengths: Vec<Vec<f64>>) -> Self {
            Scripted {
                lengths,
                stamp: 0,
                ant: 0,
                factors: Vec::new(),
                deposits: Vec::new(),
                updates: Vec::new(),
            }
        }
    }

    impl AntGraph for Scripted {
        fn walk(&mut self, w: &mut Walk, _: &mut ProjectRng, stamp: u32, alpha: f64, beta: f64) {
            if stamp != self.stamp {
                self.stamp = stamp;
                self.ant = 0;
                self.factors.push((stamp, alpha, beta));
            }
            let l = self.lengths[stamp as usize - 1][self.ant];
            self.ant += 1;
            w.reset(0);
            if l.is_finite() {
                w.cells.extend(1..=l as u32);
                w.length = l;
                w.arrived = true;
            } else {
                w.cells.push(1);
                w.length = 1.0;
            }
        }
        fn begin_update(&mut self, stamp: u32) {
            self.updates.push((true, stamp));
        }
        fn deposit(&mut self, w: &Walk, amount: f64, stamp: u32) {
            self.deposits.push((stamp, w.length, amount));
        }
        fn finish_update(&mut self, stamp: u32) {
            self.updates.push((false, stamp));
        }
        fn prune_into(&self, _: &Grid, cells: &[Cell], out: &mut Vec<Cell>) {
            out.clear();
            out.extend_from_slice(cells);
        }
        fn walk_cells(&self, w: &Walk, out: &mut Vec<u32>) {
            out.clear();
            out.extend_from_slice(&w.cells);
        }
        fn explored(&self, _: &Grid) -> Vec<Cell> {
            vec![Cell::new(0, 0)]
        }
    }

    fn row() -> Grid {
        Grid::from_rows(&["............"]).unwrap()
    }

    fn params(ants: usize, iterations: usize) -> AcoParams {
        AcoParams {
            ants,
            iterations,
            q: 2.0,
            elite_weight: 10.0,
            ..AcoParams::default()
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn ant_cycle_and_elitist_deposits_follow_the_walks_and_the_best_so_far() {
        let inf = f64::INFINITY;
        let mut g = Scripted::new(vec![vec![4.0, 8.0], vec![6.0, inf], vec![3.0, 5.0]]);
        let variant = Variant {
            elitist: true,
            ..Variant::CLASSIC
        };
        let plan = run_iterations(&mut g, &row(), 1, &params(2, 3), &variant);
        // Eq. 4 (Q / L_k on every arrived walk), then e Q / L_best on the
        // best walk so far, which iteration 2 (6 > 4) does not replace.
        let expected = [
            (1, 4.0, 0.5),
            (1, 8.0, 0.25),
            (1, 4.0, 5.0),
            (2, 6.0, 2.0 / 6.0),
            (2, 4.0, 5.0),
            (3, 3.0, 2.0 / 3.0),
            (3, 5.0, 0.4),
            (3, 3.0, 20.0 / 3.0),
        ];
        assert_eq!(g.deposits.len(), expected.len(), "{:?}", g.deposits);
        for (got, want) in g.deposits.iter().zip(expected) {
            assert!(
                got.0 == want.0 && got.1 == want.1 && close(got.2, want.2),
                "{got:?} != {want:?}"
            );
        }
        let updates: Vec<(bool, u32)> = (1..=3).flat_map(|t| [(true, t), (false, t)]).collect();
        assert_eq!(g.updates, updates);
        // Without Eq. 7-8 every iteration walks with the configured factors.
        assert_eq!(g.factors, vec![(1, 1.0, 7.0), (2, 1.0, 7.0), (3, 1.0, 7.0)]);
        assert_eq!(plan.best_per_iteration, vec![4.0, 6.0, 3.0]);
        assert_eq!(plan.mean_per_iteration, vec![6.0, 6.0, 4.0]);
        assert_eq!(plan.iterations, Some(3));
        assert_eq!(plan.converged_at, Some(3));
        assert!(plan.found);
        assert_eq!(
            plan.path,
            (0..=3).map(|x| Cell::new(x, 0)).collect::<Vec<_>>()
        );
        assert_eq!(plan.explored, vec![Cell::new(0, 0)]);
    }

    #[test]
    fn an_iteration_without_an_arrival_has_no_mean_and_no_deposit() {
        let inf = f64::INFINITY;
        let mut g = Scripted::new(vec![vec![inf, inf], vec![5.0, 7.0]]);
        let plan = run_iterations(&mut g, &row(), 1, &params(2, 2), &Variant::CLASSIC);
        assert_eq!(plan.best_per_iteration, vec![inf, 5.0]);
        assert_eq!(plan.mean_per_iteration, vec![inf, 6.0]);
        assert_eq!(plan.converged_at, Some(2));
        assert_eq!(g.deposits, vec![(2, 5.0, 0.4), (2, 7.0, 2.0 / 7.0)]);
        let mut none = Scripted::new(vec![vec![inf]]);
        let plan = run_iterations(&mut none, &row(), 1, &params(1, 1), &Variant::CLASSIC);
        assert!(!plan.found && plan.path.is_empty());
        assert_eq!(plan.converged_at, None);
        assert_eq!(plan.iterations, Some(1));
    }

    #[test]
    fn iaco_deposits_eq_6_with_the_iterations_lengths_and_walks_with_eq_7_8() {
        let mut g = Scripted::new(vec![vec![4.0, 8.0, 6.0], vec![4.0, 5.0, 9.0]]);
        let variant = crate::global::iaco::IACO;
        let p = params(3, 2);
        let plan = run_iterations(&mut g, &row(), 1, &p, &variant);
        for &(t, alpha, beta) in &g.factors {
            let t = t as usize;
            assert!(
                close(alpha, iaco::adaptive_alpha(t, 2, p.alpha)),
                "alpha({t}) = {alpha}"
            );
            assert!(
                close(beta, iaco::adaptive_beta(t, 2, p.beta)),
                "beta({t}) = {beta}"
            );
        }
        assert_eq!(g.factors.len(), 2);
        let eq6 = |l, l_opt, l_ave| {
            iaco::adaptive_deposit(l, l_opt, l_ave, p.q, p.phi, p.adaptive_deposit)
        };
        let expected = [
            (1, 4.0, eq6(4.0, 4.0, 6.0)),
            (1, 8.0, eq6(8.0, 4.0, 6.0)),
            (1, 6.0, eq6(6.0, 4.0, 6.0)),
            (2, 4.0, eq6(4.0, 4.0, 6.0)),
            (2, 5.0, eq6(5.0, 4.0, 6.0)),
            (2, 9.0, eq6(9.0, 4.0, 6.0)),
        ];
        assert_eq!(g.deposits.len(), expected.len(), "{:?}", g.deposits);
        for (got, want) in g.deposits.iter().zip(expected) {
            assert!(
                got.0 == want.0 && got.1 == want.1 && close(got.2, want.2),
                "{got:?} != {want:?}"
            );
        }
        // The shorter walk of iteration 1 is pruned first and never beaten.
        assert_eq!(plan.converged_at, Some(1));
        assert_eq!(plan.length, 4.0);
        assert_eq!(plan.best_per_iteration, vec![4.0, 4.0]);
        // With no candidates only the final best walk is pruned.
        let mut g = Scripted::new(vec![vec![4.0, 8.0, 6.0], vec![5.0, 3.0, 9.0]]);
        let p = AcoParams {
            prune_candidates: 0,
            ..p
        };
        let plan = run_iterations(&mut g, &row(), 1, &p, &variant);
        assert!(plan.found);
        assert_eq!((plan.length, plan.converged_at), (3.0, Some(2)));
    }

    #[test]
    fn walks_with_the_same_cells_in_another_order_hash_apart() {
        let walks: [&[u32]; 5] = [&[0, 1, 2], &[0, 2, 1], &[0, 1, 3], &[0, 1], &[256, 1, 2]];
        for (i, a) in walks.iter().enumerate() {
            for b in &walks[i + 1..] {
                assert_ne!(walk_hash(a), walk_hash(b), "{a:?} {b:?}");
            }
        }
    }

    /// The hash is FNV-1a (64 bits) of the cells' little-endian bytes with
    /// the cell count folded in by xor: the empty walk keeps the offset
    /// basis, and the 12 bytes of `[1, 2, 3]` hash to `0xfd1f0f4381eb0395`,
    /// then xor 3.
    #[test]
    fn the_walk_hash_is_fnv_1a_of_the_cells_xor_their_count() {
        assert_eq!(walk_hash(&[]), 0xcbf2_9ce4_8422_2325);
        assert_eq!(walk_hash(&[1, 2, 3]), 0xfd1f_0f43_81eb_0395 ^ 3);
    }

    /// A later walk of the same length as the best so far does not replace
    /// it: the run converged at the first iteration that reached the length.
    #[test]
    fn a_walk_as_long_as_the_best_so_far_does_not_replace_it() {
        let mut g = Scripted::new(vec![vec![4.0], vec![4.0], vec![5.0]]);
        let plan = run_iterations(&mut g, &row(), 1, &params(1, 3), &Variant::CLASSIC);
        assert_eq!(plan.converged_at, Some(1));
        assert_eq!(plan.length, 4.0);
    }

    /// [`Scripted`] with a pruning that turns a walk of `n` cells along row
    /// 0 into the segment from the start to the column `.1` gives for `n`.
    struct Bent(Scripted, fn(usize) -> i32);

    impl AntGraph for Bent {
        fn walk(&mut self, w: &mut Walk, rng: &mut ProjectRng, stamp: u32, alpha: f64, beta: f64) {
            self.0.walk(w, rng, stamp, alpha, beta);
        }
        fn begin_update(&mut self, stamp: u32) {
            self.0.begin_update(stamp);
        }
        fn deposit(&mut self, w: &Walk, amount: f64, stamp: u32) {
            self.0.deposit(w, amount, stamp);
        }
        fn finish_update(&mut self, stamp: u32) {
            self.0.finish_update(stamp);
        }
        fn prune_into(&self, _: &Grid, cells: &[Cell], out: &mut Vec<Cell>) {
            out.clear();
            out.push(cells[0]);
            out.push(Cell::new((self.1)(cells.len()), 0));
        }
        fn walk_cells(&self, w: &Walk, out: &mut Vec<u32>) {
            self.0.walk_cells(w, out);
        }
        fn explored(&self, grid: &Grid) -> Vec<Cell> {
            self.0.explored(grid)
        }
    }

    /// With pruning candidates the plan is the shortest pruned path of the
    /// iterations' walks, not the pruning of the shortest walk, which is the
    /// plan without candidates. Here the longer the walk, the shorter its
    /// pruned path (a walk of length `l` is pruned to `10 - l`): the walk of
    /// length 4 of iteration 1 gives 6, the walk of length 3 of iteration 2
    /// gives 7.
    #[test]
    fn with_candidates_the_plan_is_the_shortest_pruned_walk() {
        let variant = crate::global::iaco::IACO;
        for (candidates, length, converged) in [(3, 6.0, 1), (0, 7.0, 2)] {
            let mut g = Bent(Scripted::new(vec![vec![4.0], vec![3.0]]), |n| 11 - n as i32);
            let p = AcoParams {
                prune_candidates: candidates,
                ..params(1, 2)
            };
            let plan = run_iterations(&mut g, &row(), 1, &p, &variant);
            assert_eq!(
                (plan.length, plan.converged_at),
                (length, Some(converged)),
                "{candidates} candidates"
            );
            assert_eq!(plan.path.len(), 2);
        }
    }

    /// A pruned path only as short as the best pruned path so far does not
    /// replace it: two distinct walks both pruned to 5 cells, the run
    /// converged at the first.
    #[test]
    fn a_pruned_path_as_short_as_the_best_does_not_replace_it() {
        let mut g = Bent(Scripted::new(vec![vec![4.0], vec![3.0]]), |_| 5);
        let plan = run_iterations(&mut g, &row(), 1, &params(1, 2), &crate::global::iaco::IACO);
        assert_eq!((plan.length, plan.converged_at), (5.0, Some(1)));
    }

    /// The best walk so far is replaced only by a walk more than 1e-9
    /// shorter: a walk shorter by exactly that keeps the first.
    #[test]
    fn a_walk_shorter_by_no_more_than_the_tolerance_does_not_replace_the_best() {
        let mut g = Scripted::new(vec![vec![4.0], vec![4.0 - 1e-9]]);
        let plan = run_iterations(&mut g, &row(), 1, &params(1, 2), &Variant::CLASSIC);
        assert_eq!((plan.length, plan.converged_at), (4.0, Some(1)));
    }
}
