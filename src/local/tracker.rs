//! The path tracker: follows the global path while no unknown obstacle is
//! sensed (the "Track the global path" lines of Algorithm 1). Two trackers,
//! chosen by [`TrackerParams::smooth`]:
//!
//! * **Smooth (default), [`Tracker::follow`].** Pure pursuit on the
//!   [`Reference`] (corner arcs within clearance, braking speed profile; see
//!   [`crate::local::reference`]), with a clear-stop check of every command
//!   when the robot is off the reference (after an avoidance).
//! * **Polyline (`smooth = false`), [`Tracker::command`].** A heading
//!   P-controller on a carrot with speed scheduling:
//!   * *Carrot.* With local goal `P[i]` and the previous waypoint `P[i-1]`,
//!     the robot is projected onto the segment `P[i-1] P[i]`; the carrot is
//!     the point `lookahead + lookahead_time * |v|` metres further along that
//!     segment's line (clipped at `P[i]` only for the final goal).
//!   * *Yaw rate.* `omega = heading_gain * alpha`, alpha the wrapped angle
//!     from the heading to the carrot's bearing, limited to
//!     `sqrt(2 * 0.8 b_max |alpha|)` so the turn can be stopped by the time
//!     the error is 0 (no overshoot).
//!   * *Speed.* `v = min(cruise, sqrt(v_corner^2 + 2 * 0.8 a_max * d),
//!     omega_max / |curvature|) * max(cos alpha, 0)^2`, with `d` the distance
//!     left to `P[i]` and `v_corner` the speed at which the turn at `P[i]`
//!     cuts the corner by about `corner_tolerance` at 80 % of the maximum
//!     yaw rate, 0 when the turn exceeds `rotate_threshold`; `goal_speed` at
//!     the final goal. Beyond `rotate_threshold` of heading error the robot
//!     turns in place (`v = 0`).
//!
//! Both cap the cruise speed ([`Tracker::cruise_speed`]) under
//! `sensing_speed_limit` and clamp every command to the dynamic window
//! `V_s ∩ V_d` (Eq. 12-13). The navigator advances the local goal (see
//! [`crate::nav`]); the tracker only steers.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::grid::distance::DistanceField;
use crate::grid::{Grid, Point};
use crate::local::reference::{Reference, ReferenceSpec};
use crate::local::{RobotState, wrap_angle};
use crate::model::DynamicWindow;
use crate::model::RobotSpec;
use crate::model::collision::disc_sweep_hits_map;

