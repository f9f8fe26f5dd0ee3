//! QDWA: the dynamic window approach with a tabular Q-learning policy on top
//! (Section 3.2, Algorithm 3).
//!
//! Each control cycle: evaluate DWA's window `V_r` and its scores `J`
//! (Eq. 12-16), build the state `S` (Section 3.2.1), pick an action
//! epsilon-greedily (Section 3.2.4, adaptive epsilon), turn it into a command
//! `(v + dv, omega + domega)` that DWA admits (the
//! [`Coupling`] choice), and after the step compute the reward (Eq. 17-22) and
//! update the table (Eq. 23). The executed command is always one of DWA's
//! samples, so it lies in the dynamic window, and it is admissible whenever DWA
//! has an admissible sample. DWA's stuck rule (turn in place after
//! `stuck_cycles` stopped cycles) applies to QDWA's commands too, as the
//! admissible sample nearest to DWA's stuck command.
//!
//! The state's clearance `d_o` ([`clearance`]) is from the robot's disc to the
//! nearest blocked cell of the robot's known map (its distance field) or
//! sensed obstacle.

use crate::error::Result;
use crate::grid::Point;
use crate::local::dwa::{Dwa, Evaluation};
use crate::local::qdwa_params::{Coupling, TrajectoryValue};
use crate::local::qtable::QTable;
use crate::local::reward::{Reward, Transition, reward};
use crate::local::state::{ACTIONS, Features, StateSpace};
use crate::local::{LocalContext, LocalPlanner, QdwaParams, wrap_angle};
use crate::model::Outcome;
use crate::rng::{ProjectRng, rng_from_seed, stream_rng};
use rand::RngExt;

use crate::rng::EXPLORATION_STREAM;

/// Whether the planner learns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Epsilon-greedy with adaptive epsilon, and the Eq. 23 update in `observe`.
    Learning,
    /// Greedy, no exploration, no update: a saved policy evaluated as it is.
    Frozen,
}

/// What the planner remembers between `control` and `observe`.
#[derive(Debug, Clone, Copy)]
struct Pending {
    state: usize,
    action: usize,
    local_goal: Point,
    q_old: f64,
    q_new: f64,
}

/// Counters of one episode (or run).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct QdwaStats {
    /// Control cycles run.
    pub cycles: usize,
    /// Eq. 23 updates done.
    pub updates: usize,
    /// Cycles that explored (a random action).
    pub explored: usize,
    /// Cycles that executed DWA's best sample instead of the action's (gated
    /// fallback, or no admissible sample).
    pub fallbacks: usize,
    /// Sum of the rewards of the updates (Eq. 22).
    pub total_reward: f64,
}

/// The QDWA local planner.
#[derive(Debug, Clone)]
pub struct QdwaPlanner {
    dwa: Dwa,
    params: QdwaParams,
    table: QTable,
    mode: Mode,
    epsilon: f64,
    rng: ProjectRng,
    pending: Option<Pending>,
    stats: QdwaStats,
    last_reward: Option<Reward>,
    /// Consecutive cycles stopped without speeding up (DWA's stuck rule).
    stopped_cycles: usize,
    /// The last Eq. 23 update: state, action, value before it, reward, whether terminal.
    last_update: Option<(usize, usize, f64, f64, bool)>,
}

impl QdwaPlanner {
    /// A planner over `dwa` with `table`; `seed` drives exploration.
    pub fn new(dwa: Dwa, params: QdwaParams, table: QTable, mode: Mode, seed: u64) -> Result<Self> {
        params.validate()?;
        Ok(QdwaPlanner {
            dwa,
            epsilon: params.epsilon,
            params,
            table,
            mode,
            rng: rng_from_seed(seed),
            pending: None,
            stats: QdwaStats::default(),
            last_reward: None,
            last_update: None,
            stopped_cycles: 0,
        })
    }

    /// The initial (biased) table for a robot and these parameters (Section 3.2.5).
    pub fn initial_table(params: &QdwaParams, robot: &crate::model::RobotSpec) -> Result<QTable> {
        let space = StateSpace::new(params, robot.min_speed, robot.max_speed, robot.max_yaw_rate)?;
        Ok(QTable::biased(space, params.initial_bias, robot.max_accel))
    }

    /// The table.
    pub fn table(&self) -> &QTable {
        &self.table
    }

