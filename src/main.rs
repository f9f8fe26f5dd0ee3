//! The `iaco-qdwa` command line: parse, call the library, print.
//!
//! Exit status: 0 on success, 1 when the run itself fails, 2 on bad input.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use iaco_qdwa::{Error, ErrorKind};

/// Mobile-robot navigation on occupancy grids: ACO/IACO, DWA/QDWA and their hybrid.
#[derive(Debug, Parser)]
#[command(
    name = "iaco-qdwa",
    version,
    about,
    long_about = None,
    args_conflicts_with_subcommands = true,
    after_help = "With no command: the demo, IACO-QDWA on dynamic-state1 (State 1), its summary on \
                  stdout and its files under out/.\n\
                  Exit status: 0 done (a collision or timeout is a result), 1 the run failed (no \
                  path, an output not written), 2 bad input.\n\
                  Docs: README.md and docs/cli.md in the repository."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// The demo (no subcommand) only: write into a non-empty `out/` that was
    /// not written by iaco-qdwa (no `.iaco-qdwa-output.json`).
    #[arg(long)]
    force: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Convert a map (MovingAI .map or ROS map_server .yaml + PGM) to a MovingAI .map file.
    Convert(cli::convert::ConvertArgs),
    /// Plan global paths on a map: one query (--start, --goal) or a MovingAI .scen file.
    Plan(cli::plan::PlanArgs),
    /// Draw a figure (.svg, .png) or the HTML replay (.html) of a saved run, plan or results file.
    Render(cli::render::RenderArgs),
    /// List the embedded scenarios, print one (--show NAME) or check a file (--check FILE).
    Scenarios(cli::scenarios::ScenariosArgs),
    /// Train QDWA's Q-table on a scenario (Section 3.2.5) and save it.
    Train(cli::train::TrainArgs),
    /// Run one navigation episode (Algorithm 1) on a scenario.
    Navigate(cli::navigate::NavigateArgs),
    /// Run one of the paper's experiments (static, local, dynamic, ablation, paper), dynamic-phases or sensing.
    Experiment(cli::experiment::ExperimentArgs),
}

/// What a command returns: `Ok(true)` success, `Ok(false)` a run that failed as a result (exit 1).
type Outcome = Result<bool, Error>;

fn try_main(cli: Cli) -> Outcome {
    match cli.command {
        Some(Command::Convert(args)) => cli::convert::run(&args),
        Some(Command::Plan(args)) => cli::plan::run(&args),
        Some(Command::Scenarios(args)) => cli::scenarios::run(&args),
        Some(Command::Train(args)) => cli::train::run(&args),
        Some(Command::Render(args)) => cli::render::run(&args),
        None => cli::demo::run(cli.force),
        Some(Command::Experiment(args)) => cli::experiment::run(args),
        Some(Command::Navigate(args)) => cli::navigate::run(&args),
    }
}

/// Clap's usage error as one line: its first paragraph (the error, the
/// arguments it names, the possible values), without the tip and the usage
/// block that follow; `--help` gives those.
fn usage_line(rendered: &str) -> String {
    let first: Vec<&str> = rendered
        .lines()
        .map(str::trim)
        .take_while(|l| !l.is_empty())
        .collect();
    format!("{} (see --help)", first.join(" "))
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // `--help` and `--version` print to stdout, under the rule of
            // `cli::out`: a closed pipe is quiet, a full device a failure.
            if !e.use_stderr() {
                return match cli::out(&e.render().to_string()) {
                    Ok(()) => ExitCode::SUCCESS,
                    Err(err) => {
                        cli::note(&format!("iaco-qdwa: error: {err}"));
                        ExitCode::from(1)
                    }
                };
            }
            // A usage error (an unknown flag, a value outside a flag's
            // set) is bad input like any other: one message, the
            // program's prefix, exit status 2.
            cli::note(&format!(
                "iaco-qdwa: {}",
                usage_line(&e.render().to_string())
            ));
            return ExitCode::from(2);
        }
    };
    match try_main(cli) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            cli::note(&format!("iaco-qdwa: error: {e}"));
            ExitCode::from(match e.kind() {
                ErrorKind::BadInput => 2,
                ErrorKind::Failed => 1,
            })
        }
    }
}
