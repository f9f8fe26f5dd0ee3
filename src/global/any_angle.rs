//! The exact any-angle shortest path between cell centres: the shortest path
//! whose vertices are cell centres and whose segments are free under the
//! closed-square rule ([`line_of_sight`]).
//!
//! The method is A* on the full visibility graph of the free cells, made
//! cheap by three exact prunings (the argument is in `docs/planners-exact.md`):
//!
//! 1. **Bound.** Theta* runs first. Its path is such a path, so its length `U`
//!    bounds the optimum; it also decides reachability (a free segment between
//!    centres crosses only free cells, in a chain that is an 8-connected path
//!    without corner cutting, so the any-angle graph and the A* graph connect
//!    the same cells). A candidate edge `u -> v` is relaxed only when
//!    `g(u) + |uv| + |v goal| <= U` (plus a rounding margin): a vertex on an
//!    optimal path always passes this test.
//! 2. **Monotone reach.** The cells met by a free segment from `u` to `v` are
//!    free and form a chain of unit steps that never moves away from `v` in x
//!    or in y. So the only candidates `v` of `u` are the cells reachable from
//!    `u` by such monotone steps through free cells, in each of the four
//!    quadrants, within the radius `U - g(u)`. They are enumerated row by row
//!    and only their line of sight is tested, exactly. The chain itself is
//!    cut at cells whose centre fails the bound by more than `sqrt 2`: a cell
//!    met by a candidate segment contains a point of it within `sqrt(2)/2` of
//!    its centre, and every point of the segment passes the bound.
//! 3. **Cost first.** A candidate is tested for line of sight only when the
//!    edge would improve it (and it is not closed).
//!
//! The heuristic is the Euclidean distance to the goal, which is consistent
//! on Euclidean edges, so a closed vertex is final and the goal's cost when
//! it is expanded is the optimum. No candidate set of "corner cells" is
//! assumed: every free cell may be a vertex.

use std::f64::consts::SQRT_2;

use crate::error::Result;
use crate::global::astar::{MoveMasks, Scratch, heap_key, key_index};
use crate::global::theta_star::{centre_distance, theta_star_search};
use crate::global::{GlobalPlanner, Plan, check_endpoints};
use crate::grid::{Cell, Grid, line_of_sight, path_length};

/// The exact any-angle planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct AnyAngle;

/// The outcome of an exact any-angle search.
#[derive(Debug, Clone, Default)]
pub struct AnyAngleResult {
    /// Waypoints from start to goal; empty when the goal is unreachable.
    pub path: Vec<Cell>,
    /// Cells expanded by the visibility-graph search, in order (the Theta*
    /// expansions when the goal is unreachable).
    pub expanded: Vec<Cell>,
    /// Length of the Theta* path that bounded the search (0 when none).
    pub theta_length: f64,
}

/// The four quadrants of the monotone reach: (x step, y step).
const QUADRANTS: [(i32, i32); 4] = [(1, 1), (-1, 1), (-1, -1), (1, -1)];

/// How an expansion finds the candidate successors of a vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Candidates {
    /// The monotone reach (every free cell a monotone chain of free cells
    /// joins to `u`), each candidate then tested by `line_of_sight`.
    Reach,
    /// The visible cells found by an octant sweep of shadow cones, each
    /// candidate then tested by `line_of_sight`.
    Sweep,
}

/// Finds the exact shortest path between cell centres with free segments.
/// `start` and `goal` must be free cells of `grid` (otherwise the path is empty).
///
/// The candidates of an expansion are found by the shadow sweep
/// (`docs/performance.md`, "The exact any-angle optimum"); the result is
/// the one of [`any_angle_reach`], path and expansions alike.
pub fn any_angle(grid: &Grid, start: Cell, goal: Cell) -> AnyAngleResult {
    search(grid, start, goal, Candidates::Sweep)
}

