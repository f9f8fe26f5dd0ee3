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
use iaco_qdwa::local::qdwa::Mode as QdwaMode;
use iaco_qdwa::local::qtable::QTable;
use iaco_qdwa::nav::Episode;
use iaco_qdwa::nav::{AvoidPolicy, NavParams, Navigator, Replan, StraightLine};
use iaco_qdwa::pipeline::learning::MAX_EPISODES;
use iaco_qdwa::pipeline::{Combo, LocalKind, Preset, QdwaSetup, local_planner_in, run_combo};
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
    /// recoveries) or `paper` (Algorithm 1 as the paper states it, IACO-QDWA);
    /// the flags below change a preset's choice (docs/navigator.md).
    #[arg(long, value_name = "default|paper", default_value = "default")]
    pub preset: Preset,
    /// The global planner (`astar`, `theta-star`, `any-angle`, `aco`, `iaco`,
    /// `aco-elitist`, `pso`, or `straight`); default the preset's (`iaco`).
    #[arg(long, value_name = "NAME")]
    pub global: Option<super::GlobalArg>,
    /// The local planner: `dwa` or `qdwa` (the scenario's `[dwa]`/`[qdwa]`
    /// sections); default the preset's (`qdwa`).
    #[arg(long, value_name = "dwa|qdwa")]
    pub local: Option<LocalKind>,
    /// While an unknown obstacle is sensed: `local` hands every cycle to the
    /// local planner (Algorithm 1); `yield` first keeps to the route and
    /// yields to moving obstacles by speed (beyond the paper,
    /// docs/algorithms.md "Yielding to moving obstacles"); default the
    /// preset's (`yield` for `default`, `local` for `paper`).
    #[arg(long, value_name = "local|yield")]
    pub avoid: Option<AvoidPolicy>,
    /// When to plan the route again: `never` (Algorithm 1 plans once) or
    /// `blocked` (beyond the paper: when sensed unknown cells block the rest
    /// of the route, plan again from where the robot is; docs/algorithms.md
    /// "Replanning"); default the preset's (`blocked` for `default`,
    /// `never` for `paper`).
    #[arg(long, value_name = "never|blocked")]
    pub replan: Option<Replan>,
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

/// What `navigate` runs: the preset with the flags that change it.
struct Choice {
    global: super::GlobalArg,
    local: LocalKind,
    params: NavParams,
}

impl Choice {
    fn of(args: &NavigateArgs) -> Choice {
        let mut params = args.preset.nav_params();
        if let Some(a) = args.avoid {
            params.avoid = a;
        }
        if let Some(r) = args.replan {
            params.replan = r;
        }
        Choice {
            global: args.global.unwrap_or(super::GlobalArg::Iaco),
            local: args.local.unwrap_or(args.preset.combo().local),
            params,
        }
    }
}

/// Runs `navigate`: `Ok(true)` whenever the episode ran, `Ok(false)` (exit 1)
/// when the global planner found no path.
pub fn run(args: &NavigateArgs) -> Result<bool, Error> {
    let overrides = args.set.overrides()?;
    let scenario = overrides::load(&args.scenario, &overrides)?;
    let choice = Choice::of(args);
    let local = choice.local;
    if args.qtable.is_some() && local != LocalKind::Qdwa {
        return Err(Error::bad_input(format!(
            "--qtable needs --local qdwa, got --local {}",
            local.name()
        ))
        .with_field("--qtable"));
    }
    if args.train_episodes > MAX_EPISODES {
        return Err(Error::out_of_range_count(
            "--train-episodes",
            args.train_episodes as u64,
            &format!("[0, {MAX_EPISODES}]"),
        ));
    }
    // The output directory is checked before the run.
    let target = match &args.out {
        Some(dir) => Some(Prepared::new(
            dir,
            OutputSpec {
                command: "navigate".to_string(),
                args: manifest_args(args, &overrides),
                force: args.force,
            },
        )?),
        None => None,
    };
    let nav = Navigator::new(choice.params.clone())?;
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
    let (episode, training) = episode_of(args, &choice, &scenario, &nav, table)?;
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
        ) + &super::episode_summary(&scenario, &episode, &nav, training)
            + &args.out.as_ref().map_or(String::new(), |dir| {
                format!(
                    "  wrote {}/run.json, {}map.png, speed.svg, replay.html, trace.csv\n",
                    dir.display(),
                    if svg_skipped { "" } else { "map.svg, " }
                )
            })
    };
    super::out(&text)?;
    Ok(episode.outcome != Outcome::NoPath)
}

/// The episode `navigate` runs, and its training (episodes, milliseconds)
/// when QDWA trained inside the run.
fn episode_of(
    args: &NavigateArgs,
    choice: &Choice,
    scenario: &Scenario,
    nav: &Navigator,
    table: Option<QTable>,
) -> Result<(Episode, Option<(usize, f64)>), Error> {
    let local = choice.local;
    let train_straight = choice.global == super::GlobalArg::Straight
        && local == LocalKind::Qdwa
        && table.is_none()
        && args.train_episodes > 0;
    let run = if train_straight {
        // As a run of `experiment local`: trained on the segment with the
        // run seed, then measured with the measured episode's seed.
        let mut run =
            iaco_qdwa::pipeline::run_qdwa_with(scenario, nav, args.seed, args.train_episodes)?;
        // The record names the run seed, which reproduces it, not its streams.
        run.episode.seed = args.seed;
        (run.episode, Some((run.training.len(), run.train_ms)))
    } else if choice.global == super::GlobalArg::Straight {
        let mode = if table.is_some() {
            QdwaMode::Frozen
        } else {
            QdwaMode::Learning
        };
        let local = local_planner_in(local, scenario, table, mode, args.seed)?;
        (
            nav.run(scenario, Box::new(StraightLine), local, args.seed)?,
            None,
        )
    } else {
        let kind = choice
            .global
            .planner()
            .expect("`straight` is the branch above");
        let setup = match table {
            Some(table) => QdwaSetup::Frozen(table),
            None => QdwaSetup::Train(args.train_episodes),
        };
        let run = run_combo(
            scenario,
            Combo::new(kind, local),
            args.seed,
            &setup,
            nav,
            &args.preset.refine_params(),
        )?;
        let training = (run.train_episodes > 0).then_some((run.train_episodes, run.train_ms));
        (run.episode, training)
    };
    Ok(run)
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
fn manifest_args(args: &NavigateArgs, overrides: &[Override]) -> Vec<String> {
    let c = Choice::of(args);
    let mut v = vec![
        args.scenario.clone(),
        "--preset".to_string(),
        args.preset.name().to_string(),
        "--global".to_string(),
        super::value_name(&c.global),
        "--local".to_string(),
        c.local.name().to_string(),
        "--avoid".to_string(),
        c.params.avoid.name().to_string(),
        "--replan".to_string(),
        c.params.replan.name().to_string(),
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
