//! Particle swarm optimisation over waypoints: the project's stand-in for the PSO
//! global planner of the paper's "\[27\]" (equations.md, section 6), whose formulas are
//! not at hand. It keeps the four ingredients that citation names: a modified
//! velocity update with an inertia-weight schedule, a particle initialisation, and
//! an escape from local optima. Every choice is documented in `docs/algorithms.md`,
//! section "PSO".
//!
//! * **Encoding.** A particle is `K` intermediate waypoints in continuous grid units
//!   (x = column, y = row from the top), `2K` coordinates in `[0, W] x [0, H]`.
//! * **Decoding.** Each waypoint is snapped to a free cell of the start's
//!   8-connected component (its own cell if it is in it, else the nearest one by a
//!   breadth-first search over the grid); the path is start, the snapped
//!   waypoints, goal, consecutive repeats dropped. Every vertex is a cell centre.
//! * **Fitness.** Length of the decoded path plus `collision_penalty` per blocked
//!   cell its segments meet, counted exactly under the closed-square rule
//!   (touching an edge or a corner is meeting). A particle is *feasible* when it
//!   meets none: then every segment is in line of sight and the path is usable.
//! * **Update.** `v <- w(t) v + c1 r1 (p - x) + c2 r2 (g - x)` per coordinate with
//!   fresh uniform `r1, r2`, `w(t)` falling linearly from `w_max` to `w_min`, each
//!   coordinate clamped to `v_max` times the map's width or height; positions that
//!   leave the map are put back on its border with that velocity coordinate zeroed.
//! * **Initialisation.** Particle 0 lies on the straight start-goal line; the first
//!   half of the rest are arcs bowing to either side of that line; the others are
//!   uniform over the map with their waypoints ordered along the start-goal
//!   direction.
//! * **Escape.** After `stagnation` iterations without improvement of the swarm's
//!   best, the worst `reinit_fraction` of the particles (by personal best) are
//!   re-initialised (arcs, uniform, or perturbations of the swarm's best, in turn)
//!   and forget their personal bests.
//! * **Result.** Candidates: the swarm's best decoded path, the shortest feasible
//!   decoding seen, and the `finalists` best personal bests. In each, a segment
//!   that is not in line of sight is replaced by an 8-connected shortest path (A*,
//!   no corner cutting), which always exists because every vertex lies in the
//!   start's component; each is pruned by greedy line of sight (by galloping
//!   line of sight beyond [`GREEDY_MAX_NODES`](crate::global::prune::GREEDY_MAX_NODES)
//!   nodes, [`los_prune`]); the shortest wins.
//!   So `found` is true exactly when the goal is reachable, which a flood fill
//!   decides before the swarm starts.
//! * **Size limit.** A map of more than [`PSO_MAX_CELLS`] cells is refused with
//!   a bad-input error naming its size and the limit (exit status 2 on the
//!   command line): see there.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, VecDeque};

use rand::RngExt;

use crate::error::Result;
use crate::global::prune::los_prune;
use crate::global::{GlobalPlanner, Plan, PsoParams, check_endpoints};
use crate::grid::{Cell, Grid, line_of_sight};
use crate::rng::{ProjectRng, rng_from_seed};

/// The largest map, in cells, the PSO planner plans on: 1,048,576
/// (1,024 x 1,024). Its cost grows faster than the map (`docs/performance.md`:
/// 4.3 s on a 1,024 x 1,024 random map, 31 s at 2,048 x 2,048; 13 s on a
/// 1,025 maze, 58 s and 292 MB at 2,049, with a route twice the optimum,
/// since 4 waypoints cannot follow a maze); on larger maps `plan` refuses
/// rather than run for a minute into a poor answer.
pub const PSO_MAX_CELLS: usize = 1 << 20;

/// The particle swarm planner (`pso`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pso {
    /// The swarm's parameters.
    pub params: PsoParams,
}

impl Pso {
    /// A planner with the given parameters, checked with [`PsoParams::validate`].
    pub fn new(params: PsoParams) -> Result<Self> {
        params.validate()?;
        Ok(Pso { params })
    }
}

impl GlobalPlanner for Pso {
    fn name(&self) -> &'static str {
        "pso"
    }

    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, seed: u64) -> Result<Plan> {
        self.params.validate()?;
        let cells = grid.width() * grid.height();
        if cells > PSO_MAX_CELLS {
            return Err(crate::error::Error::bad_input(format!(
                "pso plans on maps of at most {PSO_MAX_CELLS} cells (1024 x 1024); this map is {} x {} = {cells} cells: use astar, theta-star, aco or iaco",
                grid.width(),
                grid.height()
            )));
        }
        check_endpoints(grid, start, goal)?;
        let component = crate::global::component(grid, start);
        if !component[grid.index(goal)] {
            return Ok(Plan {
                iterations: Some(0),
                ..Plan::not_found()
            });
        }
        if start == goal {
            return Ok(Plan {
                iterations: Some(0),
                explored: vec![start],
                ..Plan::from_path(vec![start])
            });
        }
        let swarm = Swarm::new(grid, &component, start, goal, &self.params);
        Ok(swarm.run(seed))
    }
}

