//! The dynamic window approach (Fox, Burgard and Thrun 1997), Section 3.1 of
//! the paper: Eq. 9-11 (the unicycle rollout), Eq. 12 (`V_s`), Eq. 13 (`V_d`),
//! Eq. 14 (`V_a`), Eq. 15 (`V_r = V_s ∩ V_d ∩ V_a`) and Eq. 16 (the score J).
//!
//! One control cycle ([`Dwa::evaluate`]):
//!
//! 1. The window `V_s ∩ V_d` ([`DynamicWindow::of`]) is sampled on a grid of
//!    `v_resolution` x `yaw_rate_resolution`, both edges included.
//! 2. Each sample `(v, omega)` is rolled out with Eq. 9-11 over `predict_time`
//!    at step `rollout_dt` (default the control period) against the known
//!    map's distance field and the sensed obstacles (static, or moving with
//!    their current velocity: [`ObstaclePrediction`](crate::local::dwa_params::ObstaclePrediction)).
//! 3. `V_a` (Eq. 14) decides [`Sample::admissible`]:
//!    `|v| <= sqrt(2 dist a_max)` and `|omega| <= sqrt(2 dist b_max)`, with
//!    `dist` read as [`AdmissibleDistance`].
//! 4. Over the admissible samples the terms heading, clearance and velocity
//!    ([`critics`], one file per term) are normalised
//!    ([`Normalisation`](crate::local::dwa_params::Normalisation)) and
//!    `J = mu heading + eta clearance + lambda velocity` (Eq. 16) is maximised.
//!
//! The trajectory generator (steps 1-2, [`rollout`]) is apart from the scoring
//! terms (step 4, [`critics`]); the known-map and sensed-obstacle clearance of
//! the rollout points is in the private module `clearance`. The stuck, escape and brake rules
//! are a layer outside the controller ([`crate::local::escape`]) that
//! [`Dwa`]'s [`LocalPlanner::control`] calls around each evaluation.
//!
//! The raw terms of a sample: `heading = pi - |angle from the end pose's heading
//! to the bearing of the local goal from the end position|` (radians, pi when
//! the rollout passes within `goal_reach_radius` of the local goal);
//! `clearance` = the smallest distance from the robot disc (inflated by
//! `safety_margin`) to an obstacle along the rollout, capped at
//! `clearance_cap` and 0 once it meets one; `velocity = v - robot.min_speed`
//! (a constant shift that keeps the term non-negative).

use crate::local::dwa_params::AdmissibleDistance;
use crate::local::escape::EscapeRules;
pub use crate::local::escape::brake_command;
use crate::local::{DwaParams, LocalContext, LocalPlanner};
pub use crate::model::DynamicWindow;
use crate::model::RobotSpec;

pub(crate) mod clearance;
pub mod critics;
pub mod rollout;

pub use critics::{Critic, Critics};
use rollout::Rollouts;
pub use rollout::{DwaScratch, Trajectory};

/// Most samples evaluated in one cycle; a finer resolution is coarsened to fit.
pub const MAX_SAMPLES: usize = 250_000;

/// One sampled command and its rollout's terms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Linear speed, m/s.
    pub v: f64,
    /// Yaw rate, rad/s.
    pub omega: f64,
    /// The raw terms of J, one per critic in the order of [`Critics::all`]
    /// (heading: radians in `[0, pi]`, pi = facing the local goal;
    /// clearance: metres in `[0, clearance_cap]`; velocity:
    /// `v - robot.min_speed`, m/s), read by name with [`Sample::heading`] ...
    pub terms: [f64; critics::TERMS],
    /// The smallest clearance along the rollout, unclamped: negative (the
    /// depth at the first contact) when it meets an obstacle.
    pub margin: f64,
    /// `dist(v, omega)` of Eq. 14 as read by [`AdmissibleDistance`], metres (may be infinite).
    pub dist: f64,
    /// J of Eq. 16 over the normalised terms; `-inf` when not admissible.
    pub score: f64,
    /// In `V_a` (Eq. 14).
    pub admissible: bool,
}

