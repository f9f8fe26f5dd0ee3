//! The run record of an episode (`run.json`, the `navigate --json` object of
//! docs/design.md), built in one place from the scenario and the episode: what
//! `navigate --out`, the demo and the experiments' figures write and the
//! renderers read.

use crate::error::Result;
use crate::nav::Episode;
use crate::scenario::Scenario;
use crate::sim::Outcome;

/// The run file of an episode for the renderers: the `navigate --json`
/// record with the known map, unknown cells, sensing range, start, goal and
/// the collision point.
pub fn run_file(scenario: &Scenario, episode: &Episode) -> Result<crate::render::RunFile> {
    let mut run = crate::render::RunFile::from_record(episode.record());
    run.map = Some(crate::render::MapData::from_grid(&scenario.known));
    run.unknown_cells = scenario
        .unknown_cells
        .iter()
        .map(|c| [i64::from(c.x), i64::from(c.y)])
        .collect();
    run.sensing_range = Some(scenario.spec.sensing.range);
    run.start = Some(scenario.spec.robot.start);
    run.goal = Some(scenario.spec.goal.position);
    run.overrides = crate::scenario::overrides::texts(&scenario.overrides);
    run.perception = crate::perception::metrics::PerceptionRun::of(scenario, episode);
    let plan = &episode.plan;
    if plan.found {
        run.plan_path = plan
            .path
            .iter()
            .map(|&c| {
                let p = scenario.known.cell_to_world(c);
                [p.x, p.y]
            })
            .collect();
        run.plan_length_m = Some(plan.length * scenario.known.resolution());
    }
    if episode.outcome == Outcome::Collision {
        let tr = &episode.trace;
        if let (Some(x), Some(y)) = (tr.x.last(), tr.y.last()) {
            run.collision = Some([*x, *y]);
        }
    }
    Ok(run)
}
