//! The paper's improved ACO, IACO (Section 2.1, Algorithm 2), on the colony
//! engine of [`aco`](crate::global::aco):
//!
//! * **Eq. 5**, goal-oriented initial pheromone
//!   `tau_ij(0) = tau0 * d_ab / (L_ai + d_ij + d_jb)` on every allowed edge,
//!   with `L_ai` read as `d_ai`, the straight-line distance from the start
//!   (at t = 0 no ant has walked): 1 on the straight line a-b, smaller away
//!   from it (`goal_oriented_pheromone`).
//! * **Eq. 6**, adaptive deposit with positive and negative feedback around
//!   the iteration's mean length, in the literal or the rank-consistent
//!   reading ([`adaptive_deposit`], [`AdaptiveDeposit`]); the pheromone is then
//!   clamped into `[tau_min, tau_max]`, so it stays finite and positive.
//! * **Eq. 7-8**, adaptive factors `alpha(t) = 2 cos(pi t / (2 t_max)) + alpha(0)`,
//!   `beta(t) = 2 sin(pi t / (2 t_max)) + beta(0)` ([`adaptive_alpha`],
//!   [`adaptive_beta`]).
//! * **2.1.4**, greedy line-of-sight pruning
//!   ([`prune::greedy_los`](crate::global::prune::greedy_los)) of the
//!   `prune_candidates` shortest distinct walks of every iteration (default 3;
//!   the shortest pruned path wins), or of the final best walk only when it is 0.
//!
//! Algorithm 2 order per iteration: update alpha and beta; every ant builds a
//! path; evaporate (Eq. 3) and deposit (Eq. 4 summed over the ants, each ant's
//! share from Eq. 6); prune as above.

use crate::error::Result;
use crate::global::aco::{ArcsView, DepositRule, InitialPheromone, Variant, run_colony};
use crate::global::aco_params::{AcoParams, AdaptiveDeposit};
use crate::global::pheromone::PheromoneMatrix;
use crate::global::{GlobalPlanner, Plan};
use crate::grid::{Cell, Grid};

/// The IACO planner of the paper.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Iaco {
    params: AcoParams,
}

impl Iaco {
    /// An IACO planner; the parameters are validated.
    pub fn new(params: AcoParams) -> Result<Self> {
        params.validate()?;
        Ok(Iaco { params })
    }

    /// The parameters.
    pub fn params(&self) -> &AcoParams {
        &self.params
    }
}

/// The IACO variant of the colony engine.
pub(crate) const IACO: Variant = Variant {
    initial: InitialPheromone::GoalOriented,
    adaptive_factors: true,
    deposit: DepositRule::Adaptive,
    bounded: true,
    elitist: false,
    turn_penalty: false,
    prune: true,
};

impl GlobalPlanner for Iaco {
    fn name(&self) -> &'static str {
        "iaco"
    }

    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, seed: u64) -> Result<Plan> {
        run_colony(grid, start, goal, seed, &self.params, &IACO)
    }
}

/// Eq. 5 for one edge: `d_ab / (d_ai + d_ij + d_jb)` (1 on the line a-b).
pub fn goal_oriented_value(a: Cell, b: Cell, i: Cell, j: Cell) -> f64 {
    let d_ab = a.distance(b);
    let denom = a.distance(i) + i.distance(j) + j.distance(b);
    if denom > 0.0 { d_ab / denom } else { 1.0 }
}

/// Eq. 5 on every allowed edge, scaled by `tau0`; edges that are not allowed
/// (blocked or corner-cutting) get 0.
pub(crate) fn goal_oriented_pheromone(
    grid: &Grid,
    arcs: &ArcsView<'_>,
    start: Cell,
    goal: Cell,
    tau0: f64,
) -> PheromoneMatrix {
    let mut m = PheromoneMatrix::uniform(arcs.cells(), 0.0);
    for i in 0..arcs.cells() {
        let ci = grid.cell_of(i);
        for (j, e) in arcs.out_of(i) {
            m.set(
                e,
                tau0 * goal_oriented_value(start, goal, ci, grid.cell_of(j)),
            );
        }
    }
    m
}

