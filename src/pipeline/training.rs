//! QDWA's training for a combination: on the route a run of it tracks
//! ([`train_route`]) or on its own plan ([`train_combo`]).

use std::time::Instant;

use crate::error::Result;
use crate::global::GlobalPlanner;
use crate::local::qtable::QTable;
use crate::nav::Navigator;
use crate::pipeline::learning::{Training, train_on_path};
use crate::rng::derive_seed;
use crate::scenario::Scenario;
use crate::sim::Outcome;

use super::registry::*;
use super::route::*;
use crate::rng::TRAIN_STREAM;

/// Most training episodes of a QDWA run (the default of [`super::QdwaSetup::Train`]).
pub const TRAIN_EPISODES: usize = 60;

/// A Q-table learned for a combination on a scenario ([`train_combo`]).
#[derive(Debug, Clone)]
pub struct TrainedTable {
    /// The table.
    pub table: QTable,
    /// Wall-clock milliseconds of the training (planning included).
    pub train_ms: f64,
    /// Training episodes run.
    pub episodes: usize,
    /// Training episodes that reached the goal.
    pub successes: usize,
    /// The episode at which the moving-average reward settled.
    pub settled_at: Option<usize>,
}

/// Trains QDWA for `combo` on `scenario`: the global planner plans with
/// `seed`, and QDWA trains on that route (at most `episodes` episodes) with
/// seed `derive_seed(seed, TRAIN_STREAM)`. `None` when there is no path.
pub fn train_combo(
    scenario: &Scenario,
    combo: Combo,
    seed: u64,
    episodes: usize,
    navigator: &Navigator,
    refine: &RefineParams,
) -> Result<Option<TrainedTable>> {
    let clock = Instant::now();
    let global = global_planner(combo.global, scenario)?;
    let Some(training) = train_route(scenario, global.as_ref(), seed, episodes, navigator, refine)?
    else {
        return Ok(None);
    };
    Ok(Some(TrainedTable {
        train_ms: clock.elapsed().as_secs_f64() * 1e3,
        episodes: training.episodes.len(),
        successes: training
            .episodes
            .iter()
            .filter(|e| e.outcome == Outcome::Success.name())
            .count(),
        settled_at: training.settled_at,
        table: training.table,
    }))
}

/// QDWA's training on the route a run of `global` with run seed `seed`
/// tracks ([`super::run_combo`]'s step 2): `global` plans with `seed`, the route is
/// made by [`waypoints`], and QDWA trains on it from the biased initial table
/// (at most `episodes` episodes, seed `derive_seed(seed, TRAIN_STREAM)`),
/// replanning as `navigator` says. The table equals the one a
/// [`super::QdwaSetup::Train`] run with the same seed learns before its measured
/// episode. `None` when there is no path.
pub fn train_route(
    scenario: &Scenario,
    global: &dyn GlobalPlanner,
    seed: u64,
    episodes: usize,
    navigator: &Navigator,
    refine: &RefineParams,
) -> Result<Option<Training>> {
    refine.validate().map_err(|e| e.in_section("refine"))?;
    let (plan, global_ms) = navigator.plan_cells(scenario, global, seed)?;
    let path = waypoints(scenario, &plan, navigator, refine);
    if path.len() < 2 {
        return Ok(None);
    }
    let replanner = replanner_of(global, navigator, refine);
    train_on_path(
        scenario,
        (global.name(), &plan, &path, global_ms),
        navigator,
        None,
        episodes,
        derive_seed(seed, TRAIN_STREAM),
        Some(&replanner),
    )
    .map(Some)
}
