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

/// What the yielding rule supposes a mover the robot **follows** may do, on
/// top of [`Predict`]: a mover ahead of the robot along the route whose
/// velocity lies within `along_angle` of the route's direction where the
/// mover is. Movers crossing the route are not followed, so they are
/// checked under `predict` alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Follow {
    /// As any other mover: `predict` alone (default).
    #[default]
    Constant,
    /// It may also stop where it is: the robot keeps a following distance
    /// from which it can brake to a stop and hold clear of it.
    Stop,
    /// It may also stop, or turn back at its present speed; the mover
    /// turned back is checked only until the robot has braked to a stop
    /// (the following distance lets braking stay safe; a mover that then
    /// comes on is a head-on mover, see `head_on_hold`).
    Reverse,
}

/// Where a sensed mover is with respect to the route.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Along {
    /// Ahead of the robot, moving within `along_angle` of the route's
    /// direction there: the robot follows it.
    Followed,
    /// Ahead of the robot, moving within `along_angle` against the route's
    /// direction there: it comes head-on.
    HeadOn,
    /// Behind the robot, standing, or moving across the route.
    Other,
}

/// How `o` lies on the route for a robot at `pos` (heading `theta`) at
/// arc length `s0` of `reference`: ahead of it (beyond it along the route's
/// direction at the robot), its velocity compared with the route's
/// direction at the sample nearest it (searched from `s0` to as far along
/// as the mover is from the robot, plus a metre).
fn along_route(
    reference: &Reference,
    s0: f64,
    pos: Point,
    theta: f64,
    o: &SensedObstacle,
    angle: f64,
) -> Along {
    let speed = o.velocity.x.hypot(o.velocity.y);
    if speed < STILL_SPEED {
        return Along::Other;
    }
    let here = route_tangent(reference, s0, theta);
    if (o.position.x - pos.x) * here.x + (o.position.y - pos.y) * here.y <= 0.0 {
        return Along::Other;
    }
    let reach = pos.distance(o.position) + 1.0;
    let k = reference.nearest(o.position, s0, s0 + reach);
    let there = route_tangent(reference, reference.s_at(k), theta);
    let cos = (o.velocity.x * there.x + o.velocity.y * there.y) / speed;
    let limit = angle.cos();
    if cos >= limit {
        Along::Followed
    } else if cos <= -limit {
        Along::HeadOn
    } else {
        Along::Other
    }
}

/// The obstacles the yielding manoeuvres are checked against: every
/// supposition of `predict` on each sensed obstacle, and those of `follow`
/// on each followed mover; with each the seconds the stopped robot must
/// stay clear of it (`hold`, `head_on_hold` for a head-on mover when it is
/// longer, 0 for a followed mover turned back). `places` is
/// [`places_on_route`]'s (`None`: no rule asks where a mover is). The holds
/// are `None` when every one is `hold` (the manoeuvres then checked as
/// without these rules).
fn suppositions(
    params: &YieldParams,
    perceived: &[SensedObstacle],
    places: Option<&[(Along, f64)]>,
) -> (Vec<SensedObstacle>, Option<Vec<f64>>) {
    let mut sensed = Vec::with_capacity(perceived.len() * 3);
    let mut holds = Vec::with_capacity(perceived.len() * 3);
    for (i, o) in perceived.iter().enumerate() {
        let (along, hold) = places.map_or((Along::Other, params.hold), |p| p[i]);
        for velocity in params.predict.velocities(o.velocity) {
            sensed.push(SensedObstacle { velocity, ..*o });
            holds.push(hold);
        }
        if along != Along::Followed {
            continue;
        }
        if params.follow != Follow::Constant && params.predict == Predict::Constant {
            sensed.push(SensedObstacle {
                velocity: Point::new(0.0, 0.0),
                ..*o
            });
            holds.push(hold);
        }
        if params.follow == Follow::Reverse && params.predict != Predict::Reverse {
            sensed.push(SensedObstacle {
                velocity: Point::new(-o.velocity.x, -o.velocity.y),
                ..*o
            });
            holds.push(0.0);
        }
    }
    let differ = holds.iter().any(|&h| h != params.hold);
    (sensed, differ.then_some(holds))
}

/// How each of `perceived` lies on the route and its hold
/// ([`along_and_hold`]), when `follow` or `head_on_hold` asks for it.
fn places_on_route(
    params: &YieldParams,
    perceived: &[SensedObstacle],
    reference: &Reference,
    s0: f64,
    state: &RobotState,
) -> Option<Vec<(Along, f64)>> {
    (params.follow != Follow::Constant || params.head_on_hold > params.hold).then(|| {
        perceived
            .iter()
            .map(|o| along_and_hold(params, reference, s0, state, o))
            .collect()
    })
}

