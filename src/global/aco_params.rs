//! Parameters shared by every ACO variant (`aco`, `iaco`, `aco-elitist`), in one place.
//!
//! The paper's Table 2 values are lost; the defaults are chosen and justified in
//! `docs/algorithms.md`.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Parameters of the ant colony planners (the `[aco]` section of a scenario).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AcoParams {
    /// Ants per iteration (m).
    pub ants: usize,
    /// Iterations (t_max).
    pub iterations: usize,
    /// Pheromone influence alpha (alpha(0) for IACO, Eq. 7).
    pub alpha: f64,
    /// Heuristic influence beta (beta(0) for IACO, Eq. 8).
    pub beta: f64,
    /// Evaporation rate rho of Eq. 3, in (0, 1).
    pub rho: f64,
    /// Deposit constant Q of Eq. 4 and 6.
    pub q: f64,
}

impl Default for AcoParams {
    fn default() -> Self {
        AcoParams {
            ants: 30,
            iterations: 50,
            alpha: 1.0,
            beta: 5.0,
            rho: 0.3,
            q: 1.0,
        }
    }
}

impl AcoParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        check_count("ants", self.ants, 1, 100_000)?;
        check_count("iterations", self.iterations, 1, 1_000_000)?;
        check_f64("alpha", self.alpha, 0.0, 100.0, "[0, 100]")?;
        check_f64("beta", self.beta, 0.0, 100.0, "[0, 100]")?;
        if !(self.rho > 0.0 && self.rho < 1.0) {
            return Err(Error::out_of_range("rho", self.rho, "(0, 1)"));
        }
        if !(self.q.is_finite() && self.q > 0.0) {
            return Err(Error::out_of_range("q", self.q, "(0, inf)"));
        }
        Ok(())
    }
}

/// Checks an integer count against `[lo, hi]`.
pub(crate) fn check_count(name: &str, v: usize, lo: usize, hi: usize) -> Result<()> {
    if v < lo || v > hi {
        return Err(Error::bad_input(format!(
            "{v} is out of range, expected an integer in [{lo}, {hi}]"
        ))
        .with_field(name));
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
