//! Algorithm 1 of the paper: the hybrid navigator that owns a global and a
//! local planner.
//!
//! 1. **Plan once** on the robot's known map (`Scenario::known`) with the
//!    global planner, from the start cell to the goal cell: first on the map
//!    inflated by the robot radius plus `plan_margin` (a cell is blocked when
//!    its centre is closer than that to a blocked square or the map edge;
//!    the start and goal cells are kept open when only the inflation blocks
//!    them), so the path keeps the robot off the walls where the map allows;
//!    when that map has no path, on the map itself.
//!    No path on either: the episode ends as [`Outcome::NoPath`].
//! 2. **Waypoints.** The cells become world points (cell centres; the first
//!    and last replaced by the exact start and goal) and are pruned greedily
//!    (from each waypoint, jump to the farthest later one, within
//!    `prune_window` waypoints, that is in line of sight with clearance, see
//!    [`prune_path`]).
//! 3. **Each control cycle**: sense (exact, within R_s); newly sensed unknown
//!    cells are added to the robot's known map (and its distance field
//!    rebuilt). If any unknown obstacle (circle or cell) is sensed the cycle
//!    is handed to the local planner (`avoid`), else the path tracker drives
//!    (`track`). The local goal is the waypoint `P[i]` with `i` only ever
//!    increasing: it advances when the robot is within `waypoint_radius` of
//!    `P[i]` or beyond the line through `P[i]` perpendicular to the segment
//!    `P[i-1] P[i]` ([`advance_target`]), or, with the smooth tracker, when
//!    the robot's progress on the reference passes the station of `P[i]`
//!    ([`advance_on_reference`]); and when control returns from
//!    `avoid` to `track`, the local goal becomes the end of the path segment
//!    nearest the robot among those visible from it (at or after the current
//!    one), so it is always a waypoint ahead, never one already passed
//!    ([`ahead_target`]).
//! 4. The mode of every step is recorded in the trace.

use std::time::Instant;

use serde::{Deserialize, Serialize};

pub mod cycle;
pub mod map;
pub mod passage;
pub mod recovery;
pub mod route;

pub use cycle::choose_mode;

use crate::error::{Error, Result};
use crate::global::{GlobalPlanner, Plan};
use crate::grid::{Cell, Grid, Point};
use crate::local::LocalPlanner;
pub use crate::local::progress::{advance_on_reference, advance_target};
use crate::model::collision::{disc_sweep_hits_map, segment_clearance};
use crate::scenario::Scenario;
use crate::sim::{Outcome, Trace};

pub use crate::scenario::nav::{AvoidPolicy, MAX_PRUNE_WINDOW, NavParams, Replan};

/// Replanning: the route of a scenario whose known map and start are the
/// robot's present ones (pruned world waypoints, empty when there is no
/// path) and the milliseconds it took, planned with the given seed.
pub type Replanner<'a> = dyn Fn(&Scenario, u64) -> Result<(Vec<Point>, f64)> + 'a;

pub use crate::rng::REPLAN_STREAM;

/// A route planned again during an episode ([`Replan::Blocked`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Replanned {
    /// Simulation time of the decision, seconds.
    pub t: f64,
    /// The trace step it was made at (the entry whose state it started from).
    pub step: usize,
    /// The new route, world metres, from the robot's position to the goal.
    pub path: Vec<[f64; 2]>,
}

/// The numbers of an episode.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EpisodeMetrics {
    /// Time at which the goal was reached, seconds (success only).
    pub time_to_goal_s: Option<f64>,
    /// Distance the robot travelled, metres.
    pub path_length_m: f64,
    /// Length of the (pruned) global path, metres.
    pub global_path_length_m: f64,
    /// Wall-clock milliseconds in planners: global planning plus every control cycle.
    pub compute_ms: f64,
    /// Of which the global planner.
    pub global_ms: f64,
    /// Of which the local planner (avoid cycles).
    pub local_ms: f64,
    /// Of which the path tracker (track cycles).
    pub tracker_ms: f64,
    /// Simulation steps taken.
    pub steps: usize,
    /// Steps in `avoid` mode.
    pub avoid_steps: usize,
    /// Routes planned again ([`Replan::Blocked`]); 0 under Algorithm 1.
    #[serde(default)]
    pub replans: usize,
}

