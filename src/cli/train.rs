//! `iaco-qdwa train SCENARIO --episodes N --out FILE [--seed S] [--global NAME]`:
//! episodic online training of QDWA (Section 3.2.5) on a scenario; writes the
//! learned Q-table atomically and prints the reward curve.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use iaco_qdwa::Error;
use iaco_qdwa::experiment::training::{MAX_EPISODES, train};
use iaco_qdwa::global::{GlobalPlanner, PlannerKind, registry};
use iaco_qdwa::nav::{Navigator, StraightLine};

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
    pub global: String,
    /// `--set SECTION.KEY=VALUE` (repeatable).
    #[command(flatten)]
    pub set: super::SetArgs,
}

/// The global planner of a name.
fn global_planner(
    name: &str,
    scenario: &iaco_qdwa::scenario::Scenario,
) -> Result<Box<dyn GlobalPlanner + Send + Sync>, Error> {
    if name == "straight" {
        return Ok(Box::new(StraightLine));
    }
    let kind = PlannerKind::from_str(name).map_err(|e| {
        Error::bad_input(format!("{}, or straight", e.message())).with_field("--global")
    })?;
    registry::planner(kind, &iaco_qdwa::combos::planner_params(scenario))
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
    let scenario = iaco_qdwa::scenario::overrides::load(&args.scenario, &overrides)?;
    let global = global_planner(&args.global, &scenario)?;
    let training = train(
        &scenario,
        global.as_ref(),
        &Navigator::default(),
        None,
        args.episodes,
        args.seed,
    )?;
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
