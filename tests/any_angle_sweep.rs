//! The exact any-angle planner's shadow sweep (`any_angle`) against the
//! monotone reach it replaced (`any_angle_reach`): the two must relax the
//! same edges in the same order, so the paths, the expansions and the Theta*
//! bound must be identical, on the MovingAI maps of `tests/data` (every
//! 7th, 5th and, over the first 530 lines, 53rd query; the maze's reach is
//! slow in a debug build) and on seeded
//! random maps of every density, with obstacles on the border, in corridors
//! and in open rooms. Their exactness against an independent brute force is
//! tested in `tests/exact_planners.rs`.

use crate::support;

use iaco_qdwa::global::any_angle::{AnyAngleResult, any_angle, any_angle_reach};
use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::read_scen;
use iaco_qdwa::io::{MapLoadOptions, load_map};
use iaco_qdwa::rng::rng_from_seed;
use rand::RngExt;
use support::data;

fn assert_same(grid: &Grid, start: Cell, goal: Cell, what: &str) -> AnyAngleResult {
    let sweep = any_angle(grid, start, goal);
    let reach = any_angle_reach(grid, start, goal);
    assert_eq!(sweep.path, reach.path, "{what}: paths differ");
    assert_eq!(sweep.expanded, reach.expanded, "{what}: expansions differ");
    assert_eq!(
        sweep.theta_length.to_bits(),
        reach.theta_length.to_bits(),
        "{what}: bounds differ"
    );
    sweep
}

#[test]
fn sweep_equals_reach_on_the_movingai_maps() {
    // (map, scen, every n-th line, at most so many): the maze's first half
    // only, whose routes are shorter.
    for (map, scen, step, most) in [
        ("arena.map", "arena.map.scen", 7, 20),
        (
            "random-32-32-20.map",
            "random-32-32-20-random-1.scen",
            5,
            90,
        ),
        ("maze-128-128-10.map", "maze-128-128-10-even-1.scen", 53, 10),
    ] {
        let grid = load_map(&data(map), &MapLoadOptions::default()).expect("map");
        let entries = read_scen(&data(scen)).expect("scen");
        let mut n = 0;
        for e in entries.iter().step_by(step).take(most) {
            let r = assert_same(&grid, e.start, e.goal, &format!("{scen} line {}", e.line));
            let len = iaco_qdwa::grid::path_length(&r.path);
            // The any-angle optimum is at most the octile optimum.
            assert!(len <= e.optimal + 1e-6, "{scen} line {}", e.line);
            n += 1;
        }
        assert!(n >= 5, "{scen}: only {n} queries");
    }
}

fn random_grid(w: usize, h: usize, percent: u32, seed: u64) -> Grid {
    let mut rng = rng_from_seed(seed);
    let mut g = Grid::new(w, h).expect("grid");
    for i in 0..w * h {
        if rng.random_range(0..100u32) < percent {
            g.set_blocked(g.cell_of(i), true);
        }
    }
    g
}

#[test]
fn sweep_equals_reach_on_random_maps() {
    let mut rng = rng_from_seed(24);
    let mut found = 0;
    for case in 0..240u64 {
        let w = rng.random_range(2..=40usize);
        let h = rng.random_range(1..=40usize);
        let percent = [0, 5, 10, 20, 30, 40][case as usize % 6];
        let mut g = random_grid(w, h, percent, 1000 + case);
        let start = Cell::new(rng.random_range(0..w as i32), rng.random_range(0..h as i32));
        let goal = Cell::new(rng.random_range(0..w as i32), rng.random_range(0..h as i32));
        g.set_blocked(start, false);
        g.set_blocked(goal, false);
        let r = assert_same(&g, start, goal, &format!("case {case}: {:?}", g.to_rows()));
        if r.path.len() > 2 {
            found += 1;
        }
    }
    assert!(found > 100, "only {found} maps with a turning path");
}

#[test]
fn sweep_equals_reach_in_rooms_and_corridors() {
    // Open rooms joined by doors one cell wide, diagonal walls and pillars:
    // long sight lines grazing corners, where the sweep's shadow edges matter.
    let rows = [
        "........................#...........",
        "..#.....................#...........",
        "...#....................#.....#.....",
        "....#.......................#.......",
        ".....#..................#...........",
        "........####.#######.####...........",
        "........#...........#...............",
        "........#...#...#...#....##.##.##...",
        "........#...........#...............",
        "........#....#.#....#.......#.......",
        "........#...........#......#.#......",
        "....................#.......#.......",
        "........#...........#...............",
        "........#############..........#....",
        ".................................#..",
        "....##..##..##..##..##..##.......#..",
    ];
    let g = Grid::from_rows(&rows).expect("grid");
    let mut rng = rng_from_seed(7);
    for q in 0..60 {
        let free: Vec<Cell> = (0..g.width() * g.height())
            .map(|i| g.cell_of(i))
            .filter(|&c| !g.is_blocked(c))
            .collect();
        let s = free[rng.random_range(0..free.len())];
        let t = free[rng.random_range(0..free.len())];
        assert_same(&g, s, t, &format!("query {q}: {s} -> {t}"));
    }
}
