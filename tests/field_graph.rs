//! The ant colonies on the field graph (`[aco] graph = "field"`, the default
//! `auto` on maps larger than 64 x 64): valid paths checked by brute force,
//! near the octile optimum on the 128 x 128 maze, determinism, and `auto`
//! keeping the paper's cell graph on the paper's map sizes, and the distance
//! field equal bit for bit to a binary-heap Dijkstra.

use crate::support;

use crate::scale_maps;

use std::collections::BinaryHeap;

use iaco_qdwa::global::aco_field::goal_distance_field;
use iaco_qdwa::global::aco_params::{AUTO_CELLS_LIMIT, ColonyGraph};
use iaco_qdwa::global::astar::{MOVE_COST, MoveMasks};
use iaco_qdwa::global::{Aco, AcoElitist, AcoParams, GlobalPlanner, Iaco, Plan};
use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::{read_map, read_scen};
use support::{data, segment_free};

fn small(graph: ColonyGraph) -> AcoParams {
    AcoParams {
        ants: 10,
        iterations: 10,
        graph,
        ..AcoParams::default()
    }
}

fn planners(p: &AcoParams) -> Vec<Box<dyn GlobalPlanner>> {
    vec![
        Box::new(Aco::new(p.clone()).unwrap()),
        Box::new(AcoElitist::new(p.clone()).unwrap()),
        Box::new(Iaco::new(p.clone()).unwrap()),
    ]
}

fn assert_valid(g: &Grid, plan: &Plan, start: Cell, goal: Cell, who: &str) {
    assert!(plan.found, "{who}: no path {start} -> {goal}");
    assert_eq!(plan.path.first(), Some(&start), "{who}");
    assert_eq!(plan.path.last(), Some(&goal), "{who}");
    for w in plan.path.windows(2) {
        assert!(segment_free(g, w[0], w[1]), "{who}: {} -> {}", w[0], w[1]);
    }
    assert_eq!(plan.iterations, Some(10), "{who}");
    assert_eq!(plan.best_per_iteration.len(), 10, "{who}");
}

#[test]
fn maze_routes_are_valid_and_near_the_octile_optimum() {
    let g = read_map(&data("maze-128-128-10.map")).unwrap();
    let scen = read_scen(&data("maze-128-128-10-even-1.scen")).unwrap();
    assert!(g.width() * g.height() > AUTO_CELLS_LIMIT);
    // `auto` resolves to the field graph on this map.
    let p = small(ColonyGraph::Auto);
    for e in scen.iter().rev().step_by(97).take(4) {
        for planner in planners(&p) {
            let plan = planner.plan(&g, e.start, e.goal, 7).unwrap();
            assert_valid(&g, &plan, e.start, e.goal, planner.name());
            // Ten colony iterations on ten-cell corridors: within 5 % of the
            // octile optimum, and IACO's pruned route within it.
            let bound = if planner.name() == "iaco" { 1.0 } else { 1.05 };
            assert!(
                plan.length <= bound * e.optimal + 1e-6,
                "{} line {}: {} > {bound} x optimum {}",
                planner.name(),
                e.line,
                plan.length,
                e.optimal
            );
        }
    }
}

#[test]
fn field_plans_are_deterministic_and_seeded() {
    let g = read_map(&data("arena.map")).unwrap();
    let scen = read_scen(&data("arena.map.scen")).unwrap();
    let e = scen.last().unwrap();
    let p = small(ColonyGraph::Field);
    for planner in planners(&p) {
        let a = planner.plan(&g, e.start, e.goal, 3).unwrap();
        let b = planner.plan(&g, e.start, e.goal, 3).unwrap();
        assert_eq!(a, b, "{}", planner.name());
        assert_valid(&g, &a, e.start, e.goal, planner.name());
        assert!(a.length >= e.start.distance(e.goal) - 1e-9);
        assert!(!a.explored.is_empty());
    }
}

