//! The navigator's planner combinations: a global planner and a local
//! planner, both configured from the scenario, run through Algorithm 1
//! ([`crate::nav`]).
//!
//! The paper's combinations are `aco-dwa`, `iaco-dwa`, `aco-qdwa`,
//! `iaco-qdwa` and `pso-dwa` ([`COMBOS`]); any global planner of
//! [`PlannerKind`] pairs with either local planner (`astar-qdwa`, ...).
//!
//! Parameters are shared: every combination reads the scenario's `[aco]`
//! (ACO, IACO and the elitist ACO), `[pso]`, `[dwa]` and `[qdwa]` sections,
//! so `aco-dwa` and `aco-qdwa` use the same colony and `aco-qdwa` and
//! `iaco-qdwa` the same learner.
//!
//! # One seeded run ([`run_combo`])
//!
//! With run seed `s`:
//!
//! 1. The global planner plans once on the known map with seed `s`
//!    ([`Navigator::plan`]).
//! 2. For QDWA, the Q-table is learned **inside the run**
//!    ([`QdwaSetup::Train`]): episodic training (Section 3.2.5,
//!    [`crate::experiment::training::train`]) on this run's global path,
//!    from the biased initial table, with seed
//!    `derive_seed(s, TRAIN_STREAM)`, at most `episodes` episodes (stopping
//!    early when the moving-average reward settles). A saved table can be
//!    given instead ([`QdwaSetup::Table`]).
//! 3. The measured episode runs with seed `derive_seed(s, MEASURED_STREAM)`;
//!    QDWA goes on learning online in it (epsilon-greedy, Eq. 23), as the
//!    paper's QDWA is "trained online during navigation".
//!
//! The run's `compute_ms` is the planners' wall-clock time in the measured
//! episode (global planning + every control cycle); the training's wall-clock
//! time is reported apart ([`ComboRun::train_ms`]).

use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use crate::error::{Error, Result};
use crate::experiment::training::{Training, train_on_path};
use crate::global::registry::{PlannerParams, planner};
use crate::global::{GlobalPlanner, Plan, PlannerKind};
use crate::grid::distance::DistanceField;
use crate::grid::{Grid, Point};
use crate::local::qdwa::{Mode as QdwaMode, QdwaPlanner};
use crate::local::qtable::QTable;
use crate::local::{Dwa, LocalPlanner};
use crate::model::collision::{disc_sweep_hits_map, disc_sweep_hits_obstacle, segment_clearance};
use crate::nav::{Episode, Navigator, prune_path};
use crate::rng::derive_seed;
use crate::scenario::Scenario;
use crate::sim::{Mode, Outcome};

/// The stream of a run's seed that seeds QDWA's training.
pub const TRAIN_STREAM: u64 = 0x7EA1_0000;
/// The stream of a run's seed that seeds the measured episode.
pub const MEASURED_STREAM: u64 = 1 << 32;
/// Most training episodes of a QDWA run (the default of [`QdwaSetup::Train`]).
pub const TRAIN_EPISODES: usize = 60;

/// The local planners.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LocalKind {
    /// The dynamic window approach (Eq. 12-16).
    Dwa,
    /// DWA with the Q-learning policy (Section 3.2).
    Qdwa,
}

impl LocalKind {
    /// Both local planners.
    pub const ALL: [LocalKind; 2] = [LocalKind::Dwa, LocalKind::Qdwa];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            LocalKind::Dwa => "dwa",
            LocalKind::Qdwa => "qdwa",
        }
    }
}

impl fmt::Display for LocalKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LocalKind {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        LocalKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                Error::bad_input(format!("unknown local planner {s:?}, expected dwa or qdwa"))
                    .with_field("local")
            })
    }
}

/// A global and a local planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Combo {
    /// The global planner.
    pub global: PlannerKind,
    /// The local planner.
    pub local: LocalKind,
}

/// The paper's combinations, in the order of Tables 7 and 8.
pub const COMBOS: [Combo; 5] = [
    Combo::new(PlannerKind::Aco, LocalKind::Dwa),
    Combo::new(PlannerKind::Iaco, LocalKind::Dwa),
    Combo::new(PlannerKind::Aco, LocalKind::Qdwa),
    Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
    Combo::new(PlannerKind::Pso, LocalKind::Dwa),
];