/// How `o` moves along the route, and its hold: `head_on_hold` for a
/// head-on mover when it is longer than `hold`, else `hold`.
fn along_and_hold(
    params: &YieldParams,
    reference: &Reference,
    s0: f64,
    state: &RobotState,
    o: &SensedObstacle,
) -> (Along, f64) {
    let along = along_route(
        reference,
        s0,
        state.position(),
        state.theta,
        o,
        params.along_angle,
    );
    let hold = if params.head_on_hold > params.hold && along == Along::HeadOn {
        params.head_on_hold
    } else {
        params.hold
    };
    (along, hold)
}

/// The hold of each of `places`' obstacles for the evasive manoeuvres
/// (`head_on_hold` for a head-on mover when it is longer than `hold`), or
/// `None` when every one is `hold`.
fn evade_holds(params: &YieldParams, places: Option<&[(Along, f64)]>) -> Option<Vec<f64>> {
    let holds: Vec<f64> = places?.iter().map(|&(_, hold)| hold).collect();
    holds.iter().any(|&h| h != params.hold).then_some(holds)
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
    /// What a mover the robot follows is supposed to do on top of
    /// `predict` (default `constant`: nothing more).
    pub follow: Follow,
    /// Largest angle between a mover's velocity and the route's direction
    /// (or its reverse) at which it counts as followed (or head-on),
    /// radians (default pi/4).
    pub along_angle: f64,
    /// Seconds the stopped robot must stay clear of a head-on mover (one
    /// ahead, coming toward it along the route): when longer than `hold`,
    /// a speed is passively safe only if braking leaves the robot clear of
    /// that mover this long, so the robot leaves the route (the fallback)
    /// while there is room; at most `hold`, no mover gets a longer hold
    /// (default 0).
    pub head_on_hold: f64,
}