/// For every cell, a cell of `component` near it: itself when it is in the
/// component, else the first one a multi-source breadth-first search (4-connected,
/// over blocked and free cells alike) reaches it from. `component` is not empty.
fn snap_table(grid: &Grid, component: &[bool]) -> Vec<u32> {
    let n = component.len();
    let mut snap = vec![u32::MAX; n];
    let mut queue = VecDeque::new();
    for (i, &inside) in component.iter().enumerate() {
        if inside {
            snap[i] = i as u32;
            queue.push_back(i);
        }
    }
    while let Some(i) = queue.pop_front() {
        let c = grid.cell_of(i);
        for (dx, dy) in [(1, 0), (0, 1), (-1, 0), (0, -1)] {
            let m = Cell::new(c.x + dx, c.y + dy);
            if grid.contains(m) {
                let j = grid.index(m);
                if snap[j] == u32::MAX {
                    snap[j] = snap[i];
                    queue.push_back(j);
                }
            }
        }
    }
    snap
}

/// Visits every cell whose closed square the segment between the centres of `a`
/// and `b` meets (each once), in the exact doubled-coordinate arithmetic of
/// [`line_of_sight`]. Both cells are on the map, so every visited cell is.
fn for_each_cell_met(a: Cell, b: Cell, mut visit: impl FnMut(Cell)) {
    let (a, b) = if a.x <= b.x { (a, b) } else { (b, a) };
    let ax = 2 * i64::from(a.x) + 1;
    let ay = 2 * i64::from(a.y) + 1;
    let bx = 2 * i64::from(b.x) + 1;
    let by = 2 * i64::from(b.y) + 1;
    let dx = bx - ax;
    let dy = by - ay;
    if dx == 0 {
        let (lo, hi) = if a.y <= b.y { (a.y, b.y) } else { (b.y, a.y) };
        for y in lo..=hi {
            visit(Cell::new(a.x, y));
        }
        return;
    }
    for cx in a.x..=b.x {
        let x0 = ax.max(2 * i64::from(cx));
        let x1 = bx.min(2 * i64::from(cx) + 2);
        let n0 = ay * dx + (x0 - ax) * dy;
        let n1 = ay * dx + (x1 - ax) * dy;
        let (nlo, nhi) = if n0 <= n1 { (n0, n1) } else { (n1, n0) };
        let ylo = -(-(nlo - 2 * dx)).div_euclid(2 * dx);
        let yhi = nhi.div_euclid(2 * dx);
        for cy in ylo..=yhi {
            visit(Cell::new(cx, cy as i32));
        }
    }
}

/// Number of blocked cells the segment between the centres of `a` and `b` meets;
/// the free ones are marked in `explored`.
fn blocked_met(grid: &Grid, a: Cell, b: Cell, explored: &mut [bool]) -> usize {
    let mut blocked = 0;
    for_each_cell_met(a, b, |c| {
        if grid.is_blocked(c) {
            blocked += 1;
        } else {
            explored[grid.index(c)] = true;
        }
    });
    blocked
}

/// An entry of the A* open list: smallest `f` first, ties by larger `g`.
#[derive(PartialEq)]
struct Open {
    f: f64,
    g: f64,
    index: usize,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| self.g.total_cmp(&other.g))
            .then_with(|| other.index.cmp(&self.index))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// An 8-connected shortest path (no corner cutting) from `a` to `b`, both
/// included, by A* with the octile heuristic; `None` when `b` is unreachable.
fn octile_path(grid: &Grid, a: Cell, b: Cell) -> Option<Vec<Cell>> {
    let n = grid.width() * grid.height();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let mut open = BinaryHeap::new();
    let (ia, ib) = (grid.index(a), grid.index(b));
    g[ia] = 0.0;
    open.push(Open {
        f: a.octile(b),
        g: 0.0,
        index: ia,
    });
    while let Some(Open { index, g: gi, .. }) = open.pop() {
        if closed[index] {
            continue;
        }
        closed[index] = true;
        if index == ib {
            let mut path = vec![b];
            let mut i = ib;
            while i != ia {
                i = parent[i];
                path.push(grid.cell_of(i));
            }
            path.reverse();
            return Some(path);
        }
        let c = grid.cell_of(index);
        for (m, step) in grid.neighbours(c) {
            let j = grid.index(m);
            let gj = gi + step;
            if !closed[j] && gj < g[j] {
                g[j] = gj;
                parent[j] = index;
                open.push(Open {
                    f: gj + m.octile(b),
                    g: gj,
                    index: j,
                });
            }
        }
    }
    None
}

/// The search state of one planning query.
struct Swarm<'a> {
    grid: &'a Grid,
    snap: Vec<u32>,
    start: Cell,
    goal: Cell,
    params: &'a PsoParams,
    /// Map extent per coordinate parity: (width, height) as floats.
    extent: (f64, f64),
    explored: Vec<bool>,
    /// Repair detours already computed, by (from, to): the finalists share most
    /// of their segments.
    detours: HashMap<(Cell, Cell), Option<Vec<Cell>>>,
}

/// One evaluated decoding of a particle.
struct Evaluation {
    fitness: f64,
    length: f64,
    feasible: bool,
}

impl<'a> Swarm<'a> {
    fn new(
        grid: &'a Grid,
        component: &[bool],
        start: Cell,
        goal: Cell,
        params: &'a PsoParams,
    ) -> Self {
        Swarm {
            grid,
            snap: snap_table(grid, component),
            start,
            goal,
            params,
            extent: (grid.width() as f64, grid.height() as f64),
            explored: vec![false; component.len()],
            detours: HashMap::new(),
        }
    }

