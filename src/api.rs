//! Entry points for programs that embed the library (the Python bindings in
//! `python/`, docs/python.md): each does what one command of the command
//! line does, with the same checks and the same messages, and returns the
//! document that command prints with `--json`.
//!
//! * [`plan`]: `plan --map FILE --planner NAME --start X,Y --goal X,Y --seed S --json`
//!   on a grid already in memory, with the `[aco]`/`[pso]` parameters settable;
//! * [`navigate`]: `navigate SCENARIO --preset ... --global ... --local ... --json`
//!   on a scenario already loaded;
//! * [`experiment()`]: `experiment NAME --runs N --seed S --jobs J --json`,
//!   without the output directory.
//!
//! These functions only call the library's public API; they are the one place
//! a binding has to follow when that API moves.

use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use crate::combos::LocalKind;
use crate::error::{Error, Result};
use crate::experiment::{self, ExperimentConfig, MAX_RUNS, Results};
use crate::global::registry::{PlannerParams, planner};
use crate::global::{AcoParams, PlannerKind, PsoParams, check_endpoints};
use crate::grid::{Cell, Grid};
use crate::local::qtable::QTable;
use crate::nav::{AvoidPolicy, Replan};
use crate::pipeline::Preset;
use crate::pipeline::navigate as episode;
use crate::render::RunFile;
use crate::scenario::Scenario;
use crate::scenario::overrides;

/// The JSON object `plan --json` prints for one query (docs/cli.md): `length`
/// and `turns` are null when no path was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanRecord {
    /// The planner's name.
    pub planner: String,
    /// The start cell, column and row from the top.
    pub start: [i32; 2],
    /// The goal cell.
    pub goal: [i32; 2],
    /// Whether a path was found.
    pub found: bool,
    /// The path's cells, start to goal (empty when none).
    pub path: Vec<[i32; 2]>,
    /// The path's length in cells.
    pub length: Option<f64>,
    /// The path's turning points.
    pub turns: Option<usize>,
    /// Iterations run (iterative planners).
    pub iterations: Option<usize>,
    /// The 1-based iteration of the last improvement (iterative planners).
    pub converged_at: Option<usize>,
    /// Wall time of the query, milliseconds.
    pub time_ms: f64,
    /// The optimal length of a `.scen` query (null without one).
    pub optimal: Option<f64>,
}

impl PlanRecord {
    /// The record of `plan` found by `kind` from `start` to `goal` in
    /// `time_ms`; `optimal` is the `.scen` column when there is one.
    pub fn of(
        kind: PlannerKind,
        start: Cell,
        goal: Cell,
        plan: &crate::global::Plan,
        time_ms: f64,
        optimal: Option<f64>,
    ) -> PlanRecord {
        PlanRecord {
            planner: kind.name().to_string(),
            start: [start.x, start.y],
            goal: [goal.x, goal.y],
            found: plan.found,
            path: plan.path.iter().map(|c| [c.x, c.y]).collect(),
            length: plan.found.then_some(plan.length),
            turns: plan.found.then_some(plan.turns),
            iterations: plan.iterations,
            converged_at: plan.converged_at,
            time_ms,
            optimal,
        }
    }
}

/// What [`plan`] returns: the `plan --json` record and the plan's curves.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutput {
    /// The `plan --json` object.
    pub record: PlanRecord,
    /// Best length found in each iteration (`inf` when none succeeded).
    pub best_per_iteration: Vec<f64>,
    /// Mean length of the successful solutions in each iteration.
    pub mean_per_iteration: Vec<f64>,
    /// The cells the search explored.
    pub explored: Vec<Cell>,
}

