//! The pipeline: the navigator's planner combinations: a global planner and a local
//! planner, both configured from the scenario, run through Algorithm 1
//! ([`crate::nav`]).
//!
//! The paper's combinations are `aco-dwa`, `iaco-dwa`, `aco-qdwa`,
//! `iaco-qdwa` and `pso-dwa` ([`COMBOS`]); any global planner of
//! [`crate::global::PlannerKind`] pairs with either local planner (`astar-qdwa`, ...).
//!
//! Parameters are shared: every combination reads the scenario's `[aco]`
//! (ACO, IACO and the elitist ACO), `[pso]`, `[dwa]` and `[qdwa]` sections,
//! so `aco-dwa` and `aco-qdwa` use the same colony and `aco-qdwa` and
//! `iaco-qdwa` the same learner.
//!
//! # One seeded run ([`run_combo`])
//!
//! With run seed `s`:
//!
//! 1. The global planner plans once on the known map with seed `s`
//!    ([`Navigator::plan`]).
//! 2. For QDWA, the Q-table is learned **inside the run**
//!    ([`QdwaSetup::Train`]): episodic training (Section 3.2.5,
//!    [`crate::pipeline::learning::train`]) on this run's global path,
//!    from the biased initial table, with seed
//!    `derive_seed(s, TRAIN_STREAM)`, at most `episodes` episodes (stopping
//!    early when the moving-average reward settles). A saved table can be
//!    given instead ([`QdwaSetup::Table`]).
//! 3. The measured episode runs with seed `derive_seed(s, MEASURED_STREAM)`;
//!    QDWA goes on learning online in it (epsilon-greedy, Eq. 23), as the
//!    paper's QDWA is "trained online during navigation".
//!
//! The run's `compute_ms` is the planners' wall-clock time in the measured
//! episode (global planning + every control cycle); the training's wall-clock
//! time is reported apart ([`ComboRun::train_ms`]).
//!
//! # Modules
//!
//! * [`registry`]: the combinations and the planners of a kind, configured
//!   from the scenario;
//! * [`route`]: the one route maker, for the first plan and every replan;
//! * [`learning`]: QDWA's episodic training (Section 3.2.5);
//! * [`training`]: QDWA's training on a combination's route;
//! * [`record`]: the run record of an episode, built in one place;
//! * [`diagnosis`]: failure causes and the known-future yardstick;
//! * this module: [`run_combo`], the one entry point that runs a configured
//!   combination on a scenario.

pub mod diagnosis;
pub mod learning;
pub mod navigate;
pub mod preset;
pub mod record;
pub mod registry;
pub mod route;
pub mod training;

pub use diagnosis::*;
pub use preset::Preset;
pub use registry::*;
pub use route::*;
pub use training::*;

use std::time::Instant;

use crate::error::Result;
use crate::global::Plan;
use crate::local::Dwa;
use crate::local::qdwa::{Mode as QdwaMode, QdwaPlanner};
use crate::local::qtable::QTable;
use crate::nav::{Episode, Navigator, PlannedRoute, StraightLine};
use crate::pipeline::learning::{EpisodeRecord, train, train_on_path};
use crate::rng::derive_seed;
pub use crate::rng::{MEASURED_STREAM, TRAIN_STREAM};
use crate::scenario::Scenario;
use crate::sim::Outcome;

/// Where QDWA's Q-table comes from in a run.
#[derive(Debug, Clone)]
pub enum QdwaSetup {
    /// Train inside the run on its own global path, at most this many
    /// episodes, then go on learning online in the measured episode; 0 means
    /// no training episodes (the biased table, learning online only).
    Train(usize),
    /// Start from a given (saved) table and go on learning online.
    Table(QTable),
    /// A given (saved) table used greedily, without learning.
    Frozen(QTable),
}

impl Default for QdwaSetup {
    fn default() -> Self {
        QdwaSetup::Train(TRAIN_EPISODES)
    }
}

/// One run of a combination.
#[derive(Debug, Clone)]
pub struct ComboRun {
    /// The algorithm id (`iaco-qdwa`, ...).
    pub algorithm: String,
    /// The run seed.
    pub seed: u64,
    /// Metres per cell of the scenario's map (the plan's length is in cells).
    pub resolution: f64,
    /// The measured episode.
    pub episode: Episode,
    /// Wall-clock milliseconds of QDWA's training (0 without training).
    pub train_ms: f64,
    /// Training episodes run (0 without training).
    pub train_episodes: usize,
    /// Training episodes that reached the goal.
    pub train_successes: usize,
    /// The episode at which the training's moving-average reward settled.
    pub settled_at: Option<usize>,
}