impl Combo {
    /// A combination.
    pub const fn new(global: PlannerKind, local: LocalKind) -> Self {
        Combo { global, local }
    }

    /// The algorithm id: `GLOBAL-LOCAL` (`iaco-qdwa`, ...).
    pub fn name(&self) -> String {
        format!("{}-{}", self.global.name(), self.local.name())
    }
}

impl fmt::Display for Combo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}-{}", self.global, self.local)
    }
}

impl FromStr for Combo {
    type Err = Error;

    /// Parses `GLOBAL-LOCAL`, the local planner after the last `-`.
    fn from_str(s: &str) -> Result<Self> {
        let bad = || {
            Error::bad_input(format!(
                "unknown algorithm {s:?}, expected GLOBAL-LOCAL such as {}",
                COMBOS.map(|c| c.name()).join(", ")
            ))
            .with_field("algorithm")
        };
        let (g, l) = s.rsplit_once('-').ok_or_else(bad)?;
        Ok(Combo {
            global: g.parse().map_err(|_| bad())?,
            local: l.parse().map_err(|_| bad())?,
        })
    }
}

/// The iterative planners' parameters of a scenario (its `[aco]` and `[pso]` sections).
pub fn planner_params(scenario: &Scenario) -> PlannerParams {
    PlannerParams {
        aco: scenario.spec.aco.clone(),
        pso: scenario.spec.pso.clone(),
    }
}

/// The global planner of `kind` with the scenario's parameters.
pub fn global_planner(
    kind: PlannerKind,
    scenario: &Scenario,
) -> Result<Box<dyn GlobalPlanner + Send + Sync>> {
    planner(kind, &planner_params(scenario))
}

/// The local planner registry: `kind` with the scenario's `[dwa]` (and
/// `[qdwa]`) sections. QDWA starts from `table` (else the biased initial
/// table of Section 3.2.5) and learns online, its exploration seeded by `seed`.
pub fn local_planner(
    kind: LocalKind,
    scenario: &Scenario,
    table: Option<QTable>,
    seed: u64,
) -> Result<Box<dyn LocalPlanner + Send>> {
    local_planner_in(kind, scenario, table, QdwaMode::Learning, seed)
}

/// [`local_planner`] with QDWA's mode (learning or frozen) chosen.
pub fn local_planner_in(
    kind: LocalKind,
    scenario: &Scenario,
    table: Option<QTable>,
    mode: QdwaMode,
    seed: u64,
) -> Result<Box<dyn LocalPlanner + Send>> {
    let dwa_params = scenario.spec.dwa.clone();
    dwa_params.validate().map_err(|e| e.in_section("dwa"))?;
    let dwa = Dwa::new(dwa_params);
    match kind {
        LocalKind::Dwa => Ok(Box::new(dwa)),
        LocalKind::Qdwa => {
            let params = scenario.spec.qdwa.clone();
            let table = match table {
                Some(t) => t,
                None => QdwaPlanner::initial_table(&params, &scenario.spec.robot)
                    .map_err(|e| e.in_section("qdwa"))?,
            };
            Ok(Box::new(
                QdwaPlanner::new(dwa, params, table, mode, seed)
                    .map_err(|e| e.in_section("qdwa"))?,
            ))
        }
    }
}

/// Where QDWA's Q-table comes from in a run.
#[derive(Debug, Clone)]
pub enum QdwaSetup {
    /// Train inside the run on its own global path, at most this many
    /// episodes, then go on learning online in the measured episode; 0 means
    /// no training episodes (the biased table, learning online only).
    Train(usize),
    /// Start from a given (saved) table and go on learning online.
    Table(QTable),
    /// A given (saved) table used greedily, without learning.
    Frozen(QTable),
}

impl Default for QdwaSetup {
    fn default() -> Self {
        QdwaSetup::Train(TRAIN_EPISODES)
    }
}