/// Tracker parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerParams {
    /// Carrot distance ahead of the robot's projection on the segment at
    /// standstill, metres (default 0.5).
    pub lookahead: f64,
    /// Seconds of travel added to the carrot distance: `lookahead + lookahead_time * |v|`
    /// (default 0.5), so the approach angle to the path shrinks with speed and
    /// the yaw-rate limits do not make the robot overshoot the line.
    pub lookahead_time: f64,
    /// Yaw rate per radian of heading error, 1/s (default 2.0).
    pub heading_gain: f64,
    /// Heading error beyond which the robot turns in place, radians (default 0.8).
    pub rotate_threshold: f64,
    /// Allowed corner cut that sets the corner speed of the polyline
    /// tracker, metres (default 0.05).
    pub corner_tolerance: f64,
    /// Speed reached at the final goal, m/s (default 0.3).
    pub goal_speed: f64,
    /// Cruise speed as a fraction of `max_speed`, in (0, 1] (default 1.0).
    pub speed_fraction: f64,
    /// The local goal advances when the robot centre is this close to it, metres (default 0.05).
    pub waypoint_radius: f64,
    /// Never drive faster than the robot can stop within the sensing range
    /// (less its radius and 0.5 m), so an obstacle appearing at R_s can still
    /// be avoided (default true).
    pub sensing_speed_limit: bool,
    /// Follow the reference with rounded corners and a speed profile
    /// ([`crate::local::reference`], pure pursuit) instead of the waypoint
    /// polyline with corner speeds (default true).
    pub smooth: bool,
    /// Clearance beyond the robot radius that every corner arc of the
    /// smooth reference keeps from the known blocked squares, metres (default 0.1).
    pub arc_margin: f64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        TrackerParams {
            lookahead: 0.5,
            lookahead_time: 0.5,
            heading_gain: 2.0,
            rotate_threshold: 0.8,
            corner_tolerance: 0.05,
            goal_speed: 0.3,
            speed_fraction: 1.0,
            waypoint_radius: 0.05,
            sensing_speed_limit: true,
            smooth: true,
            arc_margin: 0.1,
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
            ("arc_margin", self.arc_margin),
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

/// The robot's world as the tracker sees it in one cycle: the robot's
/// shape and limits, its map with the distance field, the control period.
#[derive(Debug, Clone, Copy)]
pub struct TrackerWorld<'a> {
    /// The robot.
    pub robot: &'a RobotSpec,
    /// The robot's map.
    pub grid: &'a Grid,
    /// Its distance field.
    pub field: &'a DistanceField,
    /// Control period, seconds.
    pub dt: f64,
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
        let omega = yaw_limit(robot, alpha, p.heading_gain * alpha);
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
        let cruise = self.cruise_speed(robot, sensing_range);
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

impl Tracker {
    /// The cruise speed of `robot` under these parameters: `speed_fraction *
    /// max_speed`, capped by [`sensing_safe_speed`] under `sensing_speed_limit`.
    pub fn cruise_speed(&self, robot: &RobotSpec, sensing_range: f64) -> f64 {
        let mut cruise = self.params.speed_fraction * robot.max_speed;
        if self.params.sensing_speed_limit {
            cruise = cruise.min(sensing_safe_speed(robot, sensing_range));
        }
        cruise
    }

    /// The smooth reference of waypoints `path` for this tracker
    /// ([`Reference::new`] with the cruise speed, `arc_margin` and `goal_speed`).
    pub fn reference(
        &self,
        path: &[Point],
        field: &DistanceField,
        robot: &RobotSpec,
        sensing_range: f64,
    ) -> Reference {
        Reference::new(
            path,
            field,
            robot,
            ReferenceSpec {
                cruise: self.cruise_speed(robot, sensing_range),
                arc_margin: self.params.arc_margin,
                goal_speed: self.params.goal_speed,
            },
        )
    }

    /// Pure pursuit on the smooth reference from the robot's progress sample
    /// `k` ([`Reference::progress`] for the local goal, as the navigator's
    /// [`advance_on_reference`](crate::local::progress::advance_on_reference) returns it):
    /// the carrot is `lookahead + lookahead_time * |v|` further along the
    /// reference (clipped at its end), pulled back in 0.25 m steps until the
    /// robot disc reaches it in a straight line. Beyond `rotate_threshold` of
    /// heading error to the carrot the robot turns in place (P-control as in
    /// [`Tracker::command`]); otherwise the speed is the profile's at `k`, at
    /// most `0.8 omega_max / kappa` for the pursuit curvature
    /// `kappa = 2 sin(alpha) / d` (`d` the carrot distance), times
    /// `cos(alpha)^2`, clamped to the dynamic window; the yaw rate is
    /// `kappa * max(v, 0.3 m/s)`, limited as in [`Tracker::command`]. More
    /// than 0.3 m off the reference, or heading more than 0.3 rad off its
    /// direction ([`Rejoin::Pose`]), the command must let the robot stop
    /// clear of the walls (`stop_margin`, braking with its yaw rate moving
    /// on toward the pursuit's);
    /// otherwise the hardest braking that turns toward the first of a few
    /// yaw rates with which it does (or comes least close) is sent.
    pub fn follow(
        &self,
        state: &RobotState,
        reference: &Reference,
        k: usize,
        world: &TrackerWorld,
    ) -> (f64, f64) {
        self.pursue(state, reference, k, world, Rejoin::Pose)
    }

    /// [`Tracker::follow`] with the rejoin check chosen: the yielding
    /// navigator takes the pursuit's command as its first candidate with
    /// [`Rejoin::Position`] (measured: with the heading test as well it lost
    /// held-out runs to timeouts and gained no wall clearance; see
    /// docs/algorithms.md, "Rejoining safely").
    pub fn pursue(
        &self,
        state: &RobotState,
        reference: &Reference,
        k: usize,
        world: &TrackerWorld,
        rejoin: Rejoin,
    ) -> (f64, f64) {
        let TrackerWorld {
            robot,
            grid,
            field,
            dt,
        } = *world;
        let window = DynamicWindow::of(robot, state.v, state.omega, dt);
        if reference.is_empty() {
            return window.brake();
        }
        let p = &self.params;
        let pos = state.position();
        let lookahead = p.lookahead + p.lookahead_time * state.v.abs();
        // The carrot: the farthest point up to `lookahead` along the
        // reference that the robot disc reaches in a straight line.
        let s_k = reference.s_at(k);
        let mut ahead = lookahead;
        let mut carrot = reference.point_at(s_k + ahead);
        while ahead > 0.0 && disc_sweep_hits_map(grid, pos, carrot, robot.radius) {
            ahead = (ahead - VISIBILITY_STEP).max(0.0);
            carrot = reference.point_at(s_k + ahead);
        }
        let d_carrot = pos.distance(carrot);
        if d_carrot < 1e-9 {
            return window.brake();
        }
        let alpha = wrap_angle((carrot.y - pos.y).atan2(carrot.x - pos.x) - state.theta);
        let limit = |w: f64| yaw_limit(robot, alpha, w);
        let turn = limit(p.heading_gain * alpha);
        let (command, omega) = if alpha.abs() > p.rotate_threshold {
            (window.clamp(0.0, turn), turn)
        } else {
            let kappa = 2.0 * alpha.sin() / d_carrot;
            let mut v = reference.speed_at(k);
            if kappa.abs() > 1e-9 {
                v = v.min(0.8 * robot.max_yaw_rate / kappa.abs());
            }
            let c = alpha.cos().max(0.0);
            v *= c * c;
            let (v, _) = window.clamp(v.max(0.0), 0.0);
            let omega = limit(kappa * v.max(MIN_TURN_SPEED));
            (window.clamp(v, omega), omega)
        };
        // On the reference its speed profile already brakes for what is
        // ahead; off it (rejoining after an avoidance) the command must let
        // the robot stop clear of the walls. Near it but heading across it,
        // the pursuit can overshoot the line into a wall before it has
        // turned: that is off it too.
        let off = pos.distance(reference.points()[k]);
        let on = off <= REJOIN_DISTANCE
            && match rejoin {
                Rejoin::Pose => {
                    wrap_angle(reference.direction_at(k) - state.theta).abs() <= REJOIN_HEADING
                }
                Rejoin::Position => true,
            };
        if on {
            return command;
        }
        // The command is checked as the robot would go on: its yaw rate
        // moving toward the pursuit's (the window clamps one period of it).
        let need = stop_need(state, robot, field);
        if stop_margin(need, state, command, omega, robot, field, dt) >= 0.0 {
            return command;
        }
        // The command would not let the robot stop clear of the known
        // walls: brake hardest, keeping the turn (tighter at lower speed),
        // or turning harder toward the carrot, else away from it. Each
        // braking turn is checked as the robot would fly it, its yaw rate
        // moving toward the candidate's within the window: one period
        // reaches only `max_yaw_accel dt` of it, and a check that held the
        // clamped rate would see every candidate turn the present way.
        let (v_lo, _) = window.brake();
        let side = if alpha >= 0.0 { 1.0 } else { -1.0 };
        let mut best = (f64::NEG_INFINITY, window.clamp(v_lo, turn));
        for w in [
            omega,
            turn,
            state.omega,
            0.0,
            side * robot.max_yaw_rate,
            -side * robot.max_yaw_rate,
        ] {
            let c = window.clamp(v_lo, w);
            let margin = stop_margin(need, state, c, w, robot, field, dt);
            if margin >= 0.0 {
                return c;
            }
            if margin > best.0 {
                best = (margin, c);
            }
        }
        // No braking manoeuvre keeps the clearance: the one that comes least close.
        best.1
    }
}

/// `w` limited to `omega_max` and to `sqrt(2 * 0.8 b_max |alpha|)`, so a
/// turn toward a heading error `alpha` can be stopped by the time it is 0.
fn yaw_limit(robot: &RobotSpec, alpha: f64, w: f64) -> f64 {
    let brake = (2.0 * 0.8 * robot.max_yaw_accel * alpha.abs()).sqrt();
    w.clamp(-brake, brake)
        .clamp(-robot.max_yaw_rate, robot.max_yaw_rate)
}

/// Step of the carrot's visibility search back along the reference, metres.
const VISIBILITY_STEP: f64 = 0.25;
/// Distance from the reference beyond which the tracker checks that each
/// command lets the robot stop clear of the walls, metres.
const REJOIN_DISTANCE: f64 = 0.3;
/// Heading difference from the reference's direction beyond which
/// [`Rejoin::Pose`] checks each command too, radians.
const REJOIN_HEADING: f64 = 0.3;

/// When the pure pursuit checks that its command lets the robot stop clear
/// of the known walls ([`Tracker::pursue`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejoin {
    /// More than 0.3 m from the reference, or heading more than 0.3 rad off
    /// its direction: the tracker driving ([`Tracker::follow`]).
    Pose,
    /// More than 0.3 m from the reference only: the yielding navigator's
    /// first candidate (it tests the sensed movers along the reference).
    Position,
}

