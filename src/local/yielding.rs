//! Yielding to moving obstacles along the route (beyond the paper): the
//! navigator's `avoid = "yield"` policy ([`crate::nav::AvoidPolicy`]).
//!
//! When only moving obstacles are sensed and the robot is within
//! [`MAX_OFFSET`] of its smooth reference, the robot keeps to the reference
//! and chooses only its speed: the fastest of [`LEVELS`] + 1 speeds, from the
//! tracker's down to the hardest braking, from which it stays **passively
//! safe**: driving at that speed for 0, 1, 2, 3 or 4 s ([`GO_TIMES`]; at least
//! one period), then braking along the reference at `0.8 a_max` to a stop and
//! standing there for `hold` seconds, it keeps `robot radius + obstacle
//! radius + margin` (plus its present offset from the reference; no margin
//! for the hardest braking) from every sensed obstacle, each predicted to
//! move on at its present velocity; an obstacle already closer than that may
//! not come closer. When no speed is, the robot brakes as hard as it can
//! along the reference, unless an obstacle comes toward it along the route
//! (braking cannot get out of its way), when the local planner takes the
//! cycle (`fallback = "auto"`, the default); `"brake"` always brakes,
//! `"local"` always hands the cycle to the local planner. When the robot is off the
//! reference, an obstacle stands still or an unknown cell is sensed, the
//! local planner (DWA or QDWA) decides, as in Algorithm 1. This is the
//! path-velocity decomposition of Kant and Zucker (1986) with the
//! passive-safety test of a braking manoeuvre.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::grid::Point;
use crate::grid::distance::DistanceField;
use crate::local::Reference;
use crate::local::tracker::MIN_TURN_SPEED;
use crate::model::RobotSpec;
use crate::model::{DynamicWindow, RobotState, SensedObstacle};

/// Braking deceleration as a fraction of `max_accel` (the tracker's).
const BRAKE_FRACTION: f64 = 0.8;
/// Speeds tried, from the tracker's down to the hardest braking, less one.
pub const LEVELS: usize = 8;
/// Seconds at the chosen speed before braking, of the manoeuvres tried
/// (the first is one period: brake at once).
pub const GO_TIMES: [f64; 5] = [0.0, 1.0, 2.0, 3.0, 4.0];
/// Arc length over which the route's direction at the robot is taken, metres.
const TANGENT_STEP: f64 = 0.5;
/// Largest offset from the reference at which the robot yields, metres.
pub const MAX_OFFSET: f64 = 1.0;
/// Below this speed an obstacle counts as standing still, m/s.
pub const STILL_SPEED: f64 = 0.05;

/// What the robot does when no speed is passively safe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fallback {
    /// Brake, unless a sensed obstacle comes toward the robot along the
    /// route (its velocity more along the route's direction than across it,
    /// and closing in): braking cannot get out of its way, so the local
    /// planner takes the cycle (default).
    #[default]
    Auto,
    /// Brake as hard as it can along the reference.
    Brake,
    /// Hand the cycle to the local planner (DWA or QDWA), as Algorithm 1.
    Local,
    /// As `auto`, but instead of braking hard, the speed whose manoeuvre
    /// comes least close to the predicted obstacles (the largest smallest
    /// slack over the manoeuvres tried): braking along a route that a
    /// mover is about to cross can be the worst choice (the default
    /// navigator's; beyond the paper).
    Least,
    /// As `least`, but first an evasive manoeuvre off the route
    /// ([`crate::local::evade`]): arcs at the robot's limits, each followed
    /// by braking to a stop, checked against the predicted obstacles and the
    /// robot's map; a passively safe one is taken (beyond the paper; an
    /// option, docs/navigator.md gives its measurements).
    Evade,
}

/// What the yielding rule supposes each sensed mover may do from now on:
/// the manoeuvre chosen must be passively safe under every supposition
/// listed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Predict {
    /// It keeps its present velocity (default).
    #[default]
    Constant,
    /// It keeps its velocity, or stops where it is: a mover met from
    /// behind or crossing ahead may stand still on the route.
    Stop,
    /// It keeps its velocity, stops where it is, or turns back at its
    /// present speed: a mover followed along the route may come back toward
    /// the robot (patrols, reversals, stop-and-go movers do).
    Reverse,
}

