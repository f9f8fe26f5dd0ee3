//! The heading term of Eq. 16 (mu): `pi - |angle from the end pose's heading
//! to the bearing of the local goal from the end position|`, radians in
//! `[0, pi]`; `pi` when the rollout passes within `goal_reach_radius` of the
//! local goal (so the robot does not circle a goal it would overshoot).

use super::Critic;
use crate::local::{DwaParams, LocalContext};
use crate::grid::Point;
use crate::local::dwa::rollout::Trajectory;
use crate::local::wrap_angle;

/// Facing the local goal at the rollout's end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingCritic {
    /// mu of Eq. 16 (`heading_weight`).
    pub weight: f64,
    /// The local goal of the cycle.
    pub goal: Point,
}

impl Critic for HeadingCritic {
    fn of(p: &DwaParams, ctx: &LocalContext) -> Self {
        HeadingCritic {
            weight: p.heading_weight,
            goal: ctx.local_goal,
        }
    }

    fn name(&self) -> &'static str {
        "heading"
    }

    fn weight(&self) -> f64 {
        self.weight
    }

    fn raw(&self, t: &Trajectory) -> f64 {
        if t.reached_goal {
            std::f64::consts::PI
        } else {
            let end_theta = t.start_theta + t.omega * t.horizon;
            let bearing = (self.goal.y - t.y).atan2(self.goal.x - t.x);
            std::f64::consts::PI - wrap_angle(bearing - end_theta).abs()
        }
    }
}