/// Sets `settings` (key and TOML value) on a copy of `section`, as a file's
/// section would be read: unknown keys and wrong types are refused, the
/// field named `SECTION.KEY`.
fn set_keys<T>(section: &T, name: &str, settings: &[(String, toml::Value)]) -> Result<T>
where
    T: Serialize + serde::de::DeserializeOwned,
{
    let mut table = toml::Table::try_from(section)
        .map_err(|e| Error::failed(format!("cannot serialise section [{name}]: {e}")))?;
    for (key, value) in settings {
        table.insert(key.clone(), value.clone());
        let check: std::result::Result<T, _> = toml::Value::Table(table.clone()).try_into();
        if let Err(e) = check {
            return Err(Error::bad_input(format!(
                "{} (section [{name}]; the keys are listed in docs/parameters.md)",
                e.message().trim()
            ))
            .with_field(format!("{name}.{key}")));
        }
    }
    toml::Value::Table(table)
        .try_into()
        .map_err(|e| Error::bad_input(e.message().trim().to_string()).with_field(name))
}

/// The parameters of planner `kind`: the defaults of the `[aco]` section (the
/// ant colony planners) or of `[pso]` with `settings` set; the exact planners
/// take none. A value out of its range is refused by [`plan`].
pub fn planner_params(
    kind: PlannerKind,
    settings: &[(String, toml::Value)],
) -> Result<PlannerParams> {
    let mut params = PlannerParams::default();
    if settings.is_empty() {
        return Ok(params);
    }
    match kind {
        PlannerKind::Aco | PlannerKind::Iaco | PlannerKind::AcoElitist => {
            params.aco = set_keys::<AcoParams>(&params.aco, "aco", settings)?;
        }
        PlannerKind::Pso => params.pso = set_keys::<PsoParams>(&params.pso, "pso", settings)?,
        PlannerKind::Astar | PlannerKind::ThetaStar | PlannerKind::AnyAngle => {
            return Err(Error::bad_input(format!(
                "`{}` has no parameters, got `{}`; the parameters are those of the [aco] \
                 section (aco, iaco, aco-elitist) and of [pso] (pso)",
                kind.name(),
                settings[0].0
            ))
            .with_field(settings[0].0.clone()));
        }
    }
    Ok(params)
}

/// One query of `plan`: the planner named `planner` (with `settings` of its
/// section, [`planner_params`]) from `start` to `goal` on `grid` with `seed`.
/// The checks, their order and their messages are those of `plan`: the
/// planner's name and parameters, then the endpoints.
pub fn plan(
    grid: &Grid,
    planner_name: &str,
    settings: &[(String, toml::Value)],
    start: Cell,
    goal: Cell,
    seed: u64,
) -> Result<PlanOutput> {
    let kind: PlannerKind = planner_name.parse()?;
    let params = planner_params(kind, settings)?;
    let planner = planner(kind, &params)?;
    check_endpoints(grid, start, goal)?;
    let t0 = Instant::now();
    let plan = planner.plan(grid, start, goal, seed)?;
    let time_ms = t0.elapsed().as_secs_f64() * 1e3;
    let record = PlanRecord::of(kind, start, goal, &plan, time_ms, None);
    Ok(PlanOutput {
        record,
        best_per_iteration: plan.best_per_iteration,
        mean_per_iteration: plan.mean_per_iteration,
        explored: plan.explored,
    })
}

/// The options of one `navigate` run, with the command line's defaults: the
/// default navigator (`--preset default`), its planners and its policies.
#[derive(Debug, Clone, PartialEq)]
pub struct NavigateRequest {
    /// `--preset`: `default` (the project's best navigator) or `paper`
    /// (Algorithm 1 as the paper states it). Set in the scenario's `[nav]`
    /// before `set`, as on the command line.
    pub preset: String,
    /// `--global`: a planner of `plan`, or `straight`; `None`: the preset's (IACO).
    pub global: Option<String>,
    /// `--local`: `dwa` or `qdwa`; `None`: the preset's (QDWA).
    pub local: Option<String>,
    /// `--avoid`: `local` or `yield`; `None`: the scenario's `[nav]` after the
    /// preset and `set`.
    pub avoid: Option<String>,
    /// `--replan`: `never` or `blocked`; `None`: as `avoid`.
    pub replan: Option<String>,
    /// `--seed`.
    pub seed: u64,
    /// `--train-episodes`.
    pub train_episodes: usize,
    /// `--qtable`: a table saved by `train`, used frozen.
    pub qtable: Option<PathBuf>,
    /// `--set SECTION.KEY=VALUE`, in order.
    pub set: Vec<String>,
}