    /// Takes the table out (after training).
    pub fn into_table(self) -> QTable {
        self.table
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Sets the mode.
    pub fn set_mode(&mut self, mode: Mode) {
        self.mode = mode;
    }

    /// The current exploration rate.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// The counters since the last [`QdwaPlanner::start_episode`].
    pub fn stats(&self) -> QdwaStats {
        self.stats
    }

    /// The reward terms of the last update.
    pub fn last_reward(&self) -> Option<Reward> {
        self.last_reward
    }

    /// Starts an episode: epsilon back to its initial value, counters cleared,
    /// no pending transition. The table and the generator carry on.
    pub fn start_episode(&mut self) {
        self.epsilon = self.params.epsilon;
        self.pending = None;
        self.stats = QdwaStats::default();
        self.last_reward = None;
        self.last_update = None;
        self.stopped_cycles = 0;
    }

    /// The continuous state of a context (Section 3.2.1).
    pub fn features(ctx: &LocalContext) -> Features {
        let pos = Point::new(ctx.state.x, ctx.state.y);
        Features {
            goal_distance: pos.distance(ctx.local_goal),
            heading_error: heading_error(ctx, ctx.local_goal),
            clearance: clearance(ctx),
            v: ctx.state.v,
            omega: ctx.state.omega,
        }
    }
}

/// The learner's exploration state a decision reads and updates: its mode,
/// its adaptive epsilon and its random stream.
struct Explorer<'a> {
    mode: Mode,
    epsilon: &'a mut f64,
    rng: &'a mut ProjectRng,
}

/// One decision (Section 3.2.4 and the coupling): the action index, the index
/// of the executed sample (`None`: use DWA's own command), whether that is a
/// fallback to DWA, and whether the action was a random one.
fn decide(
    p: &QdwaParams,
    table: &QTable,
    explorer: Explorer,
    ctx: &LocalContext,
    eval: &Evaluation,
    state: usize,
) -> (usize, Option<usize>, bool, bool) {
    let Explorer { mode, epsilon, rng } = explorer;
    let mut explored = false;
    let action = match mode {
        Mode::Learning => {
            *epsilon = if ctx.sensed.is_empty() {
                *epsilon - p.epsilon_decrease
            } else {
                *epsilon + p.epsilon_increase
            }
            .clamp(p.epsilon_min, p.epsilon_max);
            let r: f64 = rng.random();
            if r < *epsilon {
                explored = true;
                rng.random_range(0..ACTIONS.len())
            } else {
                table.greedy(state)
            }
        }
        Mode::Frozen => table.greedy(state),
    };
    if p.coupling == Coupling::Scored {
        return scored(p, table, ctx, eval, state, action, explored);
    }
    let a = ACTIONS[action];
    let target = (ctx.state.v + a.dv, ctx.state.omega + a.domega);
    let (chosen, fallback) = match p.coupling {
        // With no admissible sample at all, the sample nearest the action:
        // the policy steers (and learns to) where DWA can only brake.
        Coupling::Projected | Coupling::Scored => match nearest(eval, target, true) {
            Some(i) => (Some(i), false),
            None => (nearest(eval, target, false), true),
        },
        // Not admissible: DWA's own command (its best sample, or braking /
        // the stuck rule when it has none).
        Coupling::Gated => {
            let c = nearest(eval, target, false).filter(|&i| eval.samples[i].admissible);
            (c, c.is_none())
        }
    };
    (action, chosen, fallback, explored)
}

/// The action region of a sample: which third of the window it lies in, per axis.
fn region(eval: &Evaluation, v: f64, omega: f64) -> usize {
    let w = &eval.window;
    let third = |x: f64, lo: f64, hi: f64| {
        if hi - lo <= 1e-12 {
            1
        } else {
            (((x - lo) / (hi - lo) * 3.0).floor().max(0.0) as usize).min(2)
        }
    };
    3 * third(v, w.v_min, w.v_max) + third(omega, w.omega_min, w.omega_max)
}

