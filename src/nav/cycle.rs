//! Algorithm 1 as an explicit cycle. Every control period the navigator
//! runs these stages, each a short method of the private `Cycle`:
//!
//! 1. **sense** ([`Sensor::sense`], the exact sensor by default);
//! 2. **update the robot's map** with newly sensed unknown cells
//!    (`update_map`);
//! 3. **replan if needed** (`replan_if_needed`, under [`Replan::Blocked`]
//!    with a replanner);
//! 4. **choose the mode**: `avoid` when an unknown obstacle is perceived,
//!    else `track` ([`choose_mode`]);
//! 5. **advance the local goal** along the route (`advance_goal`);
//! 6. **command**: the tracker, the yielding rule or the local planner
//!    (`command`);
//! 7. **step the world and record** (`step`): the simulator steps, the
//!    local planner observes its step, the trace records the mode.
//!
//! The stages keep the order of every floating-point operation of the
//! single loop they replace, so every episode is bit-identical to it
//! (`tests/digests.rs`).

use std::time::Instant;

use super::{
    AvoidPolicy, Episode, EpisodeMetrics, Navigator, PlannedRoute, Replan, Replanned, Replanner,
    ahead_target, route_blocked,
};
use crate::global::Plan;
use crate::grid::distance::DistanceField;
use crate::grid::{Cell, Grid, Point};
use crate::local::progress::{advance_on_reference, advance_target};
use crate::local::tracker::TrackerWorld;
use crate::local::{LocalContext, LocalPlanner, Reference, Tracker};
use crate::model::{Mode, Outcome, RobotSpec, RobotState, SensedObstacle};
use crate::rng::REPLAN_STREAM;
use crate::scenario::Scenario;
use crate::sim::{Perception, Sensor, Simulator};

use super::map::StaticLayer;
use super::passage::{Passages, View};
use super::recovery::{Recovery, RecoveryStep};

/// Runs one episode of `nav` on `route` (see [`Navigator::run_planned_with`]).
pub(super) fn run_episode(
    nav: &Navigator,
    scenario: &Scenario,
    route: PlannedRoute,
    local: &mut dyn LocalPlanner,
    seed: u64,
    replanner: Option<&Replanner>,
) -> Episode {
    let replanner = replanner.filter(|_| nav.params.replan == Replan::Blocked);
    let sim = Simulator::new(scenario);
    let metrics = EpisodeMetrics {
        global_ms: route.global_ms,
        global_path_length_m: crate::grid::polyline_length(&route.path),
        ..EpisodeMetrics::default()
    };
    let ends = Ends {
        global: route.global,
        local: local.name(),
        plan: route.plan,
        first_path: route.path.clone(),
    };
    if route.path.len() < 2 {
        let record = Record {
            metrics,
            ..Record::default()
        };
        return finish(nav, scenario, seed, sim, Outcome::NoPath, record, ends);
    }
    let mut cycle = Cycle::new(nav, scenario, route.path, local, seed, replanner);
    cycle.record.metrics = metrics;
    let mut sim = sim;
    let outcome = loop {
        if let Some(o) = cycle.cycle(&mut sim, local) {
            break o;
        }
    };
    if let Some(r) = cycle.recovery.take() {
        cycle.record.recoveries = r.close(sim.time());
    }
    if let Some(p) = cycle.passages.take() {
        cycle.record.passage_waits = p.close(&cycle.reference, sim.time());
    }
    local.end_episode(outcome);
    cycle.record.perception = cycle.sensor.take_record();
    finish(nav, scenario, seed, sim, outcome, cycle.record, ends)
}

/// What the episode record takes from the route it started with.
struct Ends<'a> {
    global: &'a str,
    local: &'static str,
    plan: Plan,
    first_path: Vec<Point>,
}

