//! The robot model, at the bottom of the navigation stack: the robot's
//! shape and limits ([`RobotSpec`], the scenario's `[robot]` section), its
//! state ([`RobotState`]), the commands it can reach in one control period
//! ([`DynamicWindow`], Eq. 12-13), what it senses of an unknown obstacle
//! ([`SensedObstacle`]), who chose a step's command ([`Mode`]) and how an
//! episode ended ([`Outcome`]); beside them the motion of the obstacles
//! unknown to the map ([`obstacle`]) and the exact collision geometry
//! ([`collision`]).
//!
//! `scenario`, `sim`, `local` and `nav` all build on these types; this
//! module depends on none of them (only on [`crate::grid`]), so no import
//! cycle runs through it.

pub mod collision;
pub mod obstacle;

use serde::{Deserialize, Serialize};

use crate::grid::Point;

pub use obstacle::{Motion, Obstacle};

/// Largest number of simulation steps (`time_limit / dt`) a scenario may ask for.
pub const MAX_STEPS: u64 = 10_000_000;

/// Points in a scenario file: exactly two numbers `[x, y]` (serde's
/// fixed-size arrays let the TOML reader drop extra elements unread).
pub(crate) mod point2 {
    use serde::Deserialize;
    use serde::de::{Deserializer, Error as _};

    fn exact<E: serde::de::Error>(v: Vec<f64>) -> Result<[f64; 2], E> {
        match v[..] {
            [x, y] => Ok([x, y]),
            _ => Err(E::invalid_length(v.len(), &"two numbers [x, y]")),
        }
    }

    /// `[x, y]`.
    pub fn one<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        exact(Vec::<f64>::deserialize(d)?)
    }

    /// An optional `[x, y]`.
    pub fn option<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        Option::<Vec<f64>>::deserialize(d)?.map(exact).transpose()
    }

    /// An optional list of keyframes `[t, x, y]`.
    pub fn option_track<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<Vec<[f64; 3]>>, D::Error> {
        match Option::<Vec<Vec<f64>>>::deserialize(d)? {
            None => Ok(None),
            Some(list) => list
                .into_iter()
                .enumerate()
                .map(|(i, v)| match v[..] {
                    [t, x, y] => Ok([t, x, y]),
                    _ => Err(D::Error::custom(format!(
                        "keyframe {i}: {}",
                        D::Error::invalid_length(v.len(), &"three numbers [t, x, y]")
                    ))),
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
        }
    }

    /// An optional list of `[x, y]`.
    pub fn option_list<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
        match Option::<Vec<Vec<f64>>>::deserialize(d)? {
            None => Ok(None),
            Some(list) => list
                .into_iter()
                .enumerate()
                .map(|(i, v)| {
                    exact::<D::Error>(v).map_err(|e| D::Error::custom(format!("waypoint {i}: {e}")))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
        }
    }
}

/// The `[robot]` section: shape, limits and initial pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Radius of the robot disc, metres (default 0.5).
    #[serde(default = "half")]
    pub radius: f64,
    /// Minimum linear speed, m/s (default 0; negative allows reversing).
    #[serde(default)]
    pub min_speed: f64,
    /// Maximum linear speed, m/s (default 2.0).
    #[serde(default = "two")]
    pub max_speed: f64,
    /// Maximum yaw rate, rad/s, symmetric (default pi/4).
    #[serde(default = "quarter_pi")]
    pub max_yaw_rate: f64,
    /// Maximum linear acceleration, m/s^2 (default 0.3).
    #[serde(default = "max_accel")]
    pub max_accel: f64,
    /// Maximum yaw acceleration, rad/s^2 (default pi/4).
    #[serde(default = "quarter_pi")]
    pub max_yaw_accel: f64,
    /// Start position, world metres.
    #[serde(deserialize_with = "point2::one")]
    pub start: [f64; 2],
    /// Initial heading, radians (default 0 = facing +x).
    #[serde(default)]
    pub heading: f64,
}

impl RobotSpec {
    /// The robot of the paper's Section 5.2 with the `[robot]` defaults (radius
    /// 0.5 m, v in [0, 2] m/s, |omega| <= pi/4 rad/s, a_max 0.3 m/s^2, yaw
    /// acceleration pi/4 rad/s^2), starting at `start` facing +x.
    pub fn paper(start: [f64; 2]) -> Self {
        RobotSpec {
            radius: half(),
            min_speed: 0.0,
            max_speed: two(),
            max_yaw_rate: quarter_pi(),
            max_accel: max_accel(),
            max_yaw_accel: quarter_pi(),
            start,
            heading: 0.0,
        }
    }
}

/// The robot's state in the world frame: position (m), heading (rad, from +x,
/// counter-clockwise, not wrapped), linear speed (m/s) and yaw rate (rad/s).
/// `v` and `omega` are the command executed during the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    /// x, metres.
    pub x: f64,
    /// y, metres (up).
    pub y: f64,
    /// Heading, radians.
    pub theta: f64,
    /// Linear speed, m/s.
    pub v: f64,
    /// Yaw rate, rad/s.
    pub omega: f64,
}

