//! Property-based invariants on random worlds, each checked by an oracle
//! written here, independently of the library's own code:
//!
//! * **Planners on random maps** (every kind of the registry, 1..24 x 1..24
//!   cells, 0-45 % blocked): a returned path is made of free in-map cells,
//!   runs from start to goal, and each consecutive pair is a legal move of
//!   that planner (an 8-connected move without corner cutting for the raw
//!   ant walks and A*, a free closed-square segment for IACO's pruned paths,
//!   PSO, Theta* and the any-angle optimum); "no path" exactly when a flood
//!   fill written here finds the goal unreachable; lengths agree with the
//!   path and with an octile Dijkstra written here (A* equal, Theta* and
//!   any-angle at most, every planner at least the any-angle optimum); a
//!   blocked or off-map start or goal is a bad-input error naming it.
//! * **The ant colonies under their other readings** (dying ants, the literal
//!   Eq. 2 and Eq. 6, final-walk pruning, the smallest budget) and **the
//!   iterative planners with any valid parameters** (extremes included):
//!   no error, no panic, only legal paths, never a path to an unreachable
//!   goal; PSO still finds every reachable one.
//! * **Navigators on random worlds** (8..16 x 8..16 cells at 0.37-2 m per
//!   cell, known and unknown `X` blocks, 0-3 patrolling or looping movers,
//!   two robot radii, reversing allowed or not, three `dt`, two goal
//!   tolerances and sensing ranges): the paper's five `run_combo`
//!   combinations and A* + DWA through `Navigator::run` (pruning on or off,
//!   any plan margin) are replayed from the trace alone against the true map
//!   and the movers: collisions (every step sub-sampled every 2 mm with exact
//!   disc-square distances; movers at 32 instants per step from the test's
//!   own motion model), the outcome (success, timeout, collision, no path),
//!   the kinematic limits, the unicycle update, the mode of every step and
//!   the local goals. A start or goal on a block is a bad-input error.
//!
//! A failing case prints its world: the map as text rows, or the whole
//! world as a scenario file that loads as it is.

use std::fmt;

use iaco_qdwa::combos::{Combo, LocalKind, QdwaSetup, RefineParams, local_planner, run_combo};
use iaco_qdwa::error::ErrorKind;
use iaco_qdwa::global::registry::{PlannerParams, planner};
use iaco_qdwa::global::{AcoParams, Plan, PlannerKind, PsoParams};
use iaco_qdwa::grid::{Cell, Grid, line_of_sight};
use iaco_qdwa::nav::{AvoidPolicy, Episode, NavParams, Navigator};
use iaco_qdwa::scenario::parse_scenario;
use iaco_qdwa::sim::{Mode, Outcome};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// Random maps per planner property.
const PLANNER_CASES: u32 = 2048;
/// Random worlds per navigator property.
const NAV_CASES: u32 = 64;

// ---------------------------------------------------------------------------
// Planners on random maps
// ---------------------------------------------------------------------------

/// A random map with a start and a goal, either of which may be blocked or
/// just off the map.
#[derive(Clone)]
struct PlanCase {
    width: usize,
    height: usize,
    blocked: Vec<bool>,
    start: (i32, i32),
    goal: (i32, i32),
    seed: u64,
}

impl PlanCase {
    fn is_blocked(&self, x: i32, y: i32) -> bool {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return true;
        }
        self.blocked[y as usize * self.width + x as usize]
    }

    fn grid(&self) -> Grid {
        let mut g = Grid::new(self.width, self.height).expect("valid size");
        for (i, &b) in self.blocked.iter().enumerate() {
            let c = g.cell_of(i);
            g.set_blocked(c, b);
        }
        g
    }

    fn start(&self) -> Cell {
        Cell::new(self.start.0, self.start.1)
    }

    fn goal(&self) -> Cell {
        Cell::new(self.goal.0, self.goal.1)
    }
}

impl fmt::Debug for PlanCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} x {} map, start {:?}, goal {:?}, seed {} (S start, G goal, # blocked, \
             s/g on a blocked cell):",
            self.width, self.height, self.start, self.goal, self.seed
        )?;
        for y in 0..self.height as i32 {
            let row: String = (0..self.width as i32)
                .map(|x| {
                    let b = self.is_blocked(x, y);
                    match ((x, y) == self.start, (x, y) == self.goal, b) {
                        (true, _, false) => 'S',
                        (true, _, true) => 's',
                        (_, true, false) => 'G',
                        (_, true, true) => 'g',
                        (_, _, true) => '#',
                        _ => '.',
                    }
                })
                .collect();
            writeln!(f, "    \"{row}\",")?;
        }
        Ok(())
    }
}

fn plan_case() -> impl Strategy<Value = PlanCase> {
    (1usize..=24, 1usize..=24, 0.0f64..0.45)
        .prop_flat_map(|(w, h, density)| {
            let (wi, hi) = (w as i32, h as i32);
            (
                Just(w),
                Just(h),
                proptest::collection::vec(proptest::bool::weighted(density), w * h),
                // -1 and w (h) are off the map: rare, on purpose.
                (-1..=wi, -1..=hi),
                (-1..=wi, -1..=hi),
                any::<u64>(),
            )
        })
        .prop_map(|(width, height, blocked, start, goal, seed)| PlanCase {
            width,
            height,
            blocked,
            start,
            goal,
            seed,
        })
}

/// The moves of the test's own 8-connected graph (no corner cutting): a
/// diagonal needs both cells beside it free.
fn legal_grid_move(case: &PlanCase, a: Cell, b: Cell) -> bool {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    if dx.abs() > 1 || dy.abs() > 1 || (dx == 0 && dy == 0) {
        return false;
    }
    if case.is_blocked(a.x, a.y) || case.is_blocked(b.x, b.y) {
        return false;
    }
    dx == 0 || dy == 0 || (!case.is_blocked(a.x + dx, a.y) && !case.is_blocked(a.x, a.y + dy))
}

/// Octile distances from `start` over the test's own graph (Dijkstra on the
/// exact `a + b sqrt 2` costs, compared as f64); `None` = unreachable.
fn octile_dijkstra(case: &PlanCase, start: Cell) -> Vec<Option<f64>> {
    let n = case.width * case.height;
    let idx = |c: Cell| c.y as usize * case.width + c.x as usize;
    let mut dist: Vec<Option<f64>> = vec![None; n];
    let mut done = vec![false; n];
    dist[idx(start)] = Some(0.0);
    loop {
        // O(n^2) is plenty for 24 x 24.
        let mut best: Option<(usize, f64)> = None;
        for i in 0..n {
            if let (false, Some(d)) = (done[i], dist[i])
                && best.is_none_or(|(_, b)| d < b)
            {
                best = Some((i, d));
            }
        }
        let Some((i, d)) = best else { break };
        done[i] = true;
        let c = Cell::new((i % case.width) as i32, (i / case.width) as i32);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let m = Cell::new(c.x + dx, c.y + dy);
                if !legal_grid_move(case, c, m) {
                    continue;
                }
                let step = if dx != 0 && dy != 0 {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                };
                let j = idx(m);
                if !done[j] && dist[j].is_none_or(|old| d + step < old - 1e-12) {
                    dist[j] = Some(d + step);
                }
            }
        }
    }
    dist
}