/// The result of one DWA cycle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evaluation {
    /// The window `V_s ∩ V_d` that was sampled.
    pub window: DynamicWindow,
    /// Every sample, `v` ascending then `omega` ascending.
    pub samples: Vec<Sample>,
    /// Index of the admissible sample with the highest J (ties: the first).
    pub best: Option<usize>,
}

/// The dynamic window approach as a local planner: the controller
/// ([`Dwa::evaluate_scored`], no state between cycles) and the paper
/// preset's recoveries ([`EscapeRules`], [`brake_command`]) around it.
#[derive(Debug, Clone, Default)]
pub struct Dwa {
    /// Sampling and scoring parameters.
    pub params: DwaParams,
    scratch: DwaScratch,
    eval: Evaluation,
    escape: EscapeRules,
}

/// Values along an axis of the window: `lo, lo + res, ...` up to `hi`, and `hi`
/// itself when `include_max` and the resolution does not reach it exactly.
fn axis(lo: f64, hi: f64, res: f64, include_max: bool, cap: usize, out: &mut Vec<f64>) {
    out.clear();
    let width = hi - lo;
    if width.is_nan() || width <= 0.0 {
        out.push(lo);
        return;
    }
    let mut res = res;
    if width / res > cap as f64 {
        res = width / cap as f64;
    }
    let eps = 1e-9 * res;
    let mut k = 0usize;
    loop {
        let value = lo + k as f64 * res;
        // `include_max`: every grid value up to `hi`, then `hi` itself;
        // otherwise the values strictly below `hi` (numpy.arange).
        if (include_max && value > hi + eps) || (!include_max && value >= hi - eps) {
            break;
        }
        out.push(value.min(hi));
        k += 1;
    }
    let last = out.last().copied().unwrap_or(lo);
    if include_max && hi - last > eps {
        out.push(hi);
    }
}

/// `dist` of Eq. 14 for a rolled-out sample as read by `AdmissibleDistance`,
/// and whether the sample is in `V_a` (the robot can stop before `dist`).
fn admissibility(p: &DwaParams, robot: &RobotSpec, t: &Trajectory) -> (f64, bool) {
    let (v, w) = (t.v, t.omega);
    let dist = match p.admissible_distance {
        // No contact within the horizon: the arc plus the
        // clearance left at its end is free whichever way the
        // robot continues.
        AdmissibleDistance::ArcToCollision if t.hit_arc.is_infinite() => {
            t.arc + t.end_clearance.clamp(0.0, p.clearance_cap)
        }
        AdmissibleDistance::ArcToCollision => t.hit_arc,
        AdmissibleDistance::MinClearance => t.min_clearance.clamp(0.0, p.clearance_cap),
    };
    // Eq. 14: the robot can stop before dist.
    // A disc turning in place does not move: the yaw half of
    // Eq. 14 (stop turning before `dist`) does not apply to it,
    // only that nothing comes to meet it.
    let in_place = v == 0.0 && t.hit_arc.is_infinite();
    let admissible = v.abs() <= (2.0 * dist * robot.max_accel).sqrt()
        && (in_place || w.abs() <= (2.0 * dist * robot.max_yaw_accel).sqrt());
    (dist, admissible)
}

impl Dwa {
    /// A DWA with the given parameters.
    pub fn new(params: DwaParams) -> Self {
        Dwa {
            params,
            ..Dwa::default()
        }
    }

    /// One DWA cycle (allocating): the window, every sample and the best one.
    pub fn evaluate(&self, ctx: &LocalContext) -> Evaluation {
        let mut scratch = DwaScratch::default();
        let mut out = Evaluation::default();
        self.evaluate_with(ctx, &mut scratch, &mut out);
        out
    }