impl RobotState {
    /// The robot centre.
    pub fn position(&self) -> Point {
        Point::new(self.x, self.y)
    }
}

/// An obstacle unknown to the map, as sensed now: a circle with its current
/// centre, radius (0 for a point) and velocity (exact; zero for static ones).
/// A sensed unknown *cell* is not listed here: it is added to the robot's known
/// map ([`crate::local::LocalContext::grid`]) the first time it is sensed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensedObstacle {
    /// Centre, world metres.
    pub position: Point,
    /// Radius, metres.
    pub radius: f64,
    /// Velocity, m/s.
    pub velocity: Point,
}

/// The dynamic window `V_s ∩ V_d` (Eq. 12-13): the commands reachable within
/// one control period from the current `(v0, omega0)` within the robot's limits.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DynamicWindow {
    /// Lowest linear speed, m/s.
    pub v_min: f64,
    /// Highest linear speed, m/s.
    pub v_max: f64,
    /// Lowest yaw rate, rad/s.
    pub omega_min: f64,
    /// Highest yaw rate, rad/s.
    pub omega_max: f64,
}

impl DynamicWindow {
    /// `V_s ∩ V_d` for a robot moving at `(v0, omega0)` with control period `dt`:
    /// `V_s` (Eq. 12) is `[min_speed, max_speed] x [-max_yaw_rate, max_yaw_rate]`,
    /// `V_d` (Eq. 13) is `[v0 - a dt, v0 + a dt] x [omega0 - b dt, omega0 + b dt]`.
    /// When the current state lies outside `V_s` (it cannot, after a simulator
    /// step) the window collapses onto the nearest reachable edge of `V_s`.
    pub fn of(robot: &RobotSpec, v0: f64, omega0: f64, dt: f64) -> Self {
        let (v_min, v_max) = intersect(
            robot.min_speed,
            robot.max_speed,
            v0 - robot.max_accel * dt,
            v0 + robot.max_accel * dt,
        );
        let (omega_min, omega_max) = intersect(
            -robot.max_yaw_rate,
            robot.max_yaw_rate,
            omega0 - robot.max_yaw_accel * dt,
            omega0 + robot.max_yaw_accel * dt,
        );
        DynamicWindow {
            v_min,
            v_max,
            omega_min,
            omega_max,
        }
    }

    /// The command clamped into the window.
    pub fn clamp(&self, v: f64, omega: f64) -> (f64, f64) {
        let v = if v.is_finite() { v } else { 0.0 };
        let omega = if omega.is_finite() { omega } else { 0.0 };
        (
            v.clamp(self.v_min, self.v_max),
            omega.clamp(self.omega_min, self.omega_max),
        )
    }

    /// True when the command lies in the window (with a tolerance of `1e-9`).
    pub fn contains(&self, v: f64, omega: f64) -> bool {
        const EPS: f64 = 1e-9;
        v >= self.v_min - EPS
            && v <= self.v_max + EPS
            && omega >= self.omega_min - EPS
            && omega <= self.omega_max + EPS
    }

    /// The braking command: the speeds of the window closest to standstill.
    pub fn brake(&self) -> (f64, f64) {
        self.clamp(0.0, 0.0)
    }
}

/// `[a, b] ∩ [c, d]`, or the point of `[a, b]` nearest `[c, d]` when they are disjoint.
fn intersect(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    let lo = a.max(c);
    let hi = b.min(d);
    if lo <= hi {
        (lo, hi)
    } else if d < a {
        (a, a)
    } else {
        (b, b)
    }
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The robot centre came within `goal.tolerance` of the goal without a collision.
    Success,
    /// The robot disc met a blocked cell, the outside of the map or an obstacle disc.
    Collision,
    /// The time limit passed first.
    Timeout,
    /// The global planner found no path on the known map.
    NoPath,
}

impl Outcome {
    /// The name used in JSON and tables.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
            Outcome::NoPath => "no_path",
        }
    }
}

/// Who chose the command of a step (Algorithm 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The path tracker: no unknown obstacle sensed.
    Track,
    /// The local planner: an unknown obstacle within R_s.
    Avoid,
    /// Beyond the paper: a recovery step (back up, rotate, wait;
    /// [`crate::nav::recovery`]).
    Recover,
}

impl Mode {
    /// The name used in JSON (`track`, `avoid`).
    pub fn name(self) -> &'static str {
        match self {
            Mode::Track => "track",
            Mode::Avoid => "avoid",
            Mode::Recover => "recover",
        }
    }
}

/// Default of several radii and tolerances, metres.
pub(crate) fn half() -> f64 {
    0.5
}
fn two() -> f64 {
    2.0
}
fn quarter_pi() -> f64 {
    std::f64::consts::FRAC_PI_4
}
fn max_accel() -> f64 {
    0.3
}
