//! Labels of a world: whether it is drivable, the known-future yardstick
//! along the route `navigate` would track, and the oracle: a time-expanded
//! A* for the robot disc that knows every mover's future and may leave the
//! route.
//!
//! The oracle searches (node, time) on a square lattice of spacing `h` (half
//! a map cell, at most the robot radius) anchored at the start. Time runs in
//! ticks of `h / (5 v_max)`: a straight move takes 5 ticks, a diagonal one 7
//! (so at most 1.02 v_max), waiting in place 5. A move is allowed when the
//! robot disc at both nodes and at their midpoint keeps off every blocked
//! cell (known or not), the map's edge and every static disc, and when, at
//! every tick of the move, the disc at the nearer of its two nodes keeps off
//! every mover. The robot may start at full speed, turn on the spot and stop
//! at once: the oracle's time is what no navigator under the speed limit
//! beats by more than the lattice's error, and "not winnable" means that not
//! even such a robot reaches the goal within the time limit.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::grid::Point;
use crate::grid::distance::DistanceField;
use crate::scenario::Scenario;

/// Ticks of a straight move.
const STRAIGHT: u32 = 5;
/// Ticks of a diagonal move.
const DIAGONAL: u32 = 7;
/// Largest (node, tick) space the oracle searches, in states.
pub const MAX_STATES: u64 = 400_000_000;

/// The labels of one world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Labels {
    /// Start and goal free and a route for the robot disc past every static
    /// obstacle, known or not.
    pub drivable: bool,
    /// The length of that route on the oracle's lattice, metres.
    pub route_m: Option<f64>,
    /// The known-future yardstick along the A* route `navigate` would
    /// track ([`crate::combos::known_future_time`]), seconds; `None` when no
    /// drive along it wins.
    pub yardstick_s: Option<f64>,
    /// The oracle's best time, seconds; `None`: not winnable.
    pub oracle_s: Option<f64>,
    /// (node, time) states the oracle expanded.
    pub oracle_expanded: u64,
}

/// The lattice of a scenario.
struct Lattice {
    origin: Point,
    h: f64,
    nx: usize,
    ny: usize,
    /// Disc free of every static obstacle at the node.
    free: Vec<bool>,
    /// Per node, bit `k` of [`MOVES`]: the move is statically free.
    edges: Vec<u8>,
    goal: Vec<bool>,
    start: usize,
}

/// The eight moves: (dx, dy, ticks).
const MOVES: [(i32, i32, u32); 8] = [
    (1, 0, STRAIGHT),
    (-1, 0, STRAIGHT),
    (0, 1, STRAIGHT),
    (0, -1, STRAIGHT),
    (1, 1, DIAGONAL),
    (1, -1, DIAGONAL),
    (-1, 1, DIAGONAL),
    (-1, -1, DIAGONAL),
];