/// What the cycle records as it goes.
#[derive(Default)]
struct Record {
    metrics: EpisodeMetrics,
    last_mode: Option<Mode>,
    local_goals: Vec<usize>,
    replans: Vec<Replanned>,
    /// The recovery steps run.
    recoveries: Vec<super::recovery::RecoveryEvent>,
    /// The holds before occupied passages.
    passage_waits: Vec<super::passage::PassageWait>,
    /// Replans planned but not taken (a new route not short enough), so
    /// every plan gets its own seed.
    replan_attempts: u64,
    /// The last avoid step, for `observe`.
    pending: Option<Pending>,
    /// The sensor's record (the lidar's tracks and scans).
    perception: Vec<crate::perception::metrics::PerceptionStep>,
}

/// The episode from its end state.
fn finish(
    nav: &Navigator,
    scenario: &Scenario,
    seed: u64,
    sim: Simulator,
    outcome: Outcome,
    record: Record,
    ends: Ends,
) -> Episode {
    let trace = sim.into_trace();
    let mut metrics = record.metrics;
    metrics.steps = trace.len().saturating_sub(1);
    metrics.path_length_m = trace.path_length();
    metrics.avoid_steps = trace
        .mode
        .iter()
        .skip(1)
        .filter(|m| **m == Mode::Avoid)
        .count();
    metrics.compute_ms = metrics.global_ms + metrics.local_ms + metrics.tracker_ms;
    metrics.replans = record.replans.len();
    if outcome == Outcome::Success {
        metrics.time_to_goal_s = trace.t.last().copied();
    }
    Episode {
        scenario: scenario.name.clone(),
        global: ends.global.to_string(),
        local: ends.local.to_string(),
        avoid: nav.params.avoid,
        seed,
        outcome,
        trace,
        global_path: ends.first_path,
        plan: ends.plan,
        metrics,
        local_goals: record.local_goals,
        replans: record.replans,
        recoveries: record.recoveries,
        passage_waits: record.passage_waits,
        perception: record.perception,
    }
}

/// The mode of a cycle (Algorithm 1): the local planner's when any unknown
/// obstacle is perceived, else the tracker's.
pub fn choose_mode(perception: &Perception) -> Mode {
    if perception.any() {
        Mode::Avoid
    } else {
        Mode::Track
    }
}

/// What a cycle decided before it commands: the state it saw, its mode and
/// local goal, and the progress sample on the reference.
struct Decision {
    state: RobotState,
    mode: Mode,
    local_goal: Point,
    progress: usize,
}

/// The state of the navigator between cycles: the robot's map, the route in
/// force and the record.
struct Cycle<'a> {
    nav: &'a Navigator,
    scenario: &'a Scenario,
    replanner: Option<&'a Replanner<'a>>,
    sensor: Box<dyn Sensor>,
    tracker: Tracker,
    /// The robot the local planner sees (its top speed capped under
    /// `sensing_speed_limit`).
    local_robot: RobotSpec,
    seed: u64,
    /// The robot's map: the known cells plus the sensed unknown ones.
    grid: Grid,
    field: DistanceField,
    /// The sensed unknown cells put on the robot's map so far.
    mapped: Vec<Cell>,
    /// The beliefs of the static layer taken out of this cycle's
    /// perception (the route is clear of them): the local planner still
    /// sees them.
    held: Vec<SensedObstacle>,
    /// With the static layer: the layer, the known map with the sensed
    /// unknown cells, and those cells. The robot's map (`grid`) is then the
    /// base and its distance field has the beliefs' discs laid over it
    /// exactly; the planner plans on the base with the beliefs' cells.
    statics: Option<Statics>,
    /// The route in force and its smooth reference.
    path: Vec<Point>,
    reference: Reference,
    /// Whether the route in force is known to be clear of the mapped
    /// cells: false until a cell is sensed, and always without a
    /// replanner (the cells then count as in Algorithm 1).
    route_clear: bool,
    /// The local goal's index into `path`.
    target: usize,
    /// The last map update cleared a belief.
    cleared: bool,
    /// The recovery layer, when enabled.
    recovery: Option<Recovery>,
    /// The passage layer, when enabled (with the smooth tracker).
    passages: Option<Passages>,
    record: Record,
}