fn euclid_length(path: &[Cell]) -> f64 {
    path.windows(2)
        .map(|w| f64::from(w[1].x - w[0].x).hypot(f64::from(w[1].y - w[0].y)))
        .sum()
}

/// Small colonies and swarms, so that one case is quick.
fn small_params() -> PlannerParams {
    PlannerParams {
        aco: AcoParams {
            ants: 6,
            iterations: 5,
            ..AcoParams::default()
        },
        pso: PsoParams {
            particles: 6,
            iterations: 6,
            finalists: 6,
            ..PsoParams::default()
        },
    }
}

/// How a planner's consecutive waypoints must be connected.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Moves {
    /// 8-connected unit moves without corner cutting (raw ant walks, A*).
    Grid,
    /// Free closed-square segments between cell centres (pruned, any-angle).
    Sight,
}

fn moves_of(kind: PlannerKind) -> Moves {
    match kind {
        // Ant walks, unpruned (aco, aco-elitist), and A*.
        PlannerKind::Aco | PlannerKind::AcoElitist | PlannerKind::Astar => Moves::Grid,
        // IACO prunes its walks (2.1.4); PSO decodes waypoints, repairs and
        // prunes; Theta* and the exact any-angle planner join centres.
        PlannerKind::Iaco | PlannerKind::Pso | PlannerKind::ThetaStar | PlannerKind::AnyAngle => {
            Moves::Sight
        }
    }
}

fn check_planners(case: &PlanCase) -> Result<(), TestCaseError> {
    let grid = case.grid();
    let params = small_params();
    let (start, goal) = (case.start(), case.goal());
    let bad_start = case.is_blocked(start.x, start.y);
    let bad_goal = case.is_blocked(goal.x, goal.y);
    let dist = if bad_start || bad_goal {
        None
    } else {
        Some(octile_dijkstra(case, start))
    };
    let optimum = dist
        .as_ref()
        .and_then(|d| d[goal.y as usize * case.width + goal.x as usize]);
    // The exact any-angle optimum bounds every path of centres with free segments.
    let mut any_angle_length = None;
    for kind in [
        PlannerKind::AnyAngle,
        PlannerKind::Astar,
        PlannerKind::ThetaStar,
        PlannerKind::Aco,
        PlannerKind::Iaco,
        PlannerKind::AcoElitist,
        PlannerKind::Pso,
    ] {
        let p = planner(kind, &params).expect("valid parameters");
        let result = p.plan(&grid, start, goal, case.seed);
        if bad_start || bad_goal {
            let e = match result {
                Err(e) => e,
                Ok(plan) => {
                    return Err(TestCaseError::fail(format!(
                        "{kind}: blocked or off-map endpoint accepted: {plan:?}"
                    )));
                }
            };
            prop_assert_eq!(e.kind(), ErrorKind::BadInput, "{}: {}", kind, e);
            let want = if bad_start { "start" } else { "goal" };
            prop_assert_eq!(e.field(), Some(want), "{}: {}", kind, e);
            continue;
        }
        let plan = result.map_err(|e| TestCaseError::fail(format!("{kind}: error {e}")))?;
        let Some(opt) = optimum else {
            prop_assert!(
                !plan.found && plan.path.is_empty(),
                "{}: a path to an unreachable goal: {:?}",
                kind,
                plan.path
            );
            continue;
        };
        // Every planner finds every reachable goal: the exact ones by
        // construction, PSO by its documented repair ("found is true exactly
        // when the goal is reachable"), and the ant colonies because a stuck
        // ant backtracks with the dead end tabu (the default stuck rule): a
        // depth-first walk that needs at most 2 x cells steps, within the
        // default budget of 4 x cells.
        prop_assert!(
            plan.found,
            "{}: reachable goal (octile {}) not found",
            kind,
            opt
        );
        let path = &plan.path;
        prop_assert_eq!(path.first(), Some(&start), "{} starts elsewhere", kind);
        prop_assert_eq!(path.last(), Some(&goal), "{} ends elsewhere", kind);
        for c in path {
            prop_assert!(
                !case.is_blocked(c.x, c.y),
                "{}: waypoint {} is blocked or off the map: {:?}",
                kind,
                c,
                path
            );
        }
        let moves = moves_of(kind);
        for w in path.windows(2) {
            let ok = match moves {
                Moves::Grid => legal_grid_move(case, w[0], w[1]),
                Moves::Sight => w[0] != w[1] && line_of_sight(&grid, w[0], w[1]),
            };
            prop_assert!(
                ok,
                "{}: illegal {:?} move {} -> {} in {:?}",
                kind,
                moves,
                w[0],
                w[1],
                path
            );
        }
        let len = euclid_length(path);
        prop_assert!(
            (plan.length - len).abs() <= 1e-9 * len.max(1.0),
            "{}: length {} but the path measures {}",
            kind,
            plan.length,
            len
        );
        let tol = 1e-9 * opt.max(1.0);
        if kind == PlannerKind::AnyAngle {
            any_angle_length = Some(len);
        }
        let lower = any_angle_length.expect("any-angle runs first");
        prop_assert!(
            len >= lower - tol,
            "{}: length {} below the any-angle optimum {}",
            kind,
            len,
            lower
        );
        match kind {
            PlannerKind::Astar => prop_assert!(
                (len - opt).abs() <= tol,
                "A* length {} is not the octile optimum {}",
                len,
                opt
            ),
            PlannerKind::ThetaStar | PlannerKind::AnyAngle => prop_assert!(
                len <= opt + tol,
                "{}: length {} above the octile optimum {}",
                kind,
                len,
                opt
            ),
            PlannerKind::Aco | PlannerKind::AcoElitist => {
                prop_assert!(len >= opt - tol, "{}: {} < octile {}", kind, len, opt);
                // The tabu list: an ant never enters a cell twice.
                let mut seen = path.clone();
                seen.sort_unstable();
                seen.dedup();
                prop_assert_eq!(seen.len(), path.len(), "{}: a cell repeats", kind);
            }
            PlannerKind::Iaco | PlannerKind::Pso => {}
        }
    }
    Ok(())
}

/// A found path of `kind`: the goal was reachable, the path runs from
/// `start` to `goal`, and every step is a legal move of the planner.
fn check_found_path(
    case: &PlanCase,
    grid: &Grid,
    kind: PlannerKind,
    plan: &Plan,
    reachable: bool,
    start: Cell,
    goal: Cell,
) -> Result<(), TestCaseError> {
    prop_assert!(
        reachable,
        "{}: found an unreachable goal: {:?}",
        kind,
        plan.path
    );
    prop_assert_eq!(plan.path.first(), Some(&start));
    prop_assert_eq!(plan.path.last(), Some(&goal));
    for w in plan.path.windows(2) {
        let ok = match moves_of(kind) {
            Moves::Grid => legal_grid_move(case, w[0], w[1]),
            Moves::Sight => w[0] != w[1] && line_of_sight(grid, w[0], w[1]),
        };
        prop_assert!(
            ok,
            "{}: illegal move {} -> {} in {:?}",
            kind,
            w[0],
            w[1],
            plan.path
        );
    }
    Ok(())
}