/// One navigation episode.
#[derive(Debug, Clone)]
pub struct Episode {
    /// Scenario name.
    pub scenario: String,
    /// Global planner name.
    pub global: String,
    /// Local planner name.
    pub local: String,
    /// Who commanded the robot while an unknown obstacle was sensed.
    pub avoid: AvoidPolicy,
    /// The seed it was run with ([`crate::pipeline::run_combo`] records its
    /// run seed, from which the episode's streams are derived).
    pub seed: u64,
    /// How it ended.
    pub outcome: Outcome,
    /// Every step.
    pub trace: Trace,
    /// The global path the robot followed (pruned), world metres.
    pub global_path: Vec<Point>,
    /// The global planner's answer on the known map (cells).
    pub plan: Plan,
    /// The numbers.
    pub metrics: EpisodeMetrics,
    /// Index into the route in force (`global_path`, or the last of
    /// `replans` made by then) of the local goal at each decision (one per
    /// step after the first trace entry); never decreases between replans.
    pub local_goals: Vec<usize>,
    /// The routes planned again, in order ([`Replan::Blocked`]; empty under
    /// Algorithm 1).
    pub replans: Vec<Replanned>,
    /// The recovery steps run, in order (empty without the recovery layer).
    pub recoveries: Vec<recovery::RecoveryEvent>,
    /// The holds before occupied passages, in order (empty without the
    /// passage layer).
    pub passage_waits: Vec<passage::PassageWait>,
    /// What the lidar perceived at every decision (`[sensing] model =
    /// "lidar"`, docs/perception.md); empty for the exact sensor.
    pub perception: Vec<crate::perception::metrics::PerceptionStep>,
}

/// The hybrid navigator of Algorithm 1.
#[derive(Debug, Clone, Default)]
pub struct Navigator {
    /// Its parameters.
    pub params: NavParams,
}

impl Navigator {
    /// A navigator with validated parameters.
    pub fn new(params: NavParams) -> Result<Self> {
        params.validate()?;
        Ok(Navigator { params })
    }

    /// Runs one episode: plan once with `global`, then track and avoid with `local`.
    pub fn run(
        &self,
        scenario: &Scenario,
        global: Box<dyn GlobalPlanner>,
        mut local: Box<dyn LocalPlanner>,
        seed: u64,
    ) -> Result<Episode> {
        self.run_with(scenario, global.as_ref(), local.as_mut(), seed)
    }

    /// [`Navigator::run`] with borrowed planners (a learner keeps its table
    /// across episodes). Under [`Replan::Blocked`] it replans with
    /// [`Navigator::plan`] (the route maker with the refinement off, where
    /// [`crate::pipeline::run_combo`] refines for the disc: a route that
    /// grazes a corner stays one).
    pub fn run_with(
        &self,
        scenario: &Scenario,
        global: &dyn GlobalPlanner,
        local: &mut dyn LocalPlanner,
        seed: u64,
    ) -> Result<Episode> {
        let (plan, path, global_ms) = self.plan(scenario, global, seed)?;
        let replanner = self.replanner(global);
        let route = PlannedRoute {
            global: global.name(),
            plan,
            path,
            global_ms,
        };
        Ok(self.run_planned_with(scenario, route, local, seed, Some(&replanner)))
    }