impl Predict {
    /// The velocities supposed for a mover of velocity `v`.
    fn velocities(self, v: Point) -> impl Iterator<Item = Point> {
        let n = match self {
            Predict::Constant => 1,
            Predict::Stop => 2,
            Predict::Reverse => 3,
        };
        [v, Point::new(0.0, 0.0), Point::new(-v.x, -v.y)]
            .into_iter()
            .take(n)
    }

    /// `sensed` with one entry for every supposition on each obstacle.
    pub fn expand(self, sensed: &[SensedObstacle]) -> Vec<SensedObstacle> {
        sensed
            .iter()
            .flat_map(|o| {
                self.velocities(o.velocity)
                    .map(|velocity| SensedObstacle { velocity, ..*o })
            })
            .collect()
    }
}

/// Whether an obstacle of `sensed` comes toward the robot at `pos` along
/// the route whose direction there is `tangent` (a unit vector): its
/// velocity's component along the route exceeds the one across it, and it
/// closes in on the robot.
pub fn comes_along(sensed: &[SensedObstacle], pos: Point, tangent: Point) -> bool {
    sensed.iter().any(|o| {
        let (vx, vy) = (o.velocity.x, o.velocity.y);
        let along = (vx * tangent.x + vy * tangent.y).abs();
        let across = (vx * tangent.y - vy * tangent.x).abs();
        let closing = (o.position.x - pos.x) * vx + (o.position.y - pos.y) * vy < 0.0;
        along > across && closing
    })
}

/// The yielding parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct YieldParams {
    /// Seconds the stopped robot must stay clear after braking (default 2.0).
    pub hold: f64,
    /// Clearance kept beyond the two radii by any speed but the hardest
    /// braking, metres (default 0.1).
    pub margin: f64,
    /// What happens when no speed is passively safe (default `auto`).
    pub fallback: Fallback,
    /// What each sensed mover is supposed to do (default `constant`).
    pub predict: Predict,
    /// Whether the rule also yields while a sensed obstacle stands still
    /// (checked as a mover of zero velocity); else such an obstacle hands
    /// the cycle to the local planner (default false).
    pub standing: bool,
}

impl Default for YieldParams {
    fn default() -> Self {
        YieldParams {
            hold: 2.0,
            margin: 0.1,
            fallback: Fallback::Auto,
            predict: Predict::Constant,
            standing: false,
        }
    }
}

impl YieldParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        if !(self.hold.is_finite() && (0.0..=60.0).contains(&self.hold)) {
            return Err(Error::out_of_range("hold", self.hold, "[0, 60]"));
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(Error::out_of_range("margin", self.margin, "[0, inf)"));
        }
        Ok(())
    }
}

/// Whether the robot may yield under `params`: every sensed obstacle
/// moves, or `standing` lets it yield to standing ones too.
pub fn may_yield(params: &YieldParams, sensed: &[SensedObstacle]) -> bool {
    params.standing || all_moving(sensed)
}

/// Whether every sensed obstacle moves.
pub fn all_moving(sensed: &[SensedObstacle]) -> bool {
    sensed
        .iter()
        .all(|o| o.velocity.x.hypot(o.velocity.y) >= STILL_SPEED)
}

/// A yielding manoeuvre on the reference: from arc length `s0`, `go`
/// seconds at `v1`, then braking to a stop and holding `hold` seconds.
#[derive(Debug, Clone, Copy)]
struct Manoeuvre {
    s0: f64,
    v1: f64,
    go: f64,
    hold: f64,
}

/// Where the robot is on its reference: the progress sample `k` and its
/// distance `offset` from it.
#[derive(Debug, Clone, Copy)]
pub struct OnReference<'a> {
    /// The smooth reference.
    pub reference: &'a Reference,
    /// The robot's progress sample on it.
    pub k: usize,
    /// The robot's distance from that sample, metres.
    pub offset: f64,
}

/// Whether driving at `v1` from arc length `s0` for `go` seconds (at least
/// one period), then braking to a stop and holding, keeps `need[i]` from
/// every `sensed[i]`.
fn passively_safe(
    reference: &Reference,
    manoeuvre: Manoeuvre,
    sensed: &[SensedObstacle],
    need: &[f64],
    robot: &RobotSpec,
    dt: f64,
) -> bool {
    slack(reference, manoeuvre, sensed, need, robot, dt, true) >= 0.0
}