/// The ant colonies under the other readings of their **choices**: a stuck
/// ant dies instead of backtracking (so a reachable goal may legitimately be
/// missed: the docs promise only that the run ends, with `found = false`
/// when no ant arrived), the literal Eq. 2 heuristic and Eq. 6, pruning of
/// the final best walk only, and the smallest step budget. A path that is
/// returned must still be legal; an unreachable goal is never "found".
fn check_colony_readings(case: &PlanCase) -> Result<(), TestCaseError> {
    use iaco_qdwa::global::aco_params::{AdaptiveDeposit, Heuristic, StuckRule};
    let grid = case.grid();
    let (start, goal) = (case.start(), case.goal());
    if case.is_blocked(start.x, start.y) || case.is_blocked(goal.x, goal.y) {
        return Ok(());
    }
    let reachable =
        octile_dijkstra(case, start)[goal.y as usize * case.width + goal.x as usize].is_some();
    let params = PlannerParams {
        aco: AcoParams {
            ants: 5,
            iterations: 4,
            stuck: StuckRule::Die,
            heuristic: Heuristic::StepDistance,
            adaptive_deposit: AdaptiveDeposit::Literal,
            prune_candidates: 0,
            step_budget: 1.0,
            ..AcoParams::default()
        },
        pso: PsoParams::default(),
    };
    for kind in [PlannerKind::Aco, PlannerKind::Iaco, PlannerKind::AcoElitist] {
        let plan = planner(kind, &params)
            .expect("valid parameters")
            .plan(&grid, start, goal, case.seed)
            .map_err(|e| TestCaseError::fail(format!("{kind}: error {e}")))?;
        prop_assert_eq!(plan.found, !plan.path.is_empty(), "{}", kind);
        if !plan.found {
            continue;
        }
        check_found_path(case, &grid, kind, &plan, reachable, start, goal)?;
    }
    Ok(())
}

/// Any value in a documented range, with the ends (and a few awkward
/// values) drawn often: extremes are where weights overflow or underflow.
fn in_range(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(lo),
        Just(hi),
        lo..=hi,
        Just((lo + 1e-9).min(hi)),
        Just(lo + (hi - lo) * 0.5),
    ]
}

/// Random parameters anywhere in the ranges `AcoParams::validate` and
/// `PsoParams::validate` accept (small counts, to stay quick).
fn any_params() -> impl Strategy<Value = PlannerParams> {
    use iaco_qdwa::global::aco_params::{AdaptiveDeposit, ColonyGraph, Heuristic, StuckRule};
    let aco = (
        (
            1usize..=6,
            1usize..=5,
            in_range(0.0, 100.0),
            in_range(0.0, 100.0),
        ),
        (
            in_range(1e-6, 1.0 - 1e-6),
            in_range(1e-9, 1e6),
            in_range(1e-9, 1e6),
            in_range(0.0, 1e6),
        ),
        (in_range(1e-12, 1.0), 1.0f64..1e3),
        (
            prop::sample::select(vec![Heuristic::StepDistance, Heuristic::GoalDistance]),
            prop::sample::select(vec![StuckRule::Die, StuckRule::Backtrack]),
            prop::sample::select(vec![
                AdaptiveDeposit::Literal,
                AdaptiveDeposit::RankConsistent,
            ]),
            in_range(1.0, 8.0),
        ),
        (
            in_range(0.0, 1e6),
            in_range(0.0, 1e6),
            0usize..=4,
            prop::sample::select(vec![
                ColonyGraph::Auto,
                ColonyGraph::Cells,
                ColonyGraph::Field,
            ]),
        ),
    )
        .prop_map(
            |(
                (ants, iterations, alpha, beta),
                (rho, q, tau0, phi),
                (tau_min, tau_span),
                (heuristic, stuck, adaptive_deposit, step_budget),
                (elite_weight, turn_penalty, prune_candidates, graph),
            )| AcoParams {
                ants,
                iterations,
                alpha,
                beta,
                rho,
                q,
                tau0,
                phi,
                tau_min,
                tau_max: tau_min * tau_span,
                heuristic,
                stuck,
                step_budget,
                adaptive_deposit,
                elite_weight,
                turn_penalty,
                prune_candidates,
                graph,
            },
        );
    let pso = (
        (1usize..=6, 1usize..=6, 1usize..=8),
        (in_range(0.0, 2.0), in_range(0.0, 1.0)),
        (
            in_range(0.0, 10.0),
            in_range(0.0, 10.0),
            in_range(1e-6, 1.0),
        ),
        (
            in_range(1e-6, 1e6),
            1usize..=5,
            in_range(0.0, 1.0),
            0usize..=8,
        ),
    )
        .prop_map(
            |(
                (particles, iterations, waypoints),
                (w_max, w_frac),
                (c1, c2, v_max),
                (collision_penalty, stagnation, reinit_fraction, finalists),
            )| PsoParams {
                particles,
                iterations,
                waypoints,
                w_max,
                w_min: w_max * w_frac,
                c1,
                c2,
                v_max,
                collision_penalty,
                stagnation,
                reinit_fraction,
                finalists,
            },
        );
    (aco, pso).prop_map(|(aco, pso)| PlannerParams { aco, pso })
}

/// The iterative planners with any valid parameters: never a panic or an
/// error on valid endpoints, never a path to an unreachable goal, only legal
/// paths; PSO still finds every reachable goal (its repair does not depend
/// on the parameters).
fn check_any_parameters(case: &PlanCase, params: &PlannerParams) -> Result<(), TestCaseError> {
    let grid = case.grid();
    let (start, goal) = (case.start(), case.goal());
    if case.is_blocked(start.x, start.y) || case.is_blocked(goal.x, goal.y) {
        return Ok(());
    }
    let reachable =
        octile_dijkstra(case, start)[goal.y as usize * case.width + goal.x as usize].is_some();
    for kind in [
        PlannerKind::Aco,
        PlannerKind::Iaco,
        PlannerKind::AcoElitist,
        PlannerKind::Pso,
    ] {
        let p = planner(kind, params)
            .map_err(|e| TestCaseError::fail(format!("{kind}: valid parameters refused: {e}")))?;
        let plan = p
            .plan(&grid, start, goal, case.seed)
            .map_err(|e| TestCaseError::fail(format!("{kind}: error {e}")))?;
        prop_assert_eq!(plan.found, !plan.path.is_empty(), "{}", kind);
        prop_assert!(plan.length.is_finite(), "{}: length {}", kind, plan.length);
        if kind == PlannerKind::Pso {
            prop_assert_eq!(plan.found, reachable, "pso: found != reachable");
        }
        if !plan.found {
            continue;
        }
        check_found_path(case, &grid, kind, &plan, reachable, start, goal)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: PLANNER_CASES, ..ProptestConfig::default() })]

    #[test]
    fn iterative_planners_with_any_valid_parameters_stay_legal(
        case in plan_case(),
        params in any_params(),
    ) {
        check_any_parameters(&case, &params)?;
    }

    #[test]
    fn every_planner_returns_legal_paths_exactly_when_the_goal_is_reachable(case in plan_case()) {
        check_planners(&case)?;
    }

    #[test]
    fn colonies_under_other_readings_return_only_legal_paths(case in plan_case()) {
        check_colony_readings(&case)?;
    }
}

