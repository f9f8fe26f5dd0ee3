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
    /// The static layer of the robot's map (sensed discs that stand still,
    /// `[nav.map]`; [`crate::nav::map`]), used under [`Replan::Blocked`].
    pub map: MapParams,
    /// The recovery layer (`[nav.recovery]`; [`crate::nav::recovery`]).
    pub recovery: RecoveryParams,
    /// Narrow passages and the movers in them (`[nav.passage]`;
    /// [`crate::nav::passage`]).
    pub passage: PassageParams,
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
            map: MapParams::default(),
            recovery: RecoveryParams::default(),
            passage: PassageParams::default(),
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
        self.map.validate().map_err(|e| e.in_section("map"))?;
        self.recovery
            .validate()
            .map_err(|e| e.in_section("recovery"))?;
        self.passage
            .validate()
            .map_err(|e| e.in_section("passage"))?;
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
/// (see [`crate::nav::route::corridor_route`]).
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
    /// When no route is found at `step`, how many times the search is run
    /// again with the step halved (default 0: the path as planned; the
    /// default navigator sets 2, so a door a few centimetres wider than the
    /// robot, which a 0.25 m lattice can miss, is still found).
    pub finer: usize,
}

impl Default for RefineParams {
    fn default() -> Self {
        RefineParams {
            enabled: true,
            margin: 0.3,
            corridor: 1.0,
            step: 0.25,
            finer: 0,
        }
    }
}

/// Most halvings of the lattice step ([`RefineParams::finer`]).
pub const MAX_FINER: usize = 4;

impl RefineParams {
    /// No refinement ([`RefineParams::enabled`] false, the rest the
    /// defaults): the route maker only prunes.
    pub fn off() -> Self {
        RefineParams {
            enabled: false,
            ..RefineParams::default()
        }
    }

    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        use crate::global::aco_params::check_f64;
        check_f64("margin", self.margin, 0.0, 10.0, "[0, 10]")?;
        check_f64("corridor", self.corridor, 1e-3, 100.0, "[0.001, 100]")?;
        check_f64("step", self.step, 0.01, 10.0, "[0.01, 10]")?;
        if self.finer > MAX_FINER {
            return Err(Error::out_of_range_count(
                "finer",
                self.finer as u64,
                &format!("[0, {MAX_FINER}]"),
            ));
        }
        Ok(())
    }
}

/// Parameters of the static layer (`[nav.map]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MapParams {
    /// Put sensed discs that stand still on the robot's map (default false:
    /// Algorithm 1 maps sensed cells only; the default navigator sets it).
    pub static_discs: bool,
    /// Highest speed of a disc that stands still, m/s (default 0.02).
    pub still_speed: f64,
    /// Seconds a disc must stand still before it enters the map (default 0.5).
    pub still_time: f64,
    /// Largest distance between a belief and the sensed disc that matches it,
    /// metres (default 0.1).
    pub match_distance: f64,
    /// Plan again when a belief is cleared and the new route is shorter than
    /// this fraction of what is left of the route in force (default 0.8).
    pub shorter_fraction: f64,
}

impl Default for MapParams {
    fn default() -> Self {
        MapParams {
            static_discs: false,
            still_speed: 0.02,
            still_time: 0.5,
            match_distance: 0.1,
            shorter_fraction: 0.8,
        }
    }
}

impl MapParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        nonneg("still_speed", self.still_speed)?;
        nonneg("still_time", self.still_time)?;
        if !(self.match_distance.is_finite() && self.match_distance > 0.0) {
            return Err(Error::out_of_range(
                "match_distance",
                self.match_distance,
                "(0, inf)",
            ));
        }
        if !(self.shorter_fraction.is_finite()
            && self.shorter_fraction > 0.0
            && self.shorter_fraction <= 1.0)
        {
            return Err(Error::out_of_range(
                "shorter_fraction",
                self.shorter_fraction,
                "(0, 1]",
            ));
        }
        Ok(())
    }
}