/// One run of a combination.
#[derive(Debug, Clone)]
pub struct ComboRun {
    /// The algorithm id (`iaco-qdwa`, ...).
    pub algorithm: String,
    /// The run seed.
    pub seed: u64,
    /// Metres per cell of the scenario's map (the plan's length is in cells).
    pub resolution: f64,
    /// The measured episode.
    pub episode: Episode,
    /// Wall-clock milliseconds of QDWA's training (0 without training).
    pub train_ms: f64,
    /// Training episodes run (0 without training).
    pub train_episodes: usize,
    /// Training episodes that reached the goal.
    pub train_successes: usize,
    /// The episode at which the training's moving-average reward settled.
    pub settled_at: Option<usize>,
}

/// Width of the position bins of the known-future yardstick, metres.
pub const YARDSTICK_CELL: f64 = 0.1;

/// The known-future yardstick of an episode: the earliest time at which a
/// robot that keeps to the smooth reference the navigator tracked along
/// `path` (the episode's pruned global path, `navigator`'s tracker) and
/// knows every obstacle's future reaches the goal of `scenario` without
/// touching one, under the robot's `max_accel`, the reference's speed
/// profile and the scenario's time limit
/// ([`crate::local::speed_plan::fastest_time`]); `None` when it finds no
/// such drive within the limit, when the reference meets an unknown static
/// cell (no robot keeping to it can pass), or when the tracker is the
/// polyline one; an
/// error when the search would be too large
/// ([`crate::local::speed_plan::MAX_WORK`]).
pub fn known_future_time(
    scenario: &Scenario,
    path: &[Point],
    navigator: &Navigator,
) -> Result<Option<f64>> {
    let tracker_params = &navigator.params.tracker;
    if !tracker_params.smooth || path.len() < 2 {
        return Ok(None);
    }
    let spec = &scenario.spec;
    let reference = tracked_reference(scenario, path, navigator);
    // An unknown static cell on the route: a robot keeping to it cannot pass,
    // whatever it knows of the movers.
    if reference_crosses_unknown(scenario, &reference) {
        return Ok(None);
    }
    crate::local::speed_plan::fastest_time(
        &reference,
        &scenario.obstacles,
        &crate::local::speed_plan::SpeedPlanSpec {
            dt: spec.sim.dt,
            accel: spec.robot.max_accel,
            radius: spec.robot.radius,
            margin: 0.0,
            goal_tolerance: spec.goal.tolerance,
            time_limit: spec.sim.time_limit,
            cell: YARDSTICK_CELL,
        },
    )
}

/// The smooth reference `navigator`'s tracker follows along `path` on
/// `scenario`'s known map.
fn tracked_reference(
    scenario: &Scenario,
    path: &[Point],
    navigator: &Navigator,
) -> crate::local::Reference {
    let spec = &scenario.spec;
    let field = DistanceField::new(&scenario.known);
    crate::local::Tracker::new(navigator.params.tracker.clone()).reference(
        path,
        &field,
        &spec.robot,
        spec.sensing.range,
    )
}

/// Whether the robot disc along `reference` overlaps an unknown static cell.
fn reference_crosses_unknown(scenario: &Scenario, reference: &crate::local::Reference) -> bool {
    crate::grid::clearance::discs_meet_cells(
        &scenario.truth,
        &scenario.unknown_cells,
        reference.points(),
        scenario.spec.robot.radius,
    )
}

/// Whether the route the tracker follows along `path` (smooth tracker)
/// crosses one of `scenario`'s unknown static cells: a robot keeping to it
/// cannot pass, which makes [`known_future_time`] `None`.
pub fn route_crosses_unknown(scenario: &Scenario, path: &[Point], navigator: &Navigator) -> bool {
    navigator.params.tracker.smooth
        && path.len() >= 2
        && !scenario.unknown_cells.is_empty()
        && reference_crosses_unknown(scenario, &tracked_reference(scenario, path, navigator))
}