/// [`any_angle`] with the candidates of an expansion taken from the
/// monotone reach (the method of `docs/planners-exact.md`, step 3). It
/// relaxes the same edges in the same order, so it returns the same path
/// and expansions; it is kept as the reference the sweep is tested against
/// (`tests/any_angle_sweep.rs`) and timed against (`benches/scale.rs`).
pub fn any_angle_reach(grid: &Grid, start: Cell, goal: Cell) -> AnyAngleResult {
    search(grid, start, goal, Candidates::Reach)
}

fn search(grid: &Grid, start: Cell, goal: Cell, method: Candidates) -> AnyAngleResult {
    if grid.is_blocked(start) || grid.is_blocked(goal) {
        return AnyAngleResult::default();
    }
    if start == goal {
        return AnyAngleResult {
            path: vec![start],
            expanded: vec![start],
            theta_length: 0.0,
        };
    }
    let m = MoveMasks::new(grid);
    let mut s = Scratch::new(m.len());
    let cell = |i: usize| m.cell(i);
    let si = m.index(start);
    let gi = m.index(goal);
    if !theta_star_search(grid, &m, &mut s, start, goal) {
        return AnyAngleResult {
            path: Vec::new(),
            expanded: s.expanded.iter().map(|&i| cell(i as usize)).collect(),
            theta_length: 0.0,
        };
    }
    let theta_path = s.path_to(&m, gi);
    let bound = path_length(&theta_path);
    let limit = bound + 1e-9 * bound.max(1.0);
    seed_with_theta_labels(&m, &mut s, goal, limit);
    s.g[si] = 0.0;
    s.parent[si] = si as u32;
    s.stamp[si] = s.open;

    let mut rows = (
        Vec::with_capacity(grid.width()),
        Vec::with_capacity(grid.width()),
    );
    let mut sweep = Sweep::default();
    let mut found = false;
    while let Some(key) = s.heap.pop() {
        let i = key_index(key);
        if s.is_closed(i) {
            continue;
        }
        s.stamp[i] = s.closed;
        s.expanded.push(i as u32);
        if i == gi {
            found = true;
            break;
        }
        let gu = s.g[i];
        let e = Expansion {
            i,
            u: cell(i),
            gu,
            radius: limit - gu,
            limit,
            goal,
        };
        if e.radius <= 0.0 {
            continue;
        }
        match method {
            Candidates::Sweep => sweep_candidates(grid, &m, &mut s, &mut sweep, &e),
            Candidates::Reach => reach_candidates(grid, &m, &mut s, &e, &mut rows),
        }
    }
    let expanded = s.expanded.iter().map(|&i| cell(i as usize)).collect();
    let path = if found {
        s.path_to(&m, gi)
    } else {
        // Not reached in exact arithmetic (the Theta* path passes every
        // pruning); kept so that a rounding surprise still returns a valid path.
        theta_path
    };
    AnyAngleResult {
        path,
        expanded,
        theta_length: bound,
    }
}

/// Seeds the search with the Theta* labels: each is the cost of a real path
/// of free segments (its parent chain), so an upper bound on the optimum of
/// its cell. A* stays exact with such labels (the first open cell of an
/// optimal path still carries its optimal cost and a smaller f), and the
/// "cost first" test then rejects most candidates before their line of
/// sight is computed.
fn seed_with_theta_labels(m: &MoveMasks, s: &mut Scratch, goal: Cell, limit: f64) {
    let (theta_open, theta_closed) = (s.open, s.closed);
    s.begin();
    for j in 0..m.len() {
        if s.stamp[j] == theta_open || s.stamp[j] == theta_closed {
            let f = s.g[j] + centre_distance(m.cell(j), goal);
            if f <= limit {
                s.stamp[j] = s.open;
                s.heap.push(heap_key(f, s.g[j], j));
            }
        }
    }
}

/// The expansion of vertex `i` (cell `u`, cost `gu`): its candidates lie
/// within `radius = limit - gu` of `u`.
struct Expansion {
    i: usize,
    u: Cell,
    gu: f64,
    radius: f64,
    limit: f64,
    goal: Cell,
}

