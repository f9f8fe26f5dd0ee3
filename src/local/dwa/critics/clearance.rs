//! The clearance term of Eq. 16 (eta): the smallest distance from the robot
//! disc (inflated by `safety_margin`) to an obstacle along the rollout,
//! metres, capped at `clearance_cap` and 0 once the rollout meets one.

use super::Critic;
use crate::local::{DwaParams, LocalContext};
use crate::local::dwa::rollout::Trajectory;

/// The smallest clearance along the rollout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClearanceCritic {
    /// eta of Eq. 16 (`clearance_weight`).
    pub weight: f64,
    /// `clearance_cap`, metres.
    pub cap: f64,
}

impl Critic for ClearanceCritic {
    fn of(p: &DwaParams, _ctx: &LocalContext) -> Self {
        ClearanceCritic {
            weight: p.clearance_weight,
            cap: p.clearance_cap,
        }
    }

    fn name(&self) -> &'static str {
        "clearance"
    }

    fn weight(&self) -> f64 {
        self.weight
    }

    fn raw(&self, t: &Trajectory) -> f64 {
        t.min_clearance.clamp(0.0, self.cap)
    }
}
