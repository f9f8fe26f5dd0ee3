//! Parameters shared by every ACO variant (`aco`, `iaco`, `aco-elitist`), in one place.
//!
//! The paper's Table 2 values are lost. The defaults are the values of the
//! grid-ACO literature (m = 50 ants, t_max = 100 iterations, alpha = 1,
//! beta = 7, rho = 0.3, Q = 1, as in the widely reproduced MATLAB grid-ACO
//! code the paper's MATLAB experiments most likely started from), and every
//! **choice** of `paper/equations.md` defaults to the reading that measured
//! better on maps the experiments do not report. The justification and the
//! measurements are in `docs/algorithms.md` ("ACO parameters").

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Eq. 2, the heuristic `eta_ij` (a **choice** of equations.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Heuristic {
    /// Literal Eq. 2: `eta_ij = 1 / d_ij`, the length of the step from i to j
    /// (1 or 1/sqrt 2 on an 8-grid, barely informative).
    StepDistance,
    /// The common reading: `eta_ij = 1 / d_jb`, j's distance to the goal b.
    #[default]
    GoalDistance,
}

/// What an ant does when no allowed cell is left (a **choice** of equations.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StuckRule {
    /// The ant dies: its walk is discarded and deposits nothing.
    Die,
    /// The ant steps back to the previous cell of its path (the dead end stays
    /// tabu) and carries on, within the step budget.
    #[default]
    Backtrack,
}

/// Eq. 6, the adaptive term of the IACO deposit (a **choice** of equations.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AdaptiveDeposit {
    /// Eq. 6 as printed: `Q/L_k + phi (L_k - L_opt)/(L_ave - L_opt)` when
    /// `L_k <= L_ave`, `Q/L_k - phi (L_k - L_opt)/(L_ave - L_opt)` above.
    Literal,
    /// Rank-consistent: `Q/L_k + phi (L_ave - L_k)/(L_ave - L_opt)` for every
    /// ant (a bonus below the mean, largest for the best ant; a penalty above).
    #[default]
    RankConsistent,
}

/// The graph the ants walk (`graph` of `[aco]`); see
/// [`aco_field`](crate::global::aco_field) and `docs/performance.md`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColonyGraph {
    /// [`ColonyGraph::Cells`] on maps of at most [`AUTO_CELLS_LIMIT`] cells
    /// (every map of the paper), [`ColonyGraph::Field`] on larger ones.
    #[default]
    Auto,
    /// The paper's reading: every free cell a node, pheromone on every edge,
    /// Eq. 2 on the straight-line distance to the goal.
    Cells,
    /// The same rules with Eq. 2 on the exact geodesic distance to the goal
    /// (a distance field computed once per plan) and pheromone stored only
    /// where ants walk.
    Field,
}

/// The largest map (in cells, width x height) on which `graph = "auto"`
/// walks the cell graph: 64 x 64. The paper's maps (20 x 20 to 30 x 30) and
/// the 32 x 32 benchmark map stay on the paper's reading.
pub const AUTO_CELLS_LIMIT: usize = 64 * 64;

impl ColonyGraph {
    /// The graph used on a map of `cells` cells (`Auto` resolved).
    pub fn resolve(self, cells: usize) -> ColonyGraph {
        match self {
            ColonyGraph::Auto if cells <= AUTO_CELLS_LIMIT => ColonyGraph::Cells,
            ColonyGraph::Auto => ColonyGraph::Field,
            other => other,
        }
    }
}