/// The pure pursuit turns at `kappa * max(v, MIN_TURN_SPEED)`, so that it
/// still turns when slow, m/s.
pub const MIN_TURN_SPEED: f64 = 0.3;
/// Clearance the braking check keeps beyond the robot radius, metres.
const STOP_MARGIN: f64 = 0.02;

/// The clearance the braking check requires: the radius and
/// [`STOP_MARGIN`], or what the robot has now if that is less.
pub(crate) fn stop_need(state: &RobotState, robot: &RobotSpec, field: &DistanceField) -> f64 {
    let now = field.clearance_exact(state.position());
    (robot.radius + STOP_MARGIN).min(now - 1e-6)
}

/// The smallest clearance less the required one `need` along the braking
/// manoeuvre of the stop check (negative when it comes too close): one period
/// at `command`, then braking at 80 % of `max_accel` while the yaw rate moves
/// toward `turn_to` at 80 % of `max_yaw_accel` (kept when `turn_to` is the
/// command's).
fn stop_margin(
    need: f64,
    state: &RobotState,
    command: (f64, f64),
    turn_to: f64,
    robot: &RobotSpec,
    field: &DistanceField,
    dt: f64,
) -> f64 {
    let h = dt.min(0.1);
    let (mut x, mut y, mut th) = (state.x, state.y, state.theta);
    let (mut v, mut w) = command;
    let decel = 0.8 * robot.max_accel * h;
    let turn_to = turn_to.clamp(-robot.max_yaw_rate, robot.max_yaw_rate);
    let yaw_step = 0.8 * robot.max_yaw_accel * h;
    let mut first = (dt / h).round().max(1.0) as usize;
    // At most the time to stop from the top speed, plus the first period.
    let max_steps = first + (robot.max_speed.abs() / decel.max(1e-9)).ceil() as usize + 1;
    let mut worst = f64::INFINITY;
    for _ in 0..max_steps.min(10_000) {
        if first == 0 {
            if v.abs() <= 1e-9 {
                break;
            }
            v = if v > 0.0 {
                (v - decel).max(0.0)
            } else {
                (v + decel).min(0.0)
            };
            w += (turn_to - w).clamp(-yaw_step, yaw_step);
        } else {
            first -= 1;
        }
        x += v * th.cos() * h;
        y += v * th.sin() * h;
        th += w * h;
        worst = worst.min(field.clearance_exact(Point::new(x, y)) - need);
    }
    worst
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
    use crate::grid::distance::DistanceField;

    fn robot() -> RobotSpec {
        RobotSpec::paper([0.0, 0.0])
    }

    /// The tracker's world of the tests: `r` on `grid`, a 0.1 s period.
    fn world<'a>(r: &'a RobotSpec, grid: &'a Grid, field: &'a DistanceField) -> TrackerWorld<'a> {
        TrackerWorld {
            robot: r,
            grid,
            field,
            dt: 0.1,
        }
    }

    /// The robot at `(x, y)` heading `theta` at speed `v` and yaw rate `omega`.
    fn pose(x: f64, y: f64, theta: f64, v: f64, omega: f64) -> RobotState {
        RobotState {
            x,
            y,
            theta,
            v,
            omega,
        }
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

    /// Integrates the unicycle for one step (the simulator's model is exact
    /// arcs; Euler at 0.1 s is close enough for these checks).
    fn step(s: &mut RobotState, (v, w): (f64, f64), dt: f64) {
        s.x += v * s.theta.cos() * dt;
        s.y += v * s.theta.sin() * dt;
        s.theta += w * dt;
        s.v = v;
        s.omega = w;
    }

    /// Drives `path` on `grid` with the smooth or the polyline tracker;
    /// returns (time to within 0.3 m of the goal, smallest clearance).
    fn drive(grid: &Grid, path: &[Point], smooth: bool, mut s: RobotState) -> (Option<f64>, f64) {
        let r = robot();
        let field = DistanceField::new(grid);
        let t = Tracker::new(TrackerParams {
            smooth,
            ..TrackerParams::default()
        });
        let reference = t.reference(path, &field, &r, 3.0);
        let mut target = 1;
        let mut worst = f64::INFINITY;
        for k in 0..1200 {
            let pos = s.position();
            target =
                crate::local::progress::advance_target(path, target, pos, t.params.waypoint_radius);
            let mut progress = 0;
            if smooth {
                (target, progress) = crate::local::progress::advance_on_reference(
                    &reference,
                    path.len(),
                    target,
                    pos,
                );
            }
            if pos.distance(path[path.len() - 1]) < 0.3 {
                return (Some(k as f64 * 0.1), worst);
            }
            let c = if smooth {
                t.follow(&s, &reference, progress, &world(&r, grid, &field))
            } else {
                t.command(&s, path, target, &r, 3.0, 0.1)
            };
            assert!(DynamicWindow::of(&r, s.v, s.omega, 0.1).contains(c.0, c.1));
            step(&mut s, c, 0.1);
            worst = worst.min(field.clearance_exact(s.position()));
        }
        (None, worst)
    }

    #[test]
    fn the_smooth_tracker_rounds_corners_faster_and_keeps_clear() {
        let g = Grid::from_rows(&vec![".".repeat(24); 24]).unwrap();
        let path = [
            Point::new(2.0, 2.0),
            Point::new(14.0, 2.0),
            Point::new(14.0, 14.0),
            Point::new(4.0, 20.0),
        ];
        let start = RobotState {
            x: 2.0,
            y: 2.0,
            ..RobotState::default()
        };
        let (smooth, clear_s) = drive(&g, &path, true, start);
        let (polyline, _) = drive(&g, &path, false, start);
        let (smooth, polyline) = (smooth.unwrap(), polyline.unwrap());
        assert!(
            smooth < 0.85 * polyline,
            "smooth {smooth} s, polyline {polyline} s"
        );
        assert!(clear_s > 0.5, "{clear_s}");
    }

    /// A `width` x `height` open map with one blocked rectangle: text rows
    /// `rows` (row 0 is the top), columns `cols`.
    fn open_with_block(
        width: usize,
        height: usize,
        rows: std::ops::Range<usize>,
        cols: std::ops::Range<usize>,
    ) -> Grid {
        let mut text = vec![".".repeat(width); height];
        for row in &mut text[rows] {
            row.replace_range(cols.clone(), &"#".repeat(cols.len()));
        }
        Grid::from_rows(&text).unwrap()
    }

    #[test]
    fn rejoining_near_the_path_but_across_it_never_drives_into_a_wall() {
        // The dense map's block at x 19..21, y 11..13 and the route's turn
        // below its corner (19, 11), as a held-out run met them: after an
        // avoidance the robot was back within 0.3 m of the reference, but
        // heading east across its 45-degree descent and still turning left,
        // and the pursuit could not turn it down before the block's corner.
        let g = open_with_block(30, 20, 7..9, 19..21);
        let path = [
            Point::new(8.75, 12.0),
            Point::new(17.5, 11.25),
            Point::new(18.75, 10.0),
            Point::new(26.0, 10.0),
        ];
        for (x, y, theta, v, omega) in [
            (17.52, 10.79, -0.20, 0.87, 0.61),
            (17.28, 10.88, -0.39, 0.90, 0.53),
            (17.04, 11.01, -0.54, 0.87, 0.45),
            (16.83, 11.16, -0.67, 0.90, 0.46),
            (16.63, 11.35, -0.81, 0.99, 0.47),
            (16.32, 11.81, -1.08, 0.81, 0.49),
        ] {
            let start = pose(x, y, theta, v, omega);
            let (reached, worst) = drive(&g, &path, true, start);
            assert!(worst >= 0.5, "from ({x}, {y}): clearance {worst}");
            assert!(reached.is_some(), "from ({x}, {y})");
        }
        // 0.3 s later no rejoin avoids contact: the pursuit alone (the old
        // rule, 0.15 m from the reference) brings the robot's centre to 0.45
        // m of the corner, 5 cm deep. This guards the fallback's braking
        // turns: with the yaw rate held at the window-clamped value (turning
        // toward the block) the heading test would bring it to 0.35 m; with
        // the yaw rate moving toward each candidate's it does no worse than
        // the pursuit.
        let start = pose(17.78, 10.75, -0.07, 0.84, 0.37);
        let (_, worst) = drive(&g, &path, true, start);
        assert!(worst >= 0.44, "clearance {worst}");
    }

    /// A wall block (x 9..11, y 5..8) below a path that runs at y = 10 to
    /// x = 8 and then rises.
    fn block_below_path() -> (Grid, [Point; 3]) {
        let path = [
            Point::new(2.0, 10.0),
            Point::new(8.0, 10.0),
            Point::new(14.0, 12.5),
        ];
        (open_with_block(16, 16, 8..11, 9..11), path)
    }

    #[test]
    fn rejoining_from_off_the_path_never_drives_into_a_wall() {
        // A wall block (x 9..11, y 5..8) ahead-right of the robot; the path
        // runs above it. The robot starts 1 m off the path at 0.8 m/s heading
        // down toward the block, as it may after an avoidance (braking
        // straight would stop it clear).
        let (g, path) = block_below_path();
        for theta in [-1.3, -1.0, -0.5, 0.0] {
            let start = pose(7.0, 9.0, theta, 0.8, 0.0);
            let (_, worst) = drive(&g, &path, true, start);
            assert!(worst >= 0.5, "heading {theta}: clearance {worst}");
        }
    }

    #[test]
    fn a_command_still_turning_toward_a_wall_is_checked_turning_on_to_the_pursuits_rate() {
        // 1.2 m below the path, heading up toward it (0.8 rad) but still
        // turning right, toward the corner (9, 8) of the block; the pursuit
        // turns the robot left, toward the path. One period's yaw change
        // only slows the right turn: braking with that rate held would curve
        // into the corner, but the robot turns on toward the pursuit's rate,
        // and braking so stops clear. The check flies the latter, so the
        // pursuit's command is sent instead of the hardest braking.
        let (g, path) = block_below_path();
        let r = robot();
        let field = DistanceField::new(&g);
        let t = Tracker::new(TrackerParams::default());
        let reference = t.reference(&path, &field, &r, 3.0);
        let s = pose(7.2, 7.8, 0.8, 0.8, -0.57);
        let (_, k) =
            crate::local::progress::advance_on_reference(&reference, path.len(), 1, s.position());
        let c = t.follow(&s, &reference, k, &world(&r, &g, &field));
        assert!(c.0 > s.v, "braked: {c:?}");
        assert!(c.1 < 0.0, "{c:?}");
        let need = stop_need(&s, &r, &field);
        assert!(stop_margin(need, &s, c, c.1, &r, &field, 0.1) < 0.0);
        let (reached, worst) = drive(&g, &path, true, s);
        assert!(reached.is_some() && worst >= 0.5, "{reached:?} {worst}");
    }
}