/// Runs `combo` on `scenario` with run seed `seed` (see the module docs).
pub fn run_combo(
    scenario: &Scenario,
    combo: Combo,
    seed: u64,
    setup: &QdwaSetup,
    navigator: &Navigator,
    refine: &RefineParams,
) -> Result<ComboRun> {
    refine.validate().map_err(|e| e.in_section("refine"))?;
    // A preset combination (`default`) runs with the navigator it is
    // given, the preset's choices set ([`preset::Preset::apply`]).
    let preset_navigator;
    let (navigator, refine) = match combo.preset {
        Some(p) => {
            let mut params = navigator.params.clone();
            p.apply(&mut params);
            // `--set nav.KEY=VALUE` wins over the preset, as in `navigate`.
            let nav_sets: Vec<_> = scenario
                .overrides
                .iter()
                .filter(|o| o.section == crate::scenario::overrides::Section::Nav)
                .cloned()
                .collect();
            if !nav_sets.is_empty() {
                let mut s = scenario.clone();
                s.spec.nav = params;
                crate::scenario::overrides::apply(&mut s, &nav_sets)?;
                params = s.spec.nav;
            }
            preset_navigator = Navigator::new(params)?;
            (&preset_navigator, &preset_navigator.params.refine)
        }
        None => (navigator, refine),
    };
    let global = global_planner(combo.global, scenario)?;
    let (plan, global_ms) = navigator.plan_cells(scenario, global.as_ref(), seed)?;
    let path = waypoints(scenario, &plan, navigator, refine);
    let replanner = replanner_of(global.as_ref(), navigator, refine);
    let run_of = |episode| ComboRun {
        algorithm: combo.name(),
        seed,
        resolution: scenario.known.resolution(),
        episode,
        train_ms: 0.0,
        train_episodes: 0,
        train_successes: 0,
        settled_at: None,
    };
    if path.len() < 2 {
        let mut episode = no_path_episode(scenario, global.name(), &plan, global_ms, seed);
        episode.local = combo.local.name().to_string();
        return Ok(run_of(episode));
    }
    let mut training_of_run = None;
    let mut mode = QdwaMode::Learning;
    let table = match (combo.local, setup) {
        (LocalKind::Dwa, _) | (LocalKind::Qdwa, QdwaSetup::Train(0)) => None,
        (LocalKind::Qdwa, QdwaSetup::Table(t)) => Some(t.clone()),
        (LocalKind::Qdwa, QdwaSetup::Frozen(t)) => {
            mode = QdwaMode::Frozen;
            Some(t.clone())
        }
        (LocalKind::Qdwa, QdwaSetup::Train(episodes)) => {
            let clock = Instant::now();
            let training = train_on_path(
                scenario,
                (global.name(), &plan, &path, global_ms),
                navigator,
                None,
                *episodes,
                derive_seed(seed, TRAIN_STREAM),
                Some(&replanner),
            )?;
            let successes = training
                .episodes
                .iter()
                .filter(|e| e.outcome == Outcome::Success.name())
                .count();
            training_of_run = Some((
                clock.elapsed().as_secs_f64() * 1e3,
                training.episodes.len(),
                successes,
                training.settled_at,
            ));
            Some(training.table)
        }
    };
    let measured = derive_seed(seed, MEASURED_STREAM);
    let mut local = local_planner_in(combo.local, scenario, table, mode, measured)?;
    let route = PlannedRoute {
        global: global.name(),
        plan,
        path,
        global_ms,
    };
    let mut run = run_of(navigator.run_planned_with(
        scenario,
        route,
        local.as_mut(),
        measured,
        Some(&replanner),
    ));
    // The record names the run seed, which reproduces it, not its streams.
    run.episode.seed = seed;
    if let Some((ms, episodes, successes, settled)) = training_of_run {
        run.train_ms = ms;
        run.train_episodes = episodes;
        run.train_successes = successes;
        run.settled_at = settled;
    }
    Ok(run)
}

/// The episode of a run whose global planner found no path: it ends as
/// `no_path` before any step.
fn no_path_episode(
    scenario: &Scenario,
    global: &str,
    plan: &Plan,
    global_ms: f64,
    seed: u64,
) -> Episode {
    let route = PlannedRoute {
        global,
        plan: plan.clone(),
        path: Vec::new(),
        global_ms,
    };
    Navigator::default().run_planned(
        scenario,
        route,
        &mut Dwa::new(scenario.spec.dwa.clone()),
        seed,
    )
}

/// One measured episode and, for QDWA, its training.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The measured episode.
    pub episode: Episode,
    /// The training curve (QDWA only).
    pub training: Vec<EpisodeRecord>,
    /// Episode at which training settled (QDWA only).
    pub settled_at: Option<usize>,
    /// Wall-clock milliseconds of the training (0 for DWA).
    pub train_ms: f64,
}

/// One QDWA run along the straight line to the goal under `nav`: train from
/// the biased table with `seed` (at most `episodes` episodes), then one
/// measured episode that goes on learning online. `experiment local`'s QDWA
/// runs are this (`navigate --global straight --local qdwa`,
/// which with the default navigator and seed `derive_seed(base, i)` is run
/// `i` of Table 6).
pub fn run_qdwa_with(
    scenario: &Scenario,
    nav: &Navigator,
    seed: u64,
    episodes: usize,
) -> Result<RunResult> {
    let clock = std::time::Instant::now();
    let training = train(scenario, &StraightLine, nav, None, episodes, seed)?;
    let train_ms = clock.elapsed().as_secs_f64() * 1e3;
    let mut planner = QdwaPlanner::new(
        Dwa::new(scenario.spec.dwa.clone()),
        scenario.spec.qdwa.clone(),
        training.table,
        QdwaMode::Learning,
        seed,
    )?;
    let episode = nav.run_with(
        scenario,
        &StraightLine,
        &mut planner,
        derive_seed(seed, MEASURED_STREAM),
    )?;
    Ok(RunResult {
        episode,
        training: training.episodes,
        settled_at: training.settled_at,
        train_ms,
    })
}