/// Opens (or lowers) cell `j` at cost `ng` through vertex `i`; `hv` is its
/// distance to the goal.
fn relax(s: &mut Scratch, i: usize, j: usize, ng: f64, hv: f64) {
    s.g[j] = ng;
    s.parent[j] = i as u32;
    s.stamp[j] = s.open;
    s.heap.push(heap_key(ng + hv, ng, j));
}

/// The candidates of an expansion found by the shadow sweep.
fn sweep_candidates(grid: &Grid, m: &MoveMasks, s: &mut Scratch, sweep: &mut Sweep, e: &Expansion) {
    let (i, u, gu, limit, goal) = (e.i, e.u, e.gu, e.limit, e.goal);
    sweep.visible(m, u, e.radius, |v, j, d2, lit| {
        // The same tests, in the same order, as the reach below.
        let ng = gu + (d2 as f64).sqrt();
        let hv = centre_distance(v, goal);
        if ng + hv > limit || s.is_closed(j) {
            return;
        }
        if s.is_open(j) && ng >= s.g[j] {
            return;
        }
        // A cell well inside a lit span is visible (see `Sweep`).
        debug_assert!(!lit || line_of_sight(grid, u, v), "{u} -> {v}");
        if !lit && !line_of_sight(grid, u, v) {
            return;
        }
        relax(s, i, j, ng, hv);
    });
}

/// The candidates of an expansion taken from the monotone reach, quadrant
/// by quadrant and row by row (`rows`: the previous and the current row's
/// reach, reused).
fn reach_candidates(
    grid: &Grid,
    m: &MoveMasks,
    s: &mut Scratch,
    e: &Expansion,
    rows: &mut (Vec<bool>, Vec<bool>),
) {
    let (i, u, gu, radius, limit, goal) = (e.i, e.u, e.gu, e.radius, e.limit, e.goal);
    let (width, height) = (grid.width(), grid.height() as i32);
    let (prev, cur) = rows;
    for (sx, sy) in QUADRANTS {
        prev.clear();
        let mut dy: i32 = 0;
        loop {
            let y = u.y + sy * dy;
            if y < 0 || y >= height || f64::from(dy) > radius {
                break;
            }
            let reach = (radius * radius - f64::from(dy) * f64::from(dy))
                .max(0.0)
                .sqrt();
            cur.clear();
            let mut any = false;
            let mut dx: i32 = 0;
            loop {
                let x = u.x + sx * dx;
                if x < 0 || x as usize >= width || f64::from(dx) > reach {
                    break;
                }
                let k = dx as usize;
                let from_left = k > 0 && cur[k - 1];
                let from_above = if dy == 0 {
                    k == 0
                } else {
                    k < prev.len() && prev[k]
                };
                if !from_left && !from_above {
                    if k >= prev.len() {
                        break;
                    }
                    cur.push(false);
                    dx += 1;
                    continue;
                }
                let v = Cell::new(x, y);
                let j = m.index(v);
                dx += 1;
                if !m.is_free(j) {
                    cur.push(false);
                    continue;
                }
                let ng = gu + ((k * k) as f64 + f64::from(dy * dy)).sqrt();
                let hv = centre_distance(v, goal);
                // A cell met by a segment u -> v of a candidate edge lies
                // within sqrt(2)/2 of a point of it, whose bound is at most
                // `limit`: cells beyond `limit + sqrt 2` carry no candidate.
                let chain = ng + hv <= limit + SQRT_2;
                cur.push(chain);
                if !chain {
                    continue;
                }
                any = true;
                // Cells on an axis belong to two quadrants: take them once.
                let own = (sx > 0 || k != 0) && (sy > 0 || dy != 0) && (k != 0 || dy != 0);
                if !own || ng + hv > limit || s.is_closed(j) {
                    continue;
                }
                if s.is_open(j) && ng >= s.g[j] {
                    continue;
                }
                if !line_of_sight(grid, u, v) {
                    continue;
                }
                relax(s, i, j, ng, hv);
            }
            if !any {
                break;
            }
            std::mem::swap(prev, cur);
            dy += 1;
        }
    }
}