// ---------------------------------------------------------------------------
// Navigators on random worlds
// ---------------------------------------------------------------------------

/// A mover of a random world: a circle patrolling between two points, or
/// looping `from -> to -> via -> from`.
#[derive(Debug, Clone)]
struct Mover {
    from: (f64, f64),
    to: (f64, f64),
    via: Option<(f64, f64)>,
    radius: f64,
    speed: f64,
}

/// The robot and simulation settings of a world (the rest of `[robot]` is
/// the paper's defaults: v <= 2 m/s, |omega| <= pi/4, a = 0.3, b = pi/4).
#[derive(Debug, Clone, Copy)]
struct Setup {
    radius: f64,
    min_speed: f64,
    dt: f64,
    tolerance: f64,
    range: f64,
}

/// A random world: known blocks `#`, unknown blocks `X`, a start and a goal
/// cell (free), movers, a placement and a seed. The robot is the paper's
/// (the `[robot]` defaults).
#[derive(Clone)]
struct World {
    width: usize,
    height: usize,
    /// 0 free, 1 known block, 2 unknown block (`X`).
    cells: Vec<u8>,
    start: (i32, i32),
    goal: (i32, i32),
    heading: f64,
    resolution: f64,
    origin: (f64, f64),
    movers: Vec<Mover>,
    setup: Setup,
    /// The navigator of the `Navigator::run` episode: prune, plan margin.
    nav: (bool, f64),
    time_limit: f64,
    seed: u64,
}

impl World {
    fn cell(&self, x: i32, y: i32) -> u8 {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return 1;
        }
        self.cells[y as usize * self.width + x as usize]
    }

    fn rows(&self) -> Vec<String> {
        (0..self.height as i32)
            .map(|y| {
                (0..self.width as i32)
                    .map(|x| match self.cell(x, y) {
                        0 => '.',
                        1 => '#',
                        _ => 'X',
                    })
                    .collect()
            })
            .collect()
    }

    /// World metres of the centre of cell (x, y).
    fn centre(&self, (x, y): (i32, i32)) -> (f64, f64) {
        (
            self.origin.0 + (f64::from(x) + 0.5) * self.resolution,
            self.origin.1 + (self.height as f64 - f64::from(y) - 0.5) * self.resolution,
        )
    }

    /// The world as a scenario file, the navigator's only input.
    fn toml(&self) -> String {
        let mut t = String::from("name = \"random-world\"\n\n[map]\n");
        t += &format!(
            "resolution = {:?}\norigin = [{:?}, {:?}]\nrows = [\n",
            self.resolution, self.origin.0, self.origin.1
        );
        for r in self.rows() {
            t += &format!("  \"{r}\",\n");
        }
        let (sx, sy) = self.centre(self.start);
        let (gx, gy) = self.centre(self.goal);
        let u = &self.setup;
        t += &format!(
            "]\n\n[robot]\nradius = {:?}\nmin_speed = {:?}\nstart = [{sx:?}, {sy:?}]\n\
             heading = {:?}\n\n[goal]\nposition = [{gx:?}, {gy:?}]\ntolerance = {:?}\n\n\
             [sensing]\nrange = {:?}\n\n",
            u.radius, u.min_speed, self.heading, u.tolerance, u.range
        );
        t += &format!(
            "[sim]\ndt = {:?}\ntime_limit = {:?}\n\n[aco]\nants = 6\niterations = 5\n\n\
             [pso]\nparticles = 6\niterations = 6\nfinalists = 6\n",
            u.dt, self.time_limit
        );
        for m in &self.movers {
            t += &format!(
                "\n[[obstacles]]\nposition = [{:?}, {:?}]\nradius = {:?}\nspeed = {:?}\n",
                m.from.0, m.from.1, m.radius, m.speed
            );
            match m.via {
                None => t += &format!("patrol = [{:?}, {:?}]\n", m.to.0, m.to.1),
                Some(v) => {
                    t += &format!(
                        "waypoints = [[{:?}, {:?}], [{:?}, {:?}]]\n",
                        m.to.0, m.to.1, v.0, v.1
                    )
                }
            }
        }
        t
    }
}

impl fmt::Debug for World {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "world (seed {}; start cell {:?}, goal cell {:?}; Navigator::run with prune = {}, \
             plan_margin = {}) as a scenario file:",
            self.seed, self.start, self.goal, self.nav.0, self.nav.1
        )?;
        f.write_str(&self.toml())
    }
}

fn world() -> impl Strategy<Value = World> {
    (
        8usize..=16,
        8usize..=16,
        0.0f64..0.3,
        0.0f64..0.1,
        prop::sample::select(vec![1.0, 0.5, 0.37, 2.0]),
        (
            prop::sample::select(vec![0.5, 0.3]),
            prop::sample::select(vec![0.0, -0.5]),
            prop::sample::select(vec![0.1, 0.05, 0.2]),
            prop::sample::select(vec![0.5, 0.2, 0.0]),
            prop::sample::select(vec![3.0, 1.5, 0.0]),
        )
            .prop_map(|(radius, min_speed, dt, tolerance, range)| Setup {
                radius,
                min_speed,
                dt,
                tolerance,
                range,
            }),
    )
        .prop_flat_map(|(w, h, known, unknown, res, setup)| {
            let cells = proptest::collection::vec(
                (0.0f64..1.0).prop_map(move |u| {
                    if u < known {
                        1u8
                    } else if u < known + unknown {
                        2
                    } else {
                        0
                    }
                }),
                w * h,
            );
            let (wf, hf) = (w as f64 * res, h as f64 * res);
            let mover = (
                (0.0..wf, 0.0..hf),
                (0.0..wf, 0.0..hf),
                proptest::option::of((0.0..wf, 0.0..hf)),
                // Edge cases too: point movers, still ones, one faster than
                // the robot. (A patrol of zero length is refused on loading.)
                prop_oneof![4 => 0.2f64..0.5, 1 => Just(0.0)],
                prop_oneof![4 => 0.0f64..0.8, 1 => Just(0.0), 1 => Just(2.5)],
            )
                .prop_map(|(from, to, via, radius, speed)| Mover {
                    from,
                    to,
                    via,
                    radius,
                    speed,
                });
            (
                Just((w, h, res, setup)),
                cells,
                // Not on the border: at 0.5 m per cell the robot disc
                // (radius 0.5 m) would meet the outside of the map there.
                (1..w as i32 - 1, 1..h as i32 - 1),
                (1..w as i32 - 1, 1..h as i32 - 1),
                -3.2f64..3.2,
                (-3.0f64..3.0, -3.0f64..3.0),
                proptest::collection::vec(mover, 0..=3),
                // Limits that are not a multiple of dt too, and a very short
                // one (at least dt: a shorter limit is refused on loading).
                prop_oneof![
                    4 => prop::sample::select(vec![15.0, 20.0]),
                    1 => Just(15.05),
                    1 => Just(0.25),
                ],
                any::<u64>(),
                (
                    any::<bool>(),
                    prop::sample::select(vec![-1.0, 0.0, 0.1, 0.4]),
                ),
            )
        })
        .prop_map(
            |(
                (w, h, res, setup),
                mut cells,
                start,
                goal,
                heading,
                (ox, oy),
                movers,
                limit,
                seed,
                nav,
            )| {
                // Start and goal free, and the cells the robot disc covers
                // there (at most one ring for these radii and resolutions).
                let clear = ((setup.radius / res - 0.5).ceil() as i32).max(0);
                for (x, y) in [start, goal] {
                    for cy in y - clear..=y + clear {
                        for cx in x - clear..=x + clear {
                            cells[cy as usize * w + cx as usize] = 0;
                        }
                    }
                }
                // Movers live in map coordinates; shift them with the origin.
                let movers = movers
                    .into_iter()
                    .map(|m| Mover {
                        from: (m.from.0 + ox, m.from.1 + oy),
                        to: (m.to.0 + ox, m.to.1 + oy),
                        via: m.via.map(|v| (v.0 + ox, v.1 + oy)),
                        ..m
                    })
                    .collect();
                let mut world = World {
                    width: w,
                    height: h,
                    cells,
                    start,
                    goal,
                    heading,
                    resolution: res,
                    origin: (ox, oy),
                    movers,
                    setup,
                    nav,
                    time_limit: limit,
                    seed,
                };
                // A mover that overlaps the robot disc at t = 0 makes the
                // start bad input (`tests/collision.rs`); such movers are
                // left out.
                let (sx, sy) = world.centre(start);
                world
                    .movers
                    .retain(|m| (m.from.0 - sx).hypot(m.from.1 - sy) >= setup.radius + m.radius);
                world
            },
        )
}