impl Lattice {
    fn new(sc: &Scenario) -> Lattice {
        let g = &sc.truth;
        let r = sc.spec.robot.radius;
        let mut h = g.resolution() / 2.0;
        if r > 0.0 {
            h = h.min(r);
        }
        let start = sc.start();
        let (x0, y0) = (g.origin().x, g.origin().y);
        let (x1, y1) = (
            x0 + g.width() as f64 * g.resolution(),
            y0 + g.height() as f64 * g.resolution(),
        );
        let i0 = ((start.x - x0) / h).floor() as i64;
        let j0 = ((start.y - y0) / h).floor() as i64;
        let origin = Point::new(start.x - i0 as f64 * h, start.y - j0 as f64 * h);
        let nx = ((x1 - origin.x) / h).floor() as usize + 1;
        let ny = ((y1 - origin.y) / h).floor() as usize + 1;
        let field = DistanceField::new(g);
        let statics: Vec<(Point, f64)> = sc
            .obstacles
            .iter()
            .filter(|o| o.is_static())
            .map(|o| (o.position_at(0.0), o.radius))
            .collect();
        let disc_free = |p: Point| {
            field.disc_is_free(g, p, r) && statics.iter().all(|(c, rc)| p.distance(*c) >= r + rc)
        };
        let at = |i: usize, j: usize| Point::new(origin.x + i as f64 * h, origin.y + j as f64 * h);
        let mut free = vec![false; nx * ny];
        let mut goal = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let p = at(i, j);
                free[j * nx + i] = disc_free(p);
                goal[j * nx + i] = p.distance(sc.goal()) <= sc.spec.goal.tolerance;
            }
        }
        let mut edges = vec![0u8; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                if !free[j * nx + i] {
                    continue;
                }
                for (k, &(dx, dy, _)) in MOVES.iter().enumerate() {
                    let (a, b) = (i as i64 + i64::from(dx), j as i64 + i64::from(dy));
                    if a < 0 || b < 0 || a >= nx as i64 || b >= ny as i64 {
                        continue;
                    }
                    let (a, b) = (a as usize, b as usize);
                    let p = at(i, j);
                    let q = at(a, b);
                    let mid = Point::new((p.x + q.x) / 2.0, (p.y + q.y) / 2.0);
                    if free[b * nx + a] && disc_free(mid) {
                        edges[j * nx + i] |= 1 << k;
                    }
                }
            }
        }
        Lattice {
            origin,
            h,
            nx,
            ny,
            free,
            edges,
            goal,
            start: j0 as usize * nx + i0 as usize,
        }
    }

    fn point(&self, n: usize) -> Point {
        Point::new(
            self.origin.x + (n % self.nx) as f64 * self.h,
            self.origin.y + (n / self.nx) as f64 * self.h,
        )
    }

    /// Static ticks from every node to the goal disc (Dijkstra from the
    /// goal nodes; the moves are symmetric), `u32::MAX` where none.
    fn cost_to_goal(&self) -> Vec<u32> {
        let mut dist = vec![u32::MAX; self.free.len()];
        let mut heap = BinaryHeap::new();
        for (n, d) in dist.iter_mut().enumerate() {
            if self.goal[n] && self.free[n] {
                *d = 0;
                heap.push(Reverse((0u32, n)));
            }
        }
        while let Some(Reverse((d, n))) = heap.pop() {
            if d > dist[n] {
                continue;
            }
            for (k, &(_, _, ticks)) in MOVES.iter().enumerate() {
                if self.edges[n] & (1 << k) == 0 {
                    continue;
                }
                let m = self.step(n, k);
                if d + ticks < dist[m] {
                    dist[m] = d + ticks;
                    heap.push(Reverse((d + ticks, m)));
                }
            }
        }
        dist
    }

    fn step(&self, n: usize, k: usize) -> usize {
        let (dx, dy, _) = MOVES[k];
        let i = (n % self.nx) as i64 + i64::from(dx);
        let j = (n / self.nx) as i64 + i64::from(dy);
        j as usize * self.nx + i as usize
    }
}

/// Whether the world is drivable, with the lattice route's length: start
/// and goal free for the robot disc and a static route between them.
pub fn drivable(sc: &Scenario) -> Labels {
    let lat = Lattice::new(sc);
    let mut labels = Labels {
        drivable: false,
        route_m: None,
        yardstick_s: None,
        oracle_s: None,
        oracle_expanded: 0,
    };
    let goal_free = (0..lat.free.len()).any(|n| lat.goal[n] && lat.free[n]);
    if !lat.free[lat.start] || !goal_free {
        return labels;
    }
    // Dijkstra in ticks (5 straight, 7 diagonal).
    let mut dist = vec![u32::MAX; lat.free.len()];
    let mut heap = BinaryHeap::new();
    dist[lat.start] = 0;
    heap.push(Reverse((0u32, lat.start)));
    while let Some(Reverse((d, n))) = heap.pop() {
        if d > dist[n] {
            continue;
        }
        if lat.goal[n] {
            labels.drivable = true;
            labels.route_m = Some(f64::from(d) * lat.h / f64::from(STRAIGHT));
            return labels;
        }
        for (k, &(_, _, ticks)) in MOVES.iter().enumerate() {
            if lat.edges[n] & (1 << k) == 0 {
                continue;
            }
            let m = lat.step(n, k);
            if d + ticks < dist[m] {
                dist[m] = d + ticks;
                heap.push(Reverse((d + ticks, m)));
            }
        }
    }
    labels
}

/// A bit set over (tick, node).
struct Bits {
    words: Vec<u64>,
    nodes: usize,
}

impl Bits {
    fn new(ticks: usize, nodes: usize) -> Bits {
        Bits {
            words: vec![0; (ticks * nodes).div_ceil(64)],
            nodes,
        }
    }
    fn get(&self, t: usize, n: usize) -> bool {
        let i = t * self.nodes + n;
        self.words[i / 64] >> (i % 64) & 1 == 1
    }
    fn set(&mut self, t: usize, n: usize) {
        let i = t * self.nodes + n;
        self.words[i / 64] |= 1 << (i % 64);
    }
}