    /// The cell of `component` a continuous waypoint decodes to.
    fn snap_point(&self, x: f64, y: f64) -> Cell {
        let cx = (x.floor().max(0.0) as usize).min(self.grid.width() - 1);
        let cy = (y.floor().max(0.0) as usize).min(self.grid.height() - 1);
        let i = cy * self.grid.width() + cx;
        self.grid.cell_of(self.snap[i] as usize)
    }

    /// The decoded path of a position: start, snapped waypoints, goal.
    fn decode(&self, pos: &[f64], out: &mut Vec<Cell>) {
        out.clear();
        out.push(self.start);
        for w in pos.chunks_exact(2) {
            let c = self.snap_point(w[0], w[1]);
            if out.last() != Some(&c) {
                out.push(c);
            }
        }
        if out.last() != Some(&self.goal) {
            out.push(self.goal);
        }
    }

    fn evaluate(&mut self, pos: &[f64], scratch: &mut Vec<Cell>) -> Evaluation {
        self.decode(pos, scratch);
        let mut length = 0.0;
        let mut blocked = 0;
        for w in scratch.windows(2) {
            length += w[0].distance(w[1]);
            blocked += blocked_met(self.grid, w[0], w[1], &mut self.explored);
        }
        Evaluation {
            fitness: length + self.params.collision_penalty * blocked as f64,
            length,
            feasible: blocked == 0,
        }
    }

    /// Velocity clamp of coordinate `d`.
    fn v_limit(&self, d: usize) -> f64 {
        self.params.v_max * self.upper(d)
    }

    /// Upper bound of coordinate `d` (lower bound 0).
    fn upper(&self, d: usize) -> f64 {
        if d.is_multiple_of(2) {
            self.extent.0
        } else {
            self.extent.1
        }
    }

    /// An arc from start to goal bowing to a random side of the straight line.
    fn init_arc(&self, rng: &mut ProjectRng, pos: &mut [f64]) {
        let (sx, sy) = self.start.centre();
        let (gx, gy) = self.goal.centre();
        let (dx, dy) = (gx - sx, gy - sy);
        let len = dx.hypot(dy).max(1e-9);
        let (nx, ny) = (-dy / len, dx / len);
        let spread = (0.5 * len).max(2.0);
        let bow = (2.0 * rng.random::<f64>() - 1.0) * spread;
        let k = pos.len() / 2;
        for (i, w) in pos.chunks_exact_mut(2).enumerate() {
            let t = (i + 1) as f64 / (k + 1) as f64;
            let along = t + (rng.random::<f64>() - 0.5) * 0.5 / (k + 1) as f64;
            let off = bow * (std::f64::consts::PI * t).sin()
                + (2.0 * rng.random::<f64>() - 1.0) * 0.25 * spread;
            w[0] = sx + along * dx + off * nx;
            w[1] = sy + along * dy + off * ny;
        }
        self.clamp_position(pos);
    }

    /// Waypoints uniform over the map, ordered along the start-goal direction.
    fn init_uniform(&self, rng: &mut ProjectRng, pos: &mut [f64]) {
        let (sx, sy) = self.start.centre();
        let (gx, gy) = self.goal.centre();
        let (dx, dy) = (gx - sx, gy - sy);
        let mut pts: Vec<(f64, f64)> = (0..pos.len() / 2)
            .map(|_| {
                (
                    rng.random::<f64>() * self.extent.0,
                    rng.random::<f64>() * self.extent.1,
                )
            })
            .collect();
        pts.sort_by(|p, q| {
            let a = (p.0 - sx) * dx + (p.1 - sy) * dy;
            let b = (q.0 - sx) * dx + (q.1 - sy) * dy;
            a.total_cmp(&b)
        });
        for (w, p) in pos.chunks_exact_mut(2).zip(pts) {
            w[0] = p.0;
            w[1] = p.1;
        }
    }

    /// The swarm's best moved by up to 15% of the map per coordinate.
    fn init_perturbed(&self, rng: &mut ProjectRng, best: &[f64], pos: &mut [f64]) {
        for (d, (x, &b)) in pos.iter_mut().zip(best).enumerate() {
            *x = b + (2.0 * rng.random::<f64>() - 1.0) * 0.15 * self.upper(d);
        }
        self.clamp_position(pos);
    }

    fn clamp_position(&self, pos: &mut [f64]) {
        for (d, x) in pos.iter_mut().enumerate() {
            *x = x.clamp(0.0, self.upper(d));
        }
    }

    fn random_velocity(&self, rng: &mut ProjectRng, vel: &mut [f64]) {
        for (d, v) in vel.iter_mut().enumerate() {
            *v = (2.0 * rng.random::<f64>() - 1.0) * 0.25 * self.v_limit(d);
        }
    }

    /// The decoded path of `pos` with every segment that is not in line of sight
    /// replaced by an 8-connected shortest path; `None` if one does not exist.
    fn repaired(&mut self, pos: &[f64]) -> Option<Vec<Cell>> {
        let mut best = Vec::new();
        self.decode(pos, &mut best);
        let mut path = vec![self.start];
        for w in best.windows(2) {
            if line_of_sight(self.grid, w[0], w[1]) {
                path.push(w[1]);
            } else {
                let grid = self.grid;
                let detour = self
                    .detours
                    .entry((w[0], w[1]))
                    .or_insert_with(|| octile_path(grid, w[0], w[1]))
                    .as_ref()?;
                for &c in &detour[1..] {
                    self.explored[self.grid.index(c)] = true;
                }
                path.extend_from_slice(&detour[1..]);
            }
        }
        Some(path)
    }

