//! The particle swarm planner: paths are free (checked cell by cell with the
//! brute-force `segment_meets_cell`), connect start and goal, are reproducible,
//! and `found` is exactly reachability.

use std::collections::VecDeque;

use iaco_qdwa::ErrorKind;
use iaco_qdwa::global::any_angle::AnyAngle;
use iaco_qdwa::global::{GlobalPlanner, Plan, Pso, PsoParams};
use iaco_qdwa::grid::{Cell, Grid, segment_meets_cell};
use iaco_qdwa::rng::rng_from_seed;
use proptest::prelude::*;
use rand::RngExt;

/// A MovingAI `.map` file from `tests/data` (header up to the `map` line, then rows).
fn load_map(name: &str) -> Grid {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let rows: Vec<&str> = text
        .lines()
        .skip_while(|l| l.trim() != "map")
        .skip(1)
        .filter(|l| !l.is_empty())
        .collect();
    Grid::from_rows(&rows).unwrap()
}

/// The first `limit` queries of a `.scen` file: start, goal, optimal octile length.
fn load_scen(name: &str, limit: usize) -> Vec<(Cell, Cell, f64)> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .skip(1)
        .take(limit)
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let n = |i: usize| f[i].parse::<i32>().unwrap();
            (
                Cell::new(n(4), n(5)),
                Cell::new(n(6), n(7)),
                f[8].parse().unwrap(),
            )
        })
        .collect()
}

/// Reachability by breadth-first search over `Grid::neighbours`.
fn reachable(grid: &Grid, a: Cell, b: Cell) -> bool {
    let mut seen = vec![false; grid.width() * grid.height()];
    let mut q = VecDeque::from([a]);
    seen[grid.index(a)] = true;
    while let Some(c) = q.pop_front() {
        if c == b {
            return true;
        }
        for (n, _) in grid.neighbours(c) {
            if !seen[grid.index(n)] {
                seen[grid.index(n)] = true;
                q.push_back(n);
            }
        }
    }
    false
}

/// Every segment of `path` meets no blocked closed square, by brute force over
/// every cell of the segment's bounding box grown by one (off-map cells count as
/// blocked, so a vertex off the map fails too).
fn assert_free(grid: &Grid, path: &[Cell]) {
    for c in path {
        assert!(grid.is_free(*c), "vertex {c} is not a free cell");
    }
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let pa = (2 * i64::from(a.x) + 1, 2 * i64::from(a.y) + 1);
        let pb = (2 * i64::from(b.x) + 1, 2 * i64::from(b.y) + 1);
        for y in a.y.min(b.y) - 1..=a.y.max(b.y) + 1 {
            for x in a.x.min(b.x) - 1..=a.x.max(b.x) + 1 {
                let c = Cell::new(x, y);
                if grid.is_blocked(c) {
                    assert!(
                        !segment_meets_cell(pa, pb, 2, c),
                        "segment {a} -> {b} meets blocked cell {c}"
                    );
                }
            }
        }
    }
}

