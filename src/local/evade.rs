//! Evasive manoeuvres for the yielding rule's fallback `evade` (beyond the
//! paper; [`crate::local::yielding::Fallback::Evade`]).
//!
//! When no speed along the route is passively safe, the robot may still get
//! out of a mover's way by leaving the route. The manoeuvres tried are arcs:
//! the robot steers toward a target speed and turn rate at its acceleration
//! limits for `go` seconds, then brakes to a stop (at `0.8 a_max`, the turn
//! rate to zero) and stands for `hold` seconds. A manoeuvre is **passively
//! safe** when along all of it the robot disc keeps `robot radius + obstacle
//! radius + margin` from every sensed obstacle, each predicted to move on at
//! its present velocity (an obstacle already closer may not come closer), and
//! stays clear of the robot's map. Of the safe manoeuvres the one whose stop
//! lies furthest along the route (less half its distance from the route)
//! is taken; when none is safe, [`evade`] reports the one with the largest
//! smallest slack, and the yielding rule goes on as `least`. The
//! command is the manoeuvre's first step, so the choice is made again every
//! cycle (receding horizon).

use crate::grid::Point;
use crate::grid::distance::DistanceField;
use crate::local::yielding::{OnReference, YieldParams};
use crate::model::{DynamicWindow, RobotSpec, RobotState, SensedObstacle};

/// Target speeds of the manoeuvres, as fractions of the top speed (reverse
/// targets are added, as negative fractions of the reverse limit, when the
/// robot can reverse).
const SPEEDS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];
/// Target turn rates, as fractions of the top yaw rate.
const TURNS: [f64; 9] = [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0];
/// Seconds of steering toward the target before braking.
const GO_TIMES: [f64; 3] = [1.0, 2.0, 3.0];
/// Braking deceleration as a fraction of `max_accel` (the yielding rule's).
const BRAKE_FRACTION: f64 = 0.8;
/// Weight of the stop's distance from the route against its progress along it.
const OFFSET_WEIGHT: f64 = 0.5;
/// Below this bilinear clearance (beyond the robot radius) the exact
/// clearance decides, metres.
const EXACT_BELOW: f64 = 0.3;

/// The chosen manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evasion {
    /// Its first command, in the dynamic window.
    pub command: (f64, f64),
    /// Whether it is passively safe.
    pub safe: bool,
    /// Its smallest slack over the obstacles and the map, metres.
    pub slack: f64,
}

/// One manoeuvre: steer toward `(v, omega)` for `go` seconds, then brake.
#[derive(Debug, Clone, Copy)]
struct Arc {
    v: f64,
    omega: f64,
    go: f64,
}

/// Moves `x` toward `target` by at most `step`.
fn approach(x: f64, target: f64, step: f64) -> f64 {
    if target > x {
        (x + step).min(target)
    } else {
        (x - step).max(target)
    }
}

/// What the manoeuvres are checked against.
struct World<'a> {
    sensed: &'a [SensedObstacle],
    /// Clearance to keep from each sensed obstacle (centre distance).
    need: Vec<f64>,
    field: Option<&'a DistanceField>,
    robot: &'a RobotSpec,
    dt: f64,
    /// The longest hold.
    hold: f64,
    /// Seconds the stopped robot must stay clear of each sensed obstacle
    /// (`None`: `hold` for all).
    holds: Option<&'a [f64]>,
}