    /// The initial positions and velocities of `n` particles of `dims`
    /// coordinates: particle 0 evenly spaced on the straight line and at
    /// rest, about half the others on arcs, the rest uniform.
    fn initial_swarm(&self, rng: &mut ProjectRng, n: usize, dims: usize) -> (Vec<f64>, Vec<f64>) {
        let p = self.params;
        let mut pos = vec![0.0; n * dims];
        let mut vel = vec![0.0; n * dims];
        let (sx, sy) = self.start.centre();
        let (gx, gy) = self.goal.centre();
        for (i, w) in pos[..dims].chunks_exact_mut(2).enumerate() {
            let t = (i + 1) as f64 / (p.waypoints + 1) as f64;
            w[0] = sx + t * (gx - sx);
            w[1] = sy + t * (gy - sy);
        }
        let arcs = 1 + (n - 1).div_ceil(2);
        for i in 1..n {
            let slot = &mut pos[i * dims..(i + 1) * dims];
            if i < arcs {
                self.init_arc(rng, slot);
            } else {
                self.init_uniform(rng, slot);
            }
            self.random_velocity(rng, &mut vel[i * dims..(i + 1) * dims]);
        }
        (pos, vel)
    }

    /// Escape from stagnation: re-initialises the worst personal bests (a
    /// third each on arcs, uniform, and around the swarm's best).
    fn reinit_worst(&self, rng: &mut ProjectRng, state: &mut Particles, order: &mut Vec<usize>) {
        let (n, dims) = (state.n, state.dims);
        let count = ((self.params.reinit_fraction * n as f64).floor() as usize).min(n);
        order.clear();
        order.extend(0..n);
        order.sort_by(|&a, &b| {
            state.pbest_fit[b]
                .total_cmp(&state.pbest_fit[a])
                .then(a.cmp(&b))
        });
        for (r, &i) in order.iter().take(count).enumerate() {
            let slot = &mut state.pos[i * dims..(i + 1) * dims];
            match r % 3 {
                0 => self.init_arc(rng, slot),
                1 => self.init_uniform(rng, slot),
                _ => self.init_perturbed(rng, &state.gbest, slot),
            }
            self.random_velocity(rng, &mut state.vel[i * dims..(i + 1) * dims]);
            state.pbest_fit[i] = f64::INFINITY;
            state.pbest[i * dims..(i + 1) * dims].copy_from_slice(slot);
        }
    }

    /// The velocity and position update of iteration `t`, with the linear
    /// inertia schedule.
    fn move_swarm(&self, rng: &mut ProjectRng, state: &mut Particles, t: usize) {
        let p = self.params;
        let w = if p.iterations > 1 {
            p.w_max - (p.w_max - p.w_min) * (t - 1) as f64 / (p.iterations - 1) as f64
        } else {
            p.w_max
        };
        let (n, dims) = (state.n, state.dims);
        let Particles {
            pos,
            vel,
            pbest,
            gbest,
            ..
        } = state;
        for i in 0..n {
            for (d, &gd) in gbest.iter().enumerate() {
                let k = i * dims + d;
                let r1 = rng.random::<f64>();
                let r2 = rng.random::<f64>();
                let lim = self.v_limit(d);
                let v = w * vel[k] + p.c1 * r1 * (pbest[k] - pos[k]) + p.c2 * r2 * (gd - pos[k]);
                let mut v = v.clamp(-lim, lim);
                let mut x = pos[k] + v;
                let hi = self.upper(d);
                if x < 0.0 || x > hi {
                    x = x.clamp(0.0, hi);
                    v = 0.0;
                }
                vel[k] = v;
                pos[k] = x;
            }
        }
    }

    /// The result: the swarm's best decoding, repaired where needed, the
    /// shortest feasible decoding seen, and the `finalists` best personal
    /// bests, all pruned; the shortest wins. `None` when the swarm's best
    /// cannot be repaired.
    fn final_path(
        &mut self,
        state: &Particles,
        best_feasible: Option<&[f64]>,
        order: &mut Vec<usize>,
    ) -> Option<Vec<Cell>> {
        let (n, dims) = (state.n, state.dims);
        let mut path = los_prune(self.grid, &self.repaired(&state.gbest)?);
        if let Some(x) = best_feasible {
            let mut cand = Vec::new();
            self.decode(x, &mut cand);
            let cand = los_prune(self.grid, &cand);
            if crate::grid::path_length(&cand) < crate::grid::path_length(&path) - 1e-12 {
                path = cand;
            }
        }
        // The fitness only estimates the repaired length: repair and prune the
        // `finalists` best personal bests too, and keep the shortest result.
        order.clear();
        order.extend((0..n).filter(|&i| state.pbest_fit[i].is_finite()));
        order.sort_by(|&a, &b| {
            state.pbest_fit[a]
                .total_cmp(&state.pbest_fit[b])
                .then(a.cmp(&b))
        });
        for &i in order.iter().take(self.params.finalists) {
            let x = state.pbest[i * dims..(i + 1) * dims].to_vec();
            if let Some(cand) = self.repaired(&x) {
                let cand = los_prune(self.grid, &cand);
                if crate::grid::path_length(&cand) < crate::grid::path_length(&path) - 1e-12 {
                    path = cand;
                }
            }
        }
        Some(path)
    }