#[test]
fn auto_keeps_the_cell_graph_on_the_papers_sizes() {
    let g = read_map(&data("random-32-32-20.map")).unwrap();
    let scen = read_scen(&data("random-32-32-20-random-1.scen")).unwrap();
    let e = &scen[scen.len() / 2];
    let auto = Iaco::new(small(ColonyGraph::Auto)).unwrap();
    let cells = Iaco::new(small(ColonyGraph::Cells)).unwrap();
    assert_eq!(
        auto.plan(&g, e.start, e.goal, 5).unwrap(),
        cells.plan(&g, e.start, e.goal, 5).unwrap()
    );
    let field = Iaco::new(small(ColonyGraph::Field))
        .unwrap()
        .plan(&g, e.start, e.goal, 5)
        .unwrap();
    assert_valid(&g, &field, e.start, e.goal, "iaco field");
}

#[test]
fn unreachable_goals_and_bad_endpoints() {
    let g = Grid::from_rows(&["..#..", "..#..", "..#.."]).unwrap();
    let p = small(ColonyGraph::Field);
    for planner in planners(&p) {
        let plan = planner
            .plan(&g, Cell::new(0, 0), Cell::new(4, 2), 1)
            .unwrap();
        assert!(!plan.found, "{}", planner.name());
        assert!(plan.path.is_empty());
        let e = planner
            .plan(&g, Cell::new(2, 0), Cell::new(4, 2), 1)
            .unwrap_err();
        assert_eq!(e.field(), Some("start"), "{e}");
        let same = planner
            .plan(&g, Cell::new(1, 1), Cell::new(1, 1), 1)
            .unwrap();
        assert_eq!(same.path, vec![Cell::new(1, 1)]);
    }
}

/// The distance field of the previous version: Dijkstra's algorithm on a
/// binary heap keyed by the distance rounded to a power-of-two fraction of a
/// cell, a cell taken again when its label improves.
fn heap_field(masks: &MoveMasks, goal: usize) -> Vec<f64> {
    let n = masks.len();
    let mut d = vec![f64::INFINITY; n];
    let most = (n as f64 * std::f64::consts::SQRT_2).max(1.0);
    let scale = (36.0 - most.log2().ceil()).clamp(0.0, 30.0).exp2();
    let quant = move |dist: f64| -> u64 { (dist * scale) as u64 };
    let key = move |dist: f64, i: usize| -> u64 { !((quant(dist) << 28) | i as u64) };
    let mut heap = BinaryHeap::new();
    d[goal] = 0.0;
    heap.push(key(0.0, goal));
    while let Some(k) = heap.pop() {
        let k = !k;
        let i = (k & ((1 << 28) - 1)) as usize;
        let di = d[i];
        if quant(di) != k >> 28 {
            continue;
        }
        for (s, &cost) in MOVE_COST.iter().enumerate() {
            if masks.mask(i) & (1 << s) == 0 {
                continue;
            }
            let j = (i as isize + masks.offset(s)) as usize;
            let nd = di + cost;
            if nd < d[j] {
                d[j] = nd;
                heap.push(key(nd, j));
            }
        }
    }
    d
}

#[test]
fn the_bucket_field_equals_the_heap_dijkstra_bit_for_bit() {
    let mut maps: Vec<Grid> = (0..12)
        .map(|seed| scale_maps::random_map(40 + 13 * seed, 5 + 3 * seed as u32, seed as u64))
        .collect();
    maps.push(scale_maps::random_map(300, 20, 2026));
    maps.push(scale_maps::maze_map(129, 5));
    maps.push(read_map(&data("arena.map")).unwrap());
    for g in &maps {
        let m = MoveMasks::new(g);
        for goal in [
            Cell::new(1, 1),
            Cell::new(g.width() as i32 - 2, g.height() as i32 / 2),
        ] {
            if g.is_blocked(goal) {
                continue;
            }
            let gi = m.index(goal);
            let (a, b) = (goal_distance_field(&m, gi), heap_field(&m, gi));
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                assert_eq!(
                    x.to_bits(),
                    y.to_bits(),
                    "{}x{} goal {goal} cell {i}",
                    g.width(),
                    g.height()
                );
            }
        }
    }
}