impl Default for NavigateRequest {
    fn default() -> NavigateRequest {
        NavigateRequest {
            preset: Preset::default().name().to_string(),
            global: None,
            local: None,
            avoid: None,
            replan: None,
            seed: 0,
            train_episodes: crate::combos::TRAIN_EPISODES,
            qtable: None,
            set: Vec::new(),
        }
    }
}

/// What [`navigate`] returns.
#[derive(Debug, Clone)]
pub struct NavigateOutput {
    /// The `navigate --json` object (the run file of `--out DIR`).
    pub run: RunFile,
    /// QDWA's training inside the run: episodes and milliseconds, when it ran.
    pub training: Option<(usize, f64)>,
}

/// The value named `value` among `all`; else the command line's bad-input
/// error for `flag`, listing the names.
fn by_name<T: Copy>(
    value: &str,
    all: &[T],
    name: fn(T) -> &'static str,
    flag: &str,
    what: &str,
) -> Result<T> {
    all.iter()
        .copied()
        .find(|&p| name(p) == value)
        .ok_or_else(|| {
            let names: Vec<String> = all.iter().map(|&p| format!("`{}`", name(p))).collect();
            Error::bad_input(format!(
                "unknown {what} `{value}`, expected {}",
                names.join(" or ")
            ))
            .with_field(flag)
        })
}

/// One episode of `navigate` on `scenario` (as loaded, before `request.set`
/// is applied): the same checks, messages and run as the command line's, so
/// [`NavigateOutput::run`] serialises to the object `navigate --json` prints.
pub fn navigate(scenario: &Scenario, request: &NavigateRequest) -> Result<NavigateOutput> {
    let preset = by_name(
        &request.preset,
        &[Preset::Default, Preset::Paper],
        Preset::name,
        "--preset",
        "preset",
    )?;
    let overrides = overrides::parse_all(&request.set)?;
    let mut scenario = scenario.clone();
    preset.apply(&mut scenario.spec.nav);
    overrides::apply(&mut scenario, &overrides)?;
    let local: LocalKind = match &request.local {
        Some(name) => name
            .parse()
            .map_err(|e: Error| Error::bad_input(e.message().to_string()).with_field("--local"))?,
        None => preset.combo().local,
    };
    episode::check_request(local, request.qtable.is_some(), request.train_episodes)?;
    let avoid = request
        .avoid
        .as_deref()
        .map(|name| {
            by_name(
                name,
                &[AvoidPolicy::Local, AvoidPolicy::Yield],
                AvoidPolicy::name,
                "--avoid",
                "avoid policy",
            )
        })
        .transpose()?;
    let replan = request
        .replan
        .as_deref()
        .map(|name| {
            by_name(
                name,
                &[Replan::Never, Replan::Blocked],
                Replan::name,
                "--replan",
                "replan policy",
            )
        })
        .transpose()?;
    episode::set_policies(&mut scenario, avoid, replan);
    let nav = episode::navigator(&scenario)?;
    let table = match &request.qtable {
        Some(path) => Some(QTable::load(path)?),
        None => None,
    };
    let global = match request.global.as_deref() {
        None => Some(preset.combo().global),
        Some("straight") => None,
        Some(name) => Some(name.parse::<PlannerKind>().map_err(|e: Error| {
            Error::bad_input(format!("{}, or straight", e.message())).with_field("--global")
        })?),
    };
    let episode_request = episode::EpisodeRequest {
        global,
        local,
        seed: request.seed,
        train_episodes: request.train_episodes,
        table,
    };
    let (episode, training) = episode::episode(&scenario, &nav, episode_request)?;
    let run = crate::pipeline::record::run_file(&scenario, &episode)?;
    Ok(NavigateOutput { run, training })
}

