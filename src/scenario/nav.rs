//! The `[nav]` section of a scenario: the navigator's parameters
//! ([`NavParams`]: the path tracker, pruning, the planning margin, the avoid
//! and replan policies, the yielding) and the route refinement's
//! ([`RefineParams`], `[nav.refine]`), every key with its default, range and
//! meaning in docs/parameters.md and settable with `--set nav.KEY=VALUE`.
//! The navigator ([`crate::nav`]) and the pipeline ([`crate::pipeline`])
//! re-export these types; they live here, below both, so the scenario can
//! hold them without an import cycle.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::local::TrackerParams;
use crate::local::yielding::YieldParams;

/// Largest `prune_window`: how many waypoints ahead pruning may look.
pub const MAX_PRUNE_WINDOW: usize = 100_000;

/// Navigator parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NavParams {
    /// The path tracker.
    pub tracker: TrackerParams,
    /// Prune the global path with line of sight (default true).
    pub prune: bool,
    /// Clearance beyond the robot radius a pruned segment keeps from known
    /// blocked cells where the unpruned path had it, metres (default 0.1).
    pub prune_margin: f64,
    /// How many waypoints ahead pruning looks for a shortcut (default 64).
    pub prune_window: usize,
    /// Plan on the known map inflated by the robot radius plus this margin
    /// (cells whose centre is closer are blocked), falling back to the
    /// uninflated map when that has no path or blocks the start or goal;
    /// metres, negative disables inflation (default 0.1).
    pub plan_margin: f64,
    /// What the robot does while an unknown obstacle is sensed (default
    /// [`AvoidPolicy::Local`], Algorithm 1).
    pub avoid: AvoidPolicy,
    /// The yielding of [`AvoidPolicy::Yield`].
    pub yielding: YieldParams,
    /// When the navigator plans again (default [`Replan::Never`], Algorithm 1).
    pub replan: Replan,
    /// How a combination's route is refined for the robot disc before it is
    /// tracked (`[nav.refine]`, [`crate::pipeline::run_combo`]).
    pub refine: RefineParams,
}

/// When the navigator plans its route again: beyond the paper, whose
/// Algorithm 1 plans once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Replan {
    /// Never: the route of the first plan is kept (Algorithm 1).
    #[default]
    Never,
    /// When newly sensed unknown cells block the rest of the route (the
    /// robot disc would meet one along it), the global planner plans again
    /// from the robot's position on the robot's map as it now is. While the
    /// route is clear of them, sensed cells are obstacles of that map like
    /// any other and do not hand the cycle to the local planner; unknown
    /// circles still do. When no new route is found the old one is kept and
    /// sensed cells count as in Algorithm 1.
    Blocked,
}

impl Replan {
    /// The name in files and on the command line: `never` or `blocked`.
    pub fn name(self) -> &'static str {
        match self {
            Replan::Never => "never",
            Replan::Blocked => "blocked",
        }
    }
}

/// Algorithm 1's avoid branch: who commands the robot while an unknown
/// obstacle is sensed within R_s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum AvoidPolicy {
    /// The local planner (DWA or QDWA), every cycle: the paper's reading.
    #[default]
    Local,
    /// Beyond the paper: when only moving obstacles are sensed and the robot
    /// is on its smooth reference, it keeps to the reference and yields by
    /// speed alone while a passively safe speed exists
    /// ([`crate::local::yielding`]); otherwise the local planner, as `local`.
    Yield,
}

impl AvoidPolicy {
    /// The name in files and on the command line: `local` or `yield`.
    pub fn name(self) -> &'static str {
        match self {
            AvoidPolicy::Local => "local",
            AvoidPolicy::Yield => "yield",
        }
    }
}

impl Default for NavParams {
    fn default() -> Self {
        NavParams {
            tracker: TrackerParams::default(),
            prune: true,
            prune_margin: 0.1,
            prune_window: 64,
            plan_margin: 0.1,
            avoid: AvoidPolicy::Local,
            yielding: YieldParams::default(),
            replan: Replan::Never,
            refine: RefineParams::default(),
        }
    }
}

impl NavParams {
    /// Whether every parameter is its default (a scenario without `[nav]`).
    pub fn is_default(&self) -> bool {
        *self == NavParams::default()
    }

    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        self.tracker
            .validate()
            .map_err(|e| e.in_section("tracker"))?;
        if !(self.prune_margin.is_finite() && self.prune_margin >= 0.0) {
            return Err(Error::out_of_range(
                "prune_margin",
                self.prune_margin,
                "[0, inf)",
            ));
        }
        if self.prune_window == 0 || self.prune_window > MAX_PRUNE_WINDOW {
            return Err(Error::out_of_range_count(
                "prune_window",
                self.prune_window as u64,
                &format!("[1, {MAX_PRUNE_WINDOW}]"),
            ));
        }
        self.yielding
            .validate()
            .map_err(|e| e.in_section("yielding"))?;
        self.refine.validate().map_err(|e| e.in_section("refine"))?;
        if !self.plan_margin.is_finite() {
            return Err(Error::out_of_range(
                "plan_margin",
                self.plan_margin,
                "(-inf, inf), finite (negative disables inflation)",
            ));
        }
        Ok(())
    }
}

/// How the global path is made fit for the robot disc before it is tracked
/// (see [`crate::pipeline::route::corridor_route`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefineParams {
    /// Refine at all (default true).
    pub enabled: bool,
    /// Clearance sought beyond the robot radius, metres (default 0.3).
    pub margin: f64,
    /// How far the route may leave the planner's path, metres (default 1.0).
    pub corridor: f64,
    /// Lattice step of the route search, metres (default 0.25).
    pub step: f64,
}

impl Default for RefineParams {
    fn default() -> Self {
        RefineParams {
            enabled: true,
            margin: 0.3,
            corridor: 1.0,
            step: 0.25,
        }
    }
}

impl RefineParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        use crate::global::aco_params::check_f64;
        check_f64("margin", self.margin, 0.0, 10.0, "[0, 10]")?;
        check_f64("corridor", self.corridor, 1e-3, 100.0, "[0.001, 100]")?;
        check_f64("step", self.step, 0.01, 10.0, "[0.01, 10]")
    }
}
