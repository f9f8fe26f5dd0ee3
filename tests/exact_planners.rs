//! The exact planners (A*, Theta*, the any-angle optimum) against the shared
//! MovingAI scenarios and against brute-force references written here,
//! independently of the planners' code: an octile Dijkstra, a flood fill and
//! an all-pairs visibility graph whose segments are tested cell by cell with
//! `segment_meets_cell`.

use crate::support;

use std::collections::BinaryHeap;

use iaco_qdwa::global::any_angle::AnyAngle;
use iaco_qdwa::global::astar::{Astar, AstarSearch};
use iaco_qdwa::global::registry::exact_planner;
use iaco_qdwa::global::theta_star::ThetaStar;
use iaco_qdwa::global::{GlobalPlanner, PlannerKind};
use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::{check_scen, read_scen};
use iaco_qdwa::io::{MapLoadOptions, load_map};
use proptest::prelude::*;
use support::{MinEntry, data, segment_free};

const SCENARIOS: [(&str, &str); 3] = [
    ("arena.map", "arena.map.scen"),
    ("maze-128-128-10.map", "maze-128-128-10-even-1.scen"),
    ("random-32-32-20.map", "random-32-32-20-random-1.scen"),
];

/// Asserts a path goes from `start` to `goal` through free segments.
fn assert_valid_path(grid: &Grid, path: &[Cell], start: Cell, goal: Cell, what: &str) {
    assert_eq!(
        path.first(),
        Some(&start),
        "{what}: path does not start at start"
    );
    assert_eq!(
        path.last(),
        Some(&goal),
        "{what}: path does not end at goal"
    );
    for w in path.windows(2) {
        assert!(
            segment_free(grid, w[0], w[1]),
            "{what}: segment {} -> {} is not free",
            w[0],
            w[1]
        );
    }
}

/// The free 8-neighbours without corner cutting, written out here.
fn octile_moves(grid: &Grid, c: Cell) -> Vec<(Cell, f64)> {
    let mut out = Vec::new();
    for dy in -1..=1 {
        for dx in -1..=1 {
            if dx == 0 && dy == 0 {
                continue;
            }
            let n = Cell::new(c.x + dx, c.y + dy);
            if grid.is_blocked(n) {
                continue;
            }
            if dx != 0 && dy != 0 {
                if grid.is_blocked(Cell::new(c.x + dx, c.y))
                    || grid.is_blocked(Cell::new(c.x, c.y + dy))
                {
                    continue;
                }
                out.push((n, std::f64::consts::SQRT_2));
            } else {
                out.push((n, 1.0));
            }
        }
    }
    out
}

/// Dijkstra over an explicit edge function; returns the distance to `goal`.
fn dijkstra(
    n: usize,
    start: usize,
    goal: usize,
    edges: impl Fn(usize) -> Vec<(usize, f64)>,
) -> Option<f64> {
    let mut dist = vec![f64::INFINITY; n];
    let mut heap = BinaryHeap::new();
    dist[start] = 0.0;
    heap.push(MinEntry(0.0, start));
    while let Some(MinEntry(d, u)) = heap.pop() {
        if d > dist[u] {
            continue;
        }
        if u == goal {
            return Some(d);
        }
        for (v, w) in edges(u) {
            if d + w < dist[v] {
                dist[v] = d + w;
                heap.push(MinEntry(d + w, v));
            }
        }
    }
    None
}

fn octile_reference(grid: &Grid, start: Cell, goal: Cell) -> Option<f64> {
    dijkstra(
        grid.width() * grid.height(),
        grid.index(start),
        grid.index(goal),
        |u| {
            octile_moves(grid, grid.cell_of(u))
                .into_iter()
                .map(|(c, w)| (grid.index(c), w))
                .collect()
        },
    )
}