/// The static layer of the robot's map and what it is laid over.
struct Statics {
    layer: StaticLayer,
    /// The known map with the sensed unknown cells.
    base: Grid,
    /// The sensed unknown cells.
    sensed: Vec<Cell>,
}

impl<'a> Cycle<'a> {
    fn new(
        nav: &'a Navigator,
        scenario: &'a Scenario,
        path: Vec<Point>,
        local: &mut dyn LocalPlanner,
        seed: u64,
        replanner: Option<&'a Replanner<'a>>,
    ) -> Self {
        let robot = &scenario.spec.robot;
        let tracker = Tracker::new(nav.params.tracker.clone());
        // Under `sensing_speed_limit` the local planner sees the robot with its
        // top speed capped at the sensing-safe speed (the tracker's cap, less
        // its `speed_fraction`), so neither outruns its sensing.
        let mut local_robot = robot.clone();
        if nav.params.tracker.sensing_speed_limit {
            local_robot.max_speed =
                crate::local::tracker::sensing_safe_speed(robot, scenario.spec.sensing.range)
                    .max(robot.min_speed);
        }
        local.begin_episode(seed);
        let grid = scenario.known.clone();
        let field = DistanceField::new(&grid);
        let mut cycle = Cycle {
            nav,
            scenario,
            replanner,
            sensor: crate::sim::sensor_for(scenario, seed),
            tracker,
            local_robot,
            seed,
            grid,
            field,
            mapped: Vec::new(),
            held: Vec::new(),
            statics: (nav.params.map.static_discs && replanner.is_some()).then(|| Statics {
                layer: StaticLayer::new(nav.params.map.clone()),
                base: scenario.known.clone(),
                sensed: Vec::new(),
            }),
            path,
            reference: Reference::default(),
            route_clear: false,
            target: 1,
            cleared: false,
            recovery: nav
                .params
                .recovery
                .enabled
                .then(|| Recovery::new(nav.params.recovery.clone())),
            passages: (nav.params.passage.enabled && nav.params.tracker.smooth)
                .then(|| Passages::new(nav.params.passage.clone())),
            record: Record::default(),
        };
        cycle.reference = cycle.reference_of();
        cycle.route_passages(0.0, false);
        cycle
    }

    /// The smooth reference along the route in force (empty with the
    /// polyline tracker).
    fn reference_of(&self) -> Reference {
        if self.nav.params.tracker.smooth {
            self.tracker.reference(
                &self.path,
                &self.field,
                &self.scenario.spec.robot,
                self.scenario.spec.sensing.range,
            )
        } else {
            Reference::default()
        }
    }

    /// One control cycle; the outcome when the episode has ended.
    fn cycle(&mut self, sim: &mut Simulator, local: &mut dyn LocalPlanner) -> Option<Outcome> {
        if let Some(o) = sim.outcome() {
            return Some(o);
        }
        let mut perception = self.sensor.sense(sim);
        let state = sim.state();
        let changed = match self.statics.is_some() {
            false => self.update_map(&perception),
            true => self.update_layers(&perception, state.position(), sim.time()),
        };
        self.replan_if_needed(sim, &mut perception, changed, &state);
        let mode = choose_mode(&perception);
        let (mut local_goal, mut progress) = self.advance_goal(mode, state.position());
        let routes = self.record.replans.len();
        let mut act = self.passage_act(sim, &perception, &state, progress);
        if self.record.replans.len() != routes {
            // The passage layer took a route round a held passage.
            self.record.local_goals.pop();
            (local_goal, progress) = self.advance_goal(mode, state.position());
            act = self.passage_act(sim, &perception, &state, progress);
        }
        let routes = self.record.replans.len();
        let recovery = self.recover(sim, &state, local_goal, &perception);
        if self.record.replans.len() != routes {
            // The recovery planned a new route: the goal on it.
            self.record.local_goals.pop();
            (local_goal, progress) = self.advance_goal(mode, state.position());
            act = None;
        }
        let decision = Decision {
            state,
            mode: if recovery.is_some() {
                Mode::Recover
            } else {
                mode
            },
            local_goal,
            progress,
        };
        let (mut command, local_step) = match (recovery, act) {
            (Some(c), _) => (c, false),
            (None, Some(PassageAct::BackOut)) => {
                (self.back_out_command(&decision.state, progress), false)
            }
            (None, _) => self.command(sim, local, &perception, &decision),
        };
        if let (Some(PassageAct::Cap(cap)), None) = (act, recovery) {
            // The local planner's command too, unless the robot faces away
            // from the route (driving on takes it away from the passage).
            let along = crate::local::wrap_angle(
                self.reference.direction_at(progress) - decision.state.theta,
            );
            if !local_step || along.abs() < std::f64::consts::FRAC_PI_2 {
                command = capped(command, cap);
            }
        }
        self.step(sim, local, command, local_step, perception, &decision)
    }