    /// One DWA cycle into reusable buffers (no allocation once they have
    /// grown), scored by the critics of [`Dwa::params`].
    pub fn evaluate_with(
        &self,
        ctx: &LocalContext,
        scratch: &mut DwaScratch,
        out: &mut Evaluation,
    ) {
        let critics = Critics::of(&self.params, ctx);
        self.evaluate_scored(ctx, &critics, scratch, out);
    }

    /// One DWA cycle scored by `critics`: the window sampled, every sample
    /// rolled out, its terms, its admissibility (Eq. 14) and J (Eq. 16).
    pub fn evaluate_scored(
        &self,
        ctx: &LocalContext,
        critics: &Critics,
        scratch: &mut DwaScratch,
        out: &mut Evaluation,
    ) {
        let p = &self.params;
        let robot = ctx.robot;
        let s = ctx.state;
        let window = DynamicWindow::of(robot, s.v, s.omega, ctx.dt);
        out.window = window;
        out.samples.clear();
        out.best = None;

        let per_axis = (MAX_SAMPLES as f64).sqrt() as usize;
        axis(
            window.v_min,
            window.v_max,
            p.v_resolution,
            p.include_window_max,
            per_axis,
            &mut scratch.vs,
        );
        axis(
            window.omega_min,
            window.omega_max,
            p.yaw_rate_resolution,
            p.include_window_max,
            per_axis,
            &mut scratch.ws,
        );
        let rollouts = Rollouts::prepare(p, ctx, scratch);
        let batched = rollouts.batched();
        if batched {
            rollouts.arcs(scratch);
        }
        let nw = scratch.ws.len();
        out.samples.resize(scratch.vs.len() * nw, Sample::default());
        // Yaw rate outer, so the batched rollout's headings are computed
        // once a yaw rate; the samples keep their order, `v` then `omega`.
        for j in 0..nw {
            let w = scratch.ws[j];
            if batched {
                rollouts.headings(scratch, w);
            }
            for i in 0..scratch.vs.len() {
                let v = scratch.vs[i];
                let t = if batched {
                    rollouts.roll_batched(scratch, i, v, w)
                } else {
                    rollouts.roll(scratch, v, w)
                };
                let (dist, mut admissible) = admissibility(p, robot, &t);
                if admissible && rollouts.check_braking {
                    admissible = !rollouts.brakes_into_mover(scratch, v, w);
                }
                out.samples[i * nw + j] = Sample {
                    v,
                    omega: w,
                    terms: critics.raw(&t),
                    margin: t.contact.min(t.min_clearance),
                    dist,
                    score: f64::NEG_INFINITY,
                    admissible,
                };
            }
        }
        critics.score(out);
    }

    /// The stuck rule's command ([`EscapeRules::stuck_command`]) for this
    /// planner's parameters.
    pub fn stuck_command(&mut self, ctx: &LocalContext, window: &DynamicWindow) -> (f64, f64) {
        self.escape.stuck_command(ctx, &self.params, window)
    }

    /// The evaluation of the last [`LocalPlanner::control`] call.
    pub fn last_evaluation(&self) -> &Evaluation {
        &self.eval
    }
}

