//! Route making: the one route maker that turns a global plan into the
//! route the robot tracks ([`waypoints`]: refined in the corridor of the
//! plan, [`RefineParams`], then pruned), for the first plan of every run
//! and for every replan. [`crate::pipeline`] calls it with the scenario's
//! `[nav.refine]` ([`crate::pipeline::route::replanner_of`]);
//! [`super::Navigator::plan`] (a straight-line route, QDWA's training) with
//! the refinement off ([`RefineParams::off`]).

use crate::global::Plan;
use crate::grid::clearance::segment_clearance_discs;
use crate::grid::distance::DistanceField;
use crate::grid::{Grid, Point};
use crate::nav::Navigator;
use crate::scenario::Scenario;

pub use crate::scenario::nav::{MAX_FINER, RefineParams};

/// Most lattice points [`corridor_route`] searches; a larger lattice (a huge
/// map or a tiny `step`) leaves the path unrefined.
pub const MAX_LATTICE_POINTS: usize = 4_000_000;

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
    (field, discs): (&DistanceField, &[(Point, f64)]),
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
                    && segment_clearance_discs(grid, discs, q, at(i as usize, j as usize), radius)
                        >= radius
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
            if nd + 1e-12 < dist[n]
                && segment_clearance_discs(grid, discs, p, q, required) >= required - 1e-9
            {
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
/// 0.02 m; else the same three anywhere on the map; else, `finer` times, all
/// of that with the lattice step halved; else the path as
/// planned), then pruned by line of sight with that clearance
/// ([`crate::nav::prune_path_discs`]).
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
    let discs = &scenario.map_discs;
    let radius = scenario.spec.robot.radius;
    let mut required = radius + navigator.params.prune_margin;
    if refine.enabled {
        let field = DistanceField::new(known).with_discs(discs);
        // The full margin, else half of it, else just the radius and a hair;
        // and when the planner's corridor holds none (its path squeezes the
        // disc through a gap as wide as the robot), the same over the whole
        // map before the path as planned.
        // Then, when asked (`finer`), the same with the lattice step halved.
        'corridors: for halvings in 0..=refine.finer {
            let here = RefineParams {
                step: refine.step / f64::from(1u32 << halvings),
                ..refine.clone()
            };
            let anywhere = RefineParams {
                corridor: f64::INFINITY,
                ..here.clone()
            };
            for params in [&here, &anywhere] {
                for m in [refine.margin, 0.5 * refine.margin, 0.02] {
                    let route =
                        corridor_route(known, (&field, discs), &pts, radius + m, radius, params);
                    if let Some(route) = route {
                        pts = route;
                        required = radius + m;
                        break 'corridors;
                    }
                }
            }
        }
    }
    if navigator.params.prune {
        pts = crate::nav::prune_path_discs(
            known,
            discs,
            &pts,
            required,
            navigator.params.prune_window,
        );
    }
    // A start on the goal: refinement may collapse the route to one point;
    // the robot's path is still the start and the goal.
    if pts.len() < 2 {
        pts = vec![scenario.start(), scenario.goal()];
    }
    pts
}