fn assert_plan_shape(grid: &Grid, plan: &Plan, start: Cell, goal: Cell, params: &PsoParams) {
    assert!(plan.found);
    assert_eq!(plan.path.first(), Some(&start));
    assert_eq!(plan.path.last(), Some(&goal));
    assert_free(grid, &plan.path);
    assert!((plan.length - iaco_qdwa::grid::path_length(&plan.path)).abs() < 1e-9);
    assert!(plan.length >= start.distance(goal) - 1e-9);
    assert_eq!(plan.iterations, Some(params.iterations));
    let conv = plan.converged_at.unwrap();
    assert!((1..=params.iterations).contains(&conv));
    assert_eq!(plan.best_per_iteration.len(), params.iterations);
    assert_eq!(plan.mean_per_iteration.len(), params.iterations);
    for (b, m) in plan.best_per_iteration.iter().zip(&plan.mean_per_iteration) {
        assert!(b.is_infinite() == m.is_infinite());
        assert!(*b <= *m + 1e-9);
        // Pruning only shortens: the result is no longer than any feasible particle.
        assert!(plan.length <= *b + 1e-9, "{} > {b}", plan.length);
    }
    assert!(!plan.explored.is_empty());
    assert!(plan.explored.iter().all(|c| grid.is_free(*c)));
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[test]
fn random_32_map_paths_are_free_and_near_optimal() {
    let grid = load_map("random-32-32-20.map");
    let params = PsoParams::default();
    let pso = Pso::new(params.clone()).unwrap();
    let queries = load_scen("random-32-32-20-random-1.scen", 60);
    let mut vs_octile = Vec::new();
    let mut vs_line = Vec::new();
    let mut vs_any = Vec::new();
    for (i, &(s, g, opt)) in queries.iter().enumerate() {
        let plan = pso.plan(&grid, s, g, i as u64).unwrap();
        assert_plan_shape(&grid, &plan, s, g, &params);
        // The exact any-angle optimum is a lower bound no free path can beat.
        let best = AnyAngle.plan(&grid, s, g, 0).unwrap().length;
        assert!(
            plan.length >= best - 1e-9,
            "{s} -> {g}: {} < optimum {best}",
            plan.length
        );
        if best > 0.0 {
            vs_any.push(plan.length / best);
        }
        vs_octile.push(plan.length / opt);
        if s != g {
            vs_line.push(plan.length / s.distance(g));
        }
    }
    let (mo, ml, ma) = (
        median(&mut vs_octile),
        median(&mut vs_line),
        median(&mut vs_any),
    );
    let worst = vs_octile.iter().copied().fold(0.0, f64::max);
    println!(
        "pso on random-32-32-20: median length / octile optimum {mo:.4}, / any-angle optimum {ma:.4}, / straight line {ml:.4}, worst / octile {worst:.4}"
    );
    // Any-angle paths after pruning should beat or match the octile optimum typically.
    assert!(mo <= 1.02, "median ratio to the octile optimum {mo}");
    assert!(worst <= 1.35, "worst ratio to the octile optimum {worst}");
}

#[test]
fn arena_map_paths_are_free() {
    let grid = load_map("arena.map");
    let params = PsoParams {
        particles: 20,
        iterations: 40,
        ..PsoParams::default()
    };
    let pso = Pso::new(params.clone()).unwrap();
    for (i, (s, g, opt)) in load_scen("arena.map.scen", 130)
        .into_iter()
        .step_by(13)
        .enumerate()
    {
        let plan = pso.plan(&grid, s, g, 100 + i as u64).unwrap();
        assert_plan_shape(&grid, &plan, s, g, &params);
        assert!(plan.length <= 1.5 * opt + 1e-9, "{} vs {opt}", plan.length);
    }
}

#[test]
fn maze_needs_repair_and_still_finds_a_free_path() {
    // Few particles and iterations on a maze: the swarm's best is rarely feasible,
    // so the A* repair must carry the result.
    let grid = load_map("maze-128-128-10.map");
    let params = PsoParams {
        particles: 6,
        iterations: 5,
        ..PsoParams::default()
    };
    let pso = Pso::new(params.clone()).unwrap();
    for (i, (s, g, opt)) in load_scen("maze-128-128-10-even-1.scen", 1000)
        .into_iter()
        .step_by(250)
        .enumerate()
    {
        let plan = pso.plan(&grid, s, g, i as u64).unwrap();
        assert!(plan.found);
        assert_eq!(plan.path.first(), Some(&s));
        assert_eq!(plan.path.last(), Some(&g));
        assert_free(&grid, &plan.path);
        assert!(plan.length <= 1.5 * opt + 1e-9, "{} vs {opt}", plan.length);
    }
}

#[test]
fn same_seed_same_plan() {
    let grid = load_map("random-32-32-20.map");
    let pso = Pso::default();
    let (s, g, _) = load_scen("random-32-32-20-random-1.scen", 1)[0];
    let a = pso.plan(&grid, s, g, 42).unwrap();
    let b = pso.plan(&grid, s, g, 42).unwrap();
    assert_eq!(a, b);
    // The per-iteration record depends on the seed (the swarm is random).
    let c = pso.plan(&grid, s, g, 43).unwrap();
    assert_ne!(a.mean_per_iteration, c.mean_per_iteration);
}

#[test]
fn open_map_gives_the_straight_line() {
    let grid = Grid::new(20, 12).unwrap();
    let (s, g) = (Cell::new(1, 2), Cell::new(18, 9));
    let plan = Pso::default().plan(&grid, s, g, 1).unwrap();
    assert_eq!(plan.path, vec![s, g]);
    assert_eq!(plan.turns, 0);
    assert!((plan.length - s.distance(g)).abs() < 1e-12);
}

#[test]
fn wall_with_a_gap_is_passed_through_the_gap() {
    let mut rows = vec!["...................."; 11];
    rows[5] = "############.#######";
    let grid = Grid::from_rows(&rows).unwrap();
    let (s, g) = (Cell::new(2, 0), Cell::new(2, 10));
    let params = PsoParams::default();
    let plan = Pso::default().plan(&grid, s, g, 5).unwrap();
    assert_plan_shape(&grid, &plan, s, g, &params);
    assert!(plan.path.contains(&Cell::new(12, 4)) || plan.path.contains(&Cell::new(12, 6)));
}

#[test]
fn unreachable_goal_is_not_found_without_running_the_swarm() {
    let grid = Grid::from_rows(&["......", "....#.", "...#.#", "....#."]).unwrap();
    let plan = Pso::default()
        .plan(&grid, Cell::new(0, 0), Cell::new(4, 2), 3)
        .unwrap();
    assert!(!plan.found);
    assert!(plan.path.is_empty());
    assert_eq!(plan.iterations, Some(0));
    assert!(plan.best_per_iteration.is_empty());
}

#[test]
fn start_equal_to_goal_is_a_one_cell_path() {
    let grid = Grid::new(3, 3).unwrap();
    let c = Cell::new(1, 1);
    let plan = Pso::default().plan(&grid, c, c, 0).unwrap();
    assert!(plan.found);
    assert_eq!(plan.path, vec![c]);
    assert_eq!(plan.length, 0.0);
}

#[test]
fn bad_endpoints_and_parameters_are_bad_input() {
    let grid = Grid::from_rows(&["..#", "..."]).unwrap();
    let e = Pso::default()
        .plan(&grid, Cell::new(2, 0), Cell::new(0, 1), 0)
        .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::BadInput);
    assert_eq!(e.field(), Some("start"));
    let e = Pso::default()
        .plan(&grid, Cell::new(0, 0), Cell::new(5, 1), 0)
        .unwrap_err();
    assert_eq!(e.field(), Some("goal"));
    let bad = PsoParams {
        w_max: f64::NAN,
        ..PsoParams::default()
    };
    assert_eq!(Pso::new(bad.clone()).unwrap_err().field(), Some("w_max"));
    let e = Pso { params: bad }
        .plan(&grid, Cell::new(0, 0), Cell::new(0, 1), 0)
        .unwrap_err();
    assert_eq!(e.field(), Some("w_max"));
}