    fn run(mut self, seed: u64) -> Plan {
        let p = self.params;
        let mut rng = rng_from_seed(seed);
        let n = p.particles;
        let dims = 2 * p.waypoints;
        let (pos, vel) = self.initial_swarm(&mut rng, n, dims);
        let mut state = Particles {
            n,
            dims,
            pbest: pos.clone(),
            pbest_fit: vec![f64::INFINITY; n],
            gbest: pos[..dims].to_vec(),
            gbest_fit: f64::INFINITY,
            pos,
            vel,
        };
        // The shortest feasible decoding seen: with penalties, the best fitness
        // can belong to an infeasible particle whose repair is longer.
        let mut best_feasible: Option<(f64, Vec<f64>)> = None;
        let mut converged_at = None;
        let mut since_improvement = 0;
        let mut best_per_iteration = Vec::with_capacity(p.iterations);
        let mut mean_per_iteration = Vec::with_capacity(p.iterations);
        let mut scratch = Vec::with_capacity(p.waypoints + 2);
        let mut order: Vec<usize> = Vec::with_capacity(n);

        for t in 1..=p.iterations {
            let mut best_len = f64::INFINITY;
            let (mut sum, mut feasible) = (0.0, 0usize);
            let mut improved = false;
            for i in 0..n {
                let x = &state.pos[i * dims..(i + 1) * dims];
                let e = self.evaluate(x, &mut scratch);
                if e.feasible {
                    if best_feasible.as_ref().is_none_or(|b| e.length < b.0) {
                        best_feasible = Some((e.length, x.to_vec()));
                    }
                    best_len = best_len.min(e.length);
                    sum += e.length;
                    feasible += 1;
                }
                if e.fitness < state.pbest_fit[i] {
                    state.pbest_fit[i] = e.fitness;
                    state.pbest[i * dims..(i + 1) * dims].copy_from_slice(x);
                }
                if e.fitness < state.gbest_fit - 1e-12 {
                    state.gbest_fit = e.fitness;
                    state.gbest.copy_from_slice(x);
                    improved = true;
                }
            }
            best_per_iteration.push(best_len);
            mean_per_iteration.push(if feasible > 0 {
                sum / feasible as f64
            } else {
                f64::INFINITY
            });
            if improved {
                converged_at = Some(t);
                since_improvement = 0;
            } else {
                since_improvement += 1;
            }
            if t == p.iterations {
                break;
            }
            if since_improvement >= p.stagnation {
                since_improvement = 0;
                self.reinit_worst(&mut rng, &mut state, &mut order);
            }
            self.move_swarm(&mut rng, &mut state, t);
        }

        let best_feasible = best_feasible.map(|(_, x)| x);
        let Some(path) = self.final_path(&state, best_feasible.as_deref(), &mut order) else {
            // Unreachable by construction (every vertex is in the start's
            // component); kept as a guard so an impossible case is "not found".
            return Plan {
                iterations: Some(p.iterations),
                ..Plan::not_found()
            };
        };
        let explored = self
            .explored
            .iter()
            .enumerate()
            .filter(|&(_, &e)| e)
            .map(|(i, _)| self.grid.cell_of(i))
            .collect();
        Plan {
            iterations: Some(p.iterations),
            converged_at,
            best_per_iteration,
            mean_per_iteration,
            explored,
            ..Plan::from_path(path)
        }
    }
}

/// The particles' positions, velocities and bests, `dims` coordinates a
/// particle, particle-major.
struct Particles {
    n: usize,
    dims: usize,
    pos: Vec<f64>,
    vel: Vec<f64>,
    pbest: Vec<f64>,
    pbest_fit: Vec<f64>,
    gbest: Vec<f64>,
    gbest_fit: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::segment_meets_cell;

    #[test]
    fn cell_walk_matches_brute_force() {
        let g = Grid::new(7, 6).unwrap();
        for a in 0..42 {
            for b in 0..42 {
                let (ca, cb) = (g.cell_of(a), g.cell_of(b));
                let mut met = Vec::new();
                for_each_cell_met(ca, cb, |c| met.push(c));
                let n = met.len();
                met.sort();
                met.dedup();
                assert_eq!(n, met.len(), "{ca} -> {cb} visits a cell twice");
                let pa = (2 * i64::from(ca.x) + 1, 2 * i64::from(ca.y) + 1);
                let pb = (2 * i64::from(cb.x) + 1, 2 * i64::from(cb.y) + 1);
                let mut brute: Vec<Cell> = (0..42)
                    .map(|i| g.cell_of(i))
                    .filter(|&c| segment_meets_cell(pa, pb, 2, c))
                    .collect();
                brute.sort();
                assert_eq!(met, brute, "{ca} -> {cb}");
            }
        }
    }

    #[test]
    fn octile_path_is_optimal_and_prune_keeps_sight() {
        let g = Grid::from_rows(&["......", ".####.", "......"]).unwrap();
        let p = octile_path(&g, Cell::new(0, 1), Cell::new(5, 1)).unwrap();
        // No corner cutting: up, five along the top row, down.
        let expected = 7.0;
        assert!((crate::grid::path_length(&p) - expected).abs() < 1e-9);
        let q = crate::global::prune::greedy_los(&g, &p);
        assert!(q.windows(2).all(|w| line_of_sight(&g, w[0], w[1])));
        assert_eq!(q.first(), Some(&Cell::new(0, 1)));
        assert_eq!(q.last(), Some(&Cell::new(5, 1)));
        assert!(q.len() < p.len());
    }

