//! The path tracker: follows the global path waypoint by waypoint while no
//! unknown obstacle is sensed (the "Track the global path" lines of Algorithm 1).
//!
//! A heading P-controller on a carrot with speed scheduling:
//!
//! * **Carrot.** With local goal `P[i]` and the previous waypoint `P[i-1]`, the
//!   robot is projected onto the segment `P[i-1] P[i]`; the carrot is the point
//!   `lookahead + lookahead_time * |v|` metres further along that segment,
//!   clipped at `P[i]`. Steering
//!   to it pulls the robot back onto the segment (it never cuts toward `P[i+1]`).
//! * **Yaw rate.** `omega = heading_gain * alpha`, alpha the wrapped angle from
//!   the heading to the carrot's bearing, limited to `sqrt(2 * 0.8 b_max |alpha|)`
//!   so the turn can be stopped by the time the error is 0 (no overshoot).
//! * **Speed.** `v = min(speed_fraction * max_speed,
//!   sqrt(v_corner^2 + 2 * 0.8 a_max * d), omega_max / |curvature|) * max(cos alpha, 0)^2`,
//!   (with `max_speed` further capped at `sqrt(2 * 0.8 a_max * (R_s - r - 0.5))`,
//!   at least 10 % of `max_speed`, under `sensing_speed_limit`),
//!   with `d` the distance left to `P[i]` and `v_corner` the corner speed of
//!   `P[i]`: for a turn of angle phi, the speed at which a turn of radius
//!   `R = corner_tolerance / (1 / cos(phi / 2) - 1)` at 80 % of the maximum
//!   yaw rate is possible (so the corner is cut by at most about
//!   `corner_tolerance`), 0 when the turn exceeds `rotate_threshold`;
//!   `goal_speed` at the final goal. Beyond
//!   `rotate_threshold` of heading error the robot turns in place (`v = 0`).
//! * The command is clamped to the dynamic window `V_s ∩ V_d` (Eq. 12-13).
//!
//! The navigator advances the local goal (see [`crate::nav`]); the tracker
//! only steers toward it.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::grid::Point;
use crate::local::dwa::DynamicWindow;
use crate::local::{RobotState, wrap_angle};
use crate::scenario::RobotSpec;

/// Tracker parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerParams {
    /// Carrot distance ahead of the robot's projection on the segment at
    /// standstill, metres (default 0.5).
    pub lookahead: f64,
    /// Seconds of travel added to the carrot distance: `lookahead + lookahead_time * |v|`
    /// (default 1.5), so the approach angle to the path shrinks with speed and
    /// the yaw-rate limits do not make the robot overshoot the line.
    pub lookahead_time: f64,
    /// Yaw rate per radian of heading error, 1/s (default 2.0).
    pub heading_gain: f64,
    /// Heading error beyond which the robot turns in place, radians (default 0.8).
    pub rotate_threshold: f64,
    /// Allowed corner cut that sets the corner speed, metres (default 0.1).
    pub corner_tolerance: f64,
    /// Speed reached at the final goal, m/s (default 0.3).
    pub goal_speed: f64,
    /// Cruise speed as a fraction of `max_speed`, in (0, 1] (default 1.0).
    pub speed_fraction: f64,
    /// The local goal advances when the robot centre is this close to it, metres (default 0.1).
    pub waypoint_radius: f64,
    /// Never drive faster than the robot can stop within the sensing range
    /// (less its radius and 0.5 m), so an obstacle appearing at R_s can still
    /// be avoided (default true).
    pub sensing_speed_limit: bool,
}

impl Default for TrackerParams {
    fn default() -> Self {
        TrackerParams {
            lookahead: 0.5,
            lookahead_time: 1.5,
            heading_gain: 2.0,
            rotate_threshold: 0.8,
            corner_tolerance: 0.05,
            goal_speed: 0.3,
            speed_fraction: 1.0,
            waypoint_radius: 0.05,
            sensing_speed_limit: true,
        }
    }
}