/// Runs `combo` on `scenario` with run seed `seed` (see the module docs).
pub fn run_combo(
    scenario: &Scenario,
    combo: Combo,
    seed: u64,
    setup: &QdwaSetup,
    navigator: &Navigator,
    refine: &RefineParams,
) -> Result<ComboRun> {
    refine.validate().map_err(|e| e.in_section("refine"))?;
    let global = global_planner(combo.global, scenario)?;
    let (plan, global_ms) = navigator.plan_cells(scenario, global.as_ref(), seed)?;
    let path = waypoints(scenario, &plan, navigator, refine);
    let replanner = replanner_of(global.as_ref(), navigator, refine);
    let run_of = |episode| ComboRun {
        algorithm: combo.name(),
        seed,
        resolution: scenario.known.resolution(),
        episode,
        train_ms: 0.0,
        train_episodes: 0,
        train_successes: 0,
        settled_at: None,
    };
    if path.len() < 2 {
        let mut episode = no_path_episode(scenario, global.name(), &plan, global_ms, seed);
        episode.local = combo.local.name().to_string();
        return Ok(run_of(episode));
    }
    let mut training_of_run = None;
    let mut mode = QdwaMode::Learning;
    let table = match (combo.local, setup) {
        (LocalKind::Dwa, _) | (LocalKind::Qdwa, QdwaSetup::Train(0)) => None,
        (LocalKind::Qdwa, QdwaSetup::Table(t)) => Some(t.clone()),
        (LocalKind::Qdwa, QdwaSetup::Frozen(t)) => {
            mode = QdwaMode::Frozen;
            Some(t.clone())
        }
        (LocalKind::Qdwa, QdwaSetup::Train(episodes)) => {
            let clock = Instant::now();
            let training = train_on_path(
                scenario,
                (global.name(), &plan, &path, global_ms),
                navigator,
                None,
                *episodes,
                derive_seed(seed, TRAIN_STREAM),
                Some(&replanner),
            )?;
            let successes = training
                .episodes
                .iter()
                .filter(|e| e.outcome == Outcome::Success.name())
                .count();
            training_of_run = Some((
                clock.elapsed().as_secs_f64() * 1e3,
                training.episodes.len(),
                successes,
                training.settled_at,
            ));
            Some(training.table)
        }
    };
    let measured = derive_seed(seed, MEASURED_STREAM);
    let mut local = local_planner_in(combo.local, scenario, table, mode, measured)?;
    let mut run = run_of(navigator.run_planned_with(
        scenario,
        global.name(),
        plan,
        path,
        global_ms,
        local.as_mut(),
        measured,
        Some(&replanner),
    ));
    // The record names the run seed, which reproduces it, not its streams.
    run.episode.seed = seed;
    if let Some((ms, episodes, successes, settled)) = training_of_run {
        run.train_ms = ms;
        run.train_episodes = episodes;
        run.train_successes = successes;
        run.settled_at = settled;
    }
    Ok(run)
}

/// A Q-table learned for a combination on a scenario ([`train_combo`]).
#[derive(Debug, Clone)]
pub struct TrainedTable {
    /// The table.
    pub table: QTable,
    /// Wall-clock milliseconds of the training (planning included).
    pub train_ms: f64,
    /// Training episodes run.
    pub episodes: usize,
    /// Training episodes that reached the goal.
    pub successes: usize,
    /// The episode at which the moving-average reward settled.
    pub settled_at: Option<usize>,
}

/// Trains QDWA for `combo` on `scenario`: the global planner plans with
/// `seed`, and QDWA trains on that route (at most `episodes` episodes) with
/// seed `derive_seed(seed, TRAIN_STREAM)`. `None` when there is no path.
pub fn train_combo(
    scenario: &Scenario,
    combo: Combo,
    seed: u64,
    episodes: usize,
    navigator: &Navigator,
    refine: &RefineParams,
) -> Result<Option<TrainedTable>> {
    let clock = Instant::now();
    let global = global_planner(combo.global, scenario)?;
    let Some(training) = train_route(scenario, global.as_ref(), seed, episodes, navigator, refine)?
    else {
        return Ok(None);
    };
    Ok(Some(TrainedTable {
        train_ms: clock.elapsed().as_secs_f64() * 1e3,
        episodes: training.episodes.len(),
        successes: training
            .episodes
            .iter()
            .filter(|e| e.outcome == Outcome::Success.name())
            .count(),
        settled_at: training.settled_at,
        table: training.table,
    }))
}