    #[test]
    fn on_an_open_map_every_iteration_has_a_feasible_particle() {
        // No blocked cell: every decoded path is feasible, and the first
        // swarm holds the straight line from start to goal.
        let g = Grid::new(10, 10).unwrap();
        let params = PsoParams {
            iterations: 5,
            ..PsoParams::default()
        };
        let p = Pso::new(params)
            .unwrap()
            .plan(&g, Cell::new(0, 0), Cell::new(9, 9), 1)
            .unwrap();
        assert!(p.found);
        assert_eq!(p.iterations, Some(5));
        assert_eq!(p.best_per_iteration.len(), 5);
        let straight = 9.0 * std::f64::consts::SQRT_2;
        assert!((p.best_per_iteration[0] - straight).abs() < 1e-9, "{p:?}");
        assert!(p.best_per_iteration.iter().all(|&b| b >= straight - 1e-9));
        assert!(p.mean_per_iteration.iter().all(|m| m.is_finite()), "{p:?}");
        // The first swarm sets the global best: the run converged at some
        // iteration of its five.
        assert!(
            p.converged_at.is_some_and(|t| (1..=5).contains(&t)),
            "{p:?}"
        );
    }

    /// The velocity update moves the swarm: with stagnation restarts off, a
    /// swarm that never moves repeats its first iteration's figures. Around
    /// a wall the mean feasible length changes from the first iteration to
    /// the second.
    #[test]
    fn the_swarm_moves_from_its_first_places() {
        let mut rows = vec![".".repeat(20); 20];
        for row in rows.iter_mut().take(14).skip(4) {
            row.replace_range(10..11, "#");
        }
        let g = Grid::from_rows(&rows).unwrap();
        let params = PsoParams {
            iterations: 4,
            stagnation: 1000,
            ..PsoParams::default()
        };
        for seed in 0..3 {
            let p = Pso::new(params.clone())
                .unwrap()
                .plan(&g, Cell::new(2, 9), Cell::new(17, 9), seed)
                .unwrap();
            assert!(p.found);
            let m = &p.mean_per_iteration;
            assert!(m[0].is_finite() && m[1].is_finite(), "{m:?}");
            assert!((m[1] - m[0]).abs() > 0.1, "seed {seed}: {m:?}");
        }
    }

    #[test]
    fn trivial_queries_run_no_iteration() {
        let g = Grid::from_rows(&["..#..", "..#..", "..#.."]).unwrap();
        let pso = Pso::default();
        // The name the reports and the CLI's planner list carry.
        assert_eq!(pso.name(), "pso");
        // The goal beyond the wall: not found, without a swarm.
        let p = pso.plan(&g, Cell::new(0, 0), Cell::new(4, 0), 1).unwrap();
        assert!(!p.found);
        assert_eq!(p.iterations, Some(0));
        // The goal at the start: the one-cell path, the start explored.
        let p = pso.plan(&g, Cell::new(1, 1), Cell::new(1, 1), 1).unwrap();
        assert!(p.found);
        assert_eq!(p.path, vec![Cell::new(1, 1)]);
        assert_eq!(p.iterations, Some(0));
        assert_eq!(p.explored, vec![Cell::new(1, 1)]);
    }

    #[test]
    fn snap_lands_in_the_component() {
        let g = Grid::from_rows(&["..#..", "..#..", "###..", "....."]).unwrap();
        let comp = crate::global::component(&g, Cell::new(0, 0));
        let snap = snap_table(&g, &comp);
        for (i, &s) in snap.iter().enumerate() {
            assert!(comp[s as usize], "cell {} snaps outside", g.cell_of(i));
        }
        assert!(!comp[g.index(Cell::new(4, 4 - 1))]);
    }

    /// A 40 x 40 open map and its swarm's parameters.
    fn open_swarm_map() -> (Grid, PsoParams) {
        (Grid::new(40, 40).unwrap(), PsoParams::default())
    }

    /// The swarm from `start` to `goal` on `g`.
    fn swarm_between<'a>(g: &'a Grid, start: Cell, goal: Cell, params: &'a PsoParams) -> Swarm<'a> {
        Swarm::new(g, &crate::global::component(g, start), start, goal, params)
    }

    /// Arc starts spread their waypoints along the start-goal segment, in
    /// order, bowed to either side of it.
    #[test]
    fn arc_starts_follow_the_segment_and_bow_to_both_sides() {
        let (g, params) = open_swarm_map();
        let (start, goal) = (Cell::new(5, 20), Cell::new(35, 20));
        let swarm = swarm_between(&g, start, goal, &params);
        let mut rng = rng_from_seed(7);
        let mut pos = vec![0.0; 10];
        let (mut above, mut below) = (0, 0);
        for _ in 0..60 {
            swarm.init_arc(&mut rng, &mut pos);
            let xs: Vec<f64> = pos.iter().step_by(2).copied().collect();
            assert!(xs.windows(2).all(|w| w[0] < w[1]), "{xs:?}");
            assert!(xs[0] > 5.5 && xs[4] < 35.5, "{xs:?}");
            // the middle waypoint, at t = 1/2 of the bow
            if pos[5] > 20.5 {
                above += 1;
            } else {
                below += 1;
            }
        }
        assert!(above >= 10 && below >= 10, "{above} above, {below} below");
    }