/// Parameters of the ant colony planners (the `[aco]` section of a scenario).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AcoParams {
    /// Ants per iteration (m).
    pub ants: usize,
    /// Iterations (t_max).
    pub iterations: usize,
    /// Pheromone influence alpha of Eq. 1 (alpha(0) of Eq. 7 for IACO).
    pub alpha: f64,
    /// Heuristic influence beta of Eq. 1 (beta(0) of Eq. 8 for IACO).
    pub beta: f64,
    /// Evaporation rate rho of Eq. 3, in (0, 1).
    pub rho: f64,
    /// Deposit constant Q of Eq. 4 and 6.
    pub q: f64,
    /// Initial pheromone: the uniform value of classic ACO, and the scale of
    /// Eq. 5 (`tau0 * d_ab / (d_ai + d_ij + d_jb)`) and of the elitist corridor.
    pub tau0: f64,
    /// Pheromone allocation weight phi of Eq. 6.
    pub phi: f64,
    /// Lower pheromone bound (IACO): every value stays `>= tau_min > 0`.
    pub tau_min: f64,
    /// Upper pheromone bound (IACO).
    pub tau_max: f64,
    /// Eq. 2 reading.
    pub heuristic: Heuristic,
    /// What a stuck ant does.
    pub stuck: StuckRule,
    /// Step budget of one ant, as a multiple of the map's cell count (moves
    /// and backtracks both count); an ant over budget fails.
    pub step_budget: f64,
    /// Eq. 6 reading (IACO).
    pub adaptive_deposit: AdaptiveDeposit,
    /// Elitist weight e (aco-elitist): the best-so-far path receives an extra
    /// `e * Q / L_best` every iteration.
    pub elite_weight: f64,
    /// Turn penalty w of the aco-elitist heuristic: a move turning by k * 45
    /// degrees is weighted by `1 / (1 + w k)`.
    pub turn_penalty: f64,
    /// IACO: how many of each iteration's shortest walks are pruned (2.1.4)
    /// and compared by pruned length; the shortest pruned path is returned.
    /// 0 prunes only the final best walk (Algorithm 2 read literally).
    pub prune_candidates: usize,
    /// The graph the ants walk: `auto` (the default), `cells` or `field`.
    pub graph: ColonyGraph,
}

impl Default for AcoParams {
    fn default() -> Self {
        AcoParams {
            ants: 50,
            iterations: 100,
            alpha: 1.0,
            beta: 7.0,
            rho: 0.3,
            q: 1.0,
            tau0: 1.0,
            phi: 0.02,
            tau_min: 0.01,
            tau_max: 10.0,
            heuristic: Heuristic::GoalDistance,
            stuck: StuckRule::Backtrack,
            step_budget: 4.0,
            adaptive_deposit: AdaptiveDeposit::RankConsistent,
            elite_weight: 10.0,
            turn_penalty: 0.5,
            prune_candidates: 3,
            graph: ColonyGraph::Auto,
        }
    }
}

impl AcoParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        check_count("ants", self.ants, 1, 100_000)?;
        check_count("iterations", self.iterations, 1, 1_000_000)?;
        check_work("iterations", self.iterations, "ants", self.ants)?;
        check_f64("alpha", self.alpha, 0.0, 100.0, "[0, 100]")?;
        check_f64("beta", self.beta, 0.0, 100.0, "[0, 100]")?;
        if !(self.rho > 0.0 && self.rho < 1.0) {
            return Err(Error::out_of_range("rho", self.rho, "(0, 1)"));
        }
        check_positive("q", self.q)?;
        check_positive("tau0", self.tau0)?;
        check_f64("phi", self.phi, 0.0, 1e6, "[0, 1e6]")?;
        check_positive("tau_min", self.tau_min)?;
        check_positive("tau_max", self.tau_max)?;
        if self.tau_max < self.tau_min {
            return Err(Error::out_of_range(
                "tau_max",
                self.tau_max,
                &format!("[tau_min = {}, inf)", self.tau_min),
            ));
        }
        check_f64("step_budget", self.step_budget, 1.0, 1e6, "[1, 1e6]")?;
        check_f64("elite_weight", self.elite_weight, 0.0, 1e6, "[0, 1e6]")?;
        check_f64("turn_penalty", self.turn_penalty, 0.0, 1e6, "[0, 1e6]")?;
        check_count("prune_candidates", self.prune_candidates, 0, 100_000)?;
        Ok(())
    }
}