/// QDWA's training on the route a run of `global` with run seed `seed`
/// tracks ([`run_combo`]'s step 2): `global` plans with `seed`, the route is
/// made by [`waypoints`], and QDWA trains on it from the biased initial table
/// (at most `episodes` episodes, seed `derive_seed(seed, TRAIN_STREAM)`),
/// replanning as `navigator` says. The table equals the one a
/// [`QdwaSetup::Train`] run with the same seed learns before its measured
/// episode. `None` when there is no path.
pub fn train_route(
    scenario: &Scenario,
    global: &dyn GlobalPlanner,
    seed: u64,
    episodes: usize,
    navigator: &Navigator,
    refine: &RefineParams,
) -> Result<Option<Training>> {
    refine.validate().map_err(|e| e.in_section("refine"))?;
    let (plan, global_ms) = navigator.plan_cells(scenario, global, seed)?;
    let path = waypoints(scenario, &plan, navigator, refine);
    if path.len() < 2 {
        return Ok(None);
    }
    let replanner = replanner_of(global, navigator, refine);
    train_on_path(
        scenario,
        (global.name(), &plan, &path, global_ms),
        navigator,
        None,
        episodes,
        derive_seed(seed, TRAIN_STREAM),
        Some(&replanner),
    )
    .map(Some)
}

/// How the global path is made fit for the robot disc before it is tracked
/// (see [`corridor_route`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RefineParams {
    /// Refine at all (default true).
    pub enabled: bool,
    /// Clearance sought beyond the robot radius, metres (default 0.3).
    pub margin: f64,
    /// How far the route may leave the planner's path, metres (default 1.0).
    pub corridor: f64,
    /// Lattice step of the route search, metres (default 0.25).
    pub step: f64,
}

impl Default for RefineParams {
    fn default() -> Self {
        RefineParams {
            enabled: true,
            margin: 0.3,
            corridor: 1.0,
            step: 0.25,
        }
    }
}

/// Most lattice points [`corridor_route`] searches; a larger lattice (a huge
/// map or a tiny `step`) leaves the path unrefined.
pub const MAX_LATTICE_POINTS: usize = 4_000_000;

impl RefineParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        use crate::global::aco_params::check_f64;
        check_f64("margin", self.margin, 0.0, 10.0, "[0, 10]")?;
        check_f64("corridor", self.corridor, 1e-3, 100.0, "[0.001, 100]")?;
        check_f64("step", self.step, 0.01, 10.0, "[0.01, 10]")
    }
}