/// The `scored` coupling: see [`Coupling::Scored`].
fn scored(
    p: &QdwaParams,
    table: &QTable,
    ctx: &LocalContext,
    eval: &Evaluation,
    state: usize,
    action: usize,
    explored: bool,
) -> (usize, Option<usize>, bool, bool) {
    let row = table.row(state);
    let mut best: Option<(usize, f64)> = None;
    for (i, s) in eval.samples.iter().enumerate() {
        if !s.admissible {
            continue;
        }
        let r = region(eval, s.v, s.omega);
        let value = if explored {
            if r != action {
                continue;
            }
            s.score
        } else {
            s.score + p.q_weight * row[r]
        };
        if best.is_none_or(|(_, b)| value > b) {
            best = Some((i, value));
        }
    }
    match best {
        Some((i, _)) => {
            let s = eval.samples[i];
            (region(eval, s.v, s.omega), Some(i), false, explored)
        }
        None => {
            let a = ACTIONS[action];
            let target = (ctx.state.v + a.dv, ctx.state.omega + a.domega);
            match nearest(eval, target, true) {
                Some(i) => {
                    let s = eval.samples[i];
                    (region(eval, s.v, s.omega), Some(i), false, explored)
                }
                None => (action, None, true, explored),
            }
        }
    }
}

/// Heading error from the robot's heading to the direction of `goal`, in [-pi, pi).
pub fn heading_error(ctx: &LocalContext, goal: Point) -> f64 {
    let bearing = (goal.y - ctx.state.y).atan2(goal.x - ctx.state.x);
    wrap_angle(bearing - ctx.state.theta)
}

/// Clearance `d_o` of a context: from the robot's disc to the nearest blocked
/// cell of the map (the distance field) or sensed obstacle, metres.
pub fn clearance(ctx: &LocalContext) -> f64 {
    let pos = Point::new(ctx.state.x, ctx.state.y);
    let mut d = ctx.field.clearance(pos);
    for o in ctx.sensed {
        d = d.min(pos.distance(o.position) - o.radius);
    }
    d - ctx.robot.radius
}

/// The sample nearest to `target` (only admissible ones when `admissible_only`),
/// distances scaled by the window's extent in each axis.
fn nearest(eval: &Evaluation, target: (f64, f64), admissible_only: bool) -> Option<usize> {
    let w = &eval.window;
    let sv = (w.v_max - w.v_min).max(1e-9);
    let sw = (w.omega_max - w.omega_min).max(1e-9);
    let mut best: Option<(usize, f64)> = None;
    for (i, s) in eval.samples.iter().enumerate() {
        if admissible_only && !s.admissible {
            continue;
        }
        let d = ((s.v - target.0) / sv).powi(2) + ((s.omega - target.1) / sw).powi(2);
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((i, d));
        }
    }
    best.map(|(i, _)| i)
}