/// The oracle's best time on `sc` (module docs) and the states it expanded;
/// an error (field `oracle`) when the search space is over [`MAX_STATES`].
pub fn oracle_time(sc: &Scenario) -> Result<(Option<f64>, u64)> {
    let lat = Lattice::new(sc);
    let vmax = sc.spec.robot.max_speed;
    let tick = lat.h / (f64::from(STRAIGHT) * vmax);
    let last = (sc.spec.sim.time_limit / tick + 1e-9).floor() as usize;
    let nodes = lat.nx * lat.ny;
    let states = (last as u64 + 1) * nodes as u64;
    if states > MAX_STATES {
        return Err(Error::bad_input(format!(
            "the oracle's search would hold {states} (node, time) states, more than {MAX_STATES}: a large map or a long time limit"
        ))
        .with_field("oracle"));
    }
    if !lat.free[lat.start] {
        return Ok((None, 0));
    }
    // Where the movers are, tick by tick.
    let r = sc.spec.robot.radius;
    let movers: Vec<&crate::sim::Obstacle> =
        sc.obstacles.iter().filter(|o| !o.is_static()).collect();
    let mut taken = Bits::new(last + 1, nodes);
    for t in 0..=last {
        let time = t as f64 * tick;
        for o in &movers {
            let c = o.position_at(time);
            let reach = r + o.radius;
            let (ci, cj) = ((c.x - lat.origin.x) / lat.h, (c.y - lat.origin.y) / lat.h);
            let span = (reach / lat.h).ceil() + 1.0;
            let (ilo, ihi) = ((ci - span).floor().max(0.0), (ci + span).ceil());
            let (jlo, jhi) = ((cj - span).floor().max(0.0), (cj + span).ceil());
            if !(ilo.is_finite() && jlo.is_finite()) {
                continue;
            }
            let ihi = (ihi.max(0.0) as usize).min(lat.nx - 1);
            let jhi = (jhi.max(0.0) as usize).min(lat.ny - 1);
            for j in jlo as usize..=jhi {
                for i in ilo as usize..=ihi {
                    let n = j * lat.nx + i;
                    if lat.point(n).distance(c) < reach {
                        taken.set(t, n);
                    }
                }
            }
        }
    }
    if taken.get(0, lat.start) {
        return Ok((None, 0));
    }
    // The static lattice distance to the goal disc in ticks: movers only
    // add to it, so it is an admissible heuristic (and unreachable nodes
    // are never entered).
    let heuristic = lat.cost_to_goal();
    if heuristic[lat.start] == u32::MAX {
        return Ok((None, 0));
    }
    let mut seen = Bits::new(last + 1, nodes);
    let mut heap = BinaryHeap::new();
    heap.push(Reverse((heuristic[lat.start], 0u32, lat.start)));
    let mut expanded = 0u64;
    let moves = MOVES
        .iter()
        .enumerate()
        .map(|(k, &(_, _, t))| (Some(k), t))
        .chain(std::iter::once((None, STRAIGHT)));
    let moves: Vec<(Option<usize>, u32)> = moves.collect();
    while let Some(Reverse((_, g, n))) = heap.pop() {
        let gt = g as usize;
        if seen.get(gt, n) {
            continue;
        }
        seen.set(gt, n);
        expanded += 1;
        if lat.goal[n] {
            return Ok((Some(f64::from(g) * tick), expanded));
        }
        for &(k, ticks) in &moves {
            let m = match k {
                Some(k) if lat.edges[n] & (1 << k) != 0 => lat.step(n, k),
                Some(_) => continue,
                None => n,
            };
            let arrive = gt + ticks as usize;
            if heuristic[m] == u32::MAX
                || arrive + heuristic[m] as usize > last
                || seen.get(arrive, m)
            {
                continue;
            }
            let half = ticks as usize / 2;
            let blocked =
                (1..=ticks as usize).any(|s| taken.get(gt + s, if s <= half { n } else { m }));
            if !blocked {
                heap.push(Reverse((arrive as u32 + heuristic[m], arrive as u32, m)));
            }
        }
    }
    Ok((None, expanded))
}

/// Every label of `sc`: drivable, the yardstick and the oracle.
pub fn label(sc: &Scenario) -> Result<Labels> {
    let mut labels = drivable(sc);
    let nav = crate::nav::Navigator::default();
    if let Some(route) = crate::combos::astar_route(sc, &nav)? {
        labels.yardstick_s = match crate::combos::known_future_time(sc, &route, &nav) {
            Ok(t) => t,
            Err(e) if e.field() == Some("yardstick") => None,
            Err(e) => return Err(e),
        };
    }
    if labels.drivable {
        let (t, expanded) = oracle_time(sc)?;
        labels.oracle_s = t;
        labels.oracle_expanded = expanded;
    }
    Ok(labels)
}
