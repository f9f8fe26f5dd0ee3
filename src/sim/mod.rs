//! The simulator: robot kinematics, obstacles and their motion, sensing,
//! collision and the episode's trace. The episode loop itself (who decides the
//! command) is the navigator's ([`crate::nav`]); [`Simulator`] is the world.
//!
//! * **Kinematics** (Eq. 9-11): the unicycle, stepped with the scenario's fixed
//!   `dt`: `x += v cos(theta) dt; y += v sin(theta) dt; theta += omega dt`,
//!   where `(v, omega)` is the command executed during the step, first
//!   clamped to the dynamic window `V_s ∩ V_d` (Eq. 12-13) of the state at the
//!   start of the step (a non-finite command counts as 0).
//! * **Obstacles**: the cells of the scenario's `truth` grid (known cells and
//!   the unknown `X` cells) and the unknown circles ([`Obstacle`]), whose
//!   motion is a pure function of time.
//! * **Sensing** ([`Simulator::sense`]): exact, no noise, no delay. An unknown
//!   circle is sensed while the distance from the robot centre to its boundary,
//!   `|c_robot - c_obs| - r_obs`, is at most R_s; an unknown cell while the
//!   distance from the robot centre to its closed square is at most R_s. Known
//!   cells are on the robot's map and are never "sensed".
//! * **Collision** ([`Simulator::step`]): the robot disc overlapping a blocked
//!   closed square of the truth grid or the outside of the map (some point of
//!   the step closer than `r_robot`), or an obstacle disc (centres closer than
//!   `r_robot + r_obs`). Touching is not a collision. Against the map the test
//!   is exact on the segment the centre sweeps during the step. Against a
//!   circle, the step is split into `n` sub-steps, `n` such that the obstacle
//!   moves at most 5 mm per sub-step (at most 64), and within each the closest
//!   approach of the two linearly moving centres is exact; the only
//!   approximation is the chord of the obstacle's own path at a patrol's turn.
//! * **Time limit**: the episode runs at most `floor(time_limit / dt)` steps
//!   (to within 1e-9 of a step), the whole steps that end within the limit,
//!   and is a timeout when the last of them ends without a collision or the
//!   goal; so a success is never later than the limit.
//! * **Goal**: success when the segment swept by the centre during a step comes
//!   within `goal.tolerance` of the goal (checked after collision).
//!
//! Nothing here reads the wall clock.

pub use crate::model::collision::point_segment_distance;
pub use crate::model::{Mode, Outcome};
pub mod sensor;

pub use crate::model::{collision, obstacle};
pub use obstacle::{Motion, Obstacle};
pub use sensor::{ExactSensor, LidarSensor, Sensor, sensor_for};

use serde::{Deserialize, Serialize};

use crate::grid::{Cell, Grid, Point};
use crate::model::{DynamicWindow, RobotState, SensedObstacle};
use crate::scenario::Scenario;

/// One obstacle's positions at every trace step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleTrack {
    /// Radius, metres (0: a point obstacle).
    #[serde(default)]
    pub radius: f64,
    /// x at each step, metres.
    pub x: Vec<f64>,
    /// y at each step, metres.
    pub y: Vec<f64>,
}

/// The record of an episode, one entry per step; entry 0 is the start (t = 0).
/// Entry `k >= 1` is the state at `t = k dt`, with `v[k], omega[k]` the command
/// executed during `(t_{k-1}, t_k]` and `mode[k]` who chose it; `mode[0]` is the
/// mode of the first decision, `v[0], omega[0]` are 0.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Trace {
    /// The step, seconds.
    #[serde(default)]
    pub dt: f64,
    /// The robot's radius, metres.
    #[serde(default)]
    pub robot_radius: f64,
    /// Time, seconds.
    pub t: Vec<f64>,
    /// x, metres.
    pub x: Vec<f64>,
    /// y, metres.
    pub y: Vec<f64>,
    /// Heading, radians.
    pub theta: Vec<f64>,
    /// Linear speed, m/s.
    pub v: Vec<f64>,
    /// Yaw rate, rad/s.
    pub omega: Vec<f64>,
    /// Who chose the command: `track` (path tracker) or `avoid` (local planner).
    #[serde(default)]
    pub mode: Vec<Mode>,
    /// Every unknown circle's position at every step. Not serialised with
    /// the trace: `navigate --json` writes them beside it (docs/design.md).
    #[serde(skip)]
    pub obstacles: Vec<ObstacleTrack>,
}