/// Distance from `p` to the polyline `pts`.
fn polyline_distance(p: Point, pts: &[Point]) -> f64 {
    pts.windows(2)
        .map(|w| crate::sim::point_segment_distance(p, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// The shortest route for the robot centre that follows the planner's path
/// `pts` within `corridor` metres and keeps at least `required` metres from
/// every blocked square of the known map: A* over a lattice of robot centres
/// `step` metres apart (8-connected; a move is allowed when its segment keeps
/// `required`), from the start to the goal, each snapped to its nearest
/// lattice point with the clearance (joined by a straight segment that must
/// keep the robot radius). `None` when the corridor holds no such route.
pub fn corridor_route(
    grid: &Grid,
    field: &DistanceField,
    pts: &[Point],
    required: f64,
    radius: f64,
    params: &RefineParams,
) -> Option<Vec<Point>> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let (first, last) = (*pts.first()?, *pts.last()?);
    let h = params.step;
    let o = grid.origin();
    let w = grid.width() as f64 * grid.resolution();
    let ht = grid.height() as f64 * grid.resolution();
    let nx = (w / h).floor() as usize + 1;
    let ny = (ht / h).floor() as usize + 1;
    if h.is_nan() || h <= 0.0 || nx.saturating_mul(ny) > MAX_LATTICE_POINTS {
        return None;
    }
    let at = |i: usize, j: usize| Point::new(o.x + i as f64 * h, o.y + j as f64 * h);
    let valid: Vec<bool> = (0..nx * ny)
        .map(|k| {
            let p = at(k % nx, k / nx);
            polyline_distance(p, pts) <= params.corridor && field.clearance_exact(p) >= required
        })
        .collect();
    let snap = |q: Point| -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        let ci = ((q.x - o.x) / h).round() as i64;
        let cj = ((q.y - o.y) / h).round() as i64;
        for dj in -4..=4i64 {
            for di in -4..=4i64 {
                let (i, j) = (ci + di, cj + dj);
                if i < 0 || j < 0 || i >= nx as i64 || j >= ny as i64 {
                    continue;
                }
                let k = j as usize * nx + i as usize;
                let d = at(i as usize, j as usize).distance(q);
                if valid[k]
                    && best.is_none_or(|(_, bd)| d < bd)
                    && segment_clearance(grid, q, at(i as usize, j as usize), radius) >= radius
                {
                    best = Some((k, d));
                }
            }
        }
        best.map(|(k, _)| k)
    };
    let (s, g) = (snap(first)?, snap(last)?);
    let goal_pt = at(g % nx, g / nx);
    let mut dist = vec![f64::INFINITY; nx * ny];
    let mut prev = vec![usize::MAX; nx * ny];
    let mut heap = BinaryHeap::new();
    let key = |f: f64| Reverse((f * 1e6) as u64);
    dist[s] = 0.0;
    heap.push((key(at(s % nx, s / nx).distance(goal_pt)), s));
    while let Some((_, k)) = heap.pop() {
        if k == g {
            break;
        }
        let (i, j) = ((k % nx) as i64, (k / nx) as i64);
        let p = at(i as usize, j as usize);
        for (di, dj) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let (a, b) = (i + di, j + dj);
            if a < 0 || b < 0 || a >= nx as i64 || b >= ny as i64 {
                continue;
            }
            let n = b as usize * nx + a as usize;
            if !valid[n] {
                continue;
            }
            let q = at(a as usize, b as usize);
            let nd = dist[k] + p.distance(q);
            if nd + 1e-12 < dist[n] && segment_clearance(grid, p, q, required) >= required - 1e-9 {
                dist[n] = nd;
                prev[n] = k;
                heap.push((key(nd + q.distance(goal_pt)), n));
            }
        }
    }
    if !dist[g].is_finite() {
        return None;
    }
    let mut route = vec![last];
    let mut k = g;
    loop {
        route.push(at(k % nx, k / nx));
        if k == s {
            break;
        }
        k = prev[k];
    }
    route.push(first);
    route.reverse();
    route.dedup_by(|a, b| a.distance(*b) < 1e-9);
    Some(route)
}

/// The world waypoints the robot tracks for a plan: cell centres (the first
/// and last replaced by the exact start and goal), replaced by the shortest
/// route within the corridor around them that keeps the robot radius +
/// `margin` from the walls ([`corridor_route`]; else half the margin, else
/// 0.02 m; else the same three anywhere on the map; else the path as
/// planned), then pruned by line of sight with that clearance
/// ([`prune_path`]).
pub fn waypoints(
    scenario: &Scenario,
    plan: &Plan,
    navigator: &Navigator,
    refine: &RefineParams,
) -> Vec<Point> {
    let mut pts = crate::nav::world_waypoints(scenario, plan);
    if pts.is_empty() {
        return pts;
    }
    let known = &scenario.known;
    let radius = scenario.spec.robot.radius;
    let mut required = radius + navigator.params.prune_margin;
    if refine.enabled {
        let field = DistanceField::new(known);
        // The full margin, else half of it, else just the radius and a hair;
        // and when the planner's corridor holds none (its path squeezes the
        // disc through a gap as wide as the robot), the same over the whole
        // map before the path as planned.
        let anywhere = RefineParams {
            corridor: f64::INFINITY,
            ..refine.clone()
        };
        'corridors: for params in [refine, &anywhere] {
            for m in [refine.margin, 0.5 * refine.margin, 0.02] {
                if let Some(route) = corridor_route(known, &field, &pts, radius + m, radius, params)
                {
                    pts = route;
                    required = radius + m;
                    break 'corridors;
                }
            }
        }
    }
    if navigator.params.prune {
        pts = prune_path(known, &pts, required, navigator.params.prune_window);
    }
    // A start on the goal: refinement may collapse the route to one point;
    // the robot's path is still the start and the goal.
    if pts.len() < 2 {
        pts = vec![scenario.start(), scenario.goal()];
    }
    pts
}