    /// Puts the newly sensed unknown cells on the robot's map (and rebuilds
    /// its distance field); true when the map changed.
    fn update_map(&mut self, perception: &Perception) -> bool {
        let mut changed = false;
        for &c in &perception.cells {
            if self.grid.is_free(c) {
                self.grid.set_blocked(c, true);
                self.mapped.push(c);
                changed = true;
            }
        }
        if changed {
            self.field = DistanceField::new(&self.grid);
        }
        changed
    }

    /// With the static layer: puts the newly sensed unknown cells on the
    /// base map and updates the layer's beliefs; when either changed, the
    /// robot's map is the base with the beliefs' cells. True when the map
    /// changed. A belief cleared with the route clear tries a shorter route
    /// (`replan_if_shorter`).
    fn update_layers(&mut self, perception: &Perception, pos: Point, t: f64) -> bool {
        let range = self.scenario.spec.sensing.range;
        let Some(st) = self.statics.as_mut() else {
            return false;
        };
        let mut cells_changed = false;
        for &c in &perception.cells {
            if st.base.is_free(c) {
                st.base.set_blocked(c, true);
                st.sensed.push(c);
                cells_changed = true;
            }
        }
        let change = st.layer.update(&perception.obstacles, pos, range, t);
        if !(cells_changed || change.any()) {
            return false;
        }
        if cells_changed {
            self.grid = st.base.clone();
            self.mapped = st.sensed.clone();
        }
        self.field = DistanceField::new(&self.grid).with_discs(&st.layer.discs());
        self.cleared = change.cleared;
        true
    }

    /// Under a replanner: when the map changed, whether the route is still
    /// clear of the mapped cells, else a new route from the robot's
    /// position; with a clear route the mapped cells are obstacles of the
    /// known map and leave the perception.
    fn replan_if_needed(
        &mut self,
        sim: &Simulator,
        perception: &mut Perception,
        changed: bool,
        state: &RobotState,
    ) {
        let Some(replanner) = self.replanner else {
            return;
        };
        let pos = state.position();
        if changed {
            let mut progress = 0;
            if self.nav.params.tracker.smooth {
                (_, progress) =
                    advance_on_reference(&self.reference, self.path.len(), self.target, pos);
            }
            self.route_clear = !route_blocked(
                &self.grid,
                &self.mapped,
                (&self.path, self.target),
                (&self.reference, progress),
                pos,
                self.scenario.spec.robot.radius,
            );
            if let Some(st) = &self.statics {
                self.route_clear &= !super::map::route_meets(
                    st.layer.beliefs(),
                    (&self.path, self.target),
                    (&self.reference, progress),
                    pos,
                    self.scenario.spec.robot.radius,
                );
            }
        }
        if changed && !self.route_clear {
            self.replan(sim, state, replanner);
        } else if changed && std::mem::take(&mut self.cleared) {
            self.replan_if_shorter(sim, state, replanner);
        }
        if self.route_clear {
            // Cells on the robot's map, with a route clear of them:
            // obstacles of the known map, for the tracker.
            perception.cells.clear();
            if let Some(st) = &self.statics {
                let (held, rest) = std::mem::take(&mut perception.obstacles)
                    .into_iter()
                    .partition(|o| st.layer.holds(o));
                self.held = held;
                perception.obstacles = rest;
            }
        } else {
            self.held.clear();
        }
    }

