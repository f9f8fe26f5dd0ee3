//! The velocity term of Eq. 16 (lambda): `v - robot.min_speed`, m/s (a
//! constant shift that keeps the term non-negative).

use super::Critic;
use crate::local::{DwaParams, LocalContext};
use crate::local::dwa::rollout::Trajectory;

/// Speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityCritic {
    /// lambda of Eq. 16 (`velocity_weight`).
    pub weight: f64,
    /// The robot's least speed, m/s.
    pub min_speed: f64,
}

impl Critic for VelocityCritic {
    fn of(p: &DwaParams, ctx: &LocalContext) -> Self {
        VelocityCritic {
            weight: p.velocity_weight,
            min_speed: ctx.robot.min_speed,
        }
    }

    fn name(&self) -> &'static str {
        "velocity"
    }

    fn weight(&self) -> f64 {
        self.weight
    }

    fn raw(&self, t: &Trajectory) -> f64 {
        t.v - self.min_speed
    }
}