    /// The replanner that plans with `global` as [`Navigator::plan`] does
    /// (the route maker with the refinement off).
    pub fn replanner<'a>(
        &'a self,
        global: &'a dyn GlobalPlanner,
    ) -> impl Fn(&Scenario, u64) -> Result<(Vec<Point>, f64)> + 'a {
        move |sc: &Scenario, s: u64| {
            let (_, pts, ms) = self.plan(sc, global, s)?;
            Ok((pts, ms))
        }
    }

    /// Plans on the known map: the plan, its world waypoints made by the one
    /// route maker ([`route::waypoints`]) with the refinement off, so pruned
    /// only (empty when no path), and the wall-clock milliseconds it took.
    pub fn plan(
        &self,
        scenario: &Scenario,
        global: &dyn GlobalPlanner,
        seed: u64,
    ) -> Result<(Plan, Vec<Point>, f64)> {
        let (plan, ms) = self.plan_cells(scenario, global, seed)?;
        let pts = route::waypoints(scenario, &plan, self, &route::RefineParams::off());
        Ok((plan, pts, ms))
    }

    /// The global planner's answer on the known map (step 1 of the module
    /// docs: inflated first, else as it is) and its wall-clock milliseconds.
    pub fn plan_cells(
        &self,
        scenario: &Scenario,
        global: &dyn GlobalPlanner,
        seed: u64,
    ) -> Result<(Plan, f64)> {
        let with_discs;
        let known = if scenario.map_discs.is_empty() {
            &scenario.known
        } else {
            with_discs = map::planning_grid(
                &scenario.known,
                &scenario.map_discs,
                [scenario.start(), scenario.goal()],
            );
            &with_discs
        };
        let (Some(start), Some(goal)) = (scenario.start_cell(), scenario.goal_cell()) else {
            return Err(
                Error::bad_input("start or goal is outside the map").with_field("robot.start")
            );
        };
        let clock = Instant::now();
        let mut plan = Plan::not_found();
        if self.params.plan_margin >= 0.0 {
            let radius = scenario.spec.robot.radius + self.params.plan_margin;
            let mut inflated = crate::grid::inflate::inflate(known, radius)?;
            // A start or goal cell that only the inflation blocks (a robot
            // replanning beside a wall) is opened, so the rest of the route
            // still keeps the margin.
            for c in [start, goal] {
                if !inflated.is_free(c) && known.is_free(c) {
                    inflated.set_blocked(c, false);
                }
            }
            if inflated.is_free(start) && inflated.is_free(goal) {
                plan = global.plan(&inflated, start, goal, seed)?;
            }
        }
        if !plan.found {
            plan = global.plan(known, start, goal, seed)?;
        }
        Ok((plan, clock.elapsed().as_secs_f64() * 1e3))
    }

    /// Runs the episode on a given global route (see [`Navigator::plan`]),
    /// without replanning.
    pub fn run_planned(
        &self,
        scenario: &Scenario,
        route: PlannedRoute,
        local: &mut dyn LocalPlanner,
        seed: u64,
    ) -> Episode {
        self.run_planned_with(scenario, route, local, seed, None)
    }

    /// [`Navigator::run_planned`] that, under [`Replan::Blocked`], plans
    /// again with `replanner` (replan `k` with seed
    /// `derive_seed(seed, REPLAN_STREAM + k)`); without a replanner it never
    /// replans. The episode is the cycle of [`cycle`], run to its end.
    pub fn run_planned_with(
        &self,
        scenario: &Scenario,
        route: PlannedRoute,
        local: &mut dyn LocalPlanner,
        seed: u64,
        replanner: Option<&Replanner>,
    ) -> Episode {
        cycle::run_episode(self, scenario, route, local, seed, replanner)
    }
}

/// The global route an episode starts with: the planner's name, its answer
/// on the known map, the route the robot tracks (world waypoints; fewer
/// than two when there is no path) and the wall-clock milliseconds of the
/// planning.
#[derive(Debug, Clone)]
pub struct PlannedRoute<'a> {
    /// The global planner's name.
    pub global: &'a str,
    /// Its answer on the known map (cells).
    pub plan: Plan,
    /// The route the robot tracks, world metres.
    pub path: Vec<Point>,
    /// Milliseconds of global planning.
    pub global_ms: f64,
}

/// A straight-line global planner: the segment from start to goal when it is
/// in line of sight on the known map, else no path. A baseline for scenarios
/// without known obstacles in the way and for tests.
#[derive(Debug, Clone, Copy, Default)]
pub struct StraightLine;

impl GlobalPlanner for StraightLine {
    fn name(&self) -> &'static str {
        "straight"
    }

    fn plan(
        &self,
        grid: &Grid,
        start: crate::grid::Cell,
        goal: crate::grid::Cell,
        _seed: u64,
    ) -> Result<Plan> {
        crate::global::check_endpoints(grid, start, goal)?;
        if crate::grid::line_of_sight(grid, start, goal) {
            Ok(Plan::from_path(if start == goal {
                vec![start]
            } else {
                vec![start, goal]
            }))
        } else {
            Ok(Plan::not_found())
        }
    }
}