    /// Plans again from the robot's state on its present map; a planner
    /// error or no path leaves the old route.
    fn replan(&mut self, sim: &Simulator, state: &RobotState, replanner: &Replanner) {
        if let Some(pts) = self.plan_now(state, replanner) {
            self.adopt(sim, pts);
        }
    }

    /// Plans from the robot's state on its present map: the new route (two
    /// points or more), or `None` on a planner error or no path. With the
    /// static layer, the robot's and the goal's cells are open when only a
    /// belief blocks them (a coarse cell may touch a disc the robot is
    /// beside).
    fn plan_now(&mut self, state: &RobotState, replanner: &Replanner) -> Option<Vec<Point>> {
        self.plan_on(self.grid.clone(), state, replanner)
    }

    /// [`Cycle::plan_now`] on the map `grid`.
    fn plan_on(
        &mut self,
        grid: Grid,
        state: &RobotState,
        replanner: &Replanner,
    ) -> Option<Vec<Point>> {
        let pos = state.position();
        let mut now = self.scenario.clone();
        now.known = grid;
        if let Some(st) = &self.statics {
            now.map_discs = st.layer.discs();
        }
        now.spec.robot.start = [pos.x, pos.y];
        now.spec.robot.heading = state.theta;
        let k = self.record.replans.len() as u64 + self.record.replan_attempts;
        let seed_k = crate::rng::derive_seed(self.seed, REPLAN_STREAM.wrapping_add(k));
        // A planner error leaves the old route, as no path does.
        let (pts, ms) = replanner(&now, seed_k).ok()?;
        self.record.metrics.global_ms += ms;
        (pts.len() >= 2).then_some(pts)
    }

    /// A belief was cleared: plans again and takes the new route when it is
    /// shorter than `shorter_fraction` of what is left of the route in force.
    fn replan_if_shorter(&mut self, sim: &Simulator, state: &RobotState, replanner: &Replanner) {
        let pos = state.position();
        let now = route_left(pos, &self.path, self.target);
        if let Some(pts) = self.plan_now(state, replanner) {
            if route_left(pos, &pts, 1) < self.nav.params.map.shorter_fraction * now {
                self.adopt(sim, pts);
                return;
            }
            self.record.replan_attempts += 1;
        }
    }

    /// Takes `pts` as the route in force and records the replan.
    fn adopt(&mut self, sim: &Simulator, pts: Vec<Point>) {
        self.adopt_as(sim, pts, false);
    }

    /// [`Cycle::adopt`], `detour` saying whether the route goes round a
    /// held passage.
    fn adopt_as(&mut self, sim: &Simulator, pts: Vec<Point>, detour: bool) {
        self.path = pts;
        self.reference = self.reference_of();
        self.route_passages(sim.time(), detour);
        self.target = 1;
        self.route_clear = true;
        let dt = self.scenario.spec.sim.dt;
        self.record.replans.push(Replanned {
            t: sim.time(),
            step: (sim.time() / dt).round() as usize,
            path: self.path.iter().map(|p| [p.x, p.y]).collect(),
        });
    }

    /// The passages of the route in force (with the passage layer).
    fn route_passages(&mut self, t: f64, detour: bool) {
        if let Some(p) = self.passages.as_mut() {
            let radius = self.scenario.spec.robot.radius;
            p.set_route(&self.reference, &self.field, radius, t, detour);
        }
    }

