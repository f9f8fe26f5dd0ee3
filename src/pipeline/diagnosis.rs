//! Diagnosis of a run: why it failed ([`classify`], [`FailureCause`]) and
//! the known-future yardstick ([`known_future_time`]), the earliest arrival
//! of a robot that knows every obstacle's future.

use crate::error::Result;
use crate::grid::Point;
use crate::grid::distance::DistanceField;
use crate::model::collision::{disc_sweep_hits_map, disc_sweep_hits_obstacle};
use crate::nav::{Episode, Navigator};
use crate::scenario::Scenario;
use crate::sim::{Mode, Outcome};

use super::*;

/// Width of the position bins of the known-future yardstick, metres.
pub const YARDSTICK_CELL: f64 = 0.1;

/// The known-future yardstick of an episode: the earliest time at which a
/// robot that keeps to the smooth reference the navigator tracked along
/// `path` (the episode's pruned global path, `navigator`'s tracker) and
/// knows every obstacle's future reaches the goal of `scenario` without
/// touching one, under the robot's `max_accel`, the reference's speed
/// profile and the scenario's time limit
/// ([`crate::local::speed_plan::fastest_time`]); `None` when it finds no
/// such drive within the limit, when the reference meets an unknown static
/// cell (no robot keeping to it can pass), or when the tracker is the
/// polyline one; an
/// error when the search would be too large
/// ([`crate::local::speed_plan::MAX_WORK`]).
pub fn known_future_time(
    scenario: &Scenario,
    path: &[Point],
    navigator: &Navigator,
) -> Result<Option<f64>> {
    let tracker_params = &navigator.params.tracker;
    if !tracker_params.smooth || path.len() < 2 {
        return Ok(None);
    }
    let spec = &scenario.spec;
    let reference = tracked_reference(scenario, path, navigator);
    // An unknown static cell on the route: a robot keeping to it cannot pass,
    // whatever it knows of the movers.
    if reference_crosses_unknown(scenario, &reference) {
        return Ok(None);
    }
    crate::local::speed_plan::fastest_time(
        &reference,
        &scenario.obstacles,
        &crate::local::speed_plan::SpeedPlanSpec {
            dt: spec.sim.dt,
            accel: spec.robot.max_accel,
            radius: spec.robot.radius,
            margin: 0.0,
            goal_tolerance: spec.goal.tolerance,
            time_limit: spec.sim.time_limit,
            cell: YARDSTICK_CELL,
        },
    )
}

/// The smooth reference `navigator`'s tracker follows along `path` on
/// `scenario`'s known map.
fn tracked_reference(
    scenario: &Scenario,
    path: &[Point],
    navigator: &Navigator,
) -> crate::local::Reference {
    let spec = &scenario.spec;
    let field = DistanceField::new(&scenario.known);
    crate::local::Tracker::new(navigator.params.tracker.clone()).reference(
        path,
        &field,
        &spec.robot,
        spec.sensing.range,
    )
}

/// Whether the robot disc along `reference` overlaps an unknown static cell.
fn reference_crosses_unknown(scenario: &Scenario, reference: &crate::local::Reference) -> bool {
    crate::grid::clearance::discs_meet_cells(
        &scenario.truth,
        &scenario.unknown_cells,
        reference.points(),
        scenario.spec.robot.radius,
    )
}

/// Whether the route the tracker follows along `path` (smooth tracker)
/// crosses one of `scenario`'s unknown static cells: a robot keeping to it
/// cannot pass, which makes [`known_future_time`] `None`.
pub fn route_crosses_unknown(scenario: &Scenario, path: &[Point], navigator: &Navigator) -> bool {
    navigator.params.tracker.smooth
        && path.len() >= 2
        && !scenario.unknown_cells.is_empty()
        && reference_crosses_unknown(scenario, &tracked_reference(scenario, path, navigator))
}

/// Why a run failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FailureCause {
    /// The global planner found no path on the known map.
    NoPath,
    /// Hit a moving obstacle while the local planner was avoiding.
    MoverWhileAvoiding,
    /// Hit a moving obstacle while tracking the global path.
    MoverWhileTracking,
    /// Hit an unknown static obstacle (circle or cell).
    UnknownStatic,
    /// Hit a wall of the known map while the local planner was avoiding.
    WallWhileAvoiding,
    /// Hit a wall of the known map while tracking the global path.
    WallWhileTracking,
    /// Out of time, having moved less than [`STUCK_DISTANCE_M`] in the last [`STUCK_WINDOW_S`].
    TimeoutStuck,
    /// Out of time while still moving.
    TimeoutSlow,
}

/// A timeout is "stuck" when the robot moved less than this in the last [`STUCK_WINDOW_S`].
pub const STUCK_DISTANCE_M: f64 = 1.0;
/// The window of the stuck test, seconds.
pub const STUCK_WINDOW_S: f64 = 5.0;

