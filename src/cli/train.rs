//! `iaco-qdwa train SCENARIO --episodes N --out FILE [--seed S] [--global NAME]
//! [--avoid local|yield] [--replan never|blocked]`: episodic online training of
//! QDWA (Section 3.2.5) on a scenario; writes the learned Q-table atomically
//! and prints the reward curve.
//!
//! QDWA trains on the route `navigate` tracks with the same `--global`,
//! `--seed`, `--avoid` and `--replan` (the planner's path refined and pruned,
//! [`iaco_qdwa::pipeline::train_route`]): the table is the one `navigate
//! --local qdwa` learns before its measured episode with those options.

use std::path::{Path, PathBuf};

use iaco_qdwa::Error;
use iaco_qdwa::global::registry;
use iaco_qdwa::nav::StraightLine;
use iaco_qdwa::pipeline::learning::{MAX_EPISODES, train};
use iaco_qdwa::pipeline::{navigate, train_route};

/// Arguments of `train`.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    /// A scenario TOML file or an embedded scenario name.
    pub scenario: String,
    /// Most training episodes (training stops earlier when the moving-average reward settles).
    #[arg(long)]
    pub episodes: usize,
    /// The Q-table file to write (replaced atomically).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Seed of the training run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Global planner for the path QDWA's local goals come from: a `plan`
    /// planner name, or `straight` (the start-goal segment, free maps only).
    #[arg(long, default_value = "astar")]
    pub global: super::GlobalArg,
    /// As `navigate`: `--avoid local|yield`, `--replan never|blocked`.
    #[command(flatten)]
    pub policy: super::PolicyArgs,
    /// `--set SECTION.KEY=VALUE` (repeatable).
    #[command(flatten)]
    pub set: super::SetArgs,
}

/// Runs `train`: `Ok(true)` when the table was written.
pub fn run(args: &TrainArgs) -> Result<bool, Error> {
    if args.episodes == 0 || args.episodes > MAX_EPISODES {
        return Err(Error::out_of_range_count(
            "--episodes",
            args.episodes as u64,
            &format!("[1, {MAX_EPISODES}]"),
        ));
    }
    // The output is checked before the training, which may take minutes.
    iaco_qdwa::io::check_output_file(&args.out)?;
    if same_file(&args.out, Path::new(&args.scenario)) {
        return Err(Error::bad_input(
            "is the scenario file itself, expected another file for the Q-table",
        )
        .with_file(&args.out)
        .with_field("--out"));
    }
    let overrides = args.set.overrides()?;
    let mut scenario = iaco_qdwa::scenario::overrides::load(&args.scenario, &overrides)?;
    navigate::set_policies(&mut scenario, args.policy.avoid, args.policy.replan);
    let navigator = navigate::navigator(&scenario)?;
    let training = if let Some(kind) = args.global.planner() {
        let global = registry::planner(kind, &iaco_qdwa::pipeline::planner_params(&scenario))?;
        train_route(
            &scenario,
            global.as_ref(),
            args.seed,
            args.episodes,
            &navigator,
            &navigator.params.refine,
        )?
        .ok_or_else(|| {
            Error::failed(format!(
                "{}: the global planner found no path from start to goal; nothing to train on",
                scenario.name
            ))
        })?
    } else {
        train(
            &scenario,
            &StraightLine,
            &navigator,
            None,
            args.episodes,
            args.seed,
        )?
    };
    training.table.save(&args.out)?;
    super::out(&format!(
        "{}Q-table written to {}\n",
        training.summary(),
        args.out.display()
    ))?;
    Ok(true)
}

/// True when `a` and `b` name one existing file (after resolving links and
/// `..`); false when either does not exist.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}
