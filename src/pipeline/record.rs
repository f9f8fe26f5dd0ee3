//! The run record of an episode (`run.json`, the `navigate --json` object of
//! docs/design.md), built in one place from the scenario and the episode: what
//! `navigate --out`, the demo and the experiments' figures write and the
//! renderers read.

use crate::error::Result;
use crate::nav::Episode;
use crate::results::run::{MapData, RunFile};
use crate::scenario::Scenario;
use crate::sim::Outcome;

/// The run file of an episode: every field of docs/design.md's `navigate
/// --json` object, with the known map, unknown cells, sensing range, start,
/// goal, the overrides, the planner's own path and the collision point.
pub fn run_file(scenario: &Scenario, episode: &Episode) -> Result<RunFile> {
    let mut trace = episode.trace.clone();
    let obstacles = std::mem::take(&mut trace.obstacles);
    let metrics = &episode.metrics;
    let (plan_path, plan_length_m) = plan_path(scenario, episode);
    let collision = match episode.outcome {
        Outcome::Collision => trace.x.last().zip(trace.y.last()).map(|(x, y)| [*x, *y]),
        _ => None,
    };
    Ok(RunFile {
        scenario: episode.scenario.clone(),
        global: episode.global.clone(),
        local: episode.local.clone(),
        avoid: Some(episode.avoid),
        seed: episode.seed,
        outcome: episode.outcome,
        time_to_goal_s: metrics.time_to_goal_s,
        path_length_m: metrics.path_length_m,
        global_path_length_m: metrics.global_path_length_m,
        compute_ms: metrics.compute_ms,
        steps: metrics.steps,
        global_path: episode.global_path.iter().map(|p| [p.x, p.y]).collect(),
        plan_path,
        plan_length_m,
        trace,
        obstacles,
        map: Some(MapData::from_grid(&scenario.known)),
        unknown_cells: scenario
            .unknown_cells
            .iter()
            .map(|c| [i64::from(c.x), i64::from(c.y)])
            .collect(),
        sensing_range: Some(scenario.spec.sensing.range),
        goal: Some(scenario.spec.goal.position),
        start: Some(scenario.spec.robot.start),
        collision,
        overrides: crate::scenario::overrides::texts(&scenario.overrides),
        replans: episode.replans.clone(),
        recoveries: episode.recoveries.clone(),
        passage_waits: episode.passage_waits.clone(),
        perception: crate::perception::metrics::PerceptionRun::of(
            scenario,
            &episode.trace,
            &episode.perception,
        ),
    })
}

/// The global planner's own path (cell centres, world metres) and its
/// length in metres; empty and `None` when it found none.
fn plan_path(scenario: &Scenario, episode: &Episode) -> (Vec<[f64; 2]>, Option<f64>) {
    let plan = &episode.plan;
    if !plan.found {
        return (Vec::new(), None);
    }
    let path = plan
        .path
        .iter()
        .map(|&c| {
            let p = scenario.known.cell_to_world(c);
            [p.x, p.y]
        })
        .collect();
    (path, Some(plan.length * scenario.known.resolution()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The record reads back as itself, bit for bit (the signed zeros and
    /// the shortest float forms included), with the contract's strings.
    #[test]
    fn the_run_file_round_trips_through_json() {
        let sc = crate::scenario::load("dynamic-state1").unwrap();
        let nav = crate::nav::Navigator::default();
        let global =
            crate::pipeline::global_planner(crate::global::PlannerKind::Astar, &sc).unwrap();
        let local =
            crate::pipeline::local_planner(crate::pipeline::LocalKind::Dwa, &sc, None, 1).unwrap();
        let ep = nav.run(&sc, global, local, 1).unwrap();
        let run = run_file(&sc, &ep).unwrap();
        let text = serde_json::to_string(&run).unwrap();
        let back: RunFile = serde_json::from_str(&text).unwrap();
        assert_eq!(back, run);
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["outcome"], ep.outcome.name());
        assert_eq!(v["avoid"], "local");
        assert!(
            v["trace"]["mode"]
                .as_array()
                .unwrap()
                .iter()
                .all(|m| m == "track" || m == "avoid")
        );
        assert!(v["trace"].get("obstacles").is_none());
        assert_eq!(v["obstacles"].as_array().unwrap().len(), sc.obstacles.len());
    }
}
