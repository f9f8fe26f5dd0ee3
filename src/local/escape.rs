//! The paper preset's recoveries for DWA (docs/algorithms.md, "Recoveries of
//! the paper preset"): a layer outside the controller, as Nav2 keeps its
//! recoveries outside its controllers. [`Dwa`](crate::local::Dwa)'s
//! `control` consults it around each evaluation; the controller itself
//! ([`Dwa::evaluate_scored`](crate::local::Dwa::evaluate_scored)) holds no
//! state between cycles.
//!
//! - **Escape** ([`EscapeRules::begin_cycle`]): a robot that has moved less
//!   than `stuck_distance` over `stuck_window` consecutive cycles, away from
//!   its local goal, is scored without the heading term for
//!   `escape_cycles` cycles (clearance and speed only), which takes it away
//!   from an obstacle lying straight between it and its goal.
//! - **Brake** ([`brake_command`]): with no admissible sample, brake hardest,
//!   steering where braking on stops clear of the known map.
//! - **Stuck** ([`EscapeRules::stuck_command`]): stopped for `stuck_cycles`
//!   cycles with a command that does not speed it up, the robot turns in
//!   place toward the goal side.
//!
//! The default navigator's recoveries (replan, back up, rotate, wait) are
//! another layer, [`crate::nav::recovery`].

use std::collections::VecDeque;

use crate::grid::Point;
use crate::local::dwa::clearance::MapProbe;
use crate::local::dwa::rollout::Braking;
use crate::local::dwa::{Evaluation, Sample};
use crate::local::tracker::stop_need;
use crate::local::{DwaParams, LocalContext, wrap_angle};
use crate::model::DynamicWindow;

/// The state of the stuck and escape rules between cycles.
#[derive(Debug, Clone, Default)]
pub struct EscapeRules {
    stopped_cycles: usize,
    turn_sign: f64,
    /// Robot positions at the last calls of consecutive cycles.
    history: VecDeque<Point>,
    last_t: f64,
    escape_left: usize,
}

impl EscapeRules {
    /// Forgets everything (a new episode).
    pub fn reset(&mut self) {
        *self = EscapeRules::default();
    }

    /// The escape rule at the start of a cycle: whether this cycle is scored
    /// without the heading term. A gap in time (or time running back) starts
    /// the headway history afresh.
    pub fn begin_cycle(&mut self, ctx: &LocalContext, p: &DwaParams) -> bool {
        if ctx.t - self.last_t > 1.5 * ctx.dt || ctx.t < self.last_t {
            self.history.clear();
        }
        self.last_t = ctx.t;
        self.history.push_back(ctx.state.position());
        let window_len = p.stuck_window;
        while self.history.len() > window_len + 1 {
            self.history.pop_front();
        }
        if self.escape_left == 0
            && window_len > 0
            && self.history.len() == window_len + 1
            && self.history[0].distance(ctx.state.position()) < p.stuck_distance
            && ctx.state.position().distance(ctx.local_goal) > p.goal_reach_radius
        {
            self.escape_left = p.escape_cycles;
            self.history.clear();
        }
        let escaping = self.escape_left > 0;
        if escaping {
            self.escape_left -= 1;
        }
        escaping
    }

    /// The stuck rule after the controller chose `cmd`: counts the cycles
    /// stopped without speeding up, and says whether the rule takes over
    /// (never during an escape).
    pub fn is_stuck(
        &mut self,
        ctx: &LocalContext,
        p: &DwaParams,
        cmd: (f64, f64),
        escaping: bool,
    ) -> bool {
        let stopped = ctx.state.v.abs() < p.stuck_speed;
        let speeding_up = cmd.0.abs() > ctx.state.v.abs() + 1e-9;
        if stopped && !speeding_up {
            self.stopped_cycles += 1;
        } else {
            self.stopped_cycles = 0;
        }
        !escaping && self.stopped_cycles >= p.stuck_cycles
    }