/// Parameters of the recovery layer (`[nav.recovery]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecoveryParams {
    /// Run recoveries at all (default false: Algorithm 1 has none; the
    /// default navigator sets it).
    pub enabled: bool,
    /// Seconds without progress that start a sequence (default 8).
    pub window: f64,
    /// Least fall of what is left of the route that counts as progress,
    /// metres (default 0.3).
    pub progress: f64,
    /// Seconds of backing up (default 1.5).
    pub backup_time: f64,
    /// Backing-up speed, m/s, at most the robot's reverse speed (default 0.2).
    pub backup_speed: f64,
    /// Most seconds of rotating in place (default 3).
    pub rotate_time: f64,
    /// Seconds of waiting (default 2).
    pub wait_time: f64,
    /// Most sequences in one episode (default 4).
    pub max_sequences: usize,
}

impl Default for RecoveryParams {
    fn default() -> Self {
        RecoveryParams {
            enabled: false,
            window: 8.0,
            progress: 0.3,
            backup_time: 1.5,
            backup_speed: 0.2,
            rotate_time: 3.0,
            wait_time: 2.0,
            max_sequences: 4,
        }
    }
}

/// Most recovery sequences a parameter file may ask for.
pub const MAX_SEQUENCES: usize = 1000;

impl RecoveryParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        positive("window", self.window)?;
        nonneg("progress", self.progress)?;
        nonneg("backup_time", self.backup_time)?;
        nonneg("backup_speed", self.backup_speed)?;
        nonneg("rotate_time", self.rotate_time)?;
        nonneg("wait_time", self.wait_time)?;
        if self.max_sequences > MAX_SEQUENCES {
            return Err(Error::out_of_range_count(
                "max_sequences",
                self.max_sequences as u64,
                &format!("[0, {MAX_SEQUENCES}]"),
            ));
        }
        Ok(())
    }
}

/// Parameters of the passage layer (`[nav.passage]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PassageParams {
    /// Hold the robot before a narrow passage that a mover occupies
    /// (default false: Algorithm 1 has no such rule, and the default
    /// navigator leaves it off, docs/navigator.md "Passages").
    pub enabled: bool,
    /// The route is narrow where its clearance is below two robot radii
    /// plus this margin, metres (default 0.15): no room for a mover the
    /// robot's size beside the robot.
    pub margin: f64,
    /// How far the passage's zone reaches beyond its two ends along the
    /// route, metres (default 0.5).
    pub extension: f64,
    /// Passages whose entry is at most this far ahead along the route are
    /// checked, metres, at most the sensing range in effect (default 3).
    pub lookahead: f64,
    /// The robot's speed through a passage assumed for the crossing
    /// window, as a fraction of its top speed (default 0.5).
    pub crossing_speed: f64,
    /// Seconds of holding before a route round the passage is sought
    /// (default 8).
    pub max_wait: f64,
    /// The route round a held passage is taken when at most this many
    /// times what is left of the route in force (default 2).
    pub detour: f64,
}

impl Default for PassageParams {
    fn default() -> Self {
        PassageParams {
            enabled: false,
            margin: 0.15,
            extension: 0.5,
            lookahead: 3.0,
            crossing_speed: 0.5,
            max_wait: 8.0,
            detour: 2.0,
        }
    }
}

impl PassageParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        nonneg("margin", self.margin)?;
        nonneg("extension", self.extension)?;
        nonneg("lookahead", self.lookahead)?;
        nonneg("max_wait", self.max_wait)?;
        if !(self.crossing_speed.is_finite()
            && self.crossing_speed > 0.0
            && self.crossing_speed <= 1.0)
        {
            return Err(Error::out_of_range(
                "crossing_speed",
                self.crossing_speed,
                "(0, 1]",
            ));
        }
        if !(self.detour.is_finite() && self.detour >= 1.0) {
            return Err(Error::out_of_range("detour", self.detour, "[1, inf)"));
        }
        Ok(())
    }
}

/// `v` finite and at least 0, else the out-of-range error for `name`.
fn nonneg(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(name, v, "[0, inf)"))
    }
}

/// `v` finite and above 0, else the out-of-range error for `name`.
fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(name, v, "(0, inf)"))
    }
}