    /// The passage layer's part in this cycle: backing out of a passage a
    /// mover comes toward inside, or a speed cap while the robot holds
    /// before an occupied one. A hold of `max_wait` seeks a route round
    /// the passage and takes it when it is short enough; while the robot
    /// holds or backs out, the recovery layer sees no lack of progress.
    fn passage_act(
        &mut self,
        sim: &Simulator,
        perception: &Perception,
        state: &RobotState,
        progress: usize,
    ) -> Option<PassageAct> {
        let mut layer = self.passages.take()?;
        let robot = &self.scenario.spec.robot;
        let t = sim.time();
        let view = View {
            reference: &self.reference,
            s: self.reference.s_at(progress),
            radius: robot.radius,
            max_speed: robot.max_speed,
            brake: 0.5 * robot.max_accel,
            range: self.scenario.spec.sensing.range,
            t,
        };
        let act = if layer.back_out(view, &perception.obstacles, robot.min_speed < 0.0) {
            Some(PassageAct::BackOut)
        } else {
            layer.cap(view, &perception.obstacles).map(PassageAct::Cap)
        };
        let Some(act) = act else {
            self.passages = Some(layer);
            return None;
        };
        let left = route_left(state.position(), &self.path, self.target);
        let closed = layer.closed_map(&self.grid, &self.reference, t);
        let limit = layer.detour_limit(left);
        if let (Some(replanner), Some(closed)) = (self.replanner, closed) {
            layer.sought(t);
            self.passages = Some(layer);
            if let Some(pts) = self.plan_on(closed, state, replanner) {
                if route_left(state.position(), &pts, 1) <= limit {
                    self.adopt_as(sim, pts, true);
                    return None;
                }
                self.record.replan_attempts += 1;
            }
        } else {
            self.passages = Some(layer);
        }
        if let Some(r) = self.recovery.as_mut() {
            r.rest(t, left);
        }
        Some(act)
    }

    /// The command that backs the robot out of a passage along its
    /// reference (straight back at the recovery's backing speed, at most
    /// the robot's reverse speed, turning to the route's direction), or a
    /// stop when the robot cannot reverse.
    fn back_out_command(&self, state: &RobotState, progress: usize) -> (f64, f64) {
        let robot = &self.scenario.spec.robot;
        let speed = self.nav.params.recovery.backup_speed.min(-robot.min_speed);
        if speed <= 0.0 {
            return (0.0, 0.0);
        }
        let err = crate::local::wrap_angle(self.reference.direction_at(progress) - state.theta);
        (
            -speed,
            (1.5 * err).clamp(-robot.max_yaw_rate, robot.max_yaw_rate),
        )
    }

    /// The recovery layer's command this cycle, if a recovery step runs
    /// (a replan step plans again and lets the cycle command as usual).
    fn recover(
        &mut self,
        sim: &Simulator,
        state: &RobotState,
        local_goal: Point,
        perception: &Perception,
    ) -> Option<(f64, f64)> {
        let mut r = self.recovery.take()?;
        let pos = state.position();
        let left = route_left(pos, &self.path, self.target);
        let t = sim.time();
        let k = (t / self.scenario.spec.sim.dt).round() as usize;
        let robot = &self.scenario.spec.robot;
        let params = &self.nav.params.recovery;
        let command = match r.step(t, k, left) {
            None => None,
            Some(RecoveryStep::Replan) => {
                if let Some(replanner) = self.replanner {
                    self.replan(sim, state, replanner);
                }
                None
            }
            Some(RecoveryStep::BackUp) => {
                let speed = params.backup_speed.min(-robot.min_speed);
                let room = speed * (params.backup_time + 0.5);
                if speed > 0.0 && self.clear_behind(state, room, perception) {
                    Some((-speed, 0.0))
                } else {
                    r.cut(t);
                    Some((0.0, 0.0))
                }
            }
            Some(RecoveryStep::Rotate) => {
                let bearing = (local_goal.y - state.y).atan2(local_goal.x - state.x);
                let err = crate::local::wrap_angle(bearing - state.theta);
                if err.abs() < 0.1 {
                    r.cut(t);
                }
                Some((0.0, err.signum() * robot.max_yaw_rate))
            }
            Some(RecoveryStep::Wait) => Some((0.0, 0.0)),
        };
        self.recovery = Some(r);
        command
    }

