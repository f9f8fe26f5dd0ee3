//! `iaco-qdwa navigate SCENARIO [--global NAME] [--local dwa|qdwa] [--qtable FILE]
//! [--train-episodes N] [--seed S] [--json] [--out DIR [--force]]`:
//! one episode of Algorithm 1 on a scenario file (or embedded scenario name).
//!
//! A named global planner with a local planner is one run of that combination
//! ([`iaco_qdwa::pipeline::run_combo`]): `--global iaco --local qdwa` is the
//! run `iaco-qdwa` of `experiment dynamic` with the same seed. With
//! `--qtable FILE` QDWA uses that saved table frozen (greedy, no learning);
//! without it QDWA is trained inside the run (`--train-episodes`, default 60;
//! 0 = none, the biased table learning online) on the run's global path.
//!
//! Collision and timeout outcomes are results: the exit status is 0 whenever
//! the episode ran, 1 when the global planner found no path (the run, its
//! files and its summary are still written, as `plan` does) or output cannot
//! be written, 2 on bad input.

use std::path::PathBuf;

use iaco_qdwa::Error;
use iaco_qdwa::io::output_dir::{OutputSpec, Prepared};
use iaco_qdwa::local::qtable::QTable;
use iaco_qdwa::nav::{Episode, Navigator, Replan};
use iaco_qdwa::pipeline::navigate;
use iaco_qdwa::pipeline::{LocalKind, Preset};
use iaco_qdwa::render::RunFile;
use iaco_qdwa::render::{Format, render_run_map, render_speed, replay_html};
use iaco_qdwa::scenario::Scenario;
use iaco_qdwa::scenario::overrides::{self, Override};
use iaco_qdwa::sim::Outcome;

/// Arguments of `navigate`.
#[derive(Debug, clap::Args)]
pub struct NavigateArgs {
    /// A scenario TOML file, or the name of an embedded scenario.
    pub scenario: String,
    /// The navigator: `default` (the project's best: IACO and QDWA with
    /// yielding, replanning, the robot's map of what stands still and
    /// recoveries) or `paper` (Algorithm 1 as the paper states it,
    /// IACO-QDWA). It sets its choices in the scenario's `[nav]` before
    /// `--set`; the flags below change it again (docs/navigator.md).
    #[arg(long, value_name = "default|paper", default_value = "default")]
    pub preset: Preset,
    /// The global planner (`astar`, `theta-star`, `any-angle`, `aco`, `iaco`,
    /// `aco-elitist`, `pso`, or `straight`).
    #[arg(long, value_name = "NAME")]
    pub global: Option<super::GlobalArg>,
    /// The local planner: `dwa` or `qdwa` (the scenario's `[dwa]`/`[qdwa]` sections).
    #[arg(long, value_name = "dwa|qdwa")]
    pub local: Option<LocalKind>,
    /// `--avoid local|yield`, `--replan never|blocked`.
    #[command(flatten)]
    pub policy: super::PolicyArgs,
    /// The seed of the episode (global planner and learner streams).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Print the run as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// `--set SECTION.KEY=VALUE` (repeatable).
    #[command(flatten)]
    pub set: super::SetArgs,
    /// With `--local qdwa`: a Q-table saved by `train`, used frozen (greedy, no
    /// learning). Without it QDWA trains inside the run and learns online.
    #[arg(long, value_name = "FILE")]
    pub qtable: Option<PathBuf>,
    /// Most training episodes of QDWA inside the run (without `--qtable`; 0 = none).
    #[arg(long, value_name = "N", default_value_t = iaco_qdwa::pipeline::TRAIN_EPISODES)]
    pub train_episodes: usize,
    /// Write `DIR/run.json` (the `--json` object), the map figure (`map.svg`,
    /// `map.png`), speed and heading (`speed.svg`), the HTML replay
    /// (`replay.html`) and the trace as CSV (`trace.csv`), each atomically.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// With `--out`: write into a non-empty directory that was not written by
    /// iaco-qdwa (no `.iaco-qdwa-output.json`); its other files are kept.
    #[arg(long, requires = "out")]
    pub force: bool,
}