impl TrackerParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("lookahead", self.lookahead),
            ("heading_gain", self.heading_gain),
            ("corner_tolerance", self.corner_tolerance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::out_of_range(name, v, "(0, inf)"));
            }
        }
        for (name, v) in [
            ("goal_speed", self.goal_speed),
            ("lookahead_time", self.lookahead_time),
            ("waypoint_radius", self.waypoint_radius),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::out_of_range(name, v, "[0, inf)"));
            }
        }
        if !(self.rotate_threshold > 0.0 && self.rotate_threshold <= std::f64::consts::PI) {
            return Err(Error::out_of_range(
                "rotate_threshold",
                self.rotate_threshold,
                "(0, pi]",
            ));
        }
        if !(self.speed_fraction > 0.0 && self.speed_fraction <= 1.0) {
            return Err(Error::out_of_range(
                "speed_fraction",
                self.speed_fraction,
                "(0, 1]",
            ));
        }
        Ok(())
    }
}

/// The path-tracking controller.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    /// Its parameters.
    pub params: TrackerParams,
}

impl Tracker {
    /// A tracker with the given parameters.
    pub fn new(params: TrackerParams) -> Self {
        Tracker { params }
    }

    /// The command toward `path[target]` (the local goal), given the waypoint
    /// before it `path[target - 1]` (the robot's position when `target` is 0);
    /// always inside the dynamic window for control period `dt`.
    /// `sensing_range` is R_s (for the sensing speed limit).
    pub fn command(
        &self,
        state: &RobotState,
        path: &[Point],
        target: usize,
        robot: &RobotSpec,
        sensing_range: f64,
        dt: f64,
    ) -> (f64, f64) {
        let window = DynamicWindow::of(robot, state.v, state.omega, dt);
        let p = &self.params;
        let pos = state.position();
        let Some(&goal) = path.get(target) else {
            return window.brake();
        };
        let prev = if target == 0 { pos } else { path[target - 1] };
        let lookahead = p.lookahead + p.lookahead_time * state.v.abs();
        // Intermediate waypoints: the carrot runs on the segment's line past
        // P[i] (the navigator switches segments at the perpendicular through
        // P[i]), so it never swings round a nearby waypoint; the final goal
        // clips it.
        let last = target + 1 >= path.len();
        let carrot = carrot_on_segment(pos, prev, goal, lookahead, last);
        let d_carrot = pos.distance(carrot);
        let d_goal = pos.distance(goal);
        if d_carrot < 1e-9 {
            return window.brake();
        }
        let alpha = wrap_angle((carrot.y - pos.y).atan2(carrot.x - pos.x) - state.theta);
        // P-control, limited so that the turn can still be stopped by the time
        // the error is 0 (|omega| <= sqrt(2 * 0.8 b_max |alpha|)): no overshoot
        // from the yaw-acceleration limit.
        let brake = (2.0 * 0.8 * robot.max_yaw_accel * alpha.abs()).sqrt();
        let omega = (p.heading_gain * alpha)
            .clamp(-brake, brake)
            .clamp(-robot.max_yaw_rate, robot.max_yaw_rate);
        if alpha.abs() > p.rotate_threshold {
            return window.clamp(0.0, omega);
        }
        let v_corner = match path.get(target + 1) {
            None => p.goal_speed,
            Some(&next) => corner_speed(
                prev,
                goal,
                next,
                robot,
                p.corner_tolerance,
                p.rotate_threshold,
            ),
        };
        let decel = 0.8 * robot.max_accel;
        let d_left = (d_goal - p.waypoint_radius).max(0.0);
        let mut cruise = p.speed_fraction * robot.max_speed;
        if p.sensing_speed_limit {
            cruise = cruise.min(sensing_safe_speed(robot, sensing_range));
        }
        let curvature = 2.0 * alpha.sin().abs() / d_carrot;
        let mut v = cruise.min((v_corner * v_corner + 2.0 * decel * d_left).sqrt());
        if curvature > 1e-9 {
            v = v.min(robot.max_yaw_rate / curvature);
        }
        let c = alpha.cos().max(0.0);
        v *= c * c;
        window.clamp(v.max(0.0), omega)
    }
}