impl LocalPlanner for QdwaPlanner {
    fn name(&self) -> &'static str {
        "qdwa"
    }

    /// Algorithm 3: DWA's cycle (its window, scores and its own command,
    /// which is the fallback), the state, the action, the command.
    fn control(&mut self, ctx: &LocalContext) -> (f64, f64) {
        let dwa_command = self.dwa.control(ctx);
        let eval = self.dwa.last_evaluation();
        let features = QdwaPlanner::features(ctx);
        let state = self.table.space().index(&features);
        let (action, chosen, fallback, explored) = decide(
            &self.params,
            &self.table,
            Explorer {
                mode: self.mode,
                epsilon: &mut self.epsilon,
                rng: &mut self.rng,
            },
            ctx,
            eval,
            state,
        );
        self.stats.cycles += 1;
        self.stats.fallbacks += usize::from(fallback);
        self.stats.explored += usize::from(explored);
        let mut command = match chosen {
            Some(i) => (eval.samples[i].v, eval.samples[i].omega),
            None => dwa_command,
        };
        let (q_old, q_new) = match self.params.trajectory_value {
            TrajectoryValue::DwaScore => {
                let score = |i: Option<usize>| {
                    i.map(|i| eval.samples[i].score)
                        .filter(|j| j.is_finite())
                        .unwrap_or(0.0)
                };
                let hold = nearest(eval, (ctx.state.v, ctx.state.omega), true);
                match chosen {
                    Some(_) => (-score(hold), -score(chosen)),
                    None => (0.0, 0.0),
                }
            }
            // The "after" value is only known after the step: `observe` computes it.
            TrajectoryValue::HeadingError => (features.heading_error.abs(), 0.0),
        };
        // DWA's stuck rule, on QDWA's own commands: stopped for `stuck_cycles`
        // cycles without speeding up, turn in place toward the goal side.
        let window = eval.window;
        let stopped = ctx.state.v.abs() < self.dwa.params.stuck_speed;
        if stopped && command.0.abs() <= ctx.state.v.abs() + 1e-9 {
            self.stopped_cycles += 1;
        } else {
            self.stopped_cycles = 0;
        }
        if self.stopped_cycles >= self.dwa.params.stuck_cycles {
            // Only as an admissible sample (or when none is admissible), so the
            // stuck rule never breaks the admissibility guarantee.
            let turn = self.dwa.stuck_command(ctx, &window);
            let eval = self.dwa.last_evaluation();
            let any_admissible = eval.samples.iter().any(|s| s.admissible);
            match nearest(eval, turn, any_admissible) {
                Some(i) => command = (eval.samples[i].v, eval.samples[i].omega),
                None => command = turn,
            }
        }
        self.pending = Some(Pending {
            state,
            action,
            local_goal: ctx.local_goal,
            q_old,
            q_new,
        });
        command
    }

    /// A collision ends the episode: the last update becomes terminal (Eq. 23
    /// without the bootstrap term) if `observe` did not already see it as one
    /// (the simulator's collision test is exact; the planner's clearance reads
    /// only what it knows).
    fn end_episode(&mut self, outcome: Outcome) {
        if self.mode != Mode::Learning || outcome != Outcome::Collision {
            return;
        }
        if let Some((s, a, before, r, false)) = self.last_update.take() {
            self.table.set(s, a, before);
            self.table.update(
                s,
                a,
                r,
                None,
                self.params.learning_rate,
                self.params.discount,
            );
        }
    }

    /// Resets the per-episode state ([`QdwaPlanner::start_episode`]) and
    /// reseeds exploration from the episode's seed, so an episode depends on
    /// its seed and the table only.
    fn begin_episode(&mut self, seed: u64) {
        self.dwa.begin_episode(seed);
        self.start_episode();
        self.rng = stream_rng(seed, EXPLORATION_STREAM);
    }

    fn observe(&mut self, before: &LocalContext, _command: (f64, f64), after: &LocalContext) {
        let Some(p) = self.pending.take() else {
            return;
        };
        if self.mode != Mode::Learning {
            return;
        }
        let pos_old = Point::new(before.state.x, before.state.y);
        let pos_new = Point::new(after.state.x, after.state.y);
        let q_new = match self.params.trajectory_value {
            TrajectoryValue::DwaScore => p.q_new,
            TrajectoryValue::HeadingError => heading_error(after, p.local_goal).abs(),
        };
        let d = clearance(after);
        let t = Transition {
            d_old: pos_old.distance(p.local_goal),
            d_new: pos_new.distance(p.local_goal),
            v_old: before.state.v,
            v_new: after.state.v,
            omega_old: before.state.omega,
            omega_new: after.state.omega,
            theta_old: before.state.theta,
            theta_new: after.state.theta,
            q_old: p.q_old,
            q_new,
            obstacle_sensed: !before.sensed.is_empty(),
            clearance: d.min(self.params.obstacle_distance_max),
            dt: before.dt,
        };
        let r = reward(&self.params, &t);
        let next = if d <= 0.0 {
            None
        } else {
            Some(self.table.space().index(&QdwaPlanner::features(after)))
        };
        let before_value = self.table.get(p.state, p.action);
        self.table.update(
            p.state,
            p.action,
            r.total(),
            next,
            self.params.learning_rate,
            self.params.discount,
        );
        self.last_update = Some((p.state, p.action, before_value, r.total(), next.is_none()));
        self.stats.updates += 1;
        self.stats.total_reward += r.total();
        self.last_reward = Some(r);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::local::dwa::Sample;
    use crate::local::{DynamicWindow, SensedObstacle};

    // An open 20 x 20 m map with the paper's robot at (5, 10) heading +x,
    // the goal at (15, 10).
    use crate::local::dwa::tests::OpenScene as Scene;

    fn sample(v: f64, omega: f64, score: f64, admissible: bool) -> Sample {
        Sample {
            v,
            omega,
            terms: Default::default(),
            margin: 1.0,
            dist: f64::INFINITY,
            score: if admissible { score } else { f64::NEG_INFINITY },
            admissible,
        }
    }

    /// A window of v in [0.4, 0.6], omega in [-1, 1]; samples on a 3 x 3
    /// lattice of it, scores rising with the index; `blocked` inadmissible.
    fn lattice(blocked: &[usize]) -> Evaluation {
        let window = DynamicWindow {
            v_min: 0.4,
            v_max: 0.6,
            omega_min: -1.0,
            omega_max: 1.0,
        };
        let mut samples = Vec::new();
        for (i, v) in [0.4, 0.5, 0.6].into_iter().enumerate() {
            for (j, omega) in [-1.0, 0.0, 1.0].into_iter().enumerate() {
                let k = 3 * i + j;
                samples.push(sample(v, omega, k as f64, !blocked.contains(&k)));
            }
        }
        let best = (0..9).rev().find(|k| !blocked.contains(k));
        Evaluation {
            window,
            samples,
            best,
        }
    }

    #[test]
    fn nearest_scales_by_the_window_and_can_skip_inadmissible_samples() {
        let e = lattice(&[4]);
        // (0.5, 0.1) is the middle sample, which is not admissible.
        assert_eq!(nearest(&e, (0.5, 0.1), false), Some(4));
        let near = nearest(&e, (0.5, 0.1), true).unwrap();
        assert!(near != 4 && e.samples[near].admissible);
        assert_eq!(nearest(&e, (0.58, 0.7), false), Some(8));
        assert_eq!(nearest(&e, (0.42, -0.7), false), Some(0));
        // From (0.45, 0.4): (0.4, 0) is 0.25 of the window's v and 0.2 of
        // its omega away, (0.6, 0.5) 0.75 and 0.05; unscaled, the second is
        // nearer (0.0325 against 0.1625).
        let two = Evaluation {
            samples: vec![sample(0.4, 0.0, 0.0, true), sample(0.6, 0.5, 0.0, true)],
            ..lattice(&[])
        };
        assert_eq!(nearest(&two, (0.45, 0.4), true), Some(0));
        assert_eq!(nearest(&two, (0.55, 0.3), true), Some(1));
        let none = lattice(&(0..9).collect::<Vec<_>>());
        assert_eq!(nearest(&none, (0.5, 0.0), true), None);
        assert_eq!(nearest(&none, (0.48, 0.6), false), Some(5));
    }

    #[test]
    fn regions_are_the_thirds_of_the_window() {
        let e = lattice(&[]);
        for (k, s) in e.samples.iter().enumerate() {
            assert_eq!(region(&e, s.v, s.omega), k, "{s:?}");
        }
        assert_eq!(region(&e, 0.46, -0.34), 0);
        assert_eq!(region(&e, 0.47, 0.34), 5);
        let point = Evaluation {
            window: DynamicWindow {
                v_min: 0.5,
                v_max: 0.5,
                omega_min: 0.0,
                omega_max: 0.0,
            },
            ..lattice(&[])
        };
        assert_eq!(region(&point, 0.5, 0.0), 4);
    }

    #[test]
    fn heading_error_and_clearance_of_a_context() {
        let scene = Scene::new();
        let ctx = scene.context_at(0.5, &[]);
        assert_eq!(heading_error(&ctx, Point::new(15.0, 10.0)), 0.0);
        assert!(
            (heading_error(&ctx, Point::new(5.0, 12.0)) - std::f64::consts::FRAC_PI_2).abs()
                < 1e-12
        );
        assert!(
            (heading_error(&ctx, Point::new(5.0, 2.0)) + std::f64::consts::FRAC_PI_2).abs() < 1e-12
        );
        let open = clearance(&ctx);
        assert!((open - (5.0 - scene.robot.radius)).abs() < 1e-9, "{open}");
        let sensed = [SensedObstacle {
            position: Point::new(7.0, 10.0),
            radius: 0.5,
            velocity: Point::new(0.0, 0.0),
        }];
        let ctx = scene.context_at(0.5, &sensed);
        assert!((clearance(&ctx) - (1.5 - scene.robot.radius)).abs() < 1e-12);
        let f = QdwaPlanner::features(&ctx);
        assert_eq!(
            (f.goal_distance, f.heading_error, f.v, f.omega),
            (10.0, 0.0, 0.5, 0.0)
        );
        assert_eq!(f.clearance, clearance(&ctx));
    }

    fn frozen_decision(
        coupling: Coupling,
        table: &QTable,
        e: &Evaluation,
        ctx: &LocalContext,
    ) -> (usize, Option<usize>, bool, bool) {
        let p = QdwaParams {
            coupling,
            ..QdwaParams::default()
        };
        let (mut epsilon, mut rng) = (0.0, rng_from_seed(1));
        let explorer = Explorer {
            mode: Mode::Frozen,
            epsilon: &mut epsilon,
            rng: &mut rng,
        };
        decide(&p, table, explorer, ctx, e, 0)
    }

    #[test]
    fn a_greedy_action_is_projected_onto_the_sample_at_its_target() {
        let scene = Scene::new();
        let ctx = scene.context_at(0.5, &[]);
        let space = StateSpace::new(&QdwaParams::default(), 0.0, 1.0, 1.0).unwrap();
        let mut table = QTable::zeros(space);
        // Action 7 (+0.2 m/s, 0) from (0.5, 0) targets (0.7, 0): sample 7,
        // (0.6, 0), is the nearest.
        table.set(0, 7, 1.0);
        let e = lattice(&[]);
        assert_eq!(
            frozen_decision(Coupling::Projected, &table, &e, &ctx),
            (7, Some(7), false, false)
        );
        assert_eq!(
            frozen_decision(Coupling::Gated, &table, &e, &ctx),
            (7, Some(7), false, false)
        );
        // Its target's sample refused: projected takes the nearest admissible
        // one, gated falls back to DWA.
        let e = lattice(&[7]);
        let (a, chosen, fallback, _) = frozen_decision(Coupling::Projected, &table, &e, &ctx);
        assert_eq!((a, fallback), (7, false));
        assert!(matches!(chosen, Some(6 | 8)), "{chosen:?}");
        assert_eq!(
            frozen_decision(Coupling::Gated, &table, &e, &ctx),
            (7, None, true, false)
        );
        // Nothing admissible: projected takes the nearest sample, a fallback.
        let e = lattice(&(0..9).collect::<Vec<_>>());
        assert_eq!(
            frozen_decision(Coupling::Projected, &table, &e, &ctx),
            (7, Some(7), true, false)
        );
        table.set(0, 1, 2.0);
        // Action 1: (-0.2 m/s, 0) -> (0.3, 0): the slowest straight sample.
        assert_eq!(
            frozen_decision(Coupling::Projected, &table, &lattice(&[]), &ctx),
            (1, Some(1), false, false)
        );
    }

    #[test]
    fn the_scored_coupling_adds_the_regions_value_to_j_among_admissible_samples() {
        let scene = Scene::new();
        let ctx = scene.context_at(0.5, &[]);
        let space = StateSpace::new(&QdwaParams::default(), 0.0, 1.0, 1.0).unwrap();
        let mut table = QTable::zeros(space);
        // J alone picks the best admissible sample, 8 (7 with 8 refused).
        assert_eq!(
            frozen_decision(Coupling::Scored, &table, &lattice(&[]), &ctx),
            (8, Some(8), false, false)
        );
        assert_eq!(
            frozen_decision(Coupling::Scored, &table, &lattice(&[8]), &ctx),
            (7, Some(7), false, false)
        );
        // With q_weight 0.003, Q = 3000 adds 9 to region 2's J of 2 (11 > 8)
        // and wins; Q = 1000 adds 3 (5 < 8) and does not.
        table.set(0, 2, 3000.0);
        assert_eq!(
            frozen_decision(Coupling::Scored, &table, &lattice(&[]), &ctx),
            (2, Some(2), false, false)
        );
        table.set(0, 2, 1000.0);
        assert_eq!(
            frozen_decision(Coupling::Scored, &table, &lattice(&[]), &ctx),
            (8, Some(8), false, false)
        );
        // Nothing admissible: DWA's own command, a fallback.
        let none = lattice(&(0..9).collect::<Vec<_>>());
        let (_, chosen, fallback, explored) =
            frozen_decision(Coupling::Scored, &table, &none, &ctx);
        assert_eq!((chosen, fallback, explored), (None, true, false));
    }

    #[test]
    fn an_explored_scored_action_keeps_to_its_own_region() {
        let scene = Scene::new();
        let ctx = scene.context_at(0.5, &[]);
        let space = StateSpace::new(&QdwaParams::default(), 0.0, 1.0, 1.0).unwrap();
        let table = QTable::zeros(space);
        let p = QdwaParams::default();
        // An explored action 2 takes region 2's sample (J 2), not the best
        // J of the window (sample 8, J 8).
        let e = lattice(&[]);
        assert_eq!(
            scored(&p, &table, &ctx, &e, 0, 2, true),
            (2, Some(2), false, true)
        );
        assert_eq!(
            scored(&p, &table, &ctx, &e, 0, 6, true),
            (6, Some(6), false, true)
        );
        // Its region refused: the admissible sample nearest the action's
        // target, (0.3, 0.2) for action 2 from (0.5, 0): sample 1, (0.4, 0).
        let e = lattice(&[2]);
        assert_eq!(
            scored(&p, &table, &ctx, &e, 0, 2, true),
            (1, Some(1), false, true)
        );
    }

    /// DWA's stuck rule on QDWA's commands: a robot creeping below
    /// `stuck_speed` that does not speed up (here it slows down, not to 0)
    /// counts as stopped and turns in place at the window's fastest yaw
    /// rate on the `stuck_cycles`-th cycle.
    #[test]
    fn a_creeping_robot_that_does_not_speed_up_takes_the_stuck_turn() {
        let mut scene = Scene::new();
        // 0.02 m/s a period: the window's speeds from 0.04 are [0.02, 0.06].
        scene.robot.max_accel = 0.2;
        let ctx = scene.context_at(0.04, &[]);
        let params = QdwaParams {
            coupling: Coupling::Projected,
            ..QdwaParams::default()
        };
        let space = StateSpace::new(&params, 0.0, 2.0, 1.0).unwrap();
        // Projected, frozen on a zero table: action 0, (-0.2, -0.2), whose
        // nearest sample is the slowest, hardest right turn of the window.
        let mut q = frozen_on_zeros(params, space);
        let cycles = q.dwa.params.stuck_cycles;
        for cycle in 1..=cycles {
            let command = q.control(&ctx);
            let w = q.dwa.last_evaluation().window;
            assert!((w.v_min - 0.02).abs() < 1e-12, "{w:?}");
            assert!((command.0 - w.v_min).abs() < 1e-12, "{command:?}");
            if cycle < cycles {
                assert_eq!(command.1, w.omega_min, "cycle {cycle}");
            } else {
                // The goal straight ahead: the turn's side is the default, left.
                assert_eq!(command.1, w.omega_max, "cycle {cycle}");
            }
        }
    }

    #[test]
    fn a_learning_cycle_executes_an_admissible_sample_and_updates_its_value() {
        let scene = Scene::new();
        let params = QdwaParams::default();
        let table = QdwaPlanner::initial_table(&params, &scene.robot).unwrap();
        let mut q = QdwaPlanner::new(Dwa::default(), params, table, Mode::Learning, 3).unwrap();
        assert_eq!(q.name(), "qdwa");
        let before = scene.context_at(0.5, &[]);
        let command = q.control(&before);
        let e = q.dwa.last_evaluation();
        assert!(
            e.samples
                .iter()
                .any(|s| s.admissible && (s.v, s.omega) == command),
            "{command:?}"
        );
        // Nothing sensed: epsilon decreases by its step.
        assert!((q.epsilon() - (0.1 - 0.02)).abs() < 1e-12);
        let pending = q.pending.unwrap();
        let value = q.table().get(pending.state, pending.action);
        let mut after = scene.context_at(command.0, &[]);
        after.state.x += command.0 * 0.1;
        after.state.omega = command.1;
        q.observe(&before, command, &after);
        let stats = q.stats();
        assert_eq!((stats.cycles, stats.updates), (1, 1));
        let r = q.last_reward().unwrap();
        assert_eq!(stats.total_reward, r.total());
        assert!(r.total().is_finite());
        assert_ne!(q.table().get(pending.state, pending.action), value);
        // Frozen: no exploration step, no update.
        q.set_mode(Mode::Frozen);
        q.start_episode();
        let command = q.control(&before);
        q.observe(&before, command, &after);
        assert_eq!((q.stats().cycles, q.stats().updates), (1, 0));
        assert_eq!(q.epsilon(), 0.1);
    }

    /// A cycle with no admissible sample executes DWA's braking command and
    /// counts as a fallback, every time.
    #[test]
    fn a_cycle_with_no_admissible_sample_counts_a_fallback() {
        let scene = Scene::new();
        // Overlapping the robot at (5, 10), which moves at 0.5 m/s: no
        // sample of the window can stop before it.
        let sensed = [crate::model::SensedObstacle {
            position: crate::grid::Point::new(5.5, 10.0),
            radius: 1.0,
            velocity: crate::grid::Point::new(0.0, 0.0),
        }];
        let ctx = scene.context_at(0.5, &sensed);
        let params = QdwaParams::default();
        let space = StateSpace::new(&params, 0.0, 1.0, 1.0).unwrap();
        let mut q = frozen_on_zeros(params, space);
        for cycle in 1..=3 {
            q.control(&ctx);
            assert!(q.dwa.last_evaluation().best.is_none());
            let stats = q.stats();
            assert_eq!((stats.cycles, stats.fallbacks), (cycle, cycle));
        }
    }

    /// A frozen QDWA on a table of zeros, with the default DWA.
    fn frozen_on_zeros(params: QdwaParams, space: StateSpace) -> QdwaPlanner {
        QdwaPlanner::new(
            Dwa::default(),
            params,
            QTable::zeros(space),
            Mode::Frozen,
            1,
        )
        .unwrap()
    }

    /// The heading error is the goal's bearing less the robot's heading:
    /// from (5, 10) heading north (pi/2), the goal at (15, 10) east lies
    /// at -pi/2, and (5, 12) straight ahead; heading -3 rad, the goal east
    /// lies at 3 rad.
    #[test]
    fn the_heading_error_subtracts_the_robot_heading() {
        let scene = Scene::new();
        let mut ctx = scene.context_at(0.5, &[]);
        ctx.state.theta = std::f64::consts::FRAC_PI_2;
        let east = heading_error(&ctx, Point::new(15.0, 10.0));
        assert!((east + std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{east}");
        assert!(heading_error(&ctx, Point::new(5.0, 12.0)).abs() < 1e-12);
        ctx.state.theta = -3.0;
        let east = heading_error(&ctx, Point::new(15.0, 10.0));
        assert!((east - 3.0).abs() < 1e-12, "{east}");
    }

    /// Of samples at the same scaled distance from the target, the first
    /// in the window's order is the nearest: (0.5, -1) and (0.5, 1) from
    /// (0.5, 0), either way round (both at a scaled squared distance of
    /// 1/4, exactly).
    #[test]
    fn nearest_ties_go_to_the_first_sample() {
        let pair = |a: (f64, f64), b: (f64, f64)| Evaluation {
            samples: vec![sample(a.0, a.1, 0.0, true), sample(b.0, b.1, 0.0, true)],
            ..lattice(&[])
        };
        assert_eq!(
            nearest(&pair((0.5, -1.0), (0.5, 1.0)), (0.5, 0.0), true),
            Some(0)
        );
        assert_eq!(
            nearest(&pair((0.5, 1.0), (0.5, -1.0)), (0.5, 0.0), false),
            Some(0)
        );
    }

    /// A collision ends a learning episode with the last update made
    /// terminal: the value of that state and action is the update from its
    /// value before with the same reward and no bootstrap term. Any other
    /// outcome, or a frozen planner, leaves the table as it is.
    #[test]
    fn a_collision_makes_the_last_update_terminal() {
        let scene = Scene::new();
        let params = QdwaParams::default();
        let table = QdwaPlanner::initial_table(&params, &scene.robot).unwrap();
        let learn = |outcome: Outcome, mode: Mode| {
            let mut q = QdwaPlanner::new(
                Dwa::default(),
                params.clone(),
                table.clone(),
                Mode::Learning,
                3,
            )
            .unwrap();
            let before = scene.context_at(0.5, &[]);
            let command = q.control(&before);
            let pending = q.pending.unwrap();
            let old = q.table().get(pending.state, pending.action);
            let mut after = scene.context_at(command.0, &[]);
            after.state.x += command.0 * 0.1;
            q.observe(&before, command, &after);
            let r = q.last_reward().unwrap().total();
            let updated = q.table().get(pending.state, pending.action);
            q.set_mode(mode);
            q.end_episode(outcome);
            (
                old,
                r,
                updated,
                q.table().get(pending.state, pending.action),
            )
        };
        let (old, r, updated, end) = learn(Outcome::Collision, Mode::Learning);
        let terminal = old + params.learning_rate * (r - old);
        assert_ne!(updated, terminal);
        assert_eq!(end, terminal);
        for (outcome, mode) in [
            (Outcome::Timeout, Mode::Learning),
            (Outcome::Success, Mode::Learning),
            (Outcome::Collision, Mode::Frozen),
        ] {
            let (_, _, updated, end) = learn(outcome, mode);
            assert_eq!(end, updated, "{outcome:?} {mode:?}");
        }
    }
}