/// Runs `navigate`: `Ok(true)` whenever the episode ran, `Ok(false)` (exit 1)
/// when the global planner found no path.
pub fn run(args: &NavigateArgs) -> Result<bool, Error> {
    let overrides = args.set.overrides()?;
    let mut scenario = iaco_qdwa::scenario::load(&args.scenario)?;
    args.preset.apply(&mut scenario.spec.nav);
    overrides::apply(&mut scenario, &overrides)?;
    navigate::set_policies(&mut scenario, args.policy.avoid, args.policy.replan);
    navigate::check_request(local_of(args), args.qtable.is_some(), args.train_episodes)?;
    // The output directory is checked before the run.
    let target = match &args.out {
        Some(dir) => Some(Prepared::new(
            dir,
            OutputSpec {
                command: "navigate".to_string(),
                args: manifest_args(args, &scenario, &overrides),
                force: args.force,
            },
        )?),
        None => None,
    };
    let nav = navigate::navigator(&scenario)?;
    // A map too large for an SVG figure (a big random one) gets its PNG only,
    // said before the run.
    let rects = iaco_qdwa::render::map::svg_cell_rects(&scenario.known, &scenario.unknown_cells);
    let svg_skipped = target.is_some() && rects > iaco_qdwa::render::map::MAX_SVG_CELL_RUNS;
    if svg_skipped {
        super::note(&format!(
            "note: no map.svg: the map's cells need {rects} rectangles, more than {}; \
             map.png has the figure",
            iaco_qdwa::render::map::MAX_SVG_CELL_RUNS
        ));
    }
    let table = match &args.qtable {
        Some(path) => Some(load_table(path, &scenario)?),
        None => None,
    };
    let request = navigate::EpisodeRequest {
        global: global_of(args).planner(),
        local: local_of(args),
        seed: args.seed,
        train_episodes: args.train_episodes,
        table,
    };
    let (episode, training) = navigate::episode(&scenario, &nav, request)?;
    // The run file: every field of docs/design.md's `navigate --json` object plus the
    // map, unknown cells, sensing range, start, goal and collision point, so a
    // saved run renders on its own.
    let run_file = iaco_qdwa::pipeline::record::run_file(&scenario, &episode)?;
    if let Some(target) = target {
        write_outputs(target, &run_file, svg_skipped)?;
    }
    let text = if args.json {
        run_json(&run_file)? + "\n"
    } else {
        summary(args, &scenario, &episode, &nav, training, svg_skipped)
    };
    super::out(&text)?;
    Ok(episode.outcome != Outcome::NoPath)
}

/// The summary `navigate` prints without `--json`.
fn summary(
    args: &NavigateArgs,
    scenario: &Scenario,
    episode: &Episode,
    nav: &Navigator,
    training: Option<(usize, f64)>,
    svg_skipped: bool,
) -> String {
    format!(
        "{} with {}+{} (seed {}, avoid {}{}): {}\n",
        episode.scenario,
        episode.global,
        episode.local,
        episode.seed,
        nav.params.avoid.name(),
        match nav.params.replan {
            Replan::Never => String::new(),
            Replan::Blocked => format!(", replan blocked: {} replan(s)", episode.replans.len()),
        },
        episode.outcome.name()
    ) + &super::episode_summary(scenario, episode, nav, training)
        + &args.out.as_ref().map_or(String::new(), |dir| {
            format!(
                "  wrote {}/run.json, {}map.png, speed.svg, replay.html, trace.csv\n",
                dir.display(),
                if svg_skipped { "" } else { "map.svg, " }
            )
        })
}