    /// Uniform starts are ordered along the start-goal direction.
    #[test]
    fn uniform_starts_are_ordered_along_the_start_goal_direction() {
        let (g, params) = open_swarm_map();
        let (start, goal) = (Cell::new(2, 3), Cell::new(30, 25));
        let swarm = swarm_between(&g, start, goal, &params);
        let (sx, sy) = start.centre();
        let (dx, dy) = (28.0, 22.0);
        let mut rng = rng_from_seed(8);
        let mut pos = vec![0.0; 16];
        for _ in 0..20 {
            swarm.init_uniform(&mut rng, &mut pos);
            let key: Vec<f64> = pos
                .chunks_exact(2)
                .map(|w| (w[0] - sx) * dx + (w[1] - sy) * dy)
                .collect();
            assert!(key.windows(2).all(|k| k[0] <= k[1]), "{key:?}");
        }
    }

    /// On its own and the swarm's best, a particle keeps `w(t)` of its
    /// velocity: `w_max` at the first iteration, `w_min` at the last,
    /// linear between, and `w_max` in a run of one iteration.
    #[test]
    fn the_inertia_falls_linearly_over_the_run() {
        let (g, mut params) = open_swarm_map();
        let (start, goal) = (Cell::new(5, 20), Cell::new(35, 20));
        let comp = crate::global::component(&g, start);
        let mut rng = rng_from_seed(9);
        let (w_max, w_min) = (params.w_max, params.w_min);
        assert!(w_max > w_min + 0.1);
        for (iterations, t, w) in [
            (100, 1, w_max),
            (100, 100, w_min),
            (101, 51, 0.5 * (w_max + w_min)),
            (1, 1, w_max),
        ] {
            params.iterations = iterations;
            let swarm = Swarm::new(&g, &comp, start, goal, &params);
            let mut state = Particles {
                n: 1,
                dims: 2,
                pos: vec![20.0, 20.0],
                vel: vec![1.0, -1.0],
                pbest: vec![20.0, 20.0],
                pbest_fit: vec![50.0],
                gbest: vec![20.0, 20.0],
                gbest_fit: 50.0,
            };
            swarm.move_swarm(&mut rng, &mut state, t);
            let want = [w, -w];
            for (d, &vd) in want.iter().enumerate() {
                assert!(
                    (state.vel[d] - vd).abs() < 1e-12,
                    "{iterations} {t}: {:?}",
                    state.vel
                );
                assert!((state.pos[d] - 20.0 - vd).abs() < 1e-12, "{:?}", state.pos);
            }
        }
    }

    /// At rest on its own best, a particle moves towards the swarm's best.
    #[test]
    fn a_particle_at_rest_moves_towards_the_swarm_best() {
        let (g, params) = open_swarm_map();
        let (start, goal) = (Cell::new(5, 20), Cell::new(35, 20));
        let swarm = swarm_between(&g, start, goal, &params);
        let mut rng = rng_from_seed(9);
        for _ in 0..20 {
            let mut state = Particles {
                n: 1,
                dims: 2,
                pos: vec![20.0, 20.0],
                vel: vec![0.0, 0.0],
                pbest: vec![20.0, 20.0],
                pbest_fit: vec![50.0],
                gbest: vec![10.0, 30.0],
                gbest_fit: 40.0,
            };
            swarm.move_swarm(&mut rng, &mut state, 1);
            assert!(
                state.pos[0] < 20.0 && state.pos[1] > 20.0,
                "{:?}",
                state.pos
            );
        }
    }

    /// A particle whose step would take it past the map's edge stops on
    /// the edge (its velocity zeroed), on either side.
    #[test]
    fn a_particle_driven_past_the_edge_stops_on_it() {
        let (g, params) = open_swarm_map();
        let (start, goal) = (Cell::new(5, 20), Cell::new(35, 20));
        let swarm = swarm_between(&g, start, goal, &params);
        let (hx, hy) = (swarm.upper(0), swarm.upper(1));
        let mut rng = rng_from_seed(4);
        for (at, best) in [
            ([0.5, 0.5], [-1e6, -1e6]),
            ([hx - 0.5, hy - 0.5], [1e6, 1e6]),
        ] {
            for _ in 0..10 {
                let mut state = Particles {
                    n: 1,
                    dims: 2,
                    pos: at.to_vec(),
                    vel: vec![0.0, 0.0],
                    pbest: best.to_vec(),
                    pbest_fit: vec![50.0],
                    gbest: best.to_vec(),
                    gbest_fit: 40.0,
                };
                swarm.move_swarm(&mut rng, &mut state, 1);
                for (d, &b) in best.iter().enumerate() {
                    let edge = if b < 0.0 { 0.0 } else { swarm.upper(d) };
                    assert_eq!(state.pos[d], edge, "{d}: {:?}", state.pos);
                    assert_eq!(state.vel[d], 0.0, "{d}: {:?}", state.vel);
                }
            }
        }
    }

    /// A map of more cells than the limit is refused, whatever its
    /// shape (1025 x 1025: its width plus its height is far below it).
    #[test]
    fn a_map_beyond_the_cell_limit_is_refused() {
        let g = Grid::new(1025, 1025).unwrap();
        let e = Pso::default()
            .plan(&g, Cell::new(0, 0), Cell::new(1, 0), 1)
            .unwrap_err();
        assert!(e.to_string().contains("at most"), "{e}");
    }