/// Slack of the shadow sweep's slope arithmetic: a shadow cone is removed
/// shrunk by it and a slope is kept when it is within it of a lit span, so
/// rounding can only keep a cell (for `line_of_sight` to decide), never drop
/// one.
const SLOPE_SLACK: f64 = 1e-12;
/// A cell whose slope lies more than this inside a lit span, off the
/// diagonal, is visible without a `line_of_sight` test. The squares that can
/// meet a segment from `u` to a cell `(a, b)` with `b < a` are exactly those of
/// columns `1 .. a - 1` and rows `0 ..= c` of their column `c` (the segment
/// stays inside `u`'s square over column 0 and inside its end's square over
/// column `a`, below the diagonal and above the axis), the squares whose
/// shadows the sweep removes; the segment meets such a square exactly when
/// its slope lies in the square's shadow. A lit span's ends are shadow edges
/// moved by [`SLOPE_SLACK`] into the shadow, shadows are at least `2 / (2c + 1)`
/// wide and the slopes are rounded by about `1e-16`, so a slope more than this
/// inside a span is in no shadow.
const LIT_MARGIN: f64 = 1e-9;

/// The eight octants of the sweep: (x sign, y sign, major axis is y).
const OCTANTS: [(i32, i32, bool); 8] = [
    (1, 1, false),
    (1, 1, true),
    (-1, 1, false),
    (-1, 1, true),
    (-1, -1, false),
    (-1, -1, true),
    (1, -1, false),
    (1, -1, true),
];

/// The shadow sweep: the free cells visible from a cell centre, found
/// octant by octant and column by column (recursive shadow casting, without
/// the recursion).
///
/// In an octant a cell is `(a, b)` steps from `u` along the major and the
/// minor axis, `0 <= b <= a`, its slope `b / a`. Seen from `u`'s centre, a
/// blocked square `(c, r)` (or a square off the map, which is blocked) with
/// `c >= 1` covers the closed slope interval `[(2r - 1) / (2c + 1),
/// (2r + 1) / (2c - 1)]` (`[-1 / (2c - 1), ...]` for `r = 0`), and a segment
/// from `u` to a cell of column `a > c` whose slope lies in it meets the
/// square (the ray enters the square at `x <= c + 1/2 < a`). So the cells of
/// column `a` whose slope lies outside the shadows of columns `1 .. a - 1` are
/// a superset of the visible ones; the sweep keeps the lit spans of slope
/// (closed, [`SLOPE_SLACK`] wider than exact), scans in each column only the
/// rows whose square can shade a lit span, reports the free cells whose
/// slope is lit, and then removes the shadows of that column's blocked
/// squares. A reported cell can still be hidden (by a square of its own
/// column on the diagonal, or at the very edge of a shadow): unless it is
/// well inside a lit span ([`LIT_MARGIN`]) the caller tests it by
/// `line_of_sight`. The work per expansion is the number of
/// cells in or at the edge of the lit region, not of the reach.
#[derive(Debug, Default)]
struct Sweep {
    spans: Vec<(f64, f64)>,
    next: Vec<(f64, f64)>,
    shadows: Vec<(f64, f64)>,
}