impl World<'_> {
    /// The smallest slack at `p` at time `t`, the robot having stood
    /// `stood` seconds (obstacles whose hold is shorter no longer count).
    fn slack_at(&self, p: Point, t: f64, stood: f64) -> f64 {
        let mut worst = f64::INFINITY;
        for (i, (o, &need)) in self.sensed.iter().zip(&self.need).enumerate() {
            if self.holds.is_some_and(|h| stood > h[i] + 1e-9) {
                continue;
            }
            let q = Point::new(
                o.position.x + o.velocity.x * t,
                o.position.y + o.velocity.y * t,
            );
            worst = worst.min(p.distance(q) - need);
        }
        if let Some(field) = self.field {
            let mut c = field.clearance(p) - self.robot.radius;
            if c < EXACT_BELOW {
                c = field.clearance_exact(p) - self.robot.radius;
            }
            worst = worst.min(c);
        }
        worst
    }

    /// The manoeuvre's smallest slack and where it stops.
    fn rollout(&self, state: &RobotState, arc: Arc) -> (f64, Point) {
        let robot = self.robot;
        let dt = self.dt;
        let go_steps = ((arc.go / dt).round() as usize).max(1);
        let brake = BRAKE_FRACTION * robot.max_accel;
        let (mut x, mut y, mut th) = (state.x, state.y, state.theta);
        let (mut v, mut w) = (state.v, state.omega);
        let mut worst = f64::INFINITY;
        let mut k = 0usize;
        // Steering, braking, and then standing `hold` seconds.
        let max_steps = go_steps + ((robot.max_speed / brake + self.hold) / dt).ceil() as usize + 1;
        let mut stopped_at: Option<usize> = None;
        while k <= max_steps {
            let t = k as f64 * dt;
            let stood = stopped_at.map_or(0.0, |k0| (k - k0) as f64 * dt);
            worst = worst.min(self.slack_at(Point::new(x, y), t, stood));
            if let Some(k0) = stopped_at {
                if (k - k0) as f64 * dt >= self.hold {
                    break;
                }
            } else if k >= go_steps && v == 0.0 && w == 0.0 {
                stopped_at = Some(k);
            }
            let (vt, wt, a) = if k < go_steps {
                (arc.v, arc.omega, robot.max_accel)
            } else {
                (0.0, 0.0, brake)
            };
            v = approach(v, vt, a * dt).clamp(robot.min_speed, robot.max_speed);
            w = approach(w, wt, robot.max_yaw_accel * dt)
                .clamp(-robot.max_yaw_rate, robot.max_yaw_rate);
            x += v * th.cos() * dt;
            y += v * th.sin() * dt;
            th += w * dt;
            k += 1;
        }
        (worst, Point::new(x, y))
    }
}

/// The evasive manoeuvre of this cycle (see the module documentation).
pub fn evade(
    params: &YieldParams,
    state: &RobotState,
    on: OnReference,
    sensed: &[SensedObstacle],
    field: Option<&DistanceField>,
    robot: &RobotSpec,
    dt: f64,
) -> Evasion {
    evade_with(params, state, on, sensed, None, field, robot, dt)
}