/// The any-angle optimum by brute force: every free cell a vertex, every
/// free segment between two of them an edge.
fn any_angle_reference(grid: &Grid, start: Cell, goal: Cell) -> Option<f64> {
    let n = grid.width() * grid.height();
    let free: Vec<usize> = (0..n).filter(|&i| grid.is_free(grid.cell_of(i))).collect();
    let mut adj = vec![Vec::new(); n];
    for (k, &a) in free.iter().enumerate() {
        for &b in &free[k + 1..] {
            let (ca, cb) = (grid.cell_of(a), grid.cell_of(b));
            if segment_free(grid, ca, cb) {
                let d = ca.distance(cb);
                adj[a].push((b, d));
                adj[b].push((a, d));
            }
        }
    }
    dijkstra(n, grid.index(start), grid.index(goal), |u| adj[u].clone())
}

/// Cells reachable from `start` by 8-moves without corner cutting.
fn flood(grid: &Grid, start: Cell) -> Vec<bool> {
    let mut seen = vec![false; grid.width() * grid.height()];
    let mut stack = vec![start];
    seen[grid.index(start)] = true;
    while let Some(c) = stack.pop() {
        for (n, _) in octile_moves(grid, c) {
            let i = grid.index(n);
            if !seen[i] {
                seen[i] = true;
                stack.push(n);
            }
        }
    }
    seen
}

#[test]
fn astar_reproduces_every_scenario_line() {
    for (map, scen) in SCENARIOS {
        let grid = load_map(&data(map), &MapLoadOptions::default()).unwrap();
        let entries = read_scen(&data(scen)).unwrap();
        check_scen(&entries, &grid, &data(scen)).unwrap();
        assert!(
            entries.len() > 100,
            "{scen}: only {} entries",
            entries.len()
        );
        let mut search = AstarSearch::new(&grid);
        for e in &entries {
            let len = search
                .search(e.start, e.goal)
                .unwrap_or_else(|| panic!("{scen}:{} no path", e.line));
            assert!(
                (len - e.optimal).abs() < 1e-6,
                "{scen}:{}: {len} vs {}",
                e.line,
                e.optimal
            );
            let path = search.path();
            let measured = iaco_qdwa::grid::path_length(&path);
            assert!(
                (measured - e.optimal).abs() < 1e-6,
                "{scen}:{}: path length {measured}",
                e.line
            );
            assert_valid_path(&grid, &path, e.start, e.goal, &format!("{scen}:{}", e.line));
        }
    }
}

#[test]
fn planners_on_a_sample_of_scenario_lines() {
    for (map, scen) in SCENARIOS {
        let grid = load_map(&data(map), &MapLoadOptions::default()).unwrap();
        let entries = read_scen(&data(scen)).unwrap();
        for e in entries.iter().step_by(37) {
            let a = Astar.plan(&grid, e.start, e.goal, 1).unwrap();
            let t = ThetaStar.plan(&grid, e.start, e.goal, 1).unwrap();
            let y = AnyAngle.plan(&grid, e.start, e.goal, 1).unwrap();
            let at = format!("{scen}:{}", e.line);
            assert!((a.length - e.optimal).abs() < 1e-6, "{at}");
            assert!(!a.explored.is_empty());
            for (name, p) in [("astar", &a), ("theta-star", &t), ("any-angle", &y)] {
                assert!(p.found, "{at}: {name} found no path");
                assert_valid_path(&grid, &p.path, e.start, e.goal, &format!("{at} {name}"));
                assert!(p.iterations.is_none() && p.converged_at.is_none());
            }
            assert!(
                t.length <= a.length + 1e-9,
                "{at}: theta {} > astar {}",
                t.length,
                a.length
            );
            assert!(
                y.length <= t.length + 1e-9,
                "{at}: any {} > theta {}",
                y.length,
                t.length
            );
        }
    }
}