impl Sweep {
    /// Calls `visit(cell, index, squared distance, lit)` for every free
    /// cell other than `u`, at most `radius` from `u` along its major axis,
    /// that may be visible from `u` (every visible one among them), each
    /// once; `lit` is true when the cell is certainly visible: off the
    /// diagonal and more than [`LIT_MARGIN`] inside a lit span.
    fn visible(
        &mut self,
        m: &MoveMasks,
        u: Cell,
        radius: f64,
        mut visit: impl FnMut(Cell, usize, i64, bool),
    ) {
        let (w, h) = (m.width() as i32, m.height() as i32);
        // Lit spans narrower than `min_span` are dropped. A free segment
        // between cell centres `L` apart passes every corner of a square it
        // does not meet at a distance of at least `1 / (2 L)` (in doubled
        // coordinates the corners are even lattice points, the line's
        // equation has even integer values there), so the slopes lit around a
        // visible cell of column `a` (`L <= sqrt 2 a`) span at least
        // `1 / (4 a^2)` on each side;
        // no column beyond `radius` (or the map) is swept.
        let far = radius.min(f64::from(w.max(h))).max(1.0);
        let min_span = 0.25 / (far * far);
        for (sx, sy, swap) in OCTANTS {
            // Cells on the axis (b = 0) and on the diagonal (b = a) lie in
            // two octants: each is reported by one.
            let own_axis = if swap { sx == 1 } else { sy == 1 };
            let own_diagonal = !swap;
            self.spans.clear();
            self.spans.push((0.0, 1.0));
            let mut a: i32 = 1;
            while !self.spans.is_empty() && f64::from(a) <= radius {
                self.shadows.clear();
                let (below, above) = (f64::from(2 * a - 1), f64::from(2 * a + 1));
                let fa = f64::from(a);
                let mut next_row = 0;
                let mut last_blocked = -2;
                for si in 0..self.spans.len() {
                    let (lo, hi) = self.spans[si];
                    // Rows whose square's shadow meets [lo, hi].
                    // Truncation is the floor here: r0's value is above -1
                    // (and clamped at 0), r1's positive.
                    let r0 = (((lo * below - 1.0) * 0.5 - 1e-9) as i32)
                        .max(0)
                        .max(next_row);
                    let r1 = ((((hi * above + 1.0) * 0.5) + 1e-9) as i32).min(a);
                    for r in r0..=r1 {
                        let (x, y) = if swap {
                            (u.x + sx * r, u.y + sy * a)
                        } else {
                            (u.x + sx * a, u.y + sy * r)
                        };
                        let j = if x >= 0 && y >= 0 && x < w && y < h {
                            (y * w + x) as usize
                        } else {
                            usize::MAX
                        };
                        if j == usize::MAX || !m.is_free(j) {
                            let lo_r = if r == 0 {
                                -1.0 / below
                            } else {
                                f64::from(2 * r - 1) / above
                            };
                            let hi_r = f64::from(2 * r + 1) / below;
                            match self.shadows.last_mut() {
                                Some(last) if last_blocked == r - 1 => last.1 = hi_r,
                                _ => self.shadows.push((lo_r, hi_r)),
                            }
                            last_blocked = r;
                            continue;
                        }
                        let t = f64::from(r) / fa;
                        if t >= lo - SLOPE_SLACK
                            && t <= hi + SLOPE_SLACK
                            && (r != 0 || own_axis)
                            && (r != a || own_diagonal)
                        {
                            let lit = r != a && t >= lo + LIT_MARGIN && t <= hi - LIT_MARGIN;
                            visit(Cell::new(x, y), j, i64::from(a * a) + i64::from(r * r), lit);
                        }
                    }
                    next_row = next_row.max(r1 + 1);
                }
                self.cast(min_span);
                a += 1;
            }
        }
    }

    /// Removes the shadows (sorted, as the rows were scanned) from the lit
    /// spans (sorted, disjoint), dropping spans narrower than `min_span`.
    fn cast(&mut self, min_span: f64) {
        self.next.clear();
        let mut k0 = 0;
        for &(lo, hi) in &self.spans {
            let mut cur = lo;
            let mut k = k0;
            while k < self.shadows.len() {
                let (cl, ch) = (
                    self.shadows[k].0 + SLOPE_SLACK,
                    self.shadows[k].1 - SLOPE_SLACK,
                );
                if cl >= hi {
                    break;
                }
                if cl < ch && ch > cur {
                    if cl > cur && cl - cur >= min_span {
                        self.next.push((cur, cl));
                    }
                    cur = ch;
                }
                if ch >= hi {
                    // This shadow may shade the next span too.
                    break;
                }
                k += 1;
            }
            k0 = k;
            if hi - cur >= min_span {
                self.next.push((cur, hi));
            }
        }
        std::mem::swap(&mut self.spans, &mut self.next);
    }
}

