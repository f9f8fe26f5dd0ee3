//! Parameters of the dynamic window approach (the `[dwa]` section of a scenario).
//!
//! The paper's values (its Table 5) are lost; the defaults below are ours and
//! are justified in `docs/algorithms.md` ("Eq. 12-16").

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::RobotSpec;

/// How the three terms of J (Eq. 16) are scaled before weighting: the
/// **choice** of equations.md.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Normalisation {
    /// Each term divided by its sum over the admissible samples (Fox et al. 1997).
    #[default]
    Sum,
    /// Each term mapped to [0, 1] by its minimum and maximum over the admissible samples.
    MinMax,
    /// The raw terms: heading in radians, clearance in metres, speed in m/s.
    Raw,
}

/// How a sensed obstacle moves during a rollout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ObstaclePrediction {
    /// It stays where it is now (purely reactive).
    Static,
    /// It keeps its current velocity over the horizon (default).
    #[default]
    ConstantVelocity,
}

/// The reading of `dist(v, omega)` in the admissibility test of Eq. 14.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AdmissibleDistance {
    /// Arc length travelled along the rollout before it first meets an
    /// obstacle (Fox et al.); when it meets none within the horizon, its whole
    /// arc plus the clearance at its end (free whichever way the robot goes on).
    #[default]
    ArcToCollision,
    /// The smallest clearance along the rollout (more conservative).
    MinClearance,
}

/// What the admissibility test of Eq. 14 checks beyond `dist`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BrakingCheck {
    /// Eq. 14 alone: the robot can stop within `dist` (default).
    #[default]
    Arc,
    /// Also, once a sensed obstacle moves: braking to a stop from the sample
    /// (one period at it, then `max_accel` with its curvature kept), the
    /// robot meets no sensed obstacle, each predicted at its present
    /// velocity, before it is at rest. Inert with `prediction = "static"`.
    /// `dist` measures where a mover is met by a robot driving on at the
    /// sample's speed; a mover that comes toward the robot is met sooner by
    /// one that brakes.
    Moving,
}

/// DWA sampling and scoring parameters (Eq. 12-16).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaParams {
    /// m/s between linear-velocity samples (default 0.01).
    pub v_resolution: f64,
    /// rad/s between yaw-rate samples (default 0.01).
    pub yaw_rate_resolution: f64,
    /// The rollout horizon, seconds (default 2.0).
    pub predict_time: f64,
    /// Rollout integration step, seconds; absent = the control period `dt`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rollout_dt: Option<f64>,
    /// Also sample the upper edge of the window when the resolution does not
    /// divide its width (default true; false gives `numpy.arange` sampling).
    pub include_window_max: bool,
    /// mu of Eq. 16 (heading term, default 0.2).
    pub heading_weight: f64,
    /// eta of Eq. 16 (clearance term, default 0.2).
    pub clearance_weight: f64,
    /// lambda of Eq. 16 (velocity term, default 0.1).
    pub velocity_weight: f64,
    /// Scaling of the terms of J (default `sum`).
    pub normalisation: Normalisation,
    /// Motion of sensed obstacles during a rollout (default `constant-velocity`).
    pub prediction: ObstaclePrediction,
    /// Reading of dist in Eq. 14 (default `arc-to-collision`).
    pub admissible_distance: AdmissibleDistance,
    /// What Eq. 14 checks beyond `dist` (default `arc`).
    pub braking_check: BrakingCheck,
    /// The clearance term is capped at this many metres (default 3.0).
    pub clearance_cap: f64,
    /// Extra distance kept from every obstacle in rollouts, metres (default 0.05).
    pub safety_margin: f64,
    /// A rollout passing this close to the local goal gets the best heading
    /// score (the anti-oscillation rule near the goal), metres (default 0.3).
    pub goal_reach_radius: f64,
    /// Below this speed (m/s) the robot counts as stopped for the stuck rule (default 0.05).
    pub stuck_speed: f64,
    /// Cycles stopped without choosing to speed up before rotating in place (default 5).
    pub stuck_cycles: usize,
    /// Consecutive cycles over which headway is judged for the escape rule;
    /// 0 disables it (default 20).
    pub stuck_window: usize,
    /// Less displacement than this over `stuck_window` cycles starts an
    /// escape, metres (default 0.2).
    pub stuck_distance: f64,
    /// Cycles scored without the heading term during an escape (default 30).
    pub escape_cycles: usize,
}

impl Default for DwaParams {
    fn default() -> Self {
        DwaParams {
            v_resolution: 0.01,
            yaw_rate_resolution: 0.01,
            predict_time: 2.0,
            rollout_dt: None,
            include_window_max: true,
            heading_weight: 0.2,
            clearance_weight: 0.2,
            velocity_weight: 0.1,
            normalisation: Normalisation::Sum,
            prediction: ObstaclePrediction::ConstantVelocity,
            admissible_distance: AdmissibleDistance::ArcToCollision,
            braking_check: BrakingCheck::Arc,
            clearance_cap: 3.0,
            safety_margin: 0.05,
            goal_reach_radius: 0.3,
            stuck_speed: 0.05,
            stuck_cycles: 5,
            stuck_window: 20,
            stuck_distance: 0.2,
            escape_cycles: 30,
        }
    }
}

/// Most rollout steps (`predict_time / rollout_dt`, or `/ dt` without
/// `rollout_dt`) accepted, so a cycle stays bounded.
pub const MAX_SAMPLES_PER_AXIS: f64 = 10_000.0;

/// `x` rounded to 7 significant digits, for messages.
fn round7(x: f64) -> f64 {
    format!("{x:.6e}").parse().unwrap_or(x)
}