    /// The stuck rule's command: the robot has been stopped for
    /// `stuck_cycles` cycles and the best sample does not speed it up
    /// (typically it faces an obstacle with the goal behind it). It then
    /// turns in place toward a target heading (the sign of the heading
    /// error; when it already faces the target, the side it last turned to,
    /// else left) at the fastest yaw rate of the window, with the speed of
    /// the window closest to 0. The target is the local goal's bearing when
    /// a short step that way does not bring the robot closer to what it is
    /// near, else the heading nearest that bearing which does
    /// (`open_heading`): a robot inside the safety margin of an obstacle
    /// lying toward its goal would otherwise turn back to face it, where no
    /// forward sample is admissible. Turning in place does not change the
    /// space a disc robot occupies.
    pub fn stuck_command(
        &mut self,
        ctx: &LocalContext,
        p: &DwaParams,
        window: &DynamicWindow,
    ) -> (f64, f64) {
        let s = ctx.state;
        let bearing = (ctx.local_goal.y - s.y).atan2(ctx.local_goal.x - s.x);
        // Toward the goal's bearing when it leads away from what the robot
        // is close to, else toward the nearest heading that does.
        let target = open_heading(ctx, p, bearing).unwrap_or(bearing);
        let err = wrap_angle(target - s.theta);
        let sign = if err.abs() > 0.1 {
            err.signum()
        } else if self.turn_sign != 0.0 {
            self.turn_sign
        } else {
            1.0
        };
        self.turn_sign = sign;
        let omega = if sign > 0.0 {
            window.omega_max
        } else {
            window.omega_min
        };
        window.clamp(0.0, omega)
    }
}

/// The heading nearest `bearing` (5-degree steps, nearest first) along
/// which a short step (0.05 m) does not bring the robot closer to the
/// known map or to a sensed obstacle than it is now: the way out for a
/// robot inside the safety margin whose goal lies behind what it is
/// close to. `None` when nothing is within the clearance cap, or when no
/// heading opens.
fn open_heading(ctx: &LocalContext, p: &DwaParams, bearing: f64) -> Option<f64> {
    const STEP: f64 = 0.05;
    let inflate = ctx.robot.radius + p.safety_margin;
    let cap = p.clearance_cap;
    let map = MapProbe::new(ctx.field, ctx.grid);
    // Clearance of the inflated disc at (x, y) now: the known map and
    // every sensed obstacle where it is.
    let clearance = |x: f64, y: f64| {
        ctx.sensed
            .iter()
            .map(|o| o.position.distance(Point::new(x, y)) - o.radius - inflate)
            .fold(map.clearance(x, y, inflate, cap), f64::min)
            .min(cap)
    };
    let (x, y) = (ctx.state.x, ctx.state.y);
    let here = clearance(x, y);
    if here >= cap {
        return None;
    }
    let unit = 5.0_f64.to_radians();
    (0..=36)
        .flat_map(|k| [k as f64 * unit, -(k as f64) * unit])
        .map(|d| bearing + d)
        .find(|th| clearance(x + STEP * th.cos(), y + STEP * th.sin()) >= here)
}

/// The command when no sample is admissible: brake at maximum deceleration
/// (the speed of the window closest to 0) and, among the yaw rates sampled
/// at that speed, first those from which braking on (at `max_accel`, the
/// curvature kept) stops the robot clear of the known map by the tracker's
/// stop margin (the walls and the sensed cells are certain, a mover's
/// predicted path is not), then steer along the
/// rollout that meets an obstacle latest (largest `dist`), then the one that
/// meets it most shallowly (or keeps the most clearance), then the best
/// heading.
pub fn brake_command(eval: &Evaluation, ctx: &LocalContext) -> (f64, f64) {
    let (v_brake, w_brake) = eval.window.brake();
    let need = stop_need(&ctx.state, ctx.robot, ctx.field);
    let braking = Braking::after_one_period(ctx.robot, ctx.dt);
    let key = |s: &Sample| {
        let hits_map = braking.meets_map(&ctx.state, (s.v, s.omega), ctx.field, need);
        (
            !hits_map,
            s.dist.min(1e300),
            s.margin.min(1e300),
            s.heading(),
        )
    };
    let best = eval
        .samples
        .iter()
        .filter(|s| (s.v - v_brake).abs() <= 1e-12)
        .map(|s| (key(s), s))
        .fold(None, |acc, (k, s)| match acc {
            Some((bk, b)) if bk >= k => Some((bk, b)),
            _ => Some((k, s)),
        });
    match best {
        Some((_, s)) => (s.v, s.omega),
        None => (v_brake, w_brake),
    }
}