/// Writes `navigate --out`'s files into `target`, the record last.
fn write_outputs(target: Prepared, run_file: &RunFile, svg_skipped: bool) -> Result<(), Error> {
    if let Some(notice) = target.notice() {
        super::note(&notice);
    }
    let run_json = run_json(run_file)? + "\n";
    let map_svg = match svg_skipped {
        false => Some(render_run_map(run_file, Format::Svg)?),
        true => None,
    };
    let map_png = render_run_map(run_file, Format::Png)?;
    let speed_svg = render_speed(run_file, Format::Svg)?;
    let replay = replay_html(run_file)?;
    let trace_csv = iaco_qdwa::render::csv::run_csv(run_file)?;
    // The record last: it marks a complete output.
    let mut files = Vec::new();
    if let Some(svg) = &map_svg {
        files.push(("map.svg", svg.as_slice()));
    }
    files.extend([
        ("map.png", map_png.as_slice()),
        ("speed.svg", speed_svg.as_slice()),
        ("replay.html", replay.as_bytes()),
        ("trace.csv", trace_csv.as_bytes()),
        ("run.json", run_json.as_bytes()),
    ]);
    target.write(files)?;
    Ok(())
}

/// The run record as one line of JSON.
fn run_json(run_file: &RunFile) -> Result<String, Error> {
    serde_json::to_string(run_file)
        .map_err(|e| Error::failed(format!("cannot encode the run as JSON: {e}")))
}

/// The time-independent arguments recorded in the output manifest.
/// The global planner: `--global`, else the preset's (IACO).
fn global_of(args: &NavigateArgs) -> super::GlobalArg {
    args.global.unwrap_or(super::GlobalArg::Iaco)
}

/// The local planner: `--local`, else the preset's (QDWA).
fn local_of(args: &NavigateArgs) -> LocalKind {
    args.local.unwrap_or(args.preset.combo().local)
}

fn manifest_args(args: &NavigateArgs, scenario: &Scenario, overrides: &[Override]) -> Vec<String> {
    let mut v = vec![
        args.scenario.clone(),
        "--preset".to_string(),
        args.preset.name().to_string(),
        "--global".to_string(),
        super::value_name(&global_of(args)),
        "--local".to_string(),
        local_of(args).name().to_string(),
        "--avoid".to_string(),
        scenario.spec.nav.avoid.name().to_string(),
        "--replan".to_string(),
        scenario.spec.nav.replan.name().to_string(),
        "--seed".to_string(),
        args.seed.to_string(),
    ];
    for o in overrides {
        v.extend(["--set".to_string(), o.to_string()]);
    }
    match &args.qtable {
        Some(q) => v.extend(["--qtable".to_string(), q.display().to_string()]),
        None => v.extend([
            "--train-episodes".to_string(),
            args.train_episodes.to_string(),
        ]),
    }
    v
}

/// Loads `--qtable`. The file carries its own state space, which QDWA then
/// uses; when it is not the one the scenario's `[qdwa]` and `[robot]`
/// sections give (a table trained with other bins, ranges or robot speeds)
/// a note on stderr says so, axis by axis.
fn load_table(
    path: &std::path::Path,
    scenario: &iaco_qdwa::scenario::Scenario,
) -> Result<QTable, Error> {
    let table = QTable::load(path)?;
    let robot = &scenario.spec.robot;
    let own = iaco_qdwa::local::state::StateSpace::new(
        &scenario.spec.qdwa,
        robot.min_speed,
        robot.max_speed,
        robot.max_yaw_rate,
    )?;
    let names = ["goal distance", "heading error", "clearance", "v", "omega"];
    let differ: Vec<String> = names
        .iter()
        .zip(table.space().axes().iter().zip(own.axes()))
        .filter(|(_, (a, b))| *a != b)
        .map(|(name, (a, b))| {
            format!(
                "{name} {} bins over [{}, {}] (scenario: {} over [{}, {}])",
                a.bins,
                iaco_qdwa::error::number(a.min),
                iaco_qdwa::error::number(a.max),
                b.bins,
                iaco_qdwa::error::number(b.min),
                iaco_qdwa::error::number(b.max)
            )
        })
        .collect();
    if !differ.is_empty() {
        super::note(&format!(
            "note: {}: the Q-table's state space is not the scenario's; the table's is used: {}",
            path.display(),
            differ.join("; ")
        ));
    }
    Ok(table)
}