/// The smallest `distance - need[i]` over the manoeuvre and the obstacles
/// (negative when it comes closer than `need`); with `stop_early`, the
/// first negative value found.
fn slack(
    reference: &Reference,
    manoeuvre: Manoeuvre,
    sensed: &[SensedObstacle],
    need: &[f64],
    robot: &RobotSpec,
    dt: f64,
    stop_early: bool,
) -> f64 {
    let mut worst = f64::INFINITY;
    let Manoeuvre { s0, v1, go, hold } = manoeuvre;
    let brake = BRAKE_FRACTION * robot.max_accel;
    let go_steps = ((go / dt).round() as usize).max(1);
    let t_stop = go_steps as f64 * dt + v1 / brake;
    let steps = ((t_stop + hold) / dt).ceil() as usize;
    let mut s = s0;
    let mut v = v1;
    for k in 0..=steps {
        let t = k as f64 * dt;
        let p = reference.point_at(s);
        for (o, &need) in sensed.iter().zip(need) {
            let q = Point::new(
                o.position.x + o.velocity.x * t,
                o.position.y + o.velocity.y * t,
            );
            let d = p.distance(q) - need;
            if d < 0.0 && stop_early {
                return d;
            }
            worst = worst.min(d);
        }
        if s >= reference.length() {
            // At the route's end: the robot stops there.
            v = 0.0;
        }
        // `go` seconds at v1, then braking.
        if k < go_steps {
            s += v * dt;
        } else {
            let v_next = (v - brake * dt).max(0.0);
            s += 0.5 * (v + v_next) * dt;
            v = v_next;
        }
    }
    worst
}

/// The yielding command, or `None` when the local planner must decide
/// (see the module documentation).
/// `command` is the tracker's command on the reference at sample `k` (the
/// robot's progress); `offset` is the robot's distance from that sample.
pub fn yield_command(
    params: &YieldParams,
    command: (f64, f64),
    state: &RobotState,
    on: OnReference,
    sensed: &[SensedObstacle],
    robot: &RobotSpec,
    dt: f64,
) -> Option<(f64, f64)> {
    let scene = Scene {
        sensed,
        robot,
        dt,
        field: None,
    };
    yield_in(params, command, state, on, &scene)
}

/// What the yielding rule sees: the sensed obstacles, the robot, the control
/// period and the robot's map (for [`Fallback::Evade`]; without it the
/// manoeuvres are checked against the obstacles only).
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    /// The sensed obstacles.
    pub sensed: &'a [SensedObstacle],
    /// The robot's shape and limits.
    pub robot: &'a RobotSpec,
    /// Control period, seconds.
    pub dt: f64,
    /// The distance field of the robot's map.
    pub field: Option<&'a DistanceField>,
}

/// The route's direction at arc length `s0` (a unit vector over the next
/// `TANGENT_STEP`), the heading `theta`'s where the route has none.
fn route_tangent(reference: &Reference, s0: f64, theta: f64) -> Point {
    let (a, b) = (
        reference.point_at(s0),
        reference.point_at(s0 + TANGENT_STEP),
    );
    let d = a.distance(b);
    if d > 1e-9 {
        Point::new((b.x - a.x) / d, (b.y - a.y) / d)
    } else {
        Point::new(theta.cos(), theta.sin())
    }
}

