//! Parameters of the particle swarm planner (the `[pso]` section of a scenario).

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::global::aco_params::check_count;

/// Parameters of the PSO global planner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PsoParams {
    /// Particles in the swarm.
    pub particles: usize,
    /// Iterations.
    pub iterations: usize,
    /// Intermediate waypoints each particle encodes.
    pub waypoints: usize,
}

impl Default for PsoParams {
    fn default() -> Self {
        PsoParams {
            particles: 40,
            iterations: 100,
            waypoints: 4,
        }
    }
}

impl PsoParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        check_count("particles", self.particles, 1, 100_000)?;
        check_count("iterations", self.iterations, 1, 1_000_000)?;
        check_count("waypoints", self.waypoints, 1, 64)
    }
}