/// A random grid with its start and goal (both free).
fn random_case(w: usize, h: usize, density: f64, seed: u64) -> (Grid, Cell, Cell) {
    let mut rng = rng_from_seed(seed);
    let mut grid = Grid::new(w, h).unwrap();
    for y in 0..h as i32 {
        for x in 0..w as i32 {
            if rng.random::<f64>() < density {
                grid.set_blocked(Cell::new(x, y), true);
            }
        }
    }
    let s = Cell::new(rng.random_range(0..w as i32), rng.random_range(0..h as i32));
    let g = Cell::new(rng.random_range(0..w as i32), rng.random_range(0..h as i32));
    grid.set_blocked(s, false);
    grid.set_blocked(g, false);
    (grid, s, g)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_grids_found_iff_reachable_and_free(
        w in 1usize..14,
        h in 1usize..14,
        density in 0.0f64..0.45,
        seed in any::<u64>(),
        k in 1usize..6,
    ) {
        let (grid, s, g) = random_case(w, h, density, seed);
        let params = PsoParams { particles: 8, iterations: 12, waypoints: k, ..PsoParams::default() };
        let pso = Pso::new(params).unwrap();
        let plan = pso.plan(&grid, s, g, seed).unwrap();
        prop_assert_eq!(plan.found, reachable(&grid, s, g));
        if plan.found {
            prop_assert_eq!(plan.path.first(), Some(&s));
            prop_assert_eq!(plan.path.last(), Some(&g));
            assert_free(&grid, &plan.path);
        } else {
            prop_assert!(plan.path.is_empty());
        }
        prop_assert_eq!(&plan, &pso.plan(&grid, s, g, seed).unwrap());
    }
}