    /// Whether the robot disc can drive `room` metres straight back clear
    /// of its map and of every sensed obstacle where it is now.
    fn clear_behind(&self, state: &RobotState, room: f64, perception: &Perception) -> bool {
        let radius = self.scenario.spec.robot.radius;
        let steps = (room / 0.05).ceil().max(1.0) as usize;
        (1..=steps).all(|i| {
            let d = room * i as f64 / steps as f64;
            let p = Point::new(
                state.x - d * state.theta.cos(),
                state.y - d * state.theta.sin(),
            );
            self.field.clearance_exact(p) > radius + 0.05
                && perception
                    .obstacles
                    .iter()
                    .chain(&self.held)
                    .all(|o| o.position.distance(p) > o.radius + radius + 0.05)
        })
    }

    /// Advances the local goal (never backwards; after an avoid stretch to
    /// the segment ahead the robot can reach) and records it; the goal and
    /// the progress sample on the reference.
    fn advance_goal(&mut self, mode: Mode, pos: Point) -> (Point, usize) {
        let radius = self.scenario.spec.robot.radius;
        if mode == Mode::Track && matches!(self.record.last_mode, Some(Mode::Avoid | Mode::Recover))
        {
            self.target = ahead_target(&self.grid, &self.path, self.target, pos, radius);
        }
        let params = &self.nav.params.tracker;
        self.target = advance_target(&self.path, self.target, pos, params.waypoint_radius);
        let mut progress = 0;
        if params.smooth {
            (self.target, progress) =
                advance_on_reference(&self.reference, self.path.len(), self.target, pos);
        }
        self.record.local_goals.push(self.target);
        (self.path[self.target], progress)
    }

    /// The tracker's view of the robot's world.
    fn tracker_world(&self) -> TrackerWorld<'_> {
        TrackerWorld {
            robot: &self.scenario.spec.robot,
            grid: &self.grid,
            field: &self.field,
            dt: self.scenario.spec.sim.dt,
        }
    }

    /// The local planner's context of this cycle on the robot's map.
    fn context<'c>(
        &'c self,
        state: RobotState,
        local_goal: Point,
        sensed: &'c [SensedObstacle],
        t: f64,
    ) -> LocalContext<'c> {
        LocalContext {
            state,
            local_goal,
            final_goal: self.scenario.goal(),
            grid: &self.grid,
            field: &self.field,
            sensed,
            robot: &self.local_robot,
            dt: self.scenario.spec.sim.dt,
            t,
        }
    }

    /// This cycle's command and whether the local planner chose it. The
    /// pending avoid step is observed first, with this cycle's context.
    fn command(
        &mut self,
        sim: &Simulator,
        local: &mut dyn LocalPlanner,
        perception: &Perception,
        d: &Decision,
    ) -> ((f64, f64), bool) {
        let pending = self.record.pending.take();
        let with_held: Vec<SensedObstacle>;
        let sensed = if self.held.is_empty() {
            &perception.obstacles[..]
        } else {
            with_held = perception
                .obstacles
                .iter()
                .chain(&self.held)
                .copied()
                .collect();
            &with_held[..]
        };
        let ctx = self.context(d.state, d.local_goal, sensed, sim.time());
        if let Some(p) = pending {
            p.observe(local, &ctx);
        }
        let robot = &self.scenario.spec.robot;
        let dt = self.scenario.spec.sim.dt;
        let clock = Instant::now();
        let (command, local_step, tracker_time) = match d.mode {
            Mode::Track => {
                let c = if self.nav.params.tracker.smooth {
                    let world = self.tracker_world();
                    self.tracker
                        .follow(&d.state, &self.reference, d.progress, &world)
                } else {
                    self.tracker.command(
                        &d.state,
                        &self.path,
                        self.target,
                        robot,
                        self.scenario.spec.sensing.range,
                        dt,
                    )
                };
                (c, false, true)
            }
            Mode::Avoid | Mode::Recover => {
                match self.yield_command(perception, &d.state, d.progress) {
                    // Not the local planner's step: nothing for it to
                    // observe, and the tracker's time.
                    Some(c) => (c, false, true),
                    None => (local.control(&ctx), true, false),
                }
            }
        };
        let ms = clock.elapsed().as_secs_f64() * 1e3;
        if tracker_time {
            self.record.metrics.tracker_ms += ms;
        } else {
            self.record.metrics.local_ms += ms;
        }
        (command, local_step)
    }

    /// Under [`AvoidPolicy::Yield`], the yielding command of this cycle, or
    /// `None` when the local planner decides.
    fn yield_command(
        &self,
        perception: &Perception,
        state: &RobotState,
        progress: usize,
    ) -> Option<(f64, f64)> {
        use crate::local::yielding::{MAX_OFFSET, may_yield};
        let params = &self.nav.params;
        if params.avoid != AvoidPolicy::Yield
            || !params.tracker.smooth
            || !perception.cells.is_empty()
            || self.reference.is_empty()
            || !may_yield(&params.yielding, &perception.obstacles)
        {
            return None;
        }
        let offset = self.reference.points()[progress].distance(state.position());
        if offset > MAX_OFFSET {
            return None;
        }
        let robot = &self.scenario.spec.robot;
        let dt = self.scenario.spec.sim.dt;
        let command = self.tracker.pursue(
            state,
            &self.reference,
            progress,
            &self.tracker_world(),
            crate::local::tracker::Rejoin::Position,
        );
        crate::local::yielding::yield_in(
            &params.yielding,
            command,
            state,
            crate::local::yielding::OnReference {
                reference: &self.reference,
                k: progress,
                offset,
            },
            &crate::local::yielding::Scene {
                sensed: &perception.obstacles,
                robot,
                dt,
                field: Some(&self.field),
            },
        )
    }

    /// Steps the world with `command` and records it: the trace's mode, the
    /// avoid step the local planner observes next cycle (or now, when the
    /// episode ended); the outcome when it ended.
    fn step(
        &mut self,
        sim: &mut Simulator,
        local: &mut dyn LocalPlanner,
        command: (f64, f64),
        local_step: bool,
        perception: Perception,
        d: &Decision,
    ) -> Option<Outcome> {
        if self.record.last_mode.is_none() {
            sim.set_last_mode(d.mode);
        }
        let t_before = sim.time();
        let result = sim.step(command, d.mode);
        if d.mode == Mode::Avoid && local_step {
            self.record.pending = Some(Pending {
                state: d.state,
                goal: d.local_goal,
                t: t_before,
                sensed: perception.obstacles,
                command: result.command,
            });
        }
        self.record.last_mode = Some(d.mode);
        let outcome = result.outcome?;
        if let Some(p) = self.record.pending.take() {
            let sensed = self.sensor.sense(sim).obstacles;
            let after = self.context(sim.state(), d.local_goal, &sensed, sim.time());
            p.observe(local, &after);
        }
        Some(outcome)
    }
}