impl Default for YieldParams {
    fn default() -> Self {
        YieldParams {
            hold: 2.0,
            margin: 0.1,
            fallback: Fallback::Auto,
            predict: Predict::Constant,
            standing: false,
            follow: Follow::Constant,
            along_angle: std::f64::consts::FRAC_PI_4,
            head_on_hold: 0.0,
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
        let half_pi = std::f64::consts::FRAC_PI_2;
        if !(self.along_angle.is_finite() && self.along_angle > 0.0 && self.along_angle <= half_pi)
        {
            return Err(Error::out_of_range(
                "along_angle",
                self.along_angle,
                "(0, pi/2]",
            ));
        }
        if !(self.head_on_hold.is_finite() && (0.0..=60.0).contains(&self.head_on_hold)) {
            return Err(Error::out_of_range(
                "head_on_hold",
                self.head_on_hold,
                "[0, 60]",
            ));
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
    against: Against,
    robot: &RobotSpec,
    dt: f64,
) -> bool {
    slack(reference, manoeuvre, against, robot, dt, true) >= 0.0
}

/// What a manoeuvre is checked against: the obstacles, the clearance to
/// keep from each, and the seconds the stopped robot must stay clear of
/// each (`None`: the manoeuvre's `hold` for all).
#[derive(Clone, Copy)]
struct Against<'a> {
    sensed: &'a [SensedObstacle],
    need: &'a [f64],
    holds: Option<&'a [f64]>,
}

/// The smallest `distance - need[i]` over the manoeuvre and the obstacles
/// (negative when it comes closer than `need`); with `stop_early`, the
/// first negative value found.
fn slack(
    reference: &Reference,
    manoeuvre: Manoeuvre,
    against: Against,
    robot: &RobotSpec,
    dt: f64,
    stop_early: bool,
) -> f64 {
    let mut worst = f64::INFINITY;
    let Against {
        sensed,
        need,
        holds,
    } = against;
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
        for (i, (o, &need)) in sensed.iter().zip(need).enumerate() {
            if holds.is_some_and(|h| t > t_stop + h[i] + 1e-9) {
                // The robot has stood clear of it as long as it must.
                continue;
            }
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
    let s0 = reference.s_at(k);
    let places = places_on_route(params, perceived, reference, s0, state);
    let (supposed, holds) = suppositions(params, perceived, places.as_deref());
    let (sensed, holds) = (&supposed[..], holds.as_deref());
    // The longest hold any obstacle asks for.
    let hold = holds.map_or(params.hold, |h| {
        h.iter().copied().fold(params.hold, f64::max)
    });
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
        let against = Against {
            sensed,
            need,
            holds,
        };
        let safe = GO_TIMES.iter().any(|&go| {
            let manoeuvre = Manoeuvre { s0, v1, go, hold };
            passively_safe(reference, manoeuvre, against, robot, dt)
        });
        if safe {
            return Some(window.clamp(v1, turn(v1)));
        }
    }
    if params.fallback == Fallback::Evade {
        let holds = evade_holds(params, places.as_deref());
        let e = crate::local::evade::evade_with(
            params,
            state,
            on,
            perceived,
            holds.as_deref(),
            scene.field,
            robot,
            dt,
        );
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
                let manoeuvre = Manoeuvre { s0, v1, go, hold };
                let against = Against {
                    sensed,
                    need: &without,
                    holds,
                };
                let s = slack(reference, manoeuvre, against, robot, dt, false);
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
                    let against = Against {
                        sensed,
                        need: &need,
                        holds: None,
                    };
                    slack(&r, m, against, &robot, 0.1, false)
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

    /// `follow` supposes only a mover the robot follows may stop (or turn
    /// back): for the mover ahead moving away it slows the robot as
    /// `predict = "stop"` does; a mover crossing the route is checked at
    /// constant velocity, where `predict = "stop"` holds the robot back.
    #[test]
    fn only_a_followed_mover_is_supposed_to_stop_or_turn_back() {
        let speed = |sensed: &[SensedObstacle], predict: Predict, follow: Follow| {
            let p = YieldParams {
                predict,
                follow,
                fallback: Fallback::Brake,
                ..YieldParams::default()
            };
            command(sensed, 1.2, 1.0, &p).unwrap().0
        };
        let ahead = [SensedObstacle {
            position: Point::new(3.5, 5.0),
            radius: 0.3,
            velocity: Point::new(0.3, 0.0),
        }];
        let constant = speed(&ahead, Predict::Constant, Follow::Constant);
        let stop = speed(&ahead, Predict::Constant, Follow::Stop);
        let reverse = speed(&ahead, Predict::Constant, Follow::Reverse);
        assert_eq!(constant, 1.0);
        assert_eq!(stop, speed(&ahead, Predict::Stop, Follow::Constant));
        assert!(
            reverse <= stop && stop < constant,
            "{reverse} {stop} {constant}"
        );
        // 40 degrees off the route: still followed; 50 degrees: crossing.
        let off = |deg: f64| {
            let a = deg.to_radians();
            [SensedObstacle {
                velocity: Point::new(0.3 * a.cos(), 0.3 * a.sin()),
                ..ahead[0]
            }]
        };
        assert!(speed(&off(40.0), Predict::Constant, Follow::Stop) < 1.0);
        // Crossing the route just ahead: at constant velocity it is gone
        // when the robot gets there, standing it would not be.
        let crossing = [SensedObstacle {
            position: Point::new(3.8, 5.0),
            radius: 0.3,
            velocity: Point::new(0.0, 0.8),
        }];
        let constant = speed(&crossing, Predict::Constant, Follow::Constant);
        assert_eq!(speed(&crossing, Predict::Constant, Follow::Stop), constant);
        assert_eq!(
            speed(&crossing, Predict::Constant, Follow::Reverse),
            constant
        );
        assert!(speed(&crossing, Predict::Stop, Follow::Constant) < constant);
        assert_eq!(
            speed(&off(50.0), Predict::Constant, Follow::Stop),
            speed(&off(50.0), Predict::Constant, Follow::Constant)
        );
        // A mover behind the robot is not followed.
        let behind = [SensedObstacle {
            position: Point::new(-0.5, 5.0),
            ..ahead[0]
        }];
        assert_eq!(
            speed(&behind, Predict::Constant, Follow::Reverse),
            speed(&behind, Predict::Constant, Follow::Constant)
        );
    }

    /// A slow robot 6 m from a mover coming head-on at 0.5 m/s: braking
    /// now keeps it clear for the 2 s hold, so the rule yields; with a
    /// 10 s hold for head-on movers no speed is safe and the cycle goes to
    /// the local planner (the mover comes along the route) while there is
    /// room. The same mover moving away, or crossing, is not head-on.
    #[test]
    fn a_longer_hold_for_head_on_movers_hands_the_cycle_over_early() {
        let with = |head_on_hold: f64| YieldParams {
            head_on_hold,
            ..YieldParams::default()
        };
        let head_on = [SensedObstacle {
            position: Point::new(8.0, 5.0),
            radius: 0.5,
            velocity: Point::new(-0.5, 0.0),
        }];
        assert!(command(&head_on, 2.0, 0.3, &with(0.0)).is_some());
        assert!(command(&head_on, 2.0, 0.3, &with(2.0)).is_some());
        assert_eq!(command(&head_on, 2.0, 0.3, &with(10.0)), None);
        let away = [SensedObstacle {
            velocity: Point::new(0.5, 0.0),
            ..head_on[0]
        }];
        assert_eq!(
            command(&away, 2.0, 0.3, &with(10.0)),
            command(&away, 2.0, 0.3, &with(0.0))
        );
        // The brake fallback brakes instead.
        let brake = YieldParams {
            fallback: Fallback::Brake,
            ..with(10.0)
        };
        let c = command(&head_on, 2.0, 0.3, &brake).unwrap();
        assert!(c.0 < 0.3, "{c:?}");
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
            YieldParams {
                along_angle: 0.0,
                ..YieldParams::default()
            },
            YieldParams {
                along_angle: 1.6,
                ..YieldParams::default()
            },
            YieldParams {
                head_on_hold: 61.0,
                ..YieldParams::default()
            },
            YieldParams {
                head_on_hold: f64::NAN,
                ..YieldParams::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