impl Mover {
    /// Where the mover is at time `t`: constant speed along its patrol (back
    /// and forth) or its closed loop, starting at `from` (the test's own
    /// reading of the `[[obstacles]]` keys).
    fn at(&self, t: f64) -> (f64, f64) {
        let pts: Vec<(f64, f64)> = match self.via {
            None => vec![self.from, self.to],
            Some(v) => vec![self.from, self.to, v],
        };
        let lerp =
            |a: (f64, f64), b: (f64, f64), u: f64| (a.0 + (b.0 - a.0) * u, a.1 + (b.1 - a.1) * u);
        let dist = |a: (f64, f64), b: (f64, f64)| (b.0 - a.0).hypot(b.1 - a.1);
        if self.speed == 0.0 {
            return self.from;
        }
        if self.via.is_none() {
            let len = dist(self.from, self.to);
            if len == 0.0 {
                return self.from;
            }
            let s = (self.speed * t) % (2.0 * len);
            let along = if s <= len { s } else { 2.0 * len - s };
            return lerp(self.from, self.to, along / len);
        }
        let n = pts.len();
        let perimeter: f64 = (0..n).map(|i| dist(pts[i], pts[(i + 1) % n])).sum();
        if perimeter == 0.0 {
            return self.from;
        }
        let mut s = (self.speed * t) % perimeter;
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let l = dist(a, b);
            if s <= l && l > 0.0 {
                return lerp(a, b, s / l);
            }
            s -= l;
        }
        self.from
    }
}

/// Distance in metres from a world point to the closed square of cell (x, y).
fn point_cell(world: &World, px: f64, py: f64, x: i32, y: i32) -> f64 {
    let r = world.resolution;
    let x0 = world.origin.0 + f64::from(x) * r;
    let y0 = world.origin.1 + (world.height as f64 - f64::from(y) - 1.0) * r;
    let dx = (x0 - px).max(px - (x0 + r)).max(0.0);
    let dy = (y0 - py).max(py - (y0 + r)).max(0.0);
    dx.hypot(dy)
}

/// Distance in metres from a world point to the nearest blocked square of
/// the true map (known or unknown) or to the outside of the map (0 outside).
fn map_clearance(world: &World, px: f64, py: f64) -> f64 {
    clearance_to(world, px, py, |c| c != 0)
}

/// [`map_clearance`] on the robot's known map (unknown `X` cells free).
fn known_clearance(world: &World, px: f64, py: f64) -> f64 {
    clearance_to(world, px, py, |c| c == 1)
}

fn clearance_to(world: &World, px: f64, py: f64, blocked: fn(u8) -> bool) -> f64 {
    let r = world.resolution;
    let (w, h) = (world.width as f64 * r, world.height as f64 * r);
    let (lx, ly) = (px - world.origin.0, py - world.origin.1);
    let mut d = lx.min(w - lx).min(ly).min(h - ly).max(0.0);
    for y in 0..world.height as i32 {
        for x in 0..world.width as i32 {
            if blocked(world.cell(x, y)) {
                d = d.min(point_cell(world, px, py, x, y));
            }
        }
    }
    d
}

/// The smallest map clearance along the segment a -> b, sampled every
/// `SAMPLE` metres (endpoints included), and the sample spacing.
const SAMPLE: f64 = 2e-3;

fn segment_map_clearance(world: &World, a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    segment_clearance_of(world, a, b, map_clearance)
}

/// [`segment_map_clearance`] against the robot's known map only.
fn segment_known_clearance(world: &World, a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    segment_clearance_of(world, a, b, known_clearance)
}

fn segment_clearance_of(
    world: &World,
    a: (f64, f64),
    b: (f64, f64),
    clearance: fn(&World, f64, f64) -> f64,
) -> (f64, f64) {
    let len = (b.0 - a.0).hypot(b.1 - a.1);
    let n = ((len / SAMPLE).ceil() as usize).max(1);
    let mut best = f64::INFINITY;
    for i in 0..=n {
        let s = i as f64 / n as f64;
        best = best.min(clearance(
            world,
            a.0 + (b.0 - a.0) * s,
            a.1 + (b.1 - a.1) * s,
        ));
    }
    (best, len / n as f64)
}