/// The replanner of a combination's runs ([`crate::nav::Replan::Blocked`]):
/// `global` plans on the robot's present map from its position, and the
/// route is made as the first one is ([`waypoints`]).
pub fn replanner_of<'a>(
    global: &'a dyn GlobalPlanner,
    navigator: &'a Navigator,
    refine: &'a RefineParams,
) -> impl Fn(&Scenario, u64) -> Result<(Vec<Point>, f64)> + 'a {
    move |sc: &Scenario, s: u64| {
        let (plan, ms) = navigator.plan_cells(sc, global, s)?;
        Ok((waypoints(sc, &plan, navigator, refine), ms))
    }
}

/// The A* route `navigate --global astar` would track on `scenario` with
/// `navigator` (planned with seed 0, refined with the default
/// [`RefineParams`], pruned): the route `scenarios --check` and the mover
/// placement rule measure. `None` when the robot's map has no path.
pub fn astar_route(scenario: &Scenario, navigator: &Navigator) -> Result<Option<Vec<Point>>> {
    let astar = global_planner(PlannerKind::Astar, scenario)?;
    let (plan, _) = navigator.plan_cells(scenario, astar.as_ref(), 0)?;
    if !plan.found {
        return Ok(None);
    }
    Ok(Some(waypoints(
        scenario,
        &plan,
        navigator,
        &RefineParams::default(),
    )))
}

/// The episode of a run whose global planner found no path: it ends as
/// `no_path` before any step.
fn no_path_episode(
    scenario: &Scenario,
    global: &str,
    plan: &Plan,
    global_ms: f64,
    seed: u64,
) -> Episode {
    Navigator::default().run_planned(
        scenario,
        global,
        plan.clone(),
        Vec::new(),
        global_ms,
        &mut Dwa::new(scenario.spec.dwa.clone()),
        seed,
    )
}

/// Why a run failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FailureCause {
    /// The global planner found no path on the known map.
    NoPath,
    /// Hit a moving obstacle while the local planner was avoiding.
    MoverWhileAvoiding,
    /// Hit a moving obstacle while tracking the global path.
    MoverWhileTracking,
    /// Hit an unknown static obstacle (circle or cell).
    UnknownStatic,
    /// Hit a wall of the known map while the local planner was avoiding.
    WallWhileAvoiding,
    /// Hit a wall of the known map while tracking the global path.
    WallWhileTracking,
    /// Out of time, having moved less than [`STUCK_DISTANCE_M`] in the last [`STUCK_WINDOW_S`].
    TimeoutStuck,
    /// Out of time while still moving.
    TimeoutSlow,
}

/// A timeout is "stuck" when the robot moved less than this in the last [`STUCK_WINDOW_S`].
pub const STUCK_DISTANCE_M: f64 = 1.0;
/// The window of the stuck test, seconds.
pub const STUCK_WINDOW_S: f64 = 5.0;

impl FailureCause {
    /// The name used in reports and JSON.
    pub fn name(self) -> &'static str {
        match self {
            FailureCause::NoPath => "no path",
            FailureCause::MoverWhileAvoiding => "collision with a mover while avoiding",
            FailureCause::MoverWhileTracking => "collision with a mover while tracking",
            FailureCause::UnknownStatic => "collision with an unknown static obstacle",
            FailureCause::WallWhileAvoiding => "collision with a wall while avoiding",
            FailureCause::WallWhileTracking => "collision with a wall while tracking",
            FailureCause::TimeoutStuck => "timeout, stuck",
            FailureCause::TimeoutSlow => "timeout, still moving",
        }
    }
}

/// A failed run: how, when, where and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Failure {
    /// The algorithm id.
    pub algorithm: String,
    /// The scenario.
    pub scenario: String,
    /// The trial index.
    pub trial: usize,
    /// The run seed.
    pub seed: u64,
    /// `collision`, `timeout` or `no_path`.
    pub outcome: String,
    /// Simulation time at the end, seconds.
    pub time_s: f64,
    /// The robot's position at the end, world metres.
    pub position: [f64; 2],
    /// Distance left to the goal, metres.
    pub goal_distance_m: f64,
    /// The cause (see [`FailureCause`]).
    pub cause: String,
    /// The mode of the last step (`track` or `avoid`).
    pub mode: String,
    /// The run's known-future yardstick ([`known_future_time`]), seconds;
    /// null when no drive along the route meets the limit (or not computed).
    pub known_future_s: Option<f64>,
    /// The yardstick was not computed for this run (too large a search;
    /// the field is written only when true).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub known_future_skipped: bool,
}