impl GlobalPlanner for AnyAngle {
    fn name(&self) -> &'static str {
        "any-angle"
    }

    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, _seed: u64) -> Result<Plan> {
        check_endpoints(grid, start, goal)?;
        let r = any_angle(grid, start, goal);
        // An empty path is the "no path" plan.
        let mut plan = Plan::from_path(r.path);
        plan.explored = r.expanded;
        Ok(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_when_visible() {
        let g = Grid::from_rows(&["........", "........", "........"]).unwrap();
        let p = AnyAngle
            .plan(&g, Cell::new(0, 0), Cell::new(7, 2), 0)
            .unwrap();
        assert_eq!(p.path, vec![Cell::new(0, 0), Cell::new(7, 2)]);
        // The name the reports and the CLI's planner list carry.
        assert_eq!(AnyAngle.name(), "any-angle");
    }

    #[test]
    fn beats_theta_star_where_it_is_suboptimal() {
        // A map (found by a random search) on which Theta*'s parent chains
        // miss the optimum by 0.055: the any-angle search must find the
        // shorter path, not fall back to Theta*'s.
        let g = Grid::from_rows(&[
            "........", "#..#..#.", ".#..##..", "#.......", ".......#", ".......#",
        ])
        .unwrap();
        let r = any_angle(&g, Cell::new(0, 5), Cell::new(7, 0));
        assert!(!r.path.is_empty());
        let len = path_length(&r.path);
        assert!(
            len < r.theta_length - 0.05,
            "{len} is not shorter than Theta*'s {}",
            r.theta_length
        );
        for w in r.path.windows(2) {
            assert!(line_of_sight(&g, w[0], w[1]));
        }
    }

    /// The shortest path of free segments between cell centres, by
    /// Dijkstra over every pair of free cells in line of sight.
    fn brute_force_length(g: &Grid, start: Cell, goal: Cell) -> Option<f64> {
        let d = brute_force_distances(g, start)[g.index(goal)];
        d.is_finite().then_some(d)
    }

    /// [`brute_force_length`] from `start` to every cell, by grid index
    /// (infinite where none).
    fn brute_force_distances(g: &Grid, start: Cell) -> Vec<f64> {
        let n = g.width() * g.height();
        let mut dist = vec![f64::INFINITY; n];
        let mut done = vec![false; n];
        dist[g.index(start)] = 0.0;
        while let Some(u) = (0..n)
            .filter(|&i| !done[i] && dist[i].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        {
            done[u] = true;
            let cu = g.cell_of(u);
            for v in 0..n {
                let cv = g.cell_of(v);
                if !done[v] && g.is_free(cv) && line_of_sight(g, cu, cv) {
                    dist[v] = dist[v].min(dist[u] + centre_distance(cu, cv));
                }
            }
        }
        dist
    }

    /// Cells are expanded in nondecreasing order of their optimal cost plus
    /// their distance to the goal (the A* order with a consistent heuristic,
    /// relaxed edges included), every one within the Theta* bound, on the
    /// map above and on random maps.
    #[test]
    fn cells_are_expanded_in_the_order_of_their_optimal_f() {
        let mut maps = vec![
            vec![
                "........", "#..#..#.", ".#..##..", "#.......", ".......#", ".......#",
            ]
            .into_iter()
            .map(String::from)
            .collect::<Vec<_>>(),
        ];
        let mut next = crate::grid::test_numbers(2624);
        for _ in 0..6 {
            maps.push(
                (0..9)
                    .map(|_| {
                        (0..11)
                            .map(|_| if next() % 100 < 22 { '#' } else { '.' })
                            .collect()
                    })
                    .collect(),
            );
        }
        let mut checked = 0;
        for rows in &maps {
            let g = Grid::from_rows(rows).unwrap();
            let (w, h) = (g.width() as i32 - 1, g.height() as i32 - 1);
            let corners = [
                Cell::new(0, h),
                Cell::new(w, 0),
                Cell::new(0, 0),
                Cell::new(w, h),
            ];
            for (start, goal) in [(corners[0], corners[1]), (corners[2], corners[3])] {
                if g.is_blocked(start) || g.is_blocked(goal) {
                    continue;
                }
                let dist = brute_force_distances(&g, start);
                for r in [any_angle(&g, start, goal), any_angle_reach(&g, start, goal)] {
                    if r.path.is_empty() {
                        // Unreachable: Theta*'s expansions, no bound.
                        continue;
                    }
                    let mut last = 0.0;
                    for &v in &r.expanded {
                        let f = dist[g.index(v)] + centre_distance(v, goal);
                        assert!(f >= last - 1e-9, "{rows:?} {v}: {f} after {last}");
                        assert!(f <= r.theta_length + 1e-9, "{rows:?} {v}: {f}");
                        last = f;
                    }
                    checked += r.expanded.len();
                }
            }
        }
        assert!(checked > 100, "{checked}");
    }

    /// On random maps the sweep and the monotone reach return the same
    /// path and expansions, and the path is the brute-force optimum,
    /// whichever quadrant the goal lies in.
    #[test]
    fn sweep_and_reach_agree_with_the_brute_force_optimum() {
        let mut next = crate::grid::test_numbers(26);
        let mut compared = 0;
        for _ in 0..10 {
            let rows: Vec<String> = (0..9)
                .map(|_| {
                    (0..11)
                        .map(|_| if next() % 100 < 22 { '#' } else { '.' })
                        .collect()
                })
                .collect();
            let g = Grid::from_rows(&rows).unwrap();
            let centre = Cell::new(5, 4);
            if g.is_blocked(centre) {
                continue;
            }
            for goal in [
                Cell::new(0, 0),
                Cell::new(10, 0),
                Cell::new(0, 8),
                Cell::new(10, 8),
            ] {
                if g.is_blocked(goal) {
                    continue;
                }
                for (a, b) in [(centre, goal), (goal, centre)] {
                    let sweep = any_angle(&g, a, b);
                    let reach = any_angle_reach(&g, a, b);
                    assert_eq!(sweep.path, reach.path, "{rows:?} {a} -> {b}");
                    assert_eq!(sweep.expanded, reach.expanded, "{rows:?} {a} -> {b}");
                    let want = brute_force_length(&g, a, b);
                    let got = (!sweep.path.is_empty()).then(|| path_length(&sweep.path));
                    match (got, want) {
                        (Some(x), Some(y)) => {
                            assert!((x - y).abs() < 1e-9, "{rows:?} {a} -> {b}: {x} vs {y}")
                        }
                        (x, y) => assert_eq!(x.is_some(), y.is_some(), "{rows:?} {a} -> {b}"),
                    }
                    compared += usize::from(want.is_some());
                }
            }
        }
        assert!(compared >= 30, "{compared}");
    }

    /// The sweep's contract on random maps: every free cell in line of
    /// sight within the radius (along the major axis) is reported, each
    /// once, with its index and squared distance; a cell reported as lit
    /// is in line of sight. Long sight lines through narrow gaps give lit
    /// spans far narrower than a cell.
    #[test]
    fn the_sweep_reports_every_visible_cell_once() {
        let mut next = crate::grid::test_numbers(2612);
        let mut visible_far = 0;
        for density in [15, 25, 35] {
            let rows: Vec<String> = (0..28)
                .map(|_| {
                    (0..28)
                        .map(|_| if next() % 100 < density { '#' } else { '.' })
                        .collect()
                })
                .collect();
            let g = Grid::from_rows(&rows).unwrap();
            let m = MoveMasks::new(&g);
            let mut sweep = Sweep::default();
            for _ in 0..6 {
                let u = Cell::new((next() % 28) as i32, (next() % 28) as i32);
                if g.is_blocked(u) {
                    continue;
                }
                let radius = 27.0;
                let mut seen = vec![0u8; m.len()];
                sweep.visible(&m, u, radius, |v, j, d2, lit| {
                    assert_eq!(j, m.index(v));
                    let (dx, dy) = (i64::from(v.x - u.x), i64::from(v.y - u.y));
                    assert_eq!(d2, dx * dx + dy * dy);
                    assert!(!lit || line_of_sight(&g, u, v), "{u} -> {v} lit");
                    seen[j] += 1;
                });
                for (j, &count) in seen.iter().enumerate() {
                    let v = m.cell(j);
                    assert!(count <= 1, "{u} -> {v} twice");
                    if v != u && g.is_free(v) && line_of_sight(&g, u, v) {
                        assert_eq!(count, 1, "{rows:?}: {u} -> {v} not reported");
                        visible_far += usize::from((v.x - u.x).abs().max((v.y - u.y).abs()) > 10);
                    }
                }
            }
        }
        assert!(visible_far > 50, "{visible_far}");
    }

    /// From (0, 0) the shadows of the blocked squares (10, 4) and (11, 6)
    /// leave a lit span of slope 9/19 to 11/23, 0.0046 wide, through which
    /// the cell (21, 10) of slope 10/21 is visible: a span that narrow is
    /// kept within a radius of 27 cells (its bound is 0.25 / 27^2).
    #[test]
    fn a_cell_through_a_narrow_gap_is_reported() {
        let mut g = Grid::new(28, 28).unwrap();
        g.set_blocked(Cell::new(10, 4), true);
        g.set_blocked(Cell::new(11, 6), true);
        let m = MoveMasks::new(&g);
        let (u, v) = (Cell::new(0, 0), Cell::new(21, 10));
        assert!(line_of_sight(&g, u, v));
        let mut reported = Vec::new();
        Sweep::default().visible(&m, u, 27.0, |c, _, _, _| reported.push(c));
        assert!(reported.contains(&v));
    }

    /// On an open map the sweep reports every cell within the radius along
    /// the major axis, each once and none farther, and reports as lit (in
    /// sight without a test) those off the axes and the diagonals.
    #[test]
    fn on_an_open_map_the_sweep_stops_at_the_radius_and_lights_the_cells_between_the_axes() {
        let g = Grid::new(15, 15).unwrap();
        let m = MoveMasks::new(&g);
        let u = Cell::new(7, 7);
        let mut reported = Vec::new();
        Sweep::default().visible(&m, u, 3.0, |v, _, _, lit| reported.push((v, lit)));
        // The 7 x 7 square around `u`, without `u`.
        assert_eq!(reported.len(), 48, "{reported:?}");
        for &(v, lit) in &reported {
            let (dx, dy) = ((v.x - u.x).abs(), (v.y - u.y).abs());
            assert!(dx.max(dy) <= 3 && v != u, "{v}");
            assert_eq!(lit, dx != 0 && dy != 0 && dx != dy, "{v}");
        }
    }

    /// A cell whose cost plus distance to the goal is exactly the limit
    /// passes the bound: the monotone reach and the sweep relax the same
    /// cells, here the goal three cells straight ahead at the end of the
    /// radius and the two cells before it (nothing else is within the
    /// bound).
    #[test]
    fn both_candidate_methods_relax_the_cells_exactly_at_the_bound() {
        let g = Grid::new(5, 6).unwrap();
        let m = MoveMasks::new(&g);
        let (u, goal) = (Cell::new(1, 1), Cell::new(1, 4));
        let i = m.index(u);
        let e = Expansion {
            i,
            u,
            gu: 0.0,
            radius: 3.0,
            limit: 3.0,
            goal,
        };
        let relaxed = |method| {
            let mut s = Scratch::new(m.len());
            s.begin();
            match method {
                Candidates::Reach => {
                    reach_candidates(&g, &m, &mut s, &e, &mut (Vec::new(), Vec::new()))
                }
                Candidates::Sweep => sweep_candidates(&g, &m, &mut s, &mut Sweep::default(), &e),
            }
            (0..m.len())
                .filter(|&j| s.is_open(j))
                .map(|j| (m.cell(j), s.g[j], s.parent[j] as usize))
                .collect::<Vec<_>>()
        };
        let want = vec![
            (Cell::new(1, 2), 1.0, i),
            (Cell::new(1, 3), 2.0, i),
            (Cell::new(1, 4), 3.0, i),
        ];
        assert_eq!(relaxed(Candidates::Reach), want);
        assert_eq!(relaxed(Candidates::Sweep), want);
    }
}