fn point_segment(q: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let u = if l2 > 0.0 {
        (((q.0 - a.0) * dx + (q.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q.0 - a.0 - u * dx).hypot(q.1 - a.1 - u * dy)
}

/// The test's own flood fill on the robot's known map (unknown cells free):
/// is the goal cell reachable from the start cell (8-connected, no corner
/// cutting)?
fn known_reachable(world: &World) -> bool {
    let case = PlanCase {
        width: world.width,
        height: world.height,
        blocked: world.cells.iter().map(|&c| c == 1).collect(),
        start: world.start,
        goal: world.goal,
        seed: 0,
    };
    octile_dijkstra(&case, case.start())
        [world.goal.1 as usize * world.width + world.goal.0 as usize]
        .is_some()
}

/// Replays an episode from its trace against the world and checks every
/// invariant. `what` names the run in messages.
fn check_episode(world: &World, e: &Episode, what: &str) -> Result<(), TestCaseError> {
    let tr = &e.trace;
    let n = tr.len();
    let Setup {
        radius,
        min_speed,
        dt,
        tolerance,
        range,
    } = world.setup;
    let (max_speed, max_yaw, max_accel, max_yaw_accel) = (
        2.0,
        std::f64::consts::FRAC_PI_4,
        0.3,
        std::f64::consts::FRAC_PI_4,
    );
    prop_assert!(n >= 1, "{}: empty trace", what);
    for v in [&tr.x, &tr.y, &tr.theta, &tr.v, &tr.omega] {
        prop_assert_eq!(v.len(), n, "{}: trace columns differ in length", what);
    }
    prop_assert_eq!(tr.mode.len(), n);
    prop_assert_eq!(tr.obstacles.len(), world.movers.len());
    for (o, m) in tr.obstacles.iter().zip(&world.movers) {
        prop_assert_eq!(o.x.len(), n);
        prop_assert_eq!(o.y.len(), n);
        prop_assert_eq!(o.radius, m.radius);
    }
    let (sx, sy) = world.centre(world.start);
    prop_assert!(tr.x[0] == sx && tr.y[0] == sy && tr.theta[0] == world.heading);
    prop_assert!(tr.v[0] == 0.0 && tr.omega[0] == 0.0 && tr.t[0] == 0.0);

    if e.outcome == Outcome::NoPath {
        prop_assert_eq!(n, 1, "{}: no_path after moving", what);
        prop_assert!(
            !known_reachable(world),
            "{}: no_path although the goal cell is reachable on the known map",
            what
        );
        return Ok(());
    }
    prop_assert!(
        known_reachable(world),
        "{}: a path on the known map where the test's flood fill finds none",
        what
    );
    prop_assert!(e.global_path.len() >= 2, "{}: global path too short", what);
    // The first and last waypoints are the exact start and goal (nav docs, step 2).
    let (gx, gy) = world.centre(world.goal);
    let (first, end) = (e.global_path[0], e.global_path[e.global_path.len() - 1]);
    prop_assert!(
        first.x == sx && first.y == sy && end.x == gx && end.y == gy,
        "{}: global path runs {:?} -> {:?}",
        what,
        first,
        end
    );
    // Every segment of the followed path is free on the known map: no
    // sample of it lies in a known block or outside the map.
    for (i, w) in e.global_path.windows(2).enumerate() {
        let (a, b) = ((w[0].x, w[0].y), (w[1].x, w[1].y));
        let (c, _) = segment_known_clearance(world, a, b);
        prop_assert!(
            c > 0.0,
            "{}: global path segment {} {:?} -> {:?} enters a known block or leaves the map",
            what,
            i,
            w[0],
            w[1]
        );
    }
    let polyline: f64 = e
        .global_path
        .windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum();
    prop_assert!(
        (e.metrics.global_path_length_m - polyline).abs() <= 1e-9 * polyline.max(1.0),
        "{}: global_path_length_m {} but the path measures {}",
        what,
        e.metrics.global_path_length_m,
        polyline
    );

    // Kinematics: the dynamic window (Eq. 12-13) and the unicycle (Eq. 9-11).
    let rel = |limit: f64| limit * (1.0 + 1e-9) + 1e-12;
    for k in 1..n {
        let at = || format!("{what}: step {k} (t = {:.1})", tr.t[k]);
        prop_assert!(
            (tr.t[k] - k as f64 * dt).abs() <= 1e-9,
            "{}: t = {}",
            at(),
            tr.t[k]
        );
        let (v, w) = (tr.v[k], tr.omega[k]);
        prop_assert!(
            v.is_finite() && w.is_finite(),
            "{}: non-finite command",
            at()
        );
        prop_assert!(
            v >= min_speed - 1e-12 && v.abs() <= rel(max_speed),
            "{}: v = {} outside [{}, {}]",
            at(),
            v,
            min_speed,
            max_speed
        );
        prop_assert!(
            w.abs() <= rel(max_yaw),
            "{}: |omega| = {} > {}",
            at(),
            w.abs(),
            max_yaw
        );
        prop_assert!(
            (v - tr.v[k - 1]).abs() <= rel(max_accel * dt),
            "{}: dv = {} > a dt = {}",
            at(),
            v - tr.v[k - 1],
            max_accel * dt
        );
        prop_assert!(
            (w - tr.omega[k - 1]).abs() <= rel(max_yaw_accel * dt),
            "{}: domega = {} > b dt = {}",
            at(),
            w - tr.omega[k - 1],
            max_yaw_accel * dt
        );
        let th = tr.theta[k - 1];
        let (ex, ey, et) = (
            tr.x[k - 1] + v * th.cos() * dt,
            tr.y[k - 1] + v * th.sin() * dt,
            th + w * dt,
        );
        prop_assert!(
            (tr.x[k] - ex).abs() <= 1e-9
                && (tr.y[k] - ey).abs() <= 1e-9
                && (tr.theta[k] - et).abs() <= 1e-9,
            "{}: pose ({}, {}, {}) but the unicycle gives ({}, {}, {})",
            at(),
            tr.x[k],
            tr.y[k],
            tr.theta[k],
            ex,
            ey,
            et
        );
    }

    // Modes: avoid exactly when an unknown obstacle was within R_s where the
    // decision was made (the previous entry); entry 0 carries the first decision.
    let sensed_at = |k: usize, band: &mut bool| -> bool {
        let (px, py) = (tr.x[k], tr.y[k]);
        let mut seen = false;
        let mut consider = |d: f64| {
            if (d - range).abs() <= 1e-9 {
                *band = true;
            }
            seen |= d <= range;
        };
        for o in &tr.obstacles {
            consider((o.x[k] - px).hypot(o.y[k] - py) - o.radius);
        }
        for y in 0..world.height as i32 {
            for x in 0..world.width as i32 {
                if world.cell(x, y) == 2 {
                    consider(point_cell(world, px, py, x, y));
                }
            }
        }
        seen
    };
    for k in 1..n {
        let mut band = false;
        let want = if sensed_at(k - 1, &mut band) {
            Mode::Avoid
        } else {
            Mode::Track
        };
        prop_assert!(
            band || tr.mode[k] == want,
            "{}: step {} mode {:?}, expected {:?}",
            what,
            k,
            tr.mode[k],
            want
        );
    }
    if n > 1 {
        prop_assert_eq!(
            tr.mode[0],
            tr.mode[1],
            "{}: mode[0] is the first decision",
            what
        );
    }

    // Local goals: one per decision, on the path, never going back.
    prop_assert_eq!(
        e.local_goals.len(),
        n - 1,
        "{}: one local goal per step",
        what
    );
    prop_assert!(
        e.local_goals.windows(2).all(|w| w[0] <= w[1]),
        "{}: local goal went back: {:?}",
        what,
        e.local_goals
    );
    prop_assert!(
        e.local_goals
            .iter()
            .all(|&g| g >= 1 && g < e.global_path.len()),
        "{}: local goal off the path: {:?}",
        what,
        e.local_goals
    );

    // Collisions against the true map and the movers, replayed from the trace.
    let last = n - 1;
    let pos = |k: usize| (tr.x[k], tr.y[k]);
    let mover_gap = |k: usize| -> f64 {
        tr.obstacles
            .iter()
            .map(|o| (o.x[k] - tr.x[k]).hypot(o.y[k] - tr.y[k]) - o.radius - radius)
            .fold(f64::INFINITY, f64::min)
    };
    // Entry 0 is checked by the simulator before the first step.
    let (c0, _) = segment_map_clearance(world, pos(0), pos(0));
    let mut gaps = vec![(c0 - radius, 0.0, mover_gap(0))];
    for k in 1..n {
        let (c, spacing) = segment_map_clearance(world, pos(k - 1), pos(k));
        gaps.push((c - radius, spacing, mover_gap(k)));
    }
    let collided = e.outcome == Outcome::Collision;
    // The recorded mover positions follow the test's own motion model.
    for (i, (o, m)) in tr.obstacles.iter().zip(&world.movers).enumerate() {
        for k in 0..n {
            let (x, y) = m.at(tr.t[k]);
            prop_assert!(
                (o.x[k] - x).abs() <= 1e-9 && (o.y[k] - y).abs() <= 1e-9,
                "{}: mover {} at step {} recorded at ({}, {}), the motion model gives ({}, {})",
                what,
                i,
                k,
                o.x[k],
                o.y[k],
                x,
                y
            );
        }
    }
    // Between samples: robot and movers at 32 instants of every step (the
    // simulator splits a step into sub-steps of at most 5 mm of mover
    // motion, exact within each; only a patrol's turn is cut by a chord, by
    // at most 2.5 mm).
    for k in 1..n {
        if collided && k == last {
            break;
        }
        for j in 1..32 {
            let u = f64::from(j) / 32.0;
            let (px, py) = (
                tr.x[k - 1] + (tr.x[k] - tr.x[k - 1]) * u,
                tr.y[k - 1] + (tr.y[k] - tr.y[k - 1]) * u,
            );
            for (i, m) in world.movers.iter().enumerate() {
                let (mx, my) = m.at(tr.t[k - 1] + u * dt);
                let gap = (mx - px).hypot(my - py) - m.radius - radius;
                prop_assert!(
                    gap >= -2.5e-3 - 1e-6,
                    "{}: during step {} (u = {}) the robot disc overlaps mover {} by {} m, \
                     outcome {:?} at step {}",
                    what,
                    k,
                    u,
                    i,
                    -gap,
                    e.outcome,
                    last
                );
            }
        }
    }
    for (k, &(map_gap, _, mover)) in gaps.iter().enumerate() {
        if collided && k == last {
            continue;
        }
        prop_assert!(
            map_gap >= -1e-6,
            "{}: step {}: the robot disc overlaps a blocked square or the outside by {} m, \
             outcome {:?} at step {}",
            what,
            k,
            -map_gap,
            e.outcome,
            last
        );
        prop_assert!(
            mover >= -1e-6,
            "{}: step {}: the robot disc overlaps a mover by {} m, outcome {:?} at step {}",
            what,
            k,
            -mover,
            e.outcome,
            last
        );
    }
    if collided {
        let (map_gap, spacing, mover) = gaps[last];
        // Movers between samples: linear between the recorded positions,
        // off by at most a patrol turn's chord (speed dt).
        let mover_between = if last == 0 {
            mover
        } else {
            let (a, b) = (pos(last - 1), pos(last));
            tr.obstacles
                .iter()
                .zip(&world.movers)
                .map(|(o, m)| {
                    let (q0, q1) = ((o.x[last - 1], o.y[last - 1]), (o.x[last], o.y[last]));
                    let rel0 = (a.0 - q0.0, a.1 - q0.1);
                    let rel1 = (b.0 - q1.0, b.1 - q1.1);
                    point_segment((0.0, 0.0), rel0, rel1) - o.radius - radius - m.speed * dt
                })
                .fold(f64::INFINITY, f64::min)
        };
        prop_assert!(
            map_gap <= 1e-6 + spacing || mover <= 1e-6 || mover_between <= 1e-6,
            "{}: collision at step {} but the test finds a map gap {} m and a mover gap {} m",
            what,
            last,
            map_gap,
            mover_between
        );
    }

    // Goal, time limit and outcome.
    let goal = world.centre(world.goal);
    let limit = world.time_limit;
    // The whole steps that end within the limit (the simulator's docs).
    let max_steps = ((limit / dt) + 1e-9).floor() as usize;
    for k in 1..last {
        let d = point_segment(goal, pos(k - 1), pos(k));
        prop_assert!(
            d > tolerance - 1e-9,
            "{}: step {} came within {} m of the goal but the episode went on",
            what,
            k,
            d
        );
    }
    prop_assert!(
        last <= max_steps,
        "{}: {} steps > {}",
        what,
        last,
        max_steps
    );
    prop_assert!(
        tr.t[last] <= limit + 1e-9,
        "{}: the episode ran to t = {} past its limit {}",
        what,
        tr.t[last],
        limit
    );
    let final_goal = if last >= 1 {
        point_segment(goal, pos(last - 1), pos(last))
    } else {
        f64::INFINITY
    };
    match e.outcome {
        Outcome::Success => {
            prop_assert!(last >= 1);
            prop_assert!(
                final_goal <= tolerance + 1e-9,
                "{}: success {} m from the goal",
                what,
                final_goal
            );
            prop_assert!(tr.t[last] <= limit + 1e-9);
            prop_assert!(e.metrics.time_to_goal_s == Some(tr.t[last]));
        }
        Outcome::Timeout => {
            prop_assert_eq!(last, max_steps, "{}: timeout before the limit", what);
            prop_assert!(
                tr.t[last] + dt > limit + 1e-9,
                "{}: timeout at t = {} with a whole step left before {}",
                what,
                tr.t[last],
                limit
            );
            prop_assert!(
                final_goal > tolerance - 1e-9,
                "{}: timeout within tolerance",
                what
            );
        }
        Outcome::Collision => {}
        Outcome::NoPath => unreachable!("handled above"),
    }
    if e.outcome != Outcome::Success {
        prop_assert!(e.metrics.time_to_goal_s.is_none());
    }
    prop_assert_eq!(e.metrics.steps, last);
    let travelled: f64 = (1..n)
        .map(|k| (tr.x[k] - tr.x[k - 1]).hypot(tr.y[k] - tr.y[k - 1]))
        .sum();
    prop_assert!(
        (e.metrics.path_length_m - travelled).abs() <= 1e-9 * travelled.max(1.0),
        "{}: path_length_m {} but the trace measures {}",
        what,
        e.metrics.path_length_m,
        travelled
    );
    let avoid = tr
        .mode
        .iter()
        .skip(1)
        .filter(|m| **m == Mode::Avoid)
        .count();
    prop_assert_eq!(e.metrics.avoid_steps, avoid, "{}: avoid_steps", what);
    Ok(())
}

/// The same world with the start (or the goal) on an unknown block `X`:
/// a bad-input error naming `robot.start` (`goal.position`), never a panic.
fn check_blocked_endpoints(world: &World) -> Result<(), TestCaseError> {
    for (cell, field) in [(world.start, "robot.start"), (world.goal, "goal.position")] {
        if field == "goal.position" && world.goal == world.start {
            // The start is checked first.
            continue;
        }
        let mut w = world.clone();
        w.cells[cell.1 as usize * w.width + cell.0 as usize] = 2;
        let err = parse_scenario(
            &w.toml(),
            std::path::Path::new("random-world.toml"),
            std::path::Path::new("."),
            "random-world",
        )
        .err();
        let Some(err) = err else {
            return Err(TestCaseError::fail(format!("{field} on a block accepted")));
        };
        prop_assert_eq!(err.kind(), ErrorKind::BadInput, "{}", err);
        prop_assert_eq!(err.field(), Some(field), "{}", err);
    }
    Ok(())
}

fn check_navigators(world: &World) -> Result<(), TestCaseError> {
    check_blocked_endpoints(world)?;
    let text = world.toml();
    let sc = parse_scenario(
        &text,
        std::path::Path::new("random-world.toml"),
        std::path::Path::new("."),
        "random-world",
    )
    .map_err(|e| TestCaseError::fail(format!("the world does not load: {e}")))?;
    let nav = Navigator::default();
    // The paper's five combinations.
    let combos: &[Combo] = &[
        Combo::new(PlannerKind::Aco, LocalKind::Dwa),
        Combo::new(PlannerKind::Iaco, LocalKind::Dwa),
        Combo::new(PlannerKind::Aco, LocalKind::Qdwa),
        Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
        Combo::new(PlannerKind::Pso, LocalKind::Dwa),
    ];
    for &combo in combos {
        let run = run_combo(
            &sc,
            combo,
            world.seed,
            &QdwaSetup::Train(1),
            &nav,
            &RefineParams::default(),
        )
        .map_err(|e| TestCaseError::fail(format!("{combo}: error {e}")))?;
        check_episode(world, &run.episode, &combo.name())?;
    }
    // IACO-QDWA with the yielding navigator (beyond the paper): the same
    // rules hold, avoid mode included (yielding is recorded as avoid).
    let yielding = Navigator::new(NavParams {
        avoid: AvoidPolicy::Yield,
        ..NavParams::default()
    })
    .expect("valid navigator");
    let combo = Combo::new(PlannerKind::Iaco, LocalKind::Qdwa);
    let run = run_combo(
        &sc,
        combo,
        world.seed,
        &QdwaSetup::Train(1),
        &yielding,
        &RefineParams::default(),
    )
    .map_err(|e| TestCaseError::fail(format!("{combo} (yield): error {e}")))?;
    check_episode(world, &run.episode, "iaco-qdwa (yield)")?;
    // A* with DWA through the navigator itself, pruning on or off, with
    // any plan margin (negative: no inflation).
    let nav = Navigator::new(NavParams {
        prune: world.nav.0,
        plan_margin: world.nav.1,
        ..NavParams::default()
    })
    .expect("valid navigator");
    let global = planner(PlannerKind::Astar, &PlannerParams::default()).expect("astar");
    let local = local_planner(LocalKind::Dwa, &sc, None, world.seed).expect("dwa");
    let e = nav
        .run(&sc, global, local, world.seed)
        .map_err(|e| TestCaseError::fail(format!("astar-dwa: error {e}")))?;
    check_episode(world, &e, "astar-dwa (Navigator)")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: NAV_CASES, ..ProptestConfig::default() })]

    #[test]
    fn navigator_episodes_agree_with_an_independent_replay(w in world()) {
        check_navigators(&w)?;
    }
}