/// Most samples per axis of the dynamic window (`window width / resolution`):
/// the square root of [`crate::local::dwa::MAX_SAMPLES`], the per-axis count
/// beyond which the DWA cycle would coarsen the resolution.
pub const MAX_WINDOW_SAMPLES_PER_AXIS: f64 = 500.0;

impl DwaParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("v_resolution", self.v_resolution),
            ("yaw_rate_resolution", self.yaw_rate_resolution),
            ("predict_time", self.predict_time),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::out_of_range(name, v, "(0, inf)"));
            }
        }
        if let Some(h) = self.rollout_dt
            && !(h.is_finite() && h > 0.0 && h <= self.predict_time)
        {
            return Err(Error::out_of_range("rollout_dt", h, "(0, predict_time]"));
        }
        if let Some(h) = self.rollout_dt
            && self.predict_time / h > MAX_SAMPLES_PER_AXIS
        {
            return Err(Error::out_of_range(
                "rollout_dt",
                h,
                &format!(
                    "[predict_time / 10000, predict_time] = [{}, {}] s",
                    self.predict_time / MAX_SAMPLES_PER_AXIS,
                    self.predict_time
                ),
            ));
        }
        for (name, v) in [
            ("heading_weight", self.heading_weight),
            ("clearance_weight", self.clearance_weight),
            ("velocity_weight", self.velocity_weight),
            ("safety_margin", self.safety_margin),
            ("goal_reach_radius", self.goal_reach_radius),
            ("stuck_speed", self.stuck_speed),
            ("stuck_distance", self.stuck_distance),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::out_of_range(name, v, "[0, inf)"));
            }
        }
        if !(self.clearance_cap.is_finite() && self.clearance_cap > 0.0) {
            return Err(Error::out_of_range(
                "clearance_cap",
                self.clearance_cap,
                "(0, inf)",
            ));
        }
        if self.stuck_cycles == 0 || self.stuck_cycles > 1_000_000 {
            return Err(Error::out_of_range_count(
                "stuck_cycles",
                self.stuck_cycles as u64,
                "[1, 1000000]",
            ));
        }
        for (name, v) in [
            ("stuck_window", self.stuck_window),
            ("escape_cycles", self.escape_cycles),
        ] {
            if v > 1_000_000 {
                return Err(Error::out_of_range_count(name, v as u64, "[0, 1000000]"));
            }
        }
        Ok(())
    }

    /// Checks the parameters that produce counts against the robot and the
    /// control period `dt`: each resolution gives at most
    /// [`MAX_WINDOW_SAMPLES_PER_AXIS`] samples across the widest dynamic
    /// window the robot can have (`min(max_speed - min_speed, 2 max_accel dt)`
    /// in v, `min(2 max_yaw_rate, 2 max_yaw_accel dt)` in omega), and without
    /// `rollout_dt` the rollout has at most [`MAX_SAMPLES_PER_AXIS`] steps of `dt`.
    pub fn check_window(&self, robot: &RobotSpec, dt: f64) -> Result<()> {
        let v_width = (robot.max_speed - robot.min_speed).min(2.0 * robot.max_accel * dt);
        let w_width = (2.0 * robot.max_yaw_rate).min(2.0 * robot.max_yaw_accel * dt);
        for (name, res, width, unit) in [
            ("v_resolution", self.v_resolution, v_width, "m/s"),
            (
                "yaw_rate_resolution",
                self.yaw_rate_resolution,
                w_width,
                "rad/s",
            ),
        ] {
            // The relative tolerance keeps the bound as printed (7 digits) accepted.
            if width.is_finite() && width / res > MAX_WINDOW_SAMPLES_PER_AXIS * (1.0 + 1e-6) {
                return Err(Error::out_of_range(
                    name,
                    res,
                    &format!(
                        "[{}, inf) {unit}: at most {MAX_WINDOW_SAMPLES_PER_AXIS} samples across \
                         this robot's widest window of {width} {unit}",
                        round7(width / MAX_WINDOW_SAMPLES_PER_AXIS),
                        width = round7(width)
                    ),
                ));
            }
        }
        if self.rollout_dt.is_none() && self.predict_time / dt > MAX_SAMPLES_PER_AXIS {
            return Err(Error::out_of_range(
                "predict_time",
                self.predict_time,
                &format!(
                    "(0, {}] s: at most {MAX_SAMPLES_PER_AXIS} rollout steps of dt = {dt} s",
                    MAX_SAMPLES_PER_AXIS * dt
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_are_named() {
        DwaParams::default().validate().unwrap();
        let p = DwaParams {
            v_resolution: f64::NAN,
            ..DwaParams::default()
        };
        assert_eq!(p.validate().unwrap_err().field(), Some("v_resolution"));
        let p = DwaParams {
            safety_margin: -1.0,
            ..DwaParams::default()
        };
        assert_eq!(p.validate().unwrap_err().field(), Some("safety_margin"));
        let p: DwaParams =
            toml::from_str("normalisation = \"raw\"\nprediction = \"constant-velocity\"").unwrap();
        assert_eq!(p.normalisation, Normalisation::Raw);
        assert_eq!(p.braking_check, BrakingCheck::Arc);
        let p: DwaParams = toml::from_str("braking_check = \"moving\"").unwrap();
        assert_eq!(p.braking_check, BrakingCheck::Moving);
        assert!(toml::from_str::<DwaParams>("braking_check = \"always\"").is_err());
        assert!(toml::from_str::<DwaParams>("colour = 1").is_err());
    }
}