/// Eq. 7: `alpha(t) = 2 cos(pi t / (2 t_max)) + alpha(0)`, t = 1..t_max.
pub fn adaptive_alpha(t: usize, t_max: usize, alpha0: f64) -> f64 {
    let x = std::f64::consts::PI * t as f64 / (2.0 * t_max.max(1) as f64);
    2.0 * x.cos() + alpha0
}

/// Eq. 8: `beta(t) = 2 sin(pi t / (2 t_max)) + beta(0)`, t = 1..t_max.
pub fn adaptive_beta(t: usize, t_max: usize, beta0: f64) -> f64 {
    let x = std::f64::consts::PI * t as f64 / (2.0 * t_max.max(1) as f64);
    2.0 * x.sin() + beta0
}

/// Eq. 6: the pheromone ant k lays on each edge of its path, given its length
/// `l_k`, the iteration's best `l_opt` and mean `l_ave`.
///
/// When `l_ave - l_opt` vanishes (every ant equally long, or a single ant),
/// the adaptive term is dropped and the deposit is Eq. 4's `Q / L_k`. The
/// result may be negative (negative feedback); the caller clamps the
/// pheromone afterwards.
pub fn adaptive_deposit(
    l_k: f64,
    l_opt: f64,
    l_ave: f64,
    q: f64,
    phi: f64,
    reading: AdaptiveDeposit,
) -> f64 {
    let base = q / l_k;
    let spread = l_ave - l_opt;
    if !spread.is_finite() || spread <= 1e-9 * l_ave.abs().max(1.0) {
        return base;
    }
    match reading {
        AdaptiveDeposit::Literal => {
            let r = (l_k - l_opt) / spread;
            if l_k <= l_ave {
                base + phi * r
            } else {
                base - phi * r
            }
        }
        AdaptiveDeposit::RankConsistent => base + phi * (l_ave - l_k) / spread,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq5_is_one_on_the_line_and_falls_off() {
        let a = Cell::new(0, 0);
        let b = Cell::new(10, 0);
        assert!((goal_oriented_value(a, b, Cell::new(3, 0), Cell::new(4, 0)) - 1.0).abs() < 1e-12);
        let off = goal_oriented_value(a, b, Cell::new(3, 3), Cell::new(4, 3));
        assert!(off < 1.0 && off > 0.0);
        // Moving backwards is penalised.
        let back = goal_oriented_value(a, b, Cell::new(4, 0), Cell::new(3, 0));
        assert!(back < 1.0);
        // Start, goal and both ends at one cell: 1, not 0 / 0.
        assert_eq!(goal_oriented_value(a, a, a, a), 1.0);
    }

    #[test]
    fn the_planner_keeps_its_parameters() {
        let p = AcoParams {
            ants: 7,
            ..AcoParams::default()
        };
        assert_eq!(Iaco::new(p.clone()).unwrap().params(), &p);
        assert_eq!(Iaco::new(p.clone()).unwrap().name(), "iaco");
        assert!(Iaco::new(AcoParams { ants: 0, ..p }).is_err());
    }

    #[test]
    fn eq7_eq8_endpoints() {
        assert!((adaptive_alpha(0, 100, 1.0) - 3.0).abs() < 1e-12);
        assert!((adaptive_alpha(100, 100, 1.0) - 1.0).abs() < 1e-12);
        assert!((adaptive_beta(0, 100, 7.0) - 7.0).abs() < 1e-12);
        assert!((adaptive_beta(100, 100, 7.0) - 9.0).abs() < 1e-12);
        assert!(adaptive_alpha(30, 100, 1.0) > adaptive_alpha(60, 100, 1.0));
    }

    #[test]
    fn eq6_readings() {
        let (q, phi) = (1.0, 0.1);
        // Rank-consistent: the best ant gets the largest bonus, the mean none.
        let best = adaptive_deposit(10.0, 10.0, 12.0, q, phi, AdaptiveDeposit::RankConsistent);
        let mean = adaptive_deposit(12.0, 10.0, 12.0, q, phi, AdaptiveDeposit::RankConsistent);
        let bad = adaptive_deposit(16.0, 10.0, 12.0, q, phi, AdaptiveDeposit::RankConsistent);
        assert!((best - (0.1 + 0.1)).abs() < 1e-12);
        assert!((mean - 1.0 / 12.0).abs() < 1e-12);
        assert!(bad < 0.0);
        // Literal: the best ant gets no bonus, the mean ant phi.
        let best = adaptive_deposit(10.0, 10.0, 12.0, q, phi, AdaptiveDeposit::Literal);
        let mean = adaptive_deposit(12.0, 10.0, 12.0, q, phi, AdaptiveDeposit::Literal);
        assert!((best - 0.1).abs() < 1e-12);
        assert!((mean - (1.0 / 12.0 + 0.1)).abs() < 1e-12);
        // Literal, worse than the mean: phi (L_k - L_opt) / spread is taken off.
        let worse = adaptive_deposit(16.0, 10.0, 12.0, q, phi, AdaptiveDeposit::Literal);
        assert!((worse - (1.0 / 16.0 - 0.3)).abs() < 1e-12, "{worse}");
        // Guard: L_ave = L_opt.
        let same = adaptive_deposit(10.0, 10.0, 10.0, q, phi, AdaptiveDeposit::Literal);
        assert!((same - 0.1).abs() < 1e-12);
        assert!(
            adaptive_deposit(10.0, 10.0, f64::INFINITY, q, phi, AdaptiveDeposit::Literal)
                .is_finite()
        );
    }

    /// The planner runs the IACO colony: a path from start to goal through
    /// free neighbouring cells, after the configured iterations.
    #[test]
    fn the_planner_finds_a_path_around_a_wall() {
        let g = Grid::from_rows(&["......", ".####.", "......"]).unwrap();
        let p = AcoParams {
            iterations: 20,
            ..AcoParams::default()
        };
        let plan = Iaco::new(p)
            .unwrap()
            .plan(&g, Cell::new(0, 1), Cell::new(5, 1), 3)
            .unwrap();
        assert!(plan.found);
        assert_eq!(plan.path.first(), Some(&Cell::new(0, 1)));
        assert_eq!(plan.path.last(), Some(&Cell::new(5, 1)));
        assert!(plan.path.iter().all(|&c| g.is_free(c)));
        assert!(plan.length >= 4.0 + 2.0 * std::f64::consts::SQRT_2 - 1e-9);
        assert_eq!(plan.iterations, Some(20));
        assert_eq!(plan.best_per_iteration.len(), 20);
    }

    /// Eq. 6's guard is relative: a spread `L_ave - L_opt` of at most 1e-9
    /// of the mean counts as none and leaves Eq. 4's `Q / L_k`, under both
    /// readings. At a mean of 2^20 a spread of 2^-12 (2.4e-4, below
    /// 1.05e-3) is none; 2^-8 (3.9e-3) is not, and the ant at the mean
    /// (literal) or the best ant (rank-consistent) gets phi more.
    #[test]
    fn a_spread_below_a_billionth_of_the_mean_counts_as_none() {
        let (q, phi) = (1.0, 0.1);
        let l_ave = 1_048_576.0;
        for (spread, bonus) in [(2f64.powi(-12), 0.0), (2f64.powi(-8), phi)] {
            let l_opt = l_ave - spread;
            let at_mean = adaptive_deposit(l_ave, l_opt, l_ave, q, phi, AdaptiveDeposit::Literal);
            assert_eq!(at_mean, q / l_ave + bonus, "literal, spread {spread}");
            let best =
                adaptive_deposit(l_opt, l_opt, l_ave, q, phi, AdaptiveDeposit::RankConsistent);
            assert_eq!(best, q / l_opt + bonus, "rank-consistent, spread {spread}");
        }
    }
}

/// Eq. 3 and Eq. 7-8 inside the planner, not only their formulas: each is
/// switched off in turn (Eq. 7-8 by the variant's flag, Eq. 3 by a
/// negligible `rho`) and must change what the colony does in the direction
/// of Section 2.1.3: the colony settles (a small spread between the
/// iteration's mean and best walk late in the run) and converges earlier.
/// Six seeds on random-32-32-20, corner to corner; measured means (spread
/// over the last 20 iterations, iteration of the last improvement): IACO
/// 2.3 m at 20.8, without Eq. 7-8 9.3 m at 25.7, without evaporation
/// 18.5 m at 45.2.
#[cfg(test)]
mod behaviour {
    use super::*;
    use crate::io::movingai::parse_map;
    use std::path::Path;

    /// Means over `seeds` runs: (spread late in the run, convergence iteration).
    fn colony(params: &AcoParams, variant: &Variant, seeds: u64) -> (f64, f64) {
        let g = parse_map(
            include_str!("../../tests/data/random-32-32-20.map"),
            Path::new("random-32-32-20.map"),
        )
        .expect("the committed map");
        let (start, goal) = (Cell::new(1, 1), Cell::new(30, 30));
        let (mut spread, mut converged) = (0.0, 0.0);
        for seed in 0..seeds {
            let p = run_colony(&g, start, goal, seed, params, variant).expect("plans");
            assert!(p.found);
            let n = p.best_per_iteration.len();
            let late: Vec<f64> = (n - 20..n)
                .filter(|&k| p.mean_per_iteration[k].is_finite())
                .map(|k| p.mean_per_iteration[k] - p.best_per_iteration[k])
                .collect();
            assert!(!late.is_empty(), "no ant arrived late in the run");
            spread += late.iter().sum::<f64>() / late.len() as f64;
            converged += p.converged_at.expect("converged") as f64;
        }
        (spread / seeds as f64, converged / seeds as f64)
    }

    #[test]
    fn adaptive_factors_settle_the_colony_and_speed_convergence() {
        let p = AcoParams::default();
        let (spread, converged) = colony(&p, &IACO, 6);
        let fixed = Variant {
            adaptive_factors: false,
            ..IACO
        };
        let (spread_fixed, converged_fixed) = colony(&p, &fixed, 6);
        assert!(
            spread < 0.5 * spread_fixed,
            "late spread {spread:.3} with Eq. 7-8, {spread_fixed:.3} without"
        );
        assert!(
            converged < converged_fixed,
            "converged at {converged:.1} with Eq. 7-8, {converged_fixed:.1} without"
        );
    }

    #[test]
    fn evaporation_settles_the_colony_and_speeds_convergence() {
        let p = AcoParams::default();
        let (spread, converged) = colony(&p, &IACO, 6);
        let none = AcoParams { rho: 1e-9, ..p };
        let (spread_none, converged_none) = colony(&none, &IACO, 6);
        assert!(
            spread < 0.5 * spread_none,
            "late spread {spread:.3} with evaporation, {spread_none:.3} without"
        );
        assert!(
            converged < converged_none,
            "converged at {converged:.1} with evaporation, {converged_none:.1} without"
        );
    }

    /// Eq. 5 in the planner: the first iteration's ants, on an open map,
    /// walk shorter on the goal-oriented pheromone than on a uniform one
    /// (measured means of four seeds: 94.1 against 109.5 cells).
    #[test]
    fn eq5_shortens_the_first_walks() {
        let rows = vec![".".repeat(24); 24];
        let g = Grid::from_rows(&rows).unwrap();
        let p = AcoParams {
            iterations: 1,
            ants: 60,
            beta: 1.0,
            ..AcoParams::default()
        };
        let uniform = Variant {
            initial: InitialPheromone::Uniform,
            ..IACO
        };
        let (start, goal) = (Cell::new(0, 12), Cell::new(23, 12));
        let mean = |v: &Variant| {
            (0..4)
                .map(|seed| {
                    run_colony(&g, start, goal, seed, &p, v)
                        .unwrap()
                        .mean_per_iteration[0]
                })
                .sum::<f64>()
                / 4.0
        };
        let (oriented, flat) = (mean(&IACO), mean(&uniform));
        assert!(
            oriented < 0.95 * flat,
            "first mean walk {oriented:.2} with Eq. 5, {flat:.2} without"
        );
    }
}