/// [`yield_command`] with the robot's map.
pub fn yield_in(
    params: &YieldParams,
    command: (f64, f64),
    state: &RobotState,
    on: OnReference,
    scene: &Scene,
) -> Option<(f64, f64)> {
    let &Scene {
        sensed: perceived,
        robot,
        dt,
        ..
    } = scene;
    let OnReference {
        reference,
        k,
        offset,
    } = on;
    if offset > MAX_OFFSET || reference.is_empty() || !may_yield(params, perceived) {
        return None;
    }
    let supposed;
    let sensed = if params.predict == Predict::Constant {
        perceived
    } else {
        supposed = params.predict.expand(perceived);
        &supposed[..]
    };
    let s0 = reference.s_at(k);
    let window = DynamicWindow::of(robot, state.v, state.omega, dt);
    let lowest = (state.v - robot.max_accel * dt).max(robot.min_speed.max(0.0));
    let top = command.0.max(lowest);
    // The tracker's turn, scaled to a slower speed's curvature (the
    // pursuit's own rule, `omega = kappa max(v, MIN_TURN_SPEED)`).
    let turn = |v1: f64| {
        if command.0 > MIN_TURN_SPEED {
            command.1 * (v1.max(MIN_TURN_SPEED) / command.0).min(1.0)
        } else {
            command.1
        }
    };
    // The clearance to keep from each obstacle, with the margin and without;
    // an obstacle already closer may not come closer.
    let p0 = reference.point_at(s0);
    let need = |margin: f64| -> Vec<f64> {
        sensed
            .iter()
            .map(|o| {
                (robot.radius + offset + margin + o.radius).min(p0.distance(o.position) - 1e-9)
            })
            .collect()
    };
    let (with_margin, without) = (need(params.margin), need(0.0));
    for level in 0..=LEVELS {
        let v1 = top - (top - lowest) * level as f64 / LEVELS as f64;
        // The hardest braking keeps the two radii; any faster speed also
        // the margin, so that a speed chosen now still leaves a safe
        // braking next period.
        let need = if level == LEVELS {
            &without
        } else {
            &with_margin
        };
        let safe = GO_TIMES.iter().any(|&go| {
            let manoeuvre = Manoeuvre {
                s0,
                v1,
                go,
                hold: params.hold,
            };
            passively_safe(reference, manoeuvre, sensed, need, robot, dt)
        });
        if safe {
            return Some(window.clamp(v1, turn(v1)));
        }
    }
    if params.fallback == Fallback::Evade {
        let e = crate::local::evade::evade(params, state, on, perceived, scene.field, robot, dt);
        if e.safe {
            return Some(e.command);
        }
    }
    let mut brake = Some(window.clamp(lowest, turn(lowest)));
    if matches!(params.fallback, Fallback::Least | Fallback::Evade) {
        // The speed whose best manoeuvre keeps the largest smallest slack.
        let mut best = (f64::NEG_INFINITY, lowest);
        for level in 0..=LEVELS {
            let v1 = top - (top - lowest) * level as f64 / LEVELS as f64;
            for &go in &GO_TIMES {
                let manoeuvre = Manoeuvre {
                    s0,
                    v1,
                    go,
                    hold: params.hold,
                };
                let s = slack(reference, manoeuvre, sensed, &without, robot, dt, false);
                if s > best.0 {
                    best = (s, v1);
                }
            }
        }
        brake = Some(window.clamp(best.1, turn(best.1)));
    }
    match params.fallback {
        Fallback::Brake => brake,
        Fallback::Local => None,
        Fallback::Auto | Fallback::Least | Fallback::Evade => {
            let tangent = route_tangent(reference, s0, state.theta);
            if comes_along(perceived, state.position(), tangent) {
                None
            } else {
                brake
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::DistanceField;
    use crate::grid::Grid;
    use crate::local::reference::ReferenceSpec;

    /// A straight reference along y = 5 from x = 0 to x = 20 on an open map.
    fn straight() -> (Reference, RobotSpec) {
        let grid = Grid::new(22, 10).unwrap();
        let field = DistanceField::new(&grid);
        let robot = RobotSpec::paper([0.5, 5.0]);
        let path = [Point::new(0.5, 5.0), Point::new(20.5, 5.0)];
        let spec = ReferenceSpec {
            cruise: 1.2,
            arc_margin: 0.1,
            goal_speed: 0.3,
        };
        (Reference::new(&path, &field, &robot, spec), robot)
    }

    fn mover(x: f64, y: f64, vy: f64) -> SensedObstacle {
        SensedObstacle {
            position: Point::new(x, y),
            radius: 0.5,
            velocity: Point::new(0.0, vy),
        }
    }

    fn at(x: f64, v: f64) -> RobotState {
        RobotState {
            x,
            y: 5.0,
            theta: 0.0,
            v,
            omega: 0.0,
        }
    }

    fn command(
        sensed: &[SensedObstacle],
        x: f64,
        v: f64,
        params: &YieldParams,
    ) -> Option<(f64, f64)> {
        let (r, robot) = straight();
        let k = r.nearest(Point::new(x, 5.0), 0.0, r.length());
        let on = OnReference {
            reference: &r,
            k,
            offset: 0.0,
        };
        yield_command(params, (v, 0.0), &at(x, v), on, sensed, &robot, 0.1)
    }

    /// With no passively safe speed, `least` takes the speed whose best
    /// manoeuvre keeps the most slack: never less than braking's, and in
    /// some crossings a faster one (braking along the route would stop the
    /// robot where the mover crosses).
    #[test]
    fn least_keeps_at_least_the_slack_of_braking_and_sometimes_drives_on() {
        let (r, robot) = straight();
        let best_slack = |sensed: &[SensedObstacle], x: f64, v1: f64| {
            let s0 = r.s_at(r.nearest(Point::new(x, 5.0), 0.0, r.length()));
            let need: Vec<f64> = sensed.iter().map(|o| robot.radius + o.radius).collect();
            GO_TIMES
                .iter()
                .map(|&go| {
                    let m = Manoeuvre {
                        s0,
                        v1,
                        go,
                        hold: 2.0,
                    };
                    slack(&r, m, sensed, &need, &robot, 0.1, false)
                })
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let least = YieldParams {
            fallback: Fallback::Least,
            ..YieldParams::default()
        };
        let brake = YieldParams {
            fallback: Fallback::Brake,
            ..YieldParams::default()
        };
        let mut faster = 0;
        for i in 0..12 {
            for j in 0..8 {
                let o = [mover(4.0 + 0.25 * i as f64, 2.0 + 0.25 * j as f64, 0.5)];
                let (Some(l), Some(b)) =
                    (command(&o, 2.0, 1.2, &least), command(&o, 2.0, 1.2, &brake))
                else {
                    continue;
                };
                if l.0 == b.0 {
                    continue;
                }
                // Not the same: no speed was passively safe (else both
                // would have taken it) and `least` chose another.
                assert!(best_slack(&o, 2.0, l.0) >= best_slack(&o, 2.0, b.0) - 1e-12);
                if l.0 > b.0 {
                    faster += 1;
                }
            }
        }
        assert!(faster > 0, "no crossing where least drives on");
    }

    /// A mover 1.5 m ahead on the route, driving away from the robot at
    /// 0.3 m/s: at constant velocity the robot may keep 1 m/s (it would
    /// brake behind a mover that keeps going); supposing it may stop, or
    /// turn back, the robot slows, the more the more it supposes.
    #[test]
    fn supposing_a_followed_mover_stops_or_turns_back_slows_the_robot() {
        let ahead = [SensedObstacle {
            position: Point::new(3.5, 5.0),
            radius: 0.3,
            velocity: Point::new(0.3, 0.0),
        }];
        let speed = |predict: Predict| {
            let p = YieldParams {
                predict,
                fallback: Fallback::Brake,
                ..YieldParams::default()
            };
            command(&ahead, 1.2, 1.0, &p).unwrap().0
        };
        let (constant, stop, reverse) = (
            speed(Predict::Constant),
            speed(Predict::Stop),
            speed(Predict::Reverse),
        );
        assert_eq!(constant, 1.0);
        assert!(stop < constant, "{stop} {constant}");
        assert!(reverse <= stop, "{reverse} {stop}");
        assert_eq!(Predict::Reverse.expand(&ahead).len(), 3);
        assert_eq!(Predict::Constant.expand(&ahead), ahead.to_vec());
    }

    #[test]
    fn a_mover_moving_away_leaves_the_tracker_speed() {
        // 3 m ahead and 2.5 m aside, moving away from the route.
        let c = command(&[mover(5.0, 7.5, 0.5)], 2.0, 1.0, &YieldParams::default()).unwrap();
        assert_eq!(c.0, 1.0);
    }

    #[test]
    fn a_mover_about_to_cross_ahead_makes_the_robot_brake_only_when_it_must() {
        // It crosses the route at x = 6 within 2 s, so the robot cannot pass
        // in front of it. From x = 2.5 braking can wait a period; from
        // x = 2.95 only the hardest braking now stops it 1 m short of the
        // mover's lane (a speed the level search finds, not the fallback).
        let local = YieldParams {
            fallback: Fallback::Local,
            ..YieldParams::default()
        };
        let crossing = [mover(6.0, 3.5, 0.5)];
        assert_eq!(command(&crossing, 2.5, 1.0, &local).unwrap().0, 1.0);
        let c = command(&crossing, 2.95, 1.0, &local).unwrap();
        assert!((c.0 - (1.0 - 0.3 * 0.1)).abs() < 1e-9, "{c:?}");
        // Too close to stop short of it: no speed is safe.
        assert_eq!(command(&crossing, 3.2, 1.0, &local), None);
        // Far away the same crossing does not slow the robot.
        let far = command(&[mover(18.0, 1.0, 0.5)], 2.0, 1.0, &local).unwrap();
        assert_eq!(far.0, 1.0);
    }

    #[test]
    fn the_hold_decides_whether_a_late_mover_counts() {
        // The route ends at x = 20.5, inside the sweep of a lane at x = 20;
        // a mover far down the lane reaches the robot's stopping place 8 s
        // from now. Braking now, the robot stands in the lane from about 4 s:
        // safe for a 2 s hold, not for a 10 s one, and no slower speed stops
        // it short of the lane.
        let late = [mover(20.0, 0.0, 0.5)];
        let hold = |hold| YieldParams {
            hold,
            fallback: Fallback::Local,
            ..YieldParams::default()
        };
        assert_eq!(command(&late, 17.4, 1.0, &hold(2.0)).unwrap().0, 1.0);
        assert_eq!(command(&late, 17.4, 1.0, &hold(10.0)), None);
    }

    #[test]
    fn standing_obstacles_and_a_robot_off_the_route_go_to_the_local_planner() {
        let p = YieldParams::default();
        assert_eq!(command(&[mover(6.0, 5.0, 0.0)], 2.0, 1.0, &p), None);
        let (r, robot) = straight();
        let k = r.nearest(Point::new(2.0, 5.0), 0.0, r.length());
        let off = yield_command(
            &p,
            (1.0, 0.0),
            &at(2.0, 1.0),
            OnReference {
                reference: &r,
                k,
                offset: MAX_OFFSET + 0.01,
            },
            &[mover(18.0, 1.0, 0.5)],
            &robot,
            0.1,
        );
        assert_eq!(off, None);
    }

    #[test]
    fn with_no_safe_speed_the_fallback_decides() {
        let with = |fallback| YieldParams {
            fallback,
            ..YieldParams::default()
        };
        let hardest = 1.0 - 0.3 * 0.1;
        // A mover head-on along the route, 2 m ahead, closing at 1 m/s: no
        // speed is safe, and braking cannot get out of its way.
        let head_on = SensedObstacle {
            position: Point::new(4.0, 5.0),
            radius: 0.5,
            velocity: Point::new(-1.0, 0.0),
        };
        let brake = command(&[head_on], 2.0, 1.0, &with(Fallback::Brake)).unwrap();
        assert!((brake.0 - hardest).abs() < 1e-9, "{brake:?}");
        assert_eq!(command(&[head_on], 2.0, 1.0, &with(Fallback::Local)), None);
        assert_eq!(command(&[head_on], 2.0, 1.0, &with(Fallback::Auto)), None);
        // A mover crossing just ahead, too close to stop short of or to pass:
        // `auto` brakes.
        let crossing = [mover(6.0, 3.5, 0.5)];
        assert_eq!(command(&crossing, 3.2, 1.0, &with(Fallback::Local)), None);
        let auto = command(&crossing, 3.2, 1.0, &with(Fallback::Auto)).unwrap();
        assert!((auto.0 - hardest).abs() < 1e-9, "{auto:?}");
        assert_eq!(YieldParams::default().fallback, Fallback::Auto);
    }

    #[test]
    fn an_obstacle_comes_along_the_route_when_it_moves_more_along_than_across() {
        let t = Point::new(1.0, 0.0);
        let at = |x: f64, y: f64, vx: f64, vy: f64| SensedObstacle {
            position: Point::new(x, y),
            radius: 0.5,
            velocity: Point::new(vx, vy),
        };
        let robot = Point::new(0.0, 0.0);
        // Head-on, and 40 degrees off head-on: along and closing.
        assert!(comes_along(&[at(4.0, 0.0, -1.0, 0.0)], robot, t));
        assert!(comes_along(&[at(4.0, 1.0, -0.77, -0.64)], robot, t));
        // Moving away ahead, or crossing (50 degrees off the route): no.
        assert!(!comes_along(&[at(4.0, 0.0, 1.0, 0.0)], robot, t));
        assert!(!comes_along(&[at(4.0, -2.0, -0.64, 0.77)], robot, t));
    }

    #[test]
    fn parameters_are_checked() {
        assert!(YieldParams::default().validate().is_ok());
        for bad in [
            YieldParams {
                hold: -1.0,
                ..YieldParams::default()
            },
            YieldParams {
                hold: f64::NAN,
                ..YieldParams::default()
            },
            YieldParams {
                margin: f64::INFINITY,
                ..YieldParams::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