#[test]
fn registry_gives_the_three_exact_planners() {
    let grid = Grid::from_rows(&["....", ".##.", "...."]).unwrap();
    for kind in [
        PlannerKind::Astar,
        PlannerKind::ThetaStar,
        PlannerKind::AnyAngle,
    ] {
        let p = exact_planner(kind).unwrap();
        let plan = p.plan(&grid, Cell::new(0, 1), Cell::new(3, 1), 0).unwrap();
        assert!(plan.found, "{kind}");
        assert!(
            p.plan(&grid, Cell::new(1, 1), Cell::new(3, 1), 0).is_err(),
            "{kind}: blocked start accepted"
        );
        assert!(
            p.plan(&grid, Cell::new(0, 1), Cell::new(4, 1), 0).is_err(),
            "{kind}: outside goal accepted"
        );
    }
}

/// A cell-centre path where the best turning vertex is not next to any
/// obstacle: the any-angle optimum must still find it (cross-checked by
/// brute force).
#[test]
fn any_angle_matches_brute_force_on_handmade_maps() {
    let maps: [&[&str]; 3] = [
        &[
            "..........",
            "....#.....",
            "..........",
            "......#...",
            "..........",
        ],
        &[
            "...........",
            ".#.........",
            "...........",
            "........#..",
            "...#.......",
        ],
        &[
            "..#.......",
            "..#..###..",
            "..#.......",
            ".....#....",
            "#.....#...",
        ],
    ];
    for rows in maps {
        let grid = Grid::from_rows(rows).unwrap();
        let free: Vec<Cell> = (0..grid.width() * grid.height())
            .map(|i| grid.cell_of(i))
            .filter(|&c| grid.is_free(c))
            .collect();
        for (k, &a) in free.iter().enumerate().step_by(3) {
            for &b in free[k + 1..].iter().step_by(5) {
                let want = any_angle_reference(&grid, a, b);
                let got = AnyAngle.plan(&grid, a, b, 0).unwrap();
                match want {
                    Some(w) => assert!(
                        (got.length - w).abs() < 1e-9,
                        "{a} -> {b}: {} vs {w}",
                        got.length
                    ),
                    None => assert!(!got.found),
                }
            }
        }
    }
}