impl LocalPlanner for Dwa {
    fn name(&self) -> &'static str {
        "dwa"
    }

    /// The best admissible sample, with the recoveries of
    /// [`crate::local::escape`] around the controller: during an escape the
    /// heading critic weighs nothing; with no admissible sample, brake at
    /// maximum deceleration; when stuck, rotate in place toward the goal side.
    fn control(&mut self, ctx: &LocalContext) -> (f64, f64) {
        let escaping = self.escape.begin_cycle(ctx, &self.params);
        let mut critics = Critics::of(&self.params, ctx);
        if escaping {
            critics.heading.weight = 0.0;
        }
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut eval = std::mem::take(&mut self.eval);
        self.evaluate_scored(ctx, &critics, &mut scratch, &mut eval);
        let window = eval.window;
        let chosen = eval
            .best
            .map(|i| (eval.samples[i].v, eval.samples[i].omega));
        self.scratch = scratch;
        self.eval = eval;
        let cmd = chosen.unwrap_or_else(|| brake_command(&self.eval, ctx));
        if self.escape.is_stuck(ctx, &self.params, cmd, escaping) {
            return self.escape.stuck_command(ctx, &self.params, &window);
        }
        cmd
    }

    fn begin_episode(&mut self, _seed: u64) {
        self.escape.reset();
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::grid::distance::DistanceField;
    use crate::grid::{Grid, Point};
    use crate::local::dwa_params::BrakingCheck;
    use crate::local::tracker::stop_need;
    use crate::local::{RobotState, SensedObstacle};
    use rollout::Braking;

    fn robot() -> RobotSpec {
        RobotSpec::paper([0.0, 0.0])
    }

    /// An open 20 x 20 m map with the paper's robot at (5, 10), heading +x
    /// at 1 m/s, its local goal at (15, 10). The QDWA tests use it too.
    pub(crate) struct OpenScene {
        pub(crate) grid: Grid,
        pub(crate) field: DistanceField,
        pub(crate) robot: RobotSpec,
    }

    impl OpenScene {
        pub(crate) fn new() -> Self {
            let rows: Vec<String> = (0..20).map(|_| ".".repeat(20)).collect();
            let grid = Grid::from_rows(&rows).unwrap();
            let field = DistanceField::new(&grid);
            OpenScene {
                grid,
                field,
                robot: robot(),
            }
        }

        fn context<'a>(&'a self, sensed: &'a [SensedObstacle]) -> LocalContext<'a> {
            self.context_at(1.0, sensed)
        }

        /// [`OpenScene::context`] with the robot at speed `v`.
        pub(crate) fn context_at<'a>(
            &'a self,
            v: f64,
            sensed: &'a [SensedObstacle],
        ) -> LocalContext<'a> {
            LocalContext {
                state: RobotState {
                    x: 5.0,
                    y: 10.0,
                    theta: 0.0,
                    v,
                    omega: 0.0,
                },
                local_goal: Point::new(15.0, 10.0),
                final_goal: Point::new(15.0, 10.0),
                grid: &self.grid,
                field: &self.field,
                sensed,
                robot: &self.robot,
                dt: 0.1,
                t: 0.0,
            }
        }
    }

    /// The robot stopped just inside the safety margin of an obstacle at
    /// (11, 10), 1.043 m from it (contact at 1 m), facing `theta`, its
    /// local goal beyond the obstacle.
    fn stopped_in_the_margin(theta: f64) -> (OpenScene, [SensedObstacle; 1], RobotState) {
        let mut scene = OpenScene::new();
        scene.robot.radius = 0.5;
        let sensed = [SensedObstacle {
            position: Point::new(10.139 + 0.861, 9.412 + 0.588),
            radius: 0.5,
            velocity: Point::default(),
        }];
        let state = RobotState {
            x: 10.139,
            y: 9.412,
            theta,
            v: 0.0,
            omega: 0.0,
        };
        (scene, sensed, state)
    }

    /// A disc turning in place does not move: Eq. 14's yaw check does not
    /// hold it still inside the safety margin, where `dist` is 0.
    #[test]
    fn an_in_place_turn_inside_the_margin_is_admissible() {
        let (scene, sensed, state) = stopped_in_the_margin(0.78);
        let ctx = LocalContext {
            state,
            local_goal: Point::new(25.5, 24.5),
            ..scene.context(&sensed)
        };
        let e = Dwa::default().evaluate(&ctx);
        let turns: Vec<&Sample> = e.samples.iter().filter(|s| s.v == 0.0).collect();
        assert!(turns.iter().any(|s| s.omega.abs() > 0.05));
        assert!(
            turns.iter().all(|s| s.admissible && s.dist == 0.0),
            "{turns:?}"
        );
        // Forward, toward the obstacle, stays refused.
        assert!(
            e.samples
                .iter()
                .filter(|s| s.v > 0.0)
                .all(|s| !s.admissible)
        );
    }

    /// Stuck with its goal behind the obstacle, the robot turns toward the
    /// nearest heading that leads away from it (left here, about 90 degrees
    /// from the obstacle's bearing of 0.6 rad), not toward the goal's bearing
    /// (0.78 rad, to its right), which would face it into the obstacle again.
    #[test]
    fn the_stuck_rule_turns_toward_the_side_that_opens() {
        let (scene, sensed, state) = stopped_in_the_margin(0.9);
        let ctx = LocalContext {
            state,
            local_goal: Point::new(25.5, 24.5),
            ..scene.context(&sensed)
        };
        let mut dwa = Dwa::default();
        let e = dwa.evaluate(&ctx);
        let (_, omega) = dwa.stuck_command(&ctx, &e.window);
        assert!(omega > 0.0, "{omega}");
        // With the goal's bearing open, the rule turns toward the goal's side.
        let ctx = LocalContext {
            local_goal: Point::new(0.5, 9.0),
            ..ctx
        };
        let (_, omega) = dwa.stuck_command(&ctx, &e.window);
        assert!(omega > 0.0);
        let ctx = LocalContext {
            state: RobotState {
                theta: 3.6,
                ..state
            },
            ..ctx
        };
        let (_, omega) = dwa.stuck_command(&ctx, &e.window);
        assert!(omega < 0.0);
    }

    #[test]
    fn window_is_the_intersection() {
        let r = robot();
        let w = DynamicWindow::of(&r, 0.0, 0.0, 0.1);
        assert_eq!(w.v_min, 0.0);
        assert!((w.v_max - 0.03).abs() < 1e-12);
        assert!((w.omega_max - std::f64::consts::FRAC_PI_4 * 0.1).abs() < 1e-12);
        let w = DynamicWindow::of(&r, 2.0, 0.0, 0.1);
        assert_eq!(w.v_max, 2.0);
        assert!((w.v_min - 1.97).abs() < 1e-12);
    }

    #[test]
    fn chooses_an_admissible_sample_that_avoids_an_obstacle() {
        let scene = OpenScene::new();
        let sensed = [SensedObstacle {
            position: Point::new(8.5, 10.0),
            radius: 0.5,
            velocity: Point::default(),
        }];
        let ctx = scene.context(&sensed);
        let dwa = Dwa::default();
        let e = dwa.evaluate(&ctx);
        let best = e.samples[e.best.unwrap()];
        assert!(e.window.contains(best.v, best.omega));
        assert!(best.admissible);
        // Scored on clearance alone, the chosen sample turns away.
        let dwa_c = Dwa::new(DwaParams {
            heading_weight: 0.0,
            velocity_weight: 0.0,
            clearance_weight: 1.0,
            ..DwaParams::default()
        });
        let e = dwa_c.evaluate(&ctx);
        let best = e.samples[e.best.unwrap()];
        let straight = e
            .samples
            .iter()
            .min_by(|a, b| a.omega.abs().total_cmp(&b.omega.abs()))
            .unwrap();
        assert!(straight.clearance() < best.clearance());
        assert!(best.omega.abs() > 0.0);
        // Without the obstacle it keeps its speed or speeds up, heading straight.
        let ctx = LocalContext { sensed: &[], ..ctx };
        let e = dwa.evaluate(&ctx);
        let best = e.samples[e.best.unwrap()];
        assert!(best.v >= 1.0 && best.omega.abs() < 0.03, "{best:?}");
    }

    #[test]
    fn the_braking_check_refuses_to_brake_into_an_oncoming_mover() {
        let scene = OpenScene::new();
        // Head-on at 0.5 m/s: the straight rollout at 1 m/s ends 1.4 m from
        // it, but a robot braking from there meets it before it is at rest.
        let mover = SensedObstacle {
            position: Point::new(9.4, 10.0),
            radius: 0.5,
            velocity: Point::new(-0.5, 0.0),
        };
        let sensed = [mover];
        let ctx = scene.context(&sensed);
        let straight = |e: &Evaluation| {
            *e.samples
                .iter()
                .filter(|s| (s.v - 1.0).abs() < 1e-9)
                .min_by(|a, b| a.omega.abs().total_cmp(&b.omega.abs()))
                .unwrap()
        };
        let arc = Dwa::default().evaluate(&ctx);
        let moving = Dwa::new(DwaParams {
            braking_check: BrakingCheck::Moving,
            ..DwaParams::default()
        });
        let checked = moving.evaluate(&ctx);
        assert!(straight(&arc).admissible);
        assert!(!straight(&checked).admissible);
        // A mover that stands still changes nothing.
        let still = [SensedObstacle {
            velocity: Point::default(),
            ..mover
        }];
        let ctx = LocalContext {
            sensed: &still,
            ..ctx
        };
        let (a, b) = (Dwa::default().evaluate(&ctx), moving.evaluate(&ctx));
        assert_eq!(a.best, b.best);
        assert!(
            a.samples
                .iter()
                .zip(&b.samples)
                .all(|(a, b)| a.admissible == b.admissible)
        );
    }

    #[test]
    fn braking_with_no_admissible_sample_does_not_steer_into_a_wall() {
        // In the 3 m passage of `dynamic-state1` (x 21-24 m), heading for
        // the block corner at (24, 13) with a mover coming down the
        // passage's middle: no sample is admissible, and the braking turn
        // whose rollout meets something latest (the mover, found first)
        // would brake into the block.
        let sc = crate::scenario::load("dynamic-state1").unwrap();
        let field = DistanceField::new(&sc.known);
        let r = sc.spec.robot.clone();
        let state = RobotState {
            x: 22.98,
            y: 12.17,
            theta: 1.0,
            v: 0.78,
            omega: 0.05,
        };
        let sensed = [SensedObstacle {
            position: Point::new(22.5, 13.88),
            radius: 0.5,
            velocity: Point::new(0.0, -0.5),
        }];
        let ctx = LocalContext {
            state,
            local_goal: Point::new(23.25, 13.5),
            final_goal: Point::new(28.5, 18.5),
            grid: &sc.known,
            field: &field,
            sensed: &sensed,
            robot: &r,
            dt: 0.1,
            t: 0.0,
        };
        let e = Dwa::default().evaluate(&ctx);
        assert!(e.samples.iter().all(|s| !s.admissible));
        let (v_brake, _) = e.window.brake();
        let need = stop_need(&state, &r, &field);
        let braking = Braking::after_one_period(&r, 0.1);
        let stops_clear = |w: f64| !braking.meets_map(&state, (v_brake, w), &field, need);
        let latest = e
            .samples
            .iter()
            .filter(|s| (s.v - v_brake).abs() < 1e-12)
            .max_by(|a, b| a.dist.total_cmp(&b.dist))
            .unwrap();
        assert!(!stops_clear(latest.omega), "{latest:?}");
        let (v, w) = brake_command(&e, &ctx);
        assert_eq!(v, v_brake);
        assert!(stops_clear(w), "{w}");
    }

    #[test]
    fn sampling_follows_the_resolution() {
        let mut out = Vec::new();
        // numpy.arange(-0.02, 0.02, 0.01): 4 values.
        axis(-0.02, 0.02, 0.01, false, 1000, &mut out);
        assert_eq!(out.len(), 4);
        let deg = std::f64::consts::PI / 180.0;
        axis(-4.0 * deg, 4.0 * deg, 0.1 * deg, false, 1000, &mut out);
        assert_eq!(out.len(), 80);
        // Both edges with include_max.
        axis(0.0, 0.03, 0.01, true, 1000, &mut out);
        assert_eq!(out.len(), 4);
        assert!((out[3] - 0.03).abs() < 1e-12);
        axis(0.0, 0.035, 0.01, true, 1000, &mut out);
        assert_eq!(out.len(), 5);
        assert_eq!(out[4], 0.035);
        axis(0.5, 0.5, 0.01, true, 1000, &mut out);
        assert_eq!(out, vec![0.5]);
    }

    /// The values are `lo + k res` with the given resolution when the
    /// window holds exactly `cap` of its steps (0.035 / 5 is not 0.007 in
    /// floating point), and `hi` is not added again within `1e-9 res` of
    /// the last value.
    #[test]
    fn axis_values_are_multiples_of_the_resolution_up_to_the_cap() {
        let mut out = Vec::new();
        axis(0.0, 0.035, 0.007, true, 5, &mut out);
        let want: Vec<f64> = (0..6).map(|k| (f64::from(k) * 0.007).min(0.035)).collect();
        assert_eq!(out, want);
        // A window of 1e-9 res: its maximum is within the tolerance of lo.
        let res = 0.01;
        let hi = 1e-9 * res;
        axis(0.0, hi, res, true, 1000, &mut out);
        assert_eq!(out, vec![0.0]);
        axis(0.0, 3.0 * hi, res, true, 1000, &mut out);
        assert_eq!(out, vec![0.0, 3.0 * hi]);
        // A resolution finer than the cap allows is coarsened to it:
        // 1 / 0.003 would be 334 steps, the cap keeps 10 (11 values).
        axis(0.0, 1.0, 0.003, true, 10, &mut out);
        assert_eq!(out.len(), 11, "{out:?}");
        assert!((out[1] - 0.1).abs() < 1e-12 && out[10] == 1.0, "{out:?}");
    }

    /// DWA's command on the open scene, the goal straight ahead at 1 m/s:
    /// within one period's acceleration of the present velocities, and
    /// named as the registry names it.
    #[test]
    fn the_command_keeps_within_the_dynamic_window() {
        let scene = OpenScene::new();
        let mut dwa = Dwa::default();
        assert_eq!(dwa.name(), "dwa");
        let ctx = scene.context(&[]);
        let (v, w) = dwa.control(&ctx);
        let r = &scene.robot;
        assert!((v - 1.0).abs() <= r.max_accel * 0.1 + 1e-9, "{v}");
        assert!(w.abs() <= r.max_yaw_accel * 0.1 + 1e-9, "{w}");
        assert!(v > 0.0);
    }

    /// A window of no width, or one whose maximum lies below its minimum
    /// (NaN included), is its minimum alone, with or without its maximum.
    #[test]
    fn an_empty_or_inverted_window_is_its_minimum() {
        let mut out = Vec::new();
        for include_max in [false, true] {
            axis(0.5, 0.5, 0.01, include_max, 1000, &mut out);
            assert_eq!(out, vec![0.5], "{include_max}");
            axis(0.5, 0.2, 0.01, include_max, 1000, &mut out);
            assert_eq!(out, vec![0.5], "{include_max}");
            axis(0.5, f64::NAN, 0.01, include_max, 1000, &mut out);
            assert_eq!(out, vec![0.5], "{include_max}");
        }
    }

    /// Eq. 14: a sample is admissible when the robot can stop before
    /// `dist` in both speed and yaw rate, `|v| <= sqrt(2 dist a)` and
    /// `|omega| <= sqrt(2 dist a_omega)` (here 0.5 m of arc before a contact,
    /// a = 2 and a_omega = 4: 1.41 m/s and 2 rad/s).
    #[test]
    fn admissibility_is_the_stopping_distance_of_both_velocities() {
        let mut r = robot();
        r.max_accel = 2.0;
        r.max_yaw_accel = 4.0;
        let p = DwaParams::default();
        let sample = |v: f64, omega: f64| Trajectory {
            v,
            omega,
            start_theta: 0.0,
            horizon: 3.0,
            x: 0.0,
            y: 0.0,
            min_clearance: 0.0,
            arc: 0.5,
            hit_arc: 0.5,
            end_clearance: 0.2,
            contact: -0.1,
            reached_goal: false,
        };
        for (v, omega, want) in [
            (1.0, 1.5, true),
            (1.0, -1.9, true),
            (1.0, 2.1, false),
            (1.5, 0.1, false),
            (-1.3, 0.0, true),
        ] {
            let (dist, ok) = admissibility(&p, &r, &sample(v, omega));
            assert_eq!(dist, 0.5);
            assert_eq!(ok, want, "v {v} omega {omega}");
        }
        // With a_omega = 2 the yaw limit is sqrt(2) rad/s (where
        // 2 + dist a_omega would give sqrt(3)).
        r.max_yaw_accel = 2.0;
        for (omega, want) in [(1.3, true), (1.6, false)] {
            assert_eq!(
                admissibility(&p, &r, &sample(0.5, omega)).1,
                want,
                "{omega}"
            );
        }
    }

    /// The controller's command is its evaluation's best sample: from rest
    /// on an open map, facing the goal, a speed of the first window (at
    /// most `max_accel dt`) and a yaw rate within the window's.
    #[test]
    fn the_command_from_rest_is_the_best_sample_of_the_window() {
        let scene = OpenScene::new();
        let ctx = scene.context_at(0.0, &[]);
        let mut dwa = Dwa::default();
        let (v, w) = dwa.control(&ctx);
        let eval = dwa.last_evaluation();
        let best = eval.best.expect("an admissible sample on an open map");
        assert_eq!((v, w), (eval.samples[best].v, eval.samples[best].omega));
        assert!(
            v > 0.0 && v <= scene.robot.max_accel * ctx.dt + 1e-12,
            "{v}"
        );
        assert!(
            w >= eval.window.omega_min && w <= eval.window.omega_max,
            "{w}"
        );
    }

    /// Facing its target, the stuck rule turns to the side it last turned
    /// to, left when it has not turned yet: a new episode forgets the side
    /// of the last one.
    #[test]
    fn a_new_episode_forgets_the_side_the_stuck_rule_turned_to() {
        let scene = OpenScene::new();
        let ahead = scene.context_at(0.0, &[]);
        let below = LocalContext {
            local_goal: Point::new(5.0, 0.0),
            ..ahead
        };
        let mut dwa = Dwa::default();
        let window = dwa.evaluate(&ahead).window;
        assert!(window.omega_min < 0.0 && window.omega_max > 0.0);
        assert!(dwa.stuck_command(&ahead, &window).1 > 0.0);
        assert!(dwa.stuck_command(&below, &window).1 < 0.0);
        assert!(dwa.stuck_command(&ahead, &window).1 < 0.0);
        dwa.begin_episode(1);
        assert!(dwa.stuck_command(&ahead, &window).1 > 0.0);
    }

    /// With `include_max`, a grid value `lo + k res` within `1e-9 res`
    /// below `hi` is kept as it is and `hi` is not added after it: the
    /// window 0..2 + 1e-10 at a resolution of 1 is 0, 1, 2.
    #[test]
    fn a_grid_value_just_below_the_maximum_stands_for_it() {
        let mut out = Vec::new();
        axis(0.0, 2.0 + 1e-10, 1.0, true, 1000, &mut out);
        assert_eq!(out, vec![0.0, 1.0, 2.0]);
        axis(0.5, 2.5 - 1e-10, 1.0, true, 1000, &mut out);
        assert_eq!(out, vec![0.5, 1.5, 2.5 - 1e-10]);
    }
}
