//! One episode as `navigate` runs it, for the command line and the library
//! callers ([`crate::api::navigate`], the Python bindings) alike: the
//! navigator of a scenario's `[nav]` section, the checks of a request, and
//! the one branching between a planner combination ([`super::run_combo`]),
//! the straight segment with QDWA trained on it ([`super::run_qdwa_with`])
//! and the straight segment with a given local planner.

use crate::error::{Error, Result};
use crate::global::PlannerKind;
use crate::local::qdwa::Mode as QdwaMode;
use crate::local::qtable::QTable;
use crate::nav::{AvoidPolicy, Episode, Navigator, Replan, StraightLine};
use crate::scenario::Scenario;

use super::learning::MAX_EPISODES;
use super::{Combo, LocalKind, QdwaSetup, local_planner_in, run_combo, run_qdwa_with};

/// The navigator of `scenario`: its `[nav]` section (defaults where the
/// file has none, `--set nav.KEY=VALUE` applied), validated.
pub fn navigator(scenario: &Scenario) -> Result<Navigator> {
    Navigator::new(scenario.spec.nav.clone())
}

/// Sets the avoid and replan policies of `scenario`'s `[nav]` where given:
/// the command line's `--avoid X` and `--replan X`, which beat the file and
/// `--set nav.avoid`/`--set nav.replan` (not recorded among the overrides,
/// so a run's `overrides` list only its `--set` options).
pub fn set_policies(scenario: &mut Scenario, avoid: Option<AvoidPolicy>, replan: Option<Replan>) {
    if let Some(a) = avoid {
        scenario.spec.nav.avoid = a;
    }
    if let Some(r) = replan {
        scenario.spec.nav.replan = r;
    }
}

/// The navigator an experiment runs on `scenario`: the scenario's `[nav]`
/// with `base`'s avoid and replan policies (an experiment chooses those per
/// table; the file and `--set nav.KEY=VALUE` give the rest).
pub fn navigator_on(base: &Navigator, scenario: &Scenario) -> Navigator {
    Navigator {
        params: crate::nav::NavParams {
            avoid: base.params.avoid,
            replan: base.params.replan,
            ..scenario.spec.nav.clone()
        },
    }
}

/// What `navigate` runs: the global planner (`None`: the straight segment,
/// `--global straight`), the local planner, the seed, the most training
/// episodes of QDWA inside the run and the saved Q-table it uses frozen.
#[derive(Debug, Clone)]
pub struct EpisodeRequest {
    /// The global planner; `None` for the start-goal segment.
    pub global: Option<PlannerKind>,
    /// The local planner.
    pub local: LocalKind,
    /// The run seed.
    pub seed: u64,
    /// Most training episodes of QDWA inside the run (without a table).
    pub train_episodes: usize,
    /// A saved Q-table, used frozen (`--qtable`; QDWA only).
    pub table: Option<QTable>,
}

/// The checks of a request before anything runs: a Q-table only with QDWA
/// (`has_table`: `--qtable` given), at most [`MAX_EPISODES`] training
/// episodes.
pub fn check_request(local: LocalKind, has_table: bool, train_episodes: usize) -> Result<()> {
    if has_table && local != LocalKind::Qdwa {
        return Err(Error::bad_input(format!(
            "--qtable needs --local qdwa, got --local {}",
            local.name()
        ))
        .with_field("--qtable"));
    }
    if train_episodes > MAX_EPISODES {
        return Err(Error::out_of_range_count(
            "--train-episodes",
            train_episodes as u64,
            &format!("[0, {MAX_EPISODES}]"),
        ));
    }
    Ok(())
}

/// The episode `navigate` runs with `nav`, and QDWA's training inside the
/// run (episodes, milliseconds) when it trained. A named planner is the run
/// of that combination ([`run_combo`], its route refined by `[nav.refine]`);
/// the straight segment with QDWA and no table trains as a run of
/// `experiment local` does ([`run_qdwa_with`]; the record names the run
/// seed, which reproduces it); else the local planner drives on the segment.
pub fn episode(
    scenario: &Scenario,
    nav: &Navigator,
    request: EpisodeRequest,
) -> Result<(Episode, Option<(usize, f64)>)> {
    check_request(
        request.local,
        request.table.is_some(),
        request.train_episodes,
    )?;
    let seed = request.seed;
    let Some(kind) = request.global else {
        if request.local == LocalKind::Qdwa && request.table.is_none() && request.train_episodes > 0
        {
            let mut run = run_qdwa_with(scenario, nav, seed, request.train_episodes)?;
            run.episode.seed = seed;
            return Ok((run.episode, Some((run.training.len(), run.train_ms))));
        }
        let mode = match request.table {
            Some(_) => QdwaMode::Frozen,
            None => QdwaMode::Learning,
        };
        let local = local_planner_in(request.local, scenario, request.table, mode, seed)?;
        return Ok((
            nav.run(scenario, Box::new(StraightLine), local, seed)?,
            None,
        ));
    };
    let setup = match request.table {
        Some(table) => QdwaSetup::Frozen(table),
        None => QdwaSetup::Train(request.train_episodes),
    };
    let run = run_combo(
        scenario,
        Combo::new(kind, request.local),
        seed,
        &setup,
        nav,
        &nav.params.refine,
    )?;
    let training = (run.train_episodes > 0).then_some((run.train_episodes, run.train_ms));
    Ok((run.episode, training))
}