/// The speed from which the robot can stop, at 80 % of its maximum
/// deceleration, within the sensing range less its radius and 0.5 m:
/// `sqrt(2 * 0.8 a_max * max(R_s - r - 0.5, 0))`, at least 10 % of `max_speed`
/// and at most `max_speed`. Driving faster, an obstacle appearing at R_s
/// could not be avoided.
pub fn sensing_safe_speed(robot: &RobotSpec, sensing_range: f64) -> f64 {
    let room = (sensing_range - robot.radius - 0.5).max(0.0);
    (2.0 * 0.8 * robot.max_accel * room)
        .sqrt()
        .max(0.1 * robot.max_speed)
        .min(robot.max_speed)
}

/// The point `lookahead` past the projection of `pos` on the line `a b`
/// (at or after `a`), clipped to `b` when `clip`.
fn carrot_on_segment(pos: Point, a: Point, b: Point, lookahead: f64, clip: bool) -> Point {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len = dx.hypot(dy);
    if len < 1e-12 {
        return b;
    }
    let u = ((pos.x - a.x) * dx + (pos.y - a.y) * dy) / len;
    let mut s = u.max(0.0) + lookahead;
    if clip {
        s = s.min(len);
    }
    Point::new(a.x + dx * s / len, a.y + dy * s / len)
}

/// Speed at which the turn at `b` (from `a b` to `b c`) cuts the corner by at
/// most about `tolerance` metres; 0 when the turn exceeds `rotate_threshold`
/// (the robot will turn in place there).
fn corner_speed(
    a: Point,
    b: Point,
    c: Point,
    robot: &RobotSpec,
    tolerance: f64,
    rotate_threshold: f64,
) -> f64 {
    let h1 = (b.y - a.y).atan2(b.x - a.x);
    let h2 = (c.y - b.y).atan2(c.x - b.x);
    let phi = wrap_angle(h2 - h1).abs();
    if phi > rotate_threshold {
        return 0.0;
    }
    let k = 1.0 / (phi / 2.0).cos().max(1e-9) - 1.0;
    if k < 1e-12 {
        return robot.max_speed;
    }
    let radius = tolerance / k;
    (0.8 * robot.max_yaw_rate * radius).min(robot.max_speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> RobotSpec {
        RobotSpec::paper([0.0, 0.0])
    }

    #[test]
    fn command_stays_in_window_and_heads_for_the_goal() {
        let t = Tracker::default();
        let r = robot();
        let path = [Point::new(0.0, 0.0), Point::new(10.0, 0.0)];
        let mut s = RobotState::default();
        for _ in 0..200 {
            let (v, w) = t.command(&s, &path, 1, &r, 3.0, 0.1);
            assert!(DynamicWindow::of(&r, s.v, s.omega, 0.1).contains(v, w));
            s.x += v * s.theta.cos() * 0.1;
            s.y += v * s.theta.sin() * 0.1;
            s.theta += w * 0.1;
            s.v = v;
            s.omega = w;
        }
        assert!(s.x > 8.0 && s.y.abs() < 0.01, "{s:?}");
        // Facing away: turn in place.
        let s = RobotState {
            theta: std::f64::consts::PI,
            ..RobotState::default()
        };
        let (v, w) = t.command(&s, &path, 1, &r, 3.0, 0.1);
        assert_eq!(v, 0.0);
        assert!(w.abs() > 0.0);
        assert!(
            TrackerParams {
                lookahead: -1.0,
                ..TrackerParams::default()
            }
            .validate()
            .is_err()
        );
    }
}