/// The world points of a plan's cells (cell centres), the first and last
/// replaced by the scenario's exact start and goal, repeated points dropped,
/// at least two points; empty when the plan has no path (step 2 of the
/// module docs, before pruning). A start or goal off its cell's centre
/// replaces the centre only when the segment to the next (previous) point
/// then keeps at least the clearance from the known map that the planner's
/// segment had; otherwise it is joined to the centre (a planner's long
/// line-of-sight segment moved to an off-centre start can cut a corner the
/// planner's did not).
pub fn world_waypoints(scenario: &Scenario, plan: &Plan) -> Vec<Point> {
    if !plan.found || plan.path.is_empty() {
        return Vec::new();
    }
    let known = &scenario.known;
    let mut pts: Vec<Point> = plan.path.iter().map(|&c| known.cell_to_world(c)).collect();
    let (start, goal) = (scenario.start(), scenario.goal());
    if pts.len() == 1 {
        pts = vec![start, goal];
    } else {
        // Whether `end` may stand in for `pts[at]`, whose neighbour on the
        // path is `pts[next]`.
        let may_replace = |pts: &[Point], at: usize, next: usize, end: Point| {
            let limit = 10.0 * known.resolution();
            segment_clearance(known, end, pts[next], limit)
                >= segment_clearance(known, pts[at], pts[next], limit) - 1e-9
        };
        let n = pts.len();
        if may_replace(&pts, n - 1, n - 2, goal) {
            pts[n - 1] = goal;
        } else {
            pts.push(goal);
        }
        if may_replace(&pts, 0, 1, start) {
            pts[0] = start;
        } else {
            pts.insert(0, start);
        }
    }
    pts.dedup_by(|a, b| a.distance(*b) < 1e-12);
    if pts.len() == 1 {
        pts.push(goal);
    }
    pts
}

/// Greedy line-of-sight pruning with clearance: from waypoint `i`, jump to the
/// farthest `j` (at most `window` waypoints ahead) whose straight segment
/// `P[i] P[j]` keeps, from every blocked square of `grid` and the map's
/// outside, a clearance of at least `min(required, c(i..j))`, where `c(i..j)`
/// is the smallest clearance of the unpruned segments between `i` and `j`.
/// So pruning never brings the path closer to the walls than `required` or
/// than the unpruned path already was; `j = i + 1` always qualifies.
pub fn prune_path(grid: &Grid, pts: &[Point], required: f64, window: usize) -> Vec<Point> {
    prune_path_discs(grid, &[], pts, required, window)
}

/// [`prune_path`] that keeps the clearance from `discs` (centre, radius;
/// metres) as well as from the blocked squares of `grid`.
pub fn prune_path_discs(
    grid: &Grid,
    discs: &[(Point, f64)],
    pts: &[Point],
    required: f64,
    window: usize,
) -> Vec<Point> {
    use crate::grid::clearance::segment_clearance_discs;
    let segment_clearance = |g: &Grid, a, b, limit| segment_clearance_discs(g, discs, a, b, limit);
    if pts.len() <= 2 {
        return pts.to_vec();
    }
    let seg: Vec<f64> = pts
        .windows(2)
        .map(|w| segment_clearance(grid, w[0], w[1], required))
        .collect();
    let mut out = vec![pts[0]];
    let mut i = 0;
    let n = pts.len();
    while i < n - 1 {
        let hi = (i + window).min(n - 1);
        let mut next = i + 1;
        for j in (i + 2..=hi).rev() {
            let need = seg[i..j].iter().copied().fold(required, f64::min);
            if segment_clearance(grid, pts[i], pts[j], required) >= need - 1e-9 {
                next = j;
                break;
            }
        }
        out.push(pts[next]);
        i = next;
    }
    out
}