fn grid_strategy() -> impl Strategy<Value = (Grid, Cell, Cell)> {
    (2usize..=10, 2usize..=10, 0.0f64..0.45)
        .prop_flat_map(|(w, h, density)| {
            (
                Just((w, h)),
                proptest::collection::vec(proptest::bool::weighted(density), w * h),
                0..w * h,
                0..w * h,
            )
        })
        .prop_map(|((w, h), blocked, s, g)| {
            let mut grid = Grid::new(w, h).unwrap();
            for (i, &b) in blocked.iter().enumerate() {
                grid.set_blocked(grid.cell_of(i), b);
            }
            let (start, goal) = (grid.cell_of(s), grid.cell_of(g));
            grid.set_blocked(start, false);
            grid.set_blocked(goal, false);
            (grid, start, goal)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    #[test]
    fn exact_planners_agree_with_references((grid, start, goal) in grid_strategy()) {
        let reach = flood(&grid, start)[grid.index(goal)];
        let octile = octile_reference(&grid, start, goal);
        let brute = any_angle_reference(&grid, start, goal);
        prop_assert_eq!(octile.is_some(), reach);
        prop_assert_eq!(brute.is_some(), reach);

        let a = Astar.plan(&grid, start, goal, 7).unwrap();
        let t = ThetaStar.plan(&grid, start, goal, 7).unwrap();
        let y = AnyAngle.plan(&grid, start, goal, 7).unwrap();
        if !reach {
            let component = flood(&grid, start).iter().filter(|&&b| b).count();
            for (name, p) in [("astar", &a), ("theta-star", &t), ("any-angle", &y)] {
                prop_assert!(!p.found, "{} found a path to an unreachable goal", name);
                prop_assert!(p.path.is_empty());
                // It gives up after exhausting the start's component, no more.
                prop_assert!(p.explored.len() <= component, "{}: {} > {}", name, p.explored.len(), component);
            }
            return Ok(());
        }
        let (octile, brute) = (octile.unwrap(), brute.unwrap());
        for (name, p) in [("astar", &a), ("theta-star", &t), ("any-angle", &y)] {
            prop_assert!(p.found, "{} found no path", name);
            assert_valid_path(&grid, &p.path, start, goal, name);
            prop_assert!((p.length - iaco_qdwa::grid::path_length(&p.path)).abs() < 1e-12);
        }
        prop_assert!((a.length - octile).abs() < 1e-9, "astar {} vs reference {}", a.length, octile);
        prop_assert!((y.length - brute).abs() < 1e-9, "any-angle {} vs brute force {}", y.length, brute);
        prop_assert!(y.length <= t.length + 1e-9, "any {} > theta {}", y.length, t.length);
        prop_assert!(t.length <= a.length + 1e-9, "theta {} > astar {}", t.length, a.length);

        // Same seed, same path (and for exact planners any seed).
        for p in [&Astar as &dyn GlobalPlanner, &ThetaStar, &AnyAngle] {
            let first = p.plan(&grid, start, goal, 7).unwrap();
            let again = p.plan(&grid, start, goal, 7).unwrap();
            prop_assert_eq!(&first, &again);
        }
    }
}

/// The any-angle optimum restricted to "corner" vertices: start, goal and the
/// free cells with a blocked (or off-map) cell among their 8 neighbours.
fn corner_vertices_optimum(grid: &Grid, start: Cell, goal: Cell) -> Option<f64> {
    let n = grid.width() * grid.height();
    let near_obstacle = |c: Cell| {
        (-1..=1).any(|dy| (-1..=1).any(|dx| grid.is_blocked(Cell::new(c.x + dx, c.y + dy))))
    };
    let verts: Vec<usize> = (0..n)
        .filter(|&i| {
            let c = grid.cell_of(i);
            grid.is_free(c) && (c == start || c == goal || near_obstacle(c))
        })
        .collect();
    let mut adj = vec![Vec::new(); n];
    for (k, &a) in verts.iter().enumerate() {
        for &b in &verts[k + 1..] {
            let (ca, cb) = (grid.cell_of(a), grid.cell_of(b));
            if segment_free(grid, ca, cb) {
                let d = ca.distance(cb);
                adj[a].push((b, d));
                adj[b].push((a, d));
            }
        }
    }
    dijkstra(n, grid.index(start), grid.index(goal), |u| adj[u].clone())
}

/// Why the any-angle planner takes every free cell as a possible vertex:
/// on seeded random maps, vertices next to obstacles are not always enough
/// for the cell-centre optimum. The maps where they fall short are kept as
/// checks that the planner still finds the true optimum there.
#[test]
fn corner_cells_are_not_a_sufficient_vertex_set() {
    use rand::RngExt;
    let mut rng = iaco_qdwa::rng::rng_from_seed(11);
    let mut shortfalls = 0;
    for _ in 0..300 {
        let (w, h) = (rng.random_range(6..=14), rng.random_range(4..=9));
        let mut grid = Grid::new(w, h).unwrap();
        for i in 0..w * h {
            if rng.random::<f64>() < 0.12 {
                grid.set_blocked(grid.cell_of(i), true);
            }
        }
        let start = Cell::new(0, rng.random_range(0..h as i32));
        let goal = Cell::new(w as i32 - 1, rng.random_range(0..h as i32));
        grid.set_blocked(start, false);
        grid.set_blocked(goal, false);
        let (Some(full), Some(corner)) = (
            any_angle_reference(&grid, start, goal),
            corner_vertices_optimum(&grid, start, goal),
        ) else {
            continue;
        };
        assert!(corner >= full - 1e-9);
        let got = AnyAngle.plan(&grid, start, goal, 0).unwrap();
        assert!(
            (got.length - full).abs() < 1e-9,
            "{:?}: {} vs {full}",
            grid.to_rows(),
            got.length
        );
        if corner > full + 1e-9 {
            shortfalls += 1;
        }
    }
    assert!(shortfalls > 0, "no map where corner vertices fall short");
    eprintln!("corner vertices fell short of the optimum on {shortfalls} of 300 maps");
}