/// A start exactly on the goal: `Navigator::run` succeeds in one step, and
/// so must `run_combo`. It used to end the episode as `no_path` before
/// moving: the corridor refinement (`corridor_route`, on by default)
/// collapsed the route `[start, goal]` (two equal points) to one point.
/// Found by the world property above with start cell = goal cell; fixed in
/// `combos::waypoints`.
#[test]
fn run_combo_with_the_start_on_the_goal_is_not_no_path() {
    let text = "[map]\nrows = [\"....\", \"....\", \"....\"]\n\
                [robot]\nstart = [1.5, 1.5]\n[goal]\nposition = [1.5, 1.5]\n";
    let sc = parse_scenario(
        text,
        std::path::Path::new("on-goal.toml"),
        std::path::Path::new("."),
        "on-goal",
    )
    .expect("loads");
    let nav = Navigator::default();
    let global = planner(PlannerKind::Astar, &PlannerParams::default()).expect("astar");
    let local = local_planner(LocalKind::Dwa, &sc, None, 1).expect("dwa");
    let e = nav.run(&sc, global, local, 1).expect("run");
    assert_eq!(e.outcome, Outcome::Success, "Navigator::run");
    for kind in [PlannerKind::Astar, PlannerKind::Iaco] {
        let run = run_combo(
            &sc,
            Combo::new(kind, LocalKind::Dwa),
            1,
            &QdwaSetup::Train(0),
            &nav,
            &RefineParams::default(),
        )
        .expect("run");
        assert!(run.episode.plan.found, "{kind}: the plan is found");
        assert_eq!(
            run.episode.outcome,
            Outcome::Success,
            "{kind}-dwa via run_combo"
        );
    }
}