/// Most colony walks (or swarm moves) one plan may ask for: `ants x
/// iterations` (`particles x iterations` for PSO). At the default map sizes
/// 10^8 walks are hours of work; more is refused rather than left running.
pub const MAX_WORK: usize = 100_000_000;

/// Checks `count x per <= MAX_WORK`, naming `name` (the count) in the error.
pub(crate) fn check_work(name: &str, count: usize, per_name: &str, per: usize) -> Result<()> {
    if count.saturating_mul(per) > MAX_WORK {
        return Err(Error::out_of_range_count(
            name,
            count as u64,
            &format!(
                "an integer with {per_name} x {name} <= {MAX_WORK} ({per_name} = {per}, so at most {})",
                MAX_WORK / per.max(1)
            ),
        ));
    }
    Ok(())
}

/// Checks a float is finite and strictly positive.
fn check_positive(name: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::out_of_range(name, v, "(0, inf)"));
    }
    Ok(())
}

/// Checks an integer count against `[lo, hi]`.
pub(crate) fn check_count(name: &str, v: usize, lo: usize, hi: usize) -> Result<()> {
    if v < lo || v > hi {
        return Err(Error::out_of_range_count(
            name,
            v as u64,
            &format!("an integer in [{lo}, {hi}]"),
        ));
    }
    Ok(())
}

/// Checks a float is finite and in `[lo, hi]`.
pub(crate) fn check_f64(name: &str, v: f64, lo: f64, hi: f64, range: &str) -> Result<()> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(Error::out_of_range(name, v, range));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_are_named() {
        AcoParams::default().validate().unwrap();
        let bad = |f: fn(&mut AcoParams), field: &str| {
            let mut p = AcoParams::default();
            f(&mut p);
            let e = p.validate().unwrap_err();
            assert_eq!(e.field(), Some(field), "{e}");
        };
        bad(|p| p.ants = 0, "ants");
        bad(
            |p| {
                p.ants = 100_000;
                p.iterations = 1_000_000;
            },
            "iterations",
        );
        bad(|p| p.alpha = f64::NAN, "alpha");
        bad(|p| p.beta = -1.0, "beta");
        bad(|p| p.rho = 1.0, "rho");
        bad(|p| p.q = f64::INFINITY, "q");
        bad(|p| p.tau_min = 0.0, "tau_min");
        bad(|p| p.tau_max = 0.001, "tau_max");
        bad(|p| p.phi = f64::NAN, "phi");
        bad(|p| p.step_budget = 0.5, "step_budget");
    }

    #[test]
    fn choices_are_snake_case_in_toml() {
        let p: AcoParams = toml::from_str(
            "heuristic = \"step_distance\"\nstuck = \"die\"\nadaptive_deposit = \"literal\"\nants = 7",
        )
        .unwrap();
        assert_eq!(p.heuristic, Heuristic::StepDistance);
        assert_eq!(p.stuck, StuckRule::Die);
        assert_eq!(p.adaptive_deposit, AdaptiveDeposit::Literal);
        assert_eq!(p.ants, 7);
        assert_eq!(p.graph, ColonyGraph::Auto);
        let p: AcoParams = toml::from_str("graph = \"field\"").unwrap();
        assert_eq!(p.graph, ColonyGraph::Field);
        assert!(toml::from_str::<AcoParams>("graph = \"sparse\"").is_err());
        assert_eq!(ColonyGraph::Auto.resolve(30 * 30), ColonyGraph::Cells);
        assert_eq!(ColonyGraph::Auto.resolve(128 * 128), ColonyGraph::Field);
        assert_eq!(ColonyGraph::Cells.resolve(1 << 20), ColonyGraph::Cells);
        assert!(toml::from_str::<AcoParams>("antz = 3").is_err());
    }
}