    /// The first swarm: particle 0 evenly spaced on the start-goal segment
    /// and at rest, particles 1 to `(n - 1) / 2` rounded up on arcs (their
    /// waypoints within a quarter step of their places along the segment),
    /// the others uniform over the map.
    #[test]
    fn the_first_swarm_is_the_line_then_arcs_then_uniform_starts() {
        let (g, params) = open_swarm_map();
        let (start, goal) = (Cell::new(5, 20), Cell::new(35, 20));
        let swarm = swarm_between(&g, start, goal, &params);
        let (k, n) = (params.waypoints, 9);
        let dims = 2 * k;
        let (sx, gx) = (start.centre().0, goal.centre().0);
        let step = (gx - sx) / (k + 1) as f64;
        // Every waypoint within a quarter step of its place along the line.
        let on_arc = |x: &[f64]| {
            x.chunks_exact(2)
                .enumerate()
                .all(|(i, w)| (w[0] - (sx + (i + 1) as f64 * step)).abs() <= 0.25 * step + 1e-9)
        };
        let mut rng = rng_from_seed(10);
        let (mut uniform_off_arc, mut draws) = (0, 0);
        for _ in 0..20 {
            let (pos, vel) = swarm.initial_swarm(&mut rng, n, dims);
            assert_eq!((pos.len(), vel.len()), (n * dims, n * dims));
            for (i, w) in pos[..dims].chunks_exact(2).enumerate() {
                assert!((w[0] - (sx + (i + 1) as f64 * step)).abs() < 1e-12, "{w:?}");
                assert!((w[1] - 20.5).abs() < 1e-12, "{w:?}");
            }
            assert!(vel[..dims].iter().all(|&v| v == 0.0));
            for i in 1..5 {
                assert!(
                    on_arc(&pos[i * dims..(i + 1) * dims]),
                    "particle {i}: {pos:?}"
                );
            }
            for i in 5..n {
                draws += 1;
                if !on_arc(&pos[i * dims..(i + 1) * dims]) {
                    uniform_off_arc += 1;
                }
            }
        }
        // Four uniform waypoints all fall in bands of half a step (3 m of
        // 40) with a chance of about (3 / 40)^4.
        assert!(uniform_off_arc >= draws - 2, "{uniform_off_arc} of {draws}");
    }

    /// An iteration's mean length is the mean over its feasible particles:
    /// never below the iteration's shortest, and on an open map (every
    /// decoding feasible) no longer than the longest path a decoding of
    /// in-map waypoints can have.
    #[test]
    fn the_mean_length_of_an_iteration_is_at_least_its_shortest() {
        let g = Grid::new(10, 10).unwrap();
        let params = PsoParams {
            iterations: 5,
            ..PsoParams::default()
        };
        let p = Pso::new(params.clone())
            .unwrap()
            .plan(&g, Cell::new(0, 0), Cell::new(9, 9), 1)
            .unwrap();
        assert_eq!(p.mean_per_iteration.len(), 5);
        let longest = (params.waypoints + 1) as f64 * 9.0 * std::f64::consts::SQRT_2;
        for (t, (&mean, &best)) in p
            .mean_per_iteration
            .iter()
            .zip(&p.best_per_iteration)
            .enumerate()
        {
            assert!(mean >= best - 1e-9 && mean <= longest, "{t}: {mean} {best}");
        }
    }

    /// The plan is never longer than the shortest feasible decoding of any
    /// iteration, even when the swarm's best is not feasible and its repair
    /// is long. The straight line from (0, 10) to (20, 10) crosses a walled
    /// room whose only door is at the top (10, 4): with a small penalty the
    /// swarm's best stays a decoding through the room (20 long plus the
    /// penalty), repaired through the door, and with no finalists only the
    /// shortest feasible decoding, around the room's bottom, gives the plan:
    /// 24.1 to 25.5 over these seeds, where the first feasible decoding is
    /// 25.3 to 27.4 long.
    #[test]
    fn the_plan_is_no_longer_than_the_shortest_feasible_decoding() {
        let mut rows = vec![vec![b'.'; 21]; 20];
        for (r, row) in rows.iter_mut().enumerate().take(15).skip(4) {
            for (c, cell) in row.iter_mut().enumerate().take(15).skip(6) {
                if r == 4 || r == 14 || c == 6 || c == 14 {
                    *cell = b'#';
                }
            }
        }
        rows[4][10] = b'.';
        let rows: Vec<String> = rows
            .into_iter()
            .map(|r| String::from_utf8(r).unwrap())
            .collect();
        let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
        let g = Grid::from_rows(&rows).unwrap();
        let (s, t) = (Cell::new(0, 10), Cell::new(20, 10));
        let p = PsoParams {
            waypoints: 2,
            collision_penalty: 0.05,
            finalists: 0,
            ..PsoParams::default()
        };
        for seed in 0..4 {
            let plan = Pso::new(p.clone()).unwrap().plan(&g, s, t, seed).unwrap();
            assert!(plan.found, "seed {seed}");
            let shortest = plan
                .best_per_iteration
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            assert!(shortest < 26.0, "seed {seed}: {shortest}");
            assert!(
                plan.length <= shortest + 1e-9,
                "seed {seed}: plan {} against {shortest}",
                plan.length
            );
        }
    }
}
