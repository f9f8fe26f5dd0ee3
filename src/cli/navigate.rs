//! `iaco-qdwa navigate SCENARIO [--global NAME] [--local dwa|qdwa] [--seed S] [--json] [--out DIR]`:
//! one episode of Algorithm 1 on a scenario file (or embedded scenario name).
//!
//! Collision, timeout and no-path outcomes are results: the exit status is 0
//! whenever the episode ran, 2 on bad input, 1 when output cannot be written.

use std::io::Write;
use std::path::PathBuf;

use iaco_qdwa::Error;
use iaco_qdwa::global::{GlobalPlanner, PlannerKind, registry};
use iaco_qdwa::local::qdwa::{Mode, QdwaPlanner};
use iaco_qdwa::local::qtable::QTable;
use iaco_qdwa::local::{Dwa, LocalPlanner};
use iaco_qdwa::nav::{Episode, Navigator, StraightLine};
use iaco_qdwa::scenario::Scenario;

/// Arguments of `navigate`.
#[derive(Debug, clap::Args)]
pub struct NavigateArgs {
    /// A scenario TOML file, or the name of an embedded scenario.
    pub scenario: String,
    /// The global planner (`astar`, `theta-star`, `any-angle`, `aco`, `iaco`,
    /// `aco-elitist`, `pso`, or `straight`).
    #[arg(long, value_name = "NAME", default_value = "astar")]
    pub global: String,
    /// The local planner: `dwa` or `qdwa`.
    #[arg(long, value_name = "dwa|qdwa", default_value = "dwa")]
    pub local: String,
    /// The seed of the episode (global planner and learner streams).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Print the run as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// With `--local qdwa`: a Q-table saved by `train`, used frozen (greedy, no
    /// learning). Without it QDWA starts from the biased table and learns online.
    #[arg(long, value_name = "FILE")]
    pub qtable: Option<PathBuf>,
    /// Write `DIR/run.json` (the `--json` object), atomically.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The global planner called `name` (the registry's, or `straight`).
pub fn global_planner(name: &str) -> Result<Box<dyn GlobalPlanner>, Error> {
    if name == "straight" {
        return Ok(Box::new(StraightLine));
    }
    let kind: PlannerKind = name.parse().map_err(|e: Error| {
        Error::bad_input(format!("{}, or straight", e.message())).with_field("--global")
    })?;
    match registry::planner(kind) {
        Some(p) => Ok(p),
        None => Err(Error::bad_input(format!(
            "global planner {kind} is not built into this version"
        ))
        .with_field("--global")),
    }
}

/// The local planner called `name`, configured from the scenario.
pub fn local_planner(name: &str, scenario: &Scenario) -> Result<Box<dyn LocalPlanner>, Error> {
    match name {
        "dwa" => Ok(Box::new(Dwa::new(scenario.spec.dwa.clone()))),
        "qdwa" => {
            let table = QdwaPlanner::initial_table(&scenario.spec.qdwa, &scenario.spec.robot)?;
            Ok(Box::new(QdwaPlanner::new(
                Dwa::new(scenario.spec.dwa.clone()),
                scenario.spec.qdwa.clone(),
                table,
                Mode::Learning,
                0,
            )?))
        }
        other => Err(Error::bad_input(format!(
            "unknown local planner {other:?}, expected dwa or qdwa"
        ))
        .with_field("--local")),
    }
}

/// Runs `navigate`: `Ok(true)` whenever the episode ran.
pub fn run(args: &NavigateArgs) -> Result<bool, Error> {
    let scenario = iaco_qdwa::scenario::load(&args.scenario)?;
    let global = global_planner(&args.global)?;
    let local = match &args.qtable {
        None => local_planner(&args.local, &scenario)?,
        Some(path) if args.local == "qdwa" => {
            let table = QTable::load(path)?;
            Box::new(QdwaPlanner::new(
                Dwa::new(scenario.spec.dwa.clone()),
                scenario.spec.qdwa.clone(),
                table,
                Mode::Frozen,
                0,
            )?)
        }
        Some(_) => {
            return Err(Error::bad_input(format!(
                "--qtable needs --local qdwa, got --local {}",
                args.local
            ))
            .with_field("--qtable"));
        }
    };
    let episode = Navigator::default().run(&scenario, global, local, args.seed)?;
    let json = || {
        serde_json::to_string(&episode.record())
            .map_err(|e| Error::failed(format!("cannot encode the run as JSON: {e}")))
    };
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(|e| {
            Error::failed(format!("cannot create the output directory: {e}")).with_file(dir)
        })?;
        let text = json()? + "\n";
        iaco_qdwa::io::write_file_atomic(&dir.join("run.json"), text.as_bytes())?;
    }
    let text = if args.json {
        json()? + "\n"
    } else {
        summary(&episode)
    };
    // A closed pipe (`| head`) is not an error of the run.
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush())
        && e.kind() != std::io::ErrorKind::BrokenPipe
    {
        return Err(Error::failed(format!("cannot write to stdout: {e}")));
    }
    Ok(true)
}

fn summary(e: &Episode) -> String {
    use std::fmt::Write as _;
    let m = &e.metrics;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} with {}+{} (seed {}): {}",
        e.scenario,
        e.global,
        e.local,
        e.seed,
        e.outcome.name()
    );
    let _ = match m.time_to_goal_s {
        Some(t) => writeln!(s, "  time to goal    {t:.1} s"),
        None => writeln!(s, "  time to goal    -"),
    };
    let _ = writeln!(s, "  path length     {:.2} m", m.path_length_m);
    let _ = writeln!(
        s,
        "  global path     {:.2} m, {} waypoints",
        m.global_path_length_m,
        e.global_path.len()
    );
    let _ = writeln!(
        s,
        "  steps           {} ({} in avoid mode)",
        m.steps, m.avoid_steps
    );
    let _ = writeln!(s, "  compute         {:.2} ms", m.compute_ms);
    s
}