/// An avoid step waiting for its `observe` call.
struct Pending {
    state: RobotState,
    goal: Point,
    t: f64,
    sensed: Vec<SensedObstacle>,
    command: (f64, f64),
}

impl Pending {
    /// Hands this step to `local.observe` with `after`, the context that
    /// followed it; the step's own context is rebuilt on `after`'s map.
    fn observe(self, local: &mut dyn LocalPlanner, after: &LocalContext) {
        let before = LocalContext {
            state: self.state,
            local_goal: self.goal,
            sensed: &self.sensed,
            t: self.t,
            ..*after
        };
        local.observe(&before, self.command, after);
    }
}

/// What is left of `path` from `pos` with local goal `path[from]` (clamped
/// to the last point): to the local goal, then along the path.
fn route_left(pos: Point, path: &[Point], from: usize) -> f64 {
    let from = from.min(path.len() - 1);
    pos.distance(path[from]) + crate::grid::polyline_length(&path[from..])
}

/// What the passage layer does in a cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
enum PassageAct {
    /// Back out of the passage the robot is in.
    BackOut,
    /// Hold before a passage: the speed at most this, m/s.
    Cap(f64),
}

/// `command` with its speed at most `cap`, its turn scaled with it (the
/// curvature kept); a turn in place is kept.
fn capped(command: (f64, f64), cap: f64) -> (f64, f64) {
    let (v, omega) = command;
    if v <= cap {
        return command;
    }
    let scale = if v > 1e-9 { cap / v } else { 1.0 };
    (cap, omega * scale)
}