impl Trace {
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Distance travelled by the robot centre, metres.
    pub fn path_length(&self) -> f64 {
        (1..self.len())
            .map(|k| (self.x[k] - self.x[k - 1]).hypot(self.y[k] - self.y[k - 1]))
            .sum::<f64>()
            + 0.0
    }
}

/// What the robot perceives now.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Perception {
    /// Unknown circles within R_s.
    pub obstacles: Vec<SensedObstacle>,
    /// Unknown cells within R_s (the lidar: cells of unexplained structure
    /// it has seen, within R_s).
    pub cells: Vec<Cell>,
    /// Cells a ray crossed entirely before its return this cycle, for a
    /// map layer to clear; empty for the exact sensor and between scans.
    pub free: Vec<Cell>,
    /// Every confirmed track with its covariance (the lidar only; empty for
    /// the exact sensor). [`Perception::obstacles`] are those within R_s.
    pub tracks: Vec<crate::perception::tracking::TrackEstimate>,
}

impl Perception {
    /// True when any unknown obstacle (circle or cell) is sensed.
    pub fn any(&self) -> bool {
        !self.obstacles.is_empty() || !self.cells.is_empty()
    }
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResult {
    /// The command executed (after clamping to the dynamic window).
    pub command: (f64, f64),
    /// The episode ended in this step, and how (`None` while it goes on).
    pub outcome: Option<Outcome>,
}

/// The world of one episode: the robot's true state, time and the obstacles.
#[derive(Debug, Clone)]
pub struct Simulator<'a> {
    scenario: &'a Scenario,
    state: RobotState,
    step: usize,
    max_steps: usize,
    trace: Trace,
    done: Option<Outcome>,
}

impl<'a> Simulator<'a> {
    /// The world at t = 0: the robot at rest at its start pose.
    pub fn new(scenario: &'a Scenario) -> Self {
        let spec = &scenario.spec;
        let state = RobotState {
            x: spec.robot.start[0],
            y: spec.robot.start[1],
            theta: spec.robot.heading,
            v: 0.0,
            omega: 0.0,
        };
        // The whole steps that end within the limit: an episode never runs
        // past `time_limit`, so a success is always within it (a limit below
        // `dt` leaves no step, and the episode is a timeout at t = 0).
        let max_steps = ((spec.sim.time_limit / spec.sim.dt) + 1e-9).floor() as usize;
        let mut sim = Simulator {
            scenario,
            state,
            step: 0,
            max_steps,
            trace: Trace {
                dt: spec.sim.dt,
                robot_radius: spec.robot.radius,
                obstacles: scenario
                    .obstacles
                    .iter()
                    .map(|o| ObstacleTrack {
                        radius: o.radius,
                        ..ObstacleTrack::default()
                    })
                    .collect(),
                ..Trace::default()
            },
            done: None,
        };
        sim.record(Mode::Track);
        let p = state.position();
        if sim.map_hit(p, p) || sim.obstacle_hit(p, p, 0.0, 0.0) {
            sim.done = Some(Outcome::Collision);
        } else if max_steps == 0 {
            sim.done = Some(Outcome::Timeout);
        }
        sim
    }

