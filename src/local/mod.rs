//! Local planners: the dynamic window approach (DWA, Eq. 12-16), its Q-learning
//! form (QDWA, Section 3.2) and the path tracker.
//!
//! # The local-planner interface
//!
//! Every control cycle the navigator ([`crate::nav`]) hands a local planner a
//! [`LocalContext`]: the robot's state in the world frame, the local goal (the
//! next waypoint of the global path ahead of the robot) and the final goal, the
//! robot's *known* map with its distance field (the scenario's known cells plus
//! every unknown cell sensed so far), the obstacles sensed now (circles within
//! R_s, exact, with their true velocity), the robot's limits, the control period
//! `dt` and the simulation time `t`.
//!
//! The planner answers with the command `(v, omega)` to execute during the next
//! `dt`. It **must lie in the dynamic window** `V_s ∩ V_d` of Eq. 12-13
//! ([`dwa::DynamicWindow::of`]): the simulator clamps any command to it, but a
//! planner whose command is clamped has chosen blind. After the step the
//! navigator calls [`LocalPlanner::observe`] with the contexts before and after
//! and the command executed, which is where a learning planner (QDWA) updates.
//!
//! Angles are radians, counter-clockwise from +x; `theta` is not wrapped by the
//! simulator, use [`wrap_angle`] on differences.

pub mod dwa;
pub mod dwa_params;
pub mod escape;
pub mod evade;
pub mod progress;
pub mod qdwa;
pub mod qdwa_params;
pub mod qtable;
pub mod reference;
pub mod reward;
pub mod speed_plan;
pub mod state;
pub mod tracker;
pub mod yielding;

pub use crate::model::DynamicWindow;
pub use dwa::{Dwa, Evaluation, Sample};
pub use dwa_params::DwaParams;
pub use qdwa_params::QdwaParams;
pub use reference::Reference;
pub use tracker::{Tracker, TrackerParams};

use crate::grid::distance::DistanceField;
use crate::grid::{Grid, Point};
pub use crate::model::{RobotSpec, RobotState, SensedObstacle};

/// Everything a local planner sees in one control cycle.
#[derive(Debug, Clone, Copy)]
pub struct LocalContext<'a> {
    /// The robot's state.
    pub state: RobotState,
    /// The local goal: the next waypoint of the global path ahead of the robot.
    pub local_goal: Point,
    /// The final goal of the episode.
    pub final_goal: Point,
    /// The robot's known map (known cells plus unknown cells sensed so far).
    pub grid: &'a Grid,
    /// The distance field of [`LocalContext::grid`].
    pub field: &'a DistanceField,
    /// Unknown circular obstacles sensed now (within R_s).
    pub sensed: &'a [SensedObstacle],
    /// The robot's shape and limits.
    pub robot: &'a RobotSpec,
    /// Control period, seconds (the simulator step).
    pub dt: f64,
    /// Simulation time, seconds.
    pub t: f64,
}

/// A local planner: one command per control cycle.
pub trait LocalPlanner {
    /// Command-line name (`dwa`, `qdwa`).
    fn name(&self) -> &'static str;

    /// The command `(v, omega)` to execute for the next `dt`; it must lie in
    /// the dynamic window `V_s ∩ V_d` (Eq. 12-13).
    fn control(&mut self, ctx: &LocalContext) -> (f64, f64);

    /// Called after each step the planner commanded, with the context before,
    /// the command executed and the context after. For learning; default no-op.
    fn observe(&mut self, before: &LocalContext, command: (f64, f64), after: &LocalContext) {
        let _ = (before, command, after);
    }

    /// Called once at the start of each episode with the episode's seed (for a
    /// planner's own random stream, and to reset per-episode state). Default no-op.
    fn begin_episode(&mut self, seed: u64) {
        let _ = seed;
    }

    /// Called once when the episode ends, with its outcome (after the last
    /// [`LocalPlanner::observe`]); for a learner's terminal update. Default no-op.
    fn end_episode(&mut self, outcome: crate::model::Outcome) {
        let _ = outcome;
    }
}

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if !a.is_finite() {
        return 0.0;
    }
    let mut r = a.rem_euclid(TAU);
    if r > PI {
        r -= TAU;
    }
    r
}