/// The local goal after an avoidance manoeuvre: among the path segments from
/// the current one (`path[target-1] path[target]`) on, the one nearest `pos`
/// whose nearest point the robot disc (`radius`) can reach in a straight line
/// without meeting a blocked cell of the known `grid`; the goal becomes that
/// segment's end. Never less than `target`.
pub fn ahead_target(grid: &Grid, path: &[Point], target: usize, pos: Point, radius: f64) -> usize {
    let last = path.len().saturating_sub(1);
    if target == 0 || target > last {
        return target.min(last);
    }
    let mut best: Option<(usize, f64)> = None;
    for j in target..=last {
        let (a, b) = (path[j - 1], path[j]);
        let q = nearest_on_segment(pos, a, b);
        let d = pos.distance(q);
        if best.is_some_and(|(_, bd)| d >= bd) {
            continue;
        }
        if !disc_sweep_hits_map(grid, pos, q, radius) {
            best = Some((j, d));
        }
    }
    best.map_or(target, |(j, _)| j.max(target))
}

/// Whether the disc of `radius` would meet one of the `mapped` cells (the
/// sensed unknown cells now on the robot's map) along the rest of the
/// route: with the smooth tracker its reference from point `progress` on,
/// else the polyline from `pos` through `path[target..]`. Only the new
/// cells count: the route was planned clear of the rest of the map.
fn route_blocked(
    grid: &Grid,
    mapped: &[Cell],
    (path, target): (&[Point], usize),
    (reference, progress): (&crate::local::Reference, usize),
    pos: Point,
    radius: f64,
) -> bool {
    use crate::grid::clearance::{discs_meet_cells, segment_square};
    if !reference.is_empty() {
        let rest = &reference.points()[progress.min(reference.len() - 1)..];
        return discs_meet_cells(grid, mapped, rest, radius);
    }
    let r = radius / grid.resolution();
    let rest = &path[target.min(path.len())..];
    let mut a = grid.world_to_grid(pos);
    for &q in rest {
        let b = grid.world_to_grid(q);
        if mapped
            .iter()
            .any(|c| segment_square(a, b, f64::from(c.x), f64::from(c.y)) < r)
        {
            return true;
        }
        a = b;
    }
    false
}

fn nearest_on_segment(p: Point, a: Point, b: Point) -> Point {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let l2 = dx * dx + dy * dy;
    if l2 <= 0.0 {
        return a;
    }
    let u = (((p.x - a.x) * dx + (p.y - a.y) * dy) / l2).clamp(0.0, 1.0);
    Point::new(a.x + u * dx, a.y + u * dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_only_move_forward() {
        let path = [
            Point::new(0.5, 0.5),
            Point::new(5.5, 0.5),
            Point::new(5.5, 5.5),
        ];
        assert_eq!(advance_target(&path, 1, Point::new(1.0, 0.5), 0.3), 1);
        assert_eq!(advance_target(&path, 1, Point::new(5.4, 0.5), 0.3), 2);
        assert_eq!(advance_target(&path, 1, Point::new(6.0, 1.0), 0.3), 2);
        assert_eq!(advance_target(&path, 2, Point::new(0.0, 0.0), 0.3), 2);
        let g = Grid::from_rows(&vec![".".repeat(8); 8]).unwrap();
        assert_eq!(ahead_target(&g, &path, 1, Point::new(5.0, 3.0), 0.5), 2);
        assert_eq!(ahead_target(&g, &path, 2, Point::new(1.0, 0.6), 0.5), 2);
    }

    #[test]
    fn pruning_keeps_clearance() {
        // A wall in the middle: the shortcut past its corner is refused when it
        // comes closer than the unpruned path.
        let g = Grid::from_rows(&[".....", "..#..", ".....", "....."]).unwrap();
        let c = |x: i32, y: i32| g.cell_to_world(crate::grid::Cell::new(x, y));
        let pts = [c(0, 2), c(1, 2), c(2, 2), c(3, 2), c(3, 1), c(3, 0)];
        let out = prune_path(&g, &pts, 0.6, 64);
        assert_eq!(out.first(), pts.first());
        assert_eq!(out.last(), pts.last());
        for w in out.windows(2) {
            assert!(segment_clearance(&g, w[0], w[1], 0.6) >= 0.5 - 1e-9);
        }
        assert!(out.len() < pts.len());
    }
}