    /// The scenario it runs.
    pub fn scenario(&self) -> &'a Scenario {
        self.scenario
    }

    /// The robot's state now.
    pub fn state(&self) -> RobotState {
        self.state
    }

    /// Time now, seconds.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.scenario.spec.sim.dt
    }

    /// The step, seconds.
    pub fn dt(&self) -> f64 {
        self.scenario.spec.sim.dt
    }

    /// How the episode ended, once it has.
    pub fn outcome(&self) -> Option<Outcome> {
        self.done
    }

    /// The trace so far.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// The trace, consuming the simulator.
    pub fn into_trace(self) -> Trace {
        self.trace
    }

    /// Sets the mode of the latest trace entry (the navigator records who
    /// decides at t = 0 before the first step).
    pub fn set_last_mode(&mut self, mode: Mode) {
        if let Some(m) = self.trace.mode.last_mut() {
            *m = mode;
        }
    }

    /// The unknown obstacles the robot senses now (see the module docs for the rule).
    pub fn sense(&self) -> Perception {
        let range = self.scenario.spec.sensing.range;
        let t = self.time();
        let p = self.state.position();
        let obstacles = self
            .scenario
            .obstacles
            .iter()
            .filter_map(|o| {
                let c = o.position_at(t);
                (c.distance(p) - o.radius <= range).then(|| SensedObstacle {
                    position: c,
                    radius: o.radius,
                    velocity: o.velocity_at(t),
                })
            })
            .collect();
        let truth = &self.scenario.truth;
        let cells = cells_within(&self.scenario.unknown_cells, truth, p, range);
        Perception {
            obstacles,
            cells,
            ..Perception::default()
        }
    }

    /// Executes `command` for one step (clamped to the dynamic window) and
    /// records it with `mode`. After the episode has ended it does nothing.
    pub fn step(&mut self, command: (f64, f64), mode: Mode) -> StepResult {
        if let Some(o) = self.done {
            return StepResult {
                command: (0.0, 0.0),
                outcome: Some(o),
            };
        }
        let spec = &self.scenario.spec;
        let dt = spec.sim.dt;
        let window = DynamicWindow::of(&spec.robot, self.state.v, self.state.omega, dt);
        let (v, omega) = window.clamp(command.0, command.1);
        let s = self.state;
        let t0 = self.time();
        let next = RobotState {
            x: s.x + v * s.theta.cos() * dt,
            y: s.y + v * s.theta.sin() * dt,
            theta: s.theta + omega * dt,
            v,
            omega,
        };
        let (a, b) = (s.position(), next.position());
        self.state = next;
        self.step += 1;
        self.record(mode);
        let outcome = if self.map_hit(a, b) || self.obstacle_hit(a, b, t0, dt) {
            Some(Outcome::Collision)
        } else if point_segment_distance(self.scenario.goal(), a, b) <= spec.goal.tolerance {
            Some(Outcome::Success)
        } else if self.step >= self.max_steps {
            Some(Outcome::Timeout)
        } else {
            None
        };
        self.done = outcome;
        StepResult {
            command: (v, omega),
            outcome,
        }
    }

    fn record(&mut self, mode: Mode) {
        let t = self.time();
        let s = self.state;
        let tr = &mut self.trace;
        tr.t.push(t);
        tr.x.push(s.x);
        tr.y.push(s.y);
        tr.theta.push(s.theta);
        tr.v.push(s.v);
        tr.omega.push(s.omega);
        tr.mode.push(mode);
        for (track, o) in tr.obstacles.iter_mut().zip(&self.scenario.obstacles) {
            let c = o.position_at(t);
            track.x.push(c.x);
            track.y.push(c.y);
        }
    }

    fn map_hit(&self, a: Point, b: Point) -> bool {
        collision::disc_sweep_hits_map(&self.scenario.truth, a, b, self.scenario.spec.robot.radius)
    }

    /// Does the robot, moving linearly from `a` (at `t0`) to `b` (at `t0 + dt`), meet a circle?
    fn obstacle_hit(&self, a: Point, b: Point, t0: f64, dt: f64) -> bool {
        let r = self.scenario.spec.robot.radius;
        self.scenario
            .obstacles
            .iter()
            .any(|o| collision::disc_sweep_hits_obstacle(a, b, t0, dt, r, o))
    }
}

/// The cells of `cells` whose closed square on `grid` comes within `range`
/// metres of the world point `p`, in order.
pub fn cells_within(cells: &[Cell], grid: &Grid, p: Point, range: f64) -> Vec<Cell> {
    let (gx, gy) = grid.world_to_grid(p);
    let range_g = range / grid.resolution();
    cells
        .iter()
        .copied()
        .filter(|c| {
            let dx = (f64::from(c.x) - gx).max(gx - f64::from(c.x + 1)).max(0.0);
            let dy = (f64::from(c.y) - gy).max(gy - f64::from(c.y + 1)).max(0.0);
            dx.hypot(dy) <= range_g
        })
        .collect()
}