/// [`evade`], the stopped robot having to stay clear of `sensed[i]` for
/// `holds[i]` seconds (`None`: `params.hold` for each).
#[allow(clippy::too_many_arguments)]
pub fn evade_with(
    params: &YieldParams,
    state: &RobotState,
    on: OnReference,
    sensed: &[SensedObstacle],
    holds: Option<&[f64]>,
    field: Option<&DistanceField>,
    robot: &RobotSpec,
    dt: f64,
) -> Evasion {
    let p0 = state.position();
    let need = sensed
        .iter()
        .map(|o| (robot.radius + params.margin + o.radius).min(p0.distance(o.position) - 1e-9))
        .collect();
    let world = World {
        sensed,
        need,
        field,
        robot,
        dt,
        hold: holds.map_or(params.hold, |h| {
            h.iter().copied().fold(params.hold, f64::max)
        }),
        holds,
    };
    let s0 = on.reference.s_at(on.k);
    let mut speeds: Vec<f64> = SPEEDS.iter().map(|f| f * robot.max_speed).collect();
    if robot.min_speed < 0.0 {
        speeds.extend([0.5, 1.0].iter().map(|f| f * robot.min_speed));
    }
    // (score, slack, command) of the best safe manoeuvre and of the least
    // unsafe one.
    let mut best_safe: Option<(f64, f64, (f64, f64))> = None;
    let mut least: Option<(f64, (f64, f64))> = None;
    let window = DynamicWindow::of(robot, state.v, state.omega, dt);
    for &v in &speeds {
        for &f in &TURNS {
            let omega = f * robot.max_yaw_rate;
            for &go in &GO_TIMES {
                let (slack, end) = world.rollout(state, Arc { v, omega, go });
                let command = window.clamp(v, omega);
                if slack >= 0.0 {
                    let k = on.reference.nearest(end, s0 - 1.0, s0 + 10.0);
                    let score = on.reference.s_at(k)
                        - OFFSET_WEIGHT * end.distance(on.reference.points()[k]);
                    if best_safe.is_none_or(|b| score > b.0) {
                        best_safe = Some((score, slack, command));
                    }
                } else if least.is_none_or(|l| slack > l.0) {
                    least = Some((slack, command));
                }
            }
        }
    }
    match (best_safe, least) {
        (Some((_, slack, command)), _) => Evasion {
            command,
            safe: true,
            slack,
        },
        (None, Some((slack, command))) => Evasion {
            command,
            safe: false,
            slack,
        },
        (None, None) => Evasion {
            command: window.clamp(0.0, 0.0),
            safe: false,
            slack: f64::NEG_INFINITY,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Cell, Grid};
    use crate::local::Reference;
    use crate::local::reference::ReferenceSpec;

    /// A straight reference along y = 5 on a 22 x 10 map (1 m cells), the
    /// cells of `blocked` closed.
    fn world(blocked: &[(usize, usize)]) -> (Reference, DistanceField, RobotSpec) {
        let mut grid = Grid::new(22, 10).unwrap();
        for &(x, y) in blocked {
            grid.set_blocked(Cell::new(x as i32, y as i32), true);
        }
        let field = DistanceField::new(&grid);
        let mut robot = RobotSpec::paper([0.5, 5.0]);
        robot.radius = 0.3;
        robot.max_speed = 1.0;
        let path = [Point::new(0.5, 5.0), Point::new(20.5, 5.0)];
        let spec = ReferenceSpec {
            cruise: 1.0,
            arc_margin: 0.1,
            goal_speed: 0.3,
        };
        (Reference::new(&path, &field, &robot, spec), field, robot)
    }

    fn run(blocked: &[(usize, usize)], sensed: &[SensedObstacle], with_map: bool) -> Evasion {
        let (r, field, robot) = world(blocked);
        let state = RobotState {
            x: 4.0,
            y: 5.0,
            theta: 0.0,
            v: 0.6,
            omega: 0.0,
        };
        let k = r.nearest(state.position(), 0.0, r.length());
        let on = OnReference {
            reference: &r,
            k,
            offset: 0.0,
        };
        let map = with_map.then_some(&field);
        evade(
            &YieldParams::default(),
            &state,
            on,
            sensed,
            map,
            &robot,
            0.1,
        )
    }

    /// A mover coming head-on along the route: no speed on the route is
    /// safe (it keeps coming), but turning off the route is.
    fn head_on() -> Vec<SensedObstacle> {
        vec![SensedObstacle {
            position: Point::new(8.0, 5.0),
            radius: 0.45,
            velocity: Point::new(-0.8, 0.0),
        }]
    }

    #[test]
    fn a_mover_head_on_is_evaded_by_turning_off_the_route() {
        let e = run(&[], &head_on(), true);
        assert!(e.safe, "{e:?}");
        assert!(e.slack >= 0.0);
        assert!(e.command.1.abs() > 0.05, "{e:?}");
        // The command is in the dynamic window.
        let (_, _, robot) = world(&[]);
        assert!(DynamicWindow::of(&robot, 0.6, 0.0, 0.1).contains(e.command.0, e.command.1));
    }

    #[test]
    fn the_map_decides_the_side() {
        // Rows 0-3 (y = 6 .. 10; rows count from the top) closed from x = 3
        // to 12: 0.7 m of room to the north, less than the 0.85 m the mover
        // needs, so the robot turns south; and the mirror image.
        let north: Vec<(usize, usize)> =
            (3..12).flat_map(|x| (0..4).map(move |y| (x, y))).collect();
        let south: Vec<(usize, usize)> =
            (3..12).flat_map(|x| (6..10).map(move |y| (x, y))).collect();
        let n = run(&north, &head_on(), true);
        let s = run(&south, &head_on(), true);
        assert!(n.safe && s.safe, "{n:?} {s:?}");
        assert!(n.command.1 < 0.0, "north closed: turn right, {n:?}");
        assert!(s.command.1 > 0.0, "south closed: turn left, {s:?}");
    }

    #[test]
    fn walls_on_both_sides_leave_no_safe_manoeuvre() {
        // A corridor two metres wide (rows 4 and 5 open, y = 4 .. 6) and the
        // mover in it: 0.7 m of room on either side, less than the 0.85 m it
        // needs, so no arc gets out of its way.
        let walls: Vec<(usize, usize)> = (0..22)
            .flat_map(|x| {
                [
                    (x, 0),
                    (x, 1),
                    (x, 2),
                    (x, 3),
                    (x, 6),
                    (x, 7),
                    (x, 8),
                    (x, 9),
                ]
            })
            .collect();
        let e = run(&walls, &head_on(), true);
        assert!(!e.safe, "{e:?}");
        assert!(e.slack < 0.0);
        // Without the map the same mover is evaded.
        assert!(run(&walls, &head_on(), false).safe);
    }

    #[test]
    fn with_nothing_sensed_the_fastest_progress_along_the_route_wins() {
        let e = run(&[], &[], true);
        assert!(e.safe);
        // Full speed straight on: the top of the window, no turn.
        assert!((e.command.0 - 0.63).abs() < 1e-9, "{e:?}");
        assert!(e.command.1.abs() < 1e-9, "{e:?}");
    }
}