/// The time limit is never overrun: with `time_limit = 0.15` s and
/// `dt = 0.1` s the simulator used to run two steps and report a success at
/// t = 0.2 s, after the limit (it took `ceil(limit / dt)` steps). Now it runs
/// the whole steps within the limit (and a limit below `dt`, which only code
/// can set, is a timeout at t = 0).
#[test]
fn the_simulator_never_runs_past_the_time_limit() {
    use iaco_qdwa::sim::Simulator;
    let scenario = |limit: f64| {
        let text = format!(
            "[map]\nrows = [\"....\", \"....\", \"....\"]\n[robot]\nstart = [1.5, 1.5]\n\
             [goal]\nposition = [2.005, 1.5]\ntolerance = 0.5\n[sim]\ndt = 0.1\n\
             time_limit = {limit:?}\n"
        );
        parse_scenario(
            &text,
            std::path::Path::new("limit.toml"),
            std::path::Path::new("."),
            "limit",
        )
        .expect("loads")
    };
    // Full speed ahead: 3 mm in the first step, 9 mm after the second, so
    // the goal (5 mm beyond the tolerance) is reached in step 2 at t = 0.2.
    let sc = scenario(0.25);
    let mut sim = Simulator::new(&sc);
    assert_eq!(sim.step((2.0, 0.0), Mode::Track).outcome, None);
    assert_eq!(
        sim.step((2.0, 0.0), Mode::Track).outcome,
        Some(Outcome::Success)
    );
    let sc = scenario(0.15);
    let mut sim = Simulator::new(&sc);
    let r = sim.step((2.0, 0.0), Mode::Track);
    assert_eq!(r.outcome, Some(Outcome::Timeout), "t = {}", sim.time());
    assert!(sim.time() <= 0.15);
    // A limit below dt is refused on loading; a scenario built in code with
    // one gets no step and is a timeout at t = 0.
    let mut sc = scenario(0.15);
    sc.spec.sim.time_limit = 0.05;
    let sim = Simulator::new(&sc);
    assert_eq!(sim.outcome(), Some(Outcome::Timeout));
    assert_eq!(sim.trace().len(), 1);
    // A limit that is a multiple of dt up to rounding keeps all its steps.
    let sc = scenario(0.3);
    let mut sim = Simulator::new(&sc);
    let mut steps = 0;
    while sim.outcome().is_none() {
        sim.step((0.0, 0.0), Mode::Track);
        steps += 1;
    }
    assert_eq!((steps, sim.outcome()), (3, Some(Outcome::Timeout)));
}