/// One protocol of `experiment` (`static`, `local`, `dynamic`, `ablation`,
/// `paper`, ...): its `results.json` contents. `runs` and `jobs` default as
/// on the command line (the paper's counts; every core), `set` are its `--set`
/// overrides. Checked as the command line checks them, before anything runs.
/// `compare` needs its scenarios and is not run here.
pub fn experiment(
    name: &str,
    runs: Option<usize>,
    seed: u64,
    jobs: Option<usize>,
    set: &[String],
) -> Result<Results> {
    let Some(protocol) = experiment::protocol(name) else {
        return Err(Error::bad_input(format!(
            "unknown experiment {name:?}, expected one of {}",
            experiment::protocol_names().join(", ")
        ))
        .with_field("NAME"));
    };
    if name == "compare" {
        return Err(Error::bad_input(
            "`compare` needs its scenarios and combinations (--scenario, --algorithms): \
             run it from the command line, or call `navigate` for each combination",
        )
        .with_field("NAME"));
    }
    if let Some(r) = runs
        && !(1..=MAX_RUNS).contains(&r)
    {
        return Err(Error::out_of_range_count(
            "--runs",
            r as u64,
            &format!("an integer in [1, {MAX_RUNS}]"),
        ));
    }
    let jobs = jobs.unwrap_or_else(experiment::default_jobs);
    if !(1..=1024).contains(&jobs) {
        return Err(Error::out_of_range_count(
            "--jobs",
            jobs as u64,
            "an integer in [1, 1024]",
        ));
    }
    let overrides = overrides::parse_all(set)?;
    experiment::check_overrides(name, &overrides)?;
    let cfg = ExperimentConfig {
        runs,
        seed,
        jobs,
        progress: None,
        overrides,
        compare: Default::default(),
    };
    Ok(protocol(&cfg)?.results)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn simple() -> Scenario {
        crate::scenario::load("static-simple").expect("embedded scenario")
    }

    #[test]
    fn plan_gives_the_record_of_plan_json() {
        let sc = simple();
        let (s, g) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
        let out = plan(&sc.known, "astar", &[], s, g, 0).unwrap();
        assert!(out.record.found);
        assert_eq!(out.record.path.first(), Some(&[s.x, s.y]));
        assert_eq!(out.record.path.last(), Some(&[g.x, g.y]));
        let json = serde_json::to_value(&out.record).unwrap();
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(keys.len(), 11, "{keys:?}");
    }

    #[test]
    fn planner_settings_are_checked_as_a_section() {
        let ants = [("ants".to_string(), toml::Value::Integer(7))];
        let p = planner_params(PlannerKind::Iaco, &ants).unwrap();
        assert_eq!(p.aco.ants, 7);
        let bad = [("antz".to_string(), toml::Value::Integer(7))];
        let e = planner_params(PlannerKind::Iaco, &bad).unwrap_err();
        assert_eq!(e.field(), Some("aco.antz"), "{e}");
        assert!(planner_params(PlannerKind::Astar, &ants).is_err());
        let zero = [("ants".to_string(), toml::Value::Integer(0))];
        let sc = simple();
        let (s, g) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
        let e = plan(&sc.known, "iaco", &zero, s, g, 0).unwrap_err();
        assert_eq!(e.field(), Some("aco.ants"), "{e}");
    }

    #[test]
    fn navigate_refuses_what_the_command_line_refuses() {
        let sc = simple();
        let bad = NavigateRequest {
            avoid: Some("sideways".to_string()),
            ..NavigateRequest::default()
        };
        let e = navigate(&sc, &bad).unwrap_err();
        assert_eq!(e.field(), Some("--avoid"));
        let bad = NavigateRequest {
            preset: "best".to_string(),
            ..NavigateRequest::default()
        };
        let e = navigate(&sc, &bad).unwrap_err();
        assert_eq!(e.field(), Some("--preset"));
        assert!(e.message().contains("`default` or `paper`"), "{e}");
        let e = experiment("nope", None, 1, Some(1), &[]).unwrap_err();
        assert!(e.message().contains("unknown experiment"), "{e}");
        let e = experiment("static", Some(0), 1, Some(1), &[]).unwrap_err();
        assert_eq!(e.field(), Some("--runs"));
    }
}