/// Classifies the end of an episode; `None` on success.
pub fn classify(scenario: &Scenario, episode: &Episode) -> Option<FailureCause> {
    let tr = &episode.trace;
    match episode.outcome {
        Outcome::Success => None,
        Outcome::NoPath => Some(FailureCause::NoPath),
        Outcome::Timeout => {
            let n = tr.len();
            let back = (STUCK_WINDOW_S / tr.dt.max(1e-9)).round() as usize;
            let from = n.saturating_sub(back + 1);
            let moved: f64 = (from + 1..n)
                .map(|k| (tr.x[k] - tr.x[k - 1]).hypot(tr.y[k] - tr.y[k - 1]))
                .sum();
            Some(if moved < STUCK_DISTANCE_M {
                FailureCause::TimeoutStuck
            } else {
                FailureCause::TimeoutSlow
            })
        }
        Outcome::Collision => {
            let n = tr.len();
            let avoiding = tr.mode.last() == Some(&Mode::Avoid);
            if n < 2 {
                return Some(FailureCause::WallWhileTracking);
            }
            let a = Point::new(tr.x[n - 2], tr.y[n - 2]);
            let b = Point::new(tr.x[n - 1], tr.y[n - 1]);
            let r = scenario.spec.robot.radius;
            let (t0, dt) = (tr.t[n - 2], tr.t[n - 1] - tr.t[n - 2]);
            // The simulator's own test (an obstacle may turn back inside the
            // step), with a hair of slack for the trace's rounding.
            let hit_circle = scenario
                .obstacles
                .iter()
                .find(|o| disc_sweep_hits_obstacle(a, b, t0, dt, r + 1e-6, o));
            Some(match hit_circle {
                Some(o) if !o.is_static() => {
                    if avoiding {
                        FailureCause::MoverWhileAvoiding
                    } else {
                        FailureCause::MoverWhileTracking
                    }
                }
                Some(_) => FailureCause::UnknownStatic,
                None if !disc_sweep_hits_map(&scenario.known, a, b, r) => {
                    FailureCause::UnknownStatic
                }
                None if avoiding => FailureCause::WallWhileAvoiding,
                None => FailureCause::WallWhileTracking,
            })
        }
    }
}

/// The failure record of a run, `None` on success.
pub fn failure(scenario: &Scenario, trial: usize, run: &ComboRun) -> Option<Failure> {
    let cause = classify(scenario, &run.episode)?;
    let tr = &run.episode.trace;
    let (x, y) = (
        tr.x.last().copied().unwrap_or(scenario.spec.robot.start[0]),
        tr.y.last().copied().unwrap_or(scenario.spec.robot.start[1]),
    );
    Some(Failure {
        algorithm: run.algorithm.clone(),
        scenario: scenario.name.clone(),
        trial,
        seed: run.seed,
        outcome: run.episode.outcome.name().to_string(),
        time_s: tr.t.last().copied().unwrap_or(0.0),
        position: [x, y],
        goal_distance_m: Point::new(x, y).distance(scenario.goal()),
        cause: cause.name().to_string(),
        mode: tr.mode.last().map_or("track", |m| m.name()).to_string(),
        known_future_s: None,
        known_future_skipped: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for c in COMBOS {
            assert_eq!(c.name().parse::<Combo>().unwrap(), c);
        }
        let c: Combo = "aco-elitist-qdwa".parse().unwrap();
        assert_eq!(c.global, PlannerKind::AcoElitist);
        assert_eq!(c.local, LocalKind::Qdwa);
        assert!("iaco".parse::<Combo>().is_err());
        assert!("iaco-foo".parse::<Combo>().is_err());
        assert!("foo-dwa".parse::<Combo>().is_err());
        assert_eq!(COMBOS[3].name(), "iaco-qdwa");
    }
}