impl FailureCause {
    /// The name used in reports and JSON.
    pub fn name(self) -> &'static str {
        match self {
            FailureCause::NoPath => "no path",
            FailureCause::MoverWhileAvoiding => "collision with a mover while avoiding",
            FailureCause::MoverWhileTracking => "collision with a mover while tracking",
            FailureCause::UnknownStatic => "collision with an unknown static obstacle",
            FailureCause::WallWhileAvoiding => "collision with a wall while avoiding",
            FailureCause::WallWhileTracking => "collision with a wall while tracking",
            FailureCause::TimeoutStuck => "timeout, stuck",
            FailureCause::TimeoutSlow => "timeout, still moving",
        }
    }
}

/// A failed run: how, when, where and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Failure {
    /// The algorithm id.
    pub algorithm: String,
    /// The scenario.
    pub scenario: String,
    /// The trial index.
    pub trial: usize,
    /// The run seed.
    pub seed: u64,
    /// `collision`, `timeout` or `no_path`.
    pub outcome: String,
    /// Simulation time at the end, seconds.
    pub time_s: f64,
    /// The robot's position at the end, world metres.
    pub position: [f64; 2],
    /// Distance left to the goal, metres.
    pub goal_distance_m: f64,
    /// The cause (see [`FailureCause`]).
    pub cause: String,
    /// The mode of the last step (`track` or `avoid`).
    pub mode: String,
    /// The run's known-future yardstick ([`known_future_time`]), seconds;
    /// null when no drive along the route meets the limit (or not computed).
    pub known_future_s: Option<f64>,
    /// The yardstick was not computed for this run (too large a search;
    /// the field is written only when true).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub known_future_skipped: bool,
}

/// Classifies the end of an episode; `None` on success.
pub fn classify(scenario: &Scenario, episode: &Episode) -> Option<FailureCause> {
    let tr = &episode.trace;
    match episode.outcome {
        Outcome::Success => None,
        Outcome::NoPath => Some(FailureCause::NoPath),
        Outcome::Timeout => {
            let n = tr.len();
            let back = (STUCK_WINDOW_S / tr.dt.max(1e-9)).round() as usize;
            let from = n.saturating_sub(back + 1);
            let moved: f64 = (from + 1..n)
                .map(|k| (tr.x[k] - tr.x[k - 1]).hypot(tr.y[k] - tr.y[k - 1]))
                .sum();
            Some(if moved < STUCK_DISTANCE_M {
                FailureCause::TimeoutStuck
            } else {
                FailureCause::TimeoutSlow
            })
        }
        Outcome::Collision => {
            let n = tr.len();
            let avoiding = tr.mode.last() == Some(&Mode::Avoid);
            if n == 0 {
                return Some(FailureCause::WallWhileTracking);
            }
            // A collision at step 0 (one entry) is tested at the start point.
            let a = Point::new(tr.x[n.saturating_sub(2)], tr.y[n.saturating_sub(2)]);
            let b = Point::new(tr.x[n - 1], tr.y[n - 1]);
            let r = scenario.spec.robot.radius;
            let (t0, dt) = (
                tr.t[n.saturating_sub(2)],
                tr.t[n - 1] - tr.t[n.saturating_sub(2)],
            );
            // The simulator's own test (an obstacle may turn back inside the
            // step), with a hair of slack for the trace's rounding.
            let hit_circle = scenario
                .obstacles
                .iter()
                .find(|o| disc_sweep_hits_obstacle(a, b, t0, dt, r + 1e-6, o));
            Some(match hit_circle {
                Some(o) if !o.is_static() => {
                    if avoiding {
                        FailureCause::MoverWhileAvoiding
                    } else {
                        FailureCause::MoverWhileTracking
                    }
                }
                Some(_) => FailureCause::UnknownStatic,
                None if !disc_sweep_hits_map(&scenario.known, a, b, r) => {
                    FailureCause::UnknownStatic
                }
                None if avoiding => FailureCause::WallWhileAvoiding,
                None => FailureCause::WallWhileTracking,
            })
        }
    }
}

/// The failure record of a run, `None` on success.
pub fn failure(scenario: &Scenario, trial: usize, run: &ComboRun) -> Option<Failure> {
    let cause = classify(scenario, &run.episode)?;
    let tr = &run.episode.trace;
    let (x, y) = (
        tr.x.last().copied().unwrap_or(scenario.spec.robot.start[0]),
        tr.y.last().copied().unwrap_or(scenario.spec.robot.start[1]),
    );
    Some(Failure {
        algorithm: run.algorithm.clone(),
        scenario: scenario.name.clone(),
        trial,
        seed: run.seed,
        outcome: run.episode.outcome.name().to_string(),
        time_s: tr.t.last().copied().unwrap_or(0.0),
        position: [x, y],
        goal_distance_m: Point::new(x, y).distance(scenario.goal()),
        cause: cause.name().to_string(),
        mode: tr.mode.last().map_or("track", |m| m.name()).to_string(),
        known_future_s: None,
        known_future_skipped: false,
    })
}
