//! Pins the plans of the three colony planners (aco, aco-elitist, iaco) on
//! both colony graphs (`cells`, `field`), 30 iterations, on two random maps
//! and a maze of `benches/support/scale_maps.rs`, seeds 1 and 2: an FNV
//! digest of every length, path, explored cell, per-iteration best and mean
//! and convergence iteration. The digest was taken on the code before the
//! two graphs' loops became one (`global::colony`) and is unchanged by it;
//! `tests/digests.rs` pins the experiments, which walk the cell graph only.

use crate::scale_maps;

use iaco_qdwa::global::registry::{PlannerParams, planner};
use iaco_qdwa::global::{ColonyGraph, PlannerKind};
use iaco_qdwa::grid::Cell;

#[test]
fn colony_plans_on_both_graphs_are_pinned() {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    let maps = [
        (scale_maps::random_map(48, 20, 7), 48i32),
        (scale_maps::random_map(100, 20, 7), 100),
        (scale_maps::maze_map(41, 3), 41),
    ];
    for graph in [ColonyGraph::Field, ColonyGraph::Cells] {
        let mut params = PlannerParams::default();
        params.aco.graph = graph;
        params.aco.iterations = 30;
        for kind in [PlannerKind::Aco, PlannerKind::AcoElitist, PlannerKind::Iaco] {
            let p = planner(kind, &params).expect("planner");
            for (g, w) in &maps {
                for seed in 1..=2 {
                    let plan = p
                        .plan(g, Cell::new(1, 1), Cell::new(w - 2, w - 2), seed)
                        .expect("plan");
                    assert!(plan.found, "{graph:?} {kind} {w} seed {seed}");
                    eat(plan.length.to_bits());
                    for c in &plan.path {
                        eat(c.x as u64);
                        eat(c.y as u64);
                    }
                    for c in &plan.explored {
                        eat(c.x as u64 * 7919 + c.y as u64);
                    }
                    for v in plan
                        .best_per_iteration
                        .iter()
                        .chain(&plan.mean_per_iteration)
                    {
                        eat(v.to_bits());
                    }
                    eat(plan.converged_at.unwrap_or(999) as u64);
                }
            }
        }
    }
    assert_eq!(format!("{h:016x}"), "6b57264ceaf7c61e");
}
