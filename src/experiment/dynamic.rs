//! `experiment dynamic`: the hybrid planners on the dense dynamic map
//! (Section 5.3 of the paper, Table 7 and Figure 9).
//!
//! Protocol:
//!
//! - Scenarios `dynamic-state1` (movers patrol 3 m) and `dynamic-state2`
//!   (6 m); algorithms `aco-dwa`, `pso-dwa` and `iaco-qdwa`
//!   ([`crate::pipeline`]), each with the scenario's shared `[aco]`, `[pso]`,
//!   `[dwa]` and `[qdwa]` parameters.
//! - Run `i` (30 by default) of every algorithm and state has run seed
//!   `derive_seed(seed, i)`: the global planner plans with it and the
//!   measured episode runs with it.
//! - QDWA's Q-table is **trained once per state** (and combination) inside
//!   the experiment, from the base seed (`derive_seed(seed, TRAINING_RUN)`:
//!   the global planner plans with it, then at most [`TRAIN_EPISODES`]
//!   episodes on that route, [`crate::pipeline::train_combo`]); every measured
//!   run starts from that table and goes on learning online with its own
//!   seed. The training is part of the measured pipeline (it runs in the
//!   experiment's wall time) and its wall-clock time is the row's `train_ms`
//!   (one value); `compute_ms` is the planners' time in the measured episode.
//! - Success: the goal reached without collision within the scenario's 45 s.
//! - Metrics: `path_length_m` (distance travelled) and `time_to_goal_s` over
//!   the successful runs; `plan_length_m` (the global planner's path, in
//!   metres) and `global_path_length_m` (the route the robot tracks, see
//!   [`crate::pipeline::waypoints`]) over runs with a path; `compute_ms` and, for QDWA, `train_ms` over all
//!   runs; the success rate with its Wilson 95% interval and the failures.
//! - Every failure is listed with its outcome, time, position and cause
//!   ([`crate::pipeline::FailureCause`]) in `results.json` (series
//!   `failures`) and in the report.
//! - The paper's Table 7 numbers are lost; its relative claims are checked in
//!   the notes: IACO-QDWA's path 16.9-20.0% shorter than ACO-DWA's and
//!   8.9-9.4% shorter than PSO-DWA's, the fewest failures, computation time
//!   slightly above PSO-DWA's. Its State 1 success rate (96.7%, Table 8) is
//!   set beside our `iaco-qdwa` row of State 1.
//! - Figure 9: the trajectory of run 0 of each algorithm and state, as a map
//!   figure (`fig9-STATE-ALG.svg`) and its run file (`.json`).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde_json::json;

use crate::error::{Error, Result};
use crate::experiment::{
    ExperimentConfig, ExperimentOutput, MAX_RUNS, OutputFile, Results, Row, Table, derive_seed,
    fmt_num, run_trials, table_markdown,
};
use crate::global::PlannerKind;
use crate::nav::{AvoidPolicy, Episode, NavParams, Navigator};
use crate::pipeline::{
    Combo, ComboRun, Failure, LocalKind, QdwaSetup, TRAIN_EPISODES, TrainedTable, failure,
    known_future_time, run_combo, train_combo,
};
use crate::scenario::Scenario;
use crate::sim::Outcome;

/// The two states of Section 5.3 in the default layout, then in the
/// centred layout (`docs/scenarios.md`: the paper's figure is lost, both
/// readings of where the movers patrol are measured).
pub const STATES: [&str; 4] = [
    "dynamic-state1",
    "dynamic-state2",
    "dynamic-state1-centred",
    "dynamic-state2-centred",
];

/// The states the yielding navigator is measured on (beyond the paper): the
/// default layout.
pub const YIELD_STATES: [&str; 2] = [STATES[0], STATES[1]];

/// The navigator of the yielding tables: the default one with
/// [`AvoidPolicy::Yield`] (`docs/algorithms.md`, "Yielding").
pub fn yield_navigator() -> Navigator {
    Navigator {
        params: NavParams {
            avoid: AvoidPolicy::Yield,
            ..NavParams::default()
        },
    }
}

/// The scenarios of `scenarios` the yielding navigator is measured on.
pub fn yield_states(scenarios: &[Scenario]) -> Vec<Scenario> {
    scenarios
        .iter()
        .filter(|s| YIELD_STATES.contains(&s.name.as_str()))
        .cloned()
        .collect()
}

/// The blocks of the yielding navigator: every (state of [`YIELD_STATES`]
/// among `scenarios`, algorithm of [`ALGORITHMS`]) pair, as
/// [`run_blocks_with`].
pub fn run_yield_blocks(
    cfg: &ExperimentConfig,
    scenarios: &[Scenario],
    runs: usize,
    variant: Option<Variant>,
    trained: &[Block],
) -> Result<Vec<Block>> {
    let yielding = yield_states(scenarios);
    run_blocks_with(
        cfg,
        &table7_pairs(&yielding),
        runs,
        variant,
        trained,
        &yield_navigator(),
    )
}

/// Appends the yielding navigator's tables, its report section and its
/// failure series `yield/failures` to `out`.
pub fn append_yield(
    out: &mut ExperimentOutput,
    tables: Vec<Table>,
    fails: &[Failure],
    blocks: &[Block],
    prefix: &str,
) {
    out.markdown.push('\n');
    out.markdown
        .push_str(&yield_section(&tables, fails, blocks, prefix));
    out.results.tables.extend(tables);
    out.results
        .series
        .insert("yield/failures".to_string(), json!(fails));
}

/// The id suffix and the title of the table of `scenario` (`state1`,
/// `State 1`; `state1-centred`, `State 1, centred layout`).
pub fn state_label(scenario: &str) -> (String, String) {
    let id = scenario.trim_start_matches("dynamic-").to_string();
    let state = id.trim_start_matches("state");
    let title = match state.strip_suffix("-centred") {
        Some(n) => format!("State {n}, centred layout"),
        None => format!("State {state}"),
    };
    (id, title)
}

/// Whether `scenario` is State 1 of either layout.
fn is_state1(scenario: &str) -> bool {
    state_label(scenario).0.starts_with("state1")
}
/// Runs per algorithm and state (the paper's 30).
pub const DEFAULT_RUNS: usize = 30;
/// The algorithms of Table 7, in order.
pub const ALGORITHMS: [Combo; 3] = [
    Combo::new(PlannerKind::Aco, LocalKind::Dwa),
    Combo::new(PlannerKind::Pso, LocalKind::Dwa),
    Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
];
/// The trial index whose seed, `derive_seed(seed, TRAINING_RUN)`, trains
/// QDWA's table of a scenario (far from the measured runs `0..runs`).
pub const TRAINING_RUN: u64 = 1 << 40;
/// The paper's IACO-QDWA success rate in State 1 (Table 8; Section 5.4 uses
/// the protocol of Section 5.3).
pub const PAPER_IACO_QDWA_SUCCESS: f64 = 0.967;
/// The metrics of the tables, in column order.
pub const METRICS: [&str; 7] = [
    "path_length_m",
    "time_to_goal_s",
    "plan_length_m",
    "global_path_length_m",
    "compute_ms",
    "known_future_time_s",
    "train_ms",
];

/// The runs of one algorithm on one scenario, in trial order.
#[derive(Debug, Clone)]
pub struct Block {
    /// The scenario name.
    pub scenario: String,
    /// The combination.
    pub combo: Combo,
    /// Run `i` is trial `i`.
    pub runs: Vec<ComboRun>,
    /// QDWA's table for this scenario, trained once from the base seed.
    pub training: Option<TrainedTable>,
    /// Run `i`'s known-future yardstick on its own world and tracked route
    /// ([`crate::pipeline::known_future_time`]).
    pub known_future_s: Vec<Option<f64>>,
    /// Why the yardstick was not computed for some of the block's runs (the
    /// search would be too large: a long route or time limit), if so; those
    /// runs' entries of `known_future_s` are `None`.
    pub yardstick_skipped: Option<String>,
}

/// The run count of `cfg` (default [`DEFAULT_RUNS`]), checked.
pub fn run_count(cfg: &ExperimentConfig) -> Result<usize> {
    let runs = cfg.runs_or(DEFAULT_RUNS);
    if runs == 0 || runs > MAX_RUNS {
        return Err(Error::out_of_range_count(
            "runs",
            runs as u64,
            &format!("[1, {MAX_RUNS}]"),
        ));
    }
    Ok(runs)
}

/// Runs every `(scenario, combo)` pair `runs` times in one parallel batch;
/// run `i` of every pair has seed `derive_seed(cfg.seed, i)`. The result
/// does not depend on `cfg.jobs`.
pub fn run_blocks(
    cfg: &ExperimentConfig,
    pairs: &[(&Scenario, Combo)],
    runs: usize,
) -> Result<Vec<Block>> {
    run_blocks_with(cfg, pairs, runs, None, &[], &Navigator::default())
}

/// A function giving run `i`'s world from a block's scenario.
pub type Variant<'a> = &'a (dyn Fn(&Scenario, usize) -> Scenario + Sync);

/// [`run_blocks`], with run `i` of every pair on `variant(scenario, i)`
/// when given (QDWA still trains once on the scenario itself), reusing the
/// QDWA training of a block of `trained` with the same scenario and
/// combination (same config and navigator, so the same table) instead of
/// training again. Every run, training and yardstick uses `nav`.
pub fn run_blocks_with(
    cfg: &ExperimentConfig,
    pairs: &[(&Scenario, Combo)],
    runs: usize,
    variant: Option<Variant>,
    trained: &[Block],
    nav: &Navigator,
) -> Result<Vec<Block>> {
    // Each scenario's `[nav]` with the experiment's avoid and replan policies.
    let navs: Vec<Navigator> = pairs
        .iter()
        .map(|(scenario, _)| crate::pipeline::navigate::navigator_on(nav, scenario))
        .collect();
    let trainings = trainings_of(cfg, pairs, trained, &navs)?;
    let setups: Vec<QdwaSetup> = trainings
        .iter()
        .map(|t| match t {
            Some(t) => QdwaSetup::Table(t.table.clone()),
            None => QdwaSetup::Train(0),
        })
        .collect();
    let results = run_trials(pairs.len() * runs, cfg.jobs, cfg.progress(), |k| {
        let (p, i) = (k / runs, k % runs);
        let (scenario, combo) = pairs[p];
        let varied = variant.map(|f| f(scenario, i));
        run_combo(
            varied.as_ref().unwrap_or(scenario),
            combo,
            derive_seed(cfg.seed, i as u64),
            &setups[p],
            &navs[p],
            &navs[p].params.refine,
        )
    });
    let results: Vec<ComboRun> = results.into_iter().collect::<Result<_>>()?;
    let (yardsticks, slot) = yardsticks_of(cfg, pairs, runs, variant, &navs, &results)?;
    let mut it = results.into_iter().enumerate();
    let mut blocks = Vec::with_capacity(pairs.len());
    for (&(scenario, combo), training) in pairs.iter().zip(trainings) {
        let (mut block_runs, mut known) = (Vec::with_capacity(runs), Vec::with_capacity(runs));
        let mut skipped = None;
        for (k, run) in it.by_ref().take(runs) {
            match &yardsticks[slot[k]] {
                Ok(t) => known.push(*t),
                Err(why) => {
                    known.push(None);
                    skipped.get_or_insert_with(|| why.clone());
                }
            }
            block_runs.push(run);
        }
        blocks.push(Block {
            scenario: scenario.name.clone(),
            combo,
            runs: block_runs,
            training,
            known_future_s: known,
            yardstick_skipped: skipped,
        });
    }
    Ok(blocks)
}

/// QDWA's tables: one per (scenario, combination), from the base seed;
/// `None` for a DWA combination; a training of `trained` reused.
fn trainings_of(
    cfg: &ExperimentConfig,
    pairs: &[(&Scenario, Combo)],
    trained: &[Block],
    navs: &[Navigator],
) -> Result<Vec<Option<TrainedTable>>> {
    let trainings: Vec<Result<Option<TrainedTable>>> =
        run_trials(pairs.len(), cfg.jobs, cfg.progress(), |p| {
            let (scenario, combo) = pairs[p];
            if combo.local != LocalKind::Qdwa {
                return Ok(None);
            }
            if let Some(b) = trained
                .iter()
                .find(|b| b.scenario == scenario.name && b.combo == combo && b.training.is_some())
            {
                return Ok(b.training.clone());
            }
            train_combo(
                scenario,
                combo,
                derive_seed(cfg.seed, TRAINING_RUN),
                TRAIN_EPISODES,
                &navs[p],
                &navs[p].params.refine,
            )
        });
    trainings.into_iter().collect::<Result<_>>()
}

/// A yardstick outcome: the known-future time (or none), or why it was left out.
type Yardstick = std::result::Result<Option<f64>, String>;

/// The yardstick of each distinct (world, tracked route) among `results`
/// (run `k` is run `k % runs` of pair `k / runs`), and the index of each
/// run's among them.
fn yardsticks_of(
    cfg: &ExperimentConfig,
    pairs: &[(&Scenario, Combo)],
    runs: usize,
    variant: Option<Variant>,
    navs: &[Navigator],
    results: &[ComboRun],
) -> Result<(Vec<Yardstick>, Vec<usize>)> {
    // The yardstick of each distinct (world, tracked route): without a
    // variant every run of a scenario shares its world.
    type Key = (usize, usize, Vec<u64>);
    let key = |k: usize| -> Key {
        let (p, i) = (k / runs, k % runs);
        let scenario = pairs
            .iter()
            .position(|q| std::ptr::eq(q.0, pairs[p].0))
            .unwrap_or(p);
        let world = if variant.is_some() { i } else { usize::MAX };
        let route = results[k]
            .episode
            .global_path
            .iter()
            .flat_map(|q| [q.x.to_bits(), q.y.to_bits()])
            .collect();
        (scenario, world, route)
    };
    let mut keys: Vec<(Key, usize)> = (0..results.len()).map(|k| (key(k), k)).collect();
    keys.sort();
    let mut firsts: Vec<usize> = Vec::new();
    let mut slot = vec![0usize; results.len()];
    for (j, (k, at)) in keys.iter().enumerate() {
        if j == 0 || keys[j - 1].0 != *k {
            firsts.push(*at);
        }
        slot[*at] = firsts.len() - 1;
    }
    let yardsticks = run_trials(firsts.len(), cfg.jobs, cfg.progress(), |u| {
        let k = firsts[u];
        let (p, i) = (k / runs, k % runs);
        let varied = variant.map(|f| f(pairs[p].0, i));
        match known_future_time(
            varied.as_ref().unwrap_or(pairs[p].0),
            &results[k].episode.global_path,
            &navs[p],
        ) {
            Ok(t) => Ok(Ok(t)),
            // Too large a search (a long route or time limit on a user's
            // scenario) leaves the yardstick out rather than the experiment.
            Err(e) if e.field() == Some("yardstick") => Ok(Err(e.message().to_string())),
            Err(e) => Err(e),
        }
    });
    let yardsticks: Vec<Yardstick> = yardsticks.into_iter().collect::<Result<_>>()?;
    Ok((yardsticks, slot))
}

/// The table row of a block.
pub fn row(block: &Block) -> Row {
    let ok: Vec<&Episode> = block
        .runs
        .iter()
        .map(|r| &r.episode)
        .filter(|e| e.outcome == Outcome::Success)
        .collect();
    let mut metrics: Vec<(&str, Vec<f64>)> = vec![
        (
            "path_length_m",
            ok.iter().map(|e| e.metrics.path_length_m).collect(),
        ),
        (
            "time_to_goal_s",
            ok.iter().filter_map(|e| e.metrics.time_to_goal_s).collect(),
        ),
        (
            "plan_length_m",
            block
                .runs
                .iter()
                .filter(|r| r.episode.plan.found)
                .map(|r| r.episode.plan.length * r.resolution)
                .collect(),
        ),
        (
            "global_path_length_m",
            block
                .runs
                .iter()
                .filter(|r| r.episode.outcome != Outcome::NoPath)
                .map(|r| r.episode.metrics.global_path_length_m)
                .collect(),
        ),
        (
            "compute_ms",
            block
                .runs
                .iter()
                .map(|r| r.episode.metrics.compute_ms)
                .collect(),
        ),
    ];
    metrics.push((
        "known_future_time_s",
        block.known_future_s.iter().flatten().copied().collect(),
    ));
    if let Some(t) = &block.training {
        metrics.push(("train_ms", vec![t.train_ms]));
    }
    // Routes planned again per run, where the navigator replanned at all
    // (never under Algorithm 1, so no table of the paper has the column).
    if block.runs.iter().any(|r| r.episode.metrics.replans > 0) {
        metrics.push((
            "replans",
            block
                .runs
                .iter()
                .map(|r| r.episode.metrics.replans as f64)
                .collect(),
        ));
    }
    Row::new(&block.combo.name(), block.runs.len(), ok.len(), &metrics)
}

/// Every failure of a block, in trial order, each classified on its run's
/// world: `variant(scenario, i)` for run `i` when given (only failed runs
/// build it), else `scenario`.
pub fn failures(scenario: &Scenario, block: &Block, variant: Option<Variant>) -> Vec<Failure> {
    block
        .runs
        .iter()
        .enumerate()
        .filter(|(_, r)| r.episode.outcome != Outcome::Success)
        .filter_map(|(i, r)| match variant {
            Some(f) => failure(&f(scenario, i), i, r),
            None => failure(scenario, i, r),
        })
        .map(|f| with_yardstick(f, block))
        .collect()
}

/// `f` with its run's known-future yardstick from `block`.
pub fn with_yardstick(mut f: Failure, block: &Block) -> Failure {
    f.known_future_s = block.known_future_s.get(f.trial).copied().flatten();
    f.known_future_skipped = f.known_future_s.is_none() && block.yardstick_skipped.is_some();
    f
}

/// How many different episodes there are: episodes whose traces are
/// bit-identical in length, final pose and final speed count once.
pub fn distinct_episodes<'a>(episodes: impl IntoIterator<Item = &'a Episode>) -> usize {
    let mut keys: Vec<(usize, u64, u64, u64, u64)> = episodes
        .into_iter()
        .map(|e| {
            let t = &e.trace;
            let last = |v: &[f64]| v.last().copied().unwrap_or(0.0).to_bits();
            (t.len(), last(&t.x), last(&t.y), last(&t.theta), last(&t.v))
        })
        .collect();
    keys.sort_unstable();
    keys.dedup();
    keys.len()
}

/// The note on a block whose runs repeat one another, if they do: its
/// confidence intervals assume independent runs.
pub fn repeat_note(block: &Block) -> Option<String> {
    let (n, d) = (
        block.runs.len(),
        distinct_episodes(block.runs.iter().map(|r| &r.episode)),
    );
    (n > 1 && d < n).then(|| {
        format!(
            "`{}`: its {n} runs are {d} distinct episode(s) (runs with bit-identical traces count once; with the movers as written the seeds reach only the global planner and Q-learning): its interval treats {n} runs as independent, in effect n = {d}.",
            block.combo.name()
        )
    })
}

/// The note on a block's known-future yardstick: in how many runs a robot
/// keeping to the run's tracked route and knowing the movers' futures could
/// reach the goal within the time limit, against the successes.
pub fn yardstick_note(block: &Block) -> String {
    if let Some(why) = &block.yardstick_skipped {
        return format!(
            "`{}`: known-future yardstick not computed for some runs (too large a search: a long route or time limit; {why}).",
            block.combo.name()
        );
    }
    let n = block.known_future_s.len();
    let winnable = block.known_future_s.iter().flatten().count();
    let ok = block
        .runs
        .iter()
        .filter(|r| r.episode.outcome == Outcome::Success)
        .count();
    let mut times: Vec<f64> = block.known_future_s.iter().flatten().copied().collect();
    times.sort_by(f64::total_cmp);
    let median = times
        .get(times.len() / 2)
        .map_or(String::new(), |t| format!(", median {t:.1} s"));
    let replanned = block.runs.iter().any(|r| r.episode.metrics.replans > 0);
    format!(
        "`{}`: known-future yardstick: a robot keeping to the run's tracked route and knowing every mover's future reaches the goal within the limit in {winnable} of {n} runs{median}; the combination succeeded in {ok}{}.",
        block.combo.name(),
        if replanned {
            " (the yardstick is of each run's first route, which the runs planned again)"
        } else {
            ""
        }
    )
}

/// Counts of failure causes, `cause: n` joined, or `none`.
pub fn cause_counts(fails: &[Failure]) -> String {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for f in fails {
        *counts.entry(f.cause.as_str()).or_default() += 1;
    }
    if counts.is_empty() {
        return "none".to_string();
    }
    counts
        .iter()
        .map(|(c, n)| format!("{c}: {n}"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Mean of a metric of a row, if measured.
pub fn mean(row: &Row, metric: &str) -> Option<f64> {
    row.metrics.get(metric).map(|s| s.mean)
}

/// `100 (1 - b / a)`: how much shorter `b` is than `a`, percent.
pub fn shorter_pct(a: f64, b: f64) -> f64 {
    100.0 * (1.0 - b / a)
}

/// The notes checking the paper's Table 7 claims on one state's rows.
pub fn claims(rows: &[Row]) -> Vec<String> {
    let find = |name: &str| rows.iter().find(|r| r.algorithm == name);
    let (Some(aco), Some(pso), Some(ours)) = (find("aco-dwa"), find("pso-dwa"), find("iaco-qdwa"))
    else {
        return Vec::new();
    };
    let mut notes = Vec::new();
    for (other, lo, hi) in [(aco, 16.9, 20.0), (pso, 8.9, 9.4)] {
        for metric in ["plan_length_m", "path_length_m"] {
            let what = if metric == "path_length_m" {
                "travelled path (successful runs)"
            } else {
                "planned global path"
            };
            match (mean(other, metric), mean(ours, metric)) {
                (Some(a), Some(b)) => {
                    let pct = shorter_pct(a, b);
                    let verdict = if (lo..=hi).contains(&pct) {
                        "holds (within the paper's range)"
                    } else if pct > 0.0 {
                        "holds in direction only (shorter, outside the paper's range)"
                    } else {
                        "does not hold (not shorter)"
                    };
                    let change = if pct > 0.0 {
                        format!("{pct:.1}% shorter")
                    } else if pct < 0.0 {
                        format!("{:.1}% longer", -pct)
                    } else {
                        "the same length".to_string()
                    };
                    notes.push(format!(
                        "Paper: IACO-QDWA path {lo}-{hi}% shorter than {}. Ours, {what}: {} vs {} m, {change}: {verdict}.",
                        other.algorithm.to_uppercase(),
                        fmt_num(b),
                        fmt_num(a)
                    ));
                }
                _ => notes.push(format!(
                    "Paper: IACO-QDWA path {lo}-{hi}% shorter than {}. Ours, {what}: cannot be checked (no successful runs on one side).",
                    other.algorithm.to_uppercase()
                )),
            }
        }
    }
    let fewest = rows
        .iter()
        .filter(|r| r.algorithm != "iaco-qdwa")
        .all(|r| ours.failures <= r.failures);
    let strictly = rows
        .iter()
        .filter(|r| r.algorithm != "iaco-qdwa")
        .all(|r| ours.failures < r.failures);
    notes.push(format!(
        "Paper: IACO-QDWA has the fewest failures. Ours: {} (ACO-DWA {}, PSO-DWA {}): {}.",
        ours.failures,
        aco.failures,
        pso.failures,
        if strictly {
            "holds"
        } else if fewest {
            "holds only as a tie"
        } else {
            "does not hold"
        }
    ));
    if let (Some(a), Some(b)) = (mean(pso, "compute_ms"), mean(ours, "compute_ms")) {
        let ratio = b / a;
        notes.push(format!(
            "Paper: IACO-QDWA computation time slightly above PSO-DWA's. Ours (planners in the measured episode): {} vs {} ms, ratio {ratio:.2}: {}.",
            fmt_num(b),
            fmt_num(a),
            if ratio > 1.0 && ratio <= 1.5 {
                "holds"
            } else if ratio > 1.0 {
                "above, but not slightly"
            } else {
                "does not hold (not above)"
            }
        ));
        if let Some(t) = mean(ours, "train_ms") {
            notes.push(format!(
                "QDWA's training, once per state: {} ms, {:.1}x PSO-DWA's per-run time.",
                fmt_num(t),
                t / a
            ));
        }
    }
    notes
}

pub use crate::pipeline::record::run_file;

/// The map figure (SVG) and run file (JSON) of an episode, named `stem.svg`/`stem.json`.
pub fn figure_files(scenario: &Scenario, episode: &Episode, stem: &str) -> Result<Vec<OutputFile>> {
    let run = run_file(scenario, episode)?;
    let json = serde_json::to_string(&run)
        .map_err(|e| Error::failed(format!("cannot encode the run: {e}")))?;
    let svg = crate::render::render_run_map(&run, crate::render::Format::Svg)?;
    Ok(vec![
        OutputFile {
            name: format!("{stem}.json"),
            contents: json.into_bytes(),
        },
        OutputFile {
            name: format!("{stem}.svg"),
            contents: svg,
        },
    ])
}

/// A markdown table of failures.
pub fn failures_markdown(fails: &[Failure]) -> String {
    if fails.is_empty() {
        return "No failures.\n\n".to_string();
    }
    let mut md = String::from(
        "| algorithm | scenario | trial | outcome | time (s) | position (m) | to goal (m) | mode | cause | known future (s) |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for f in fails {
        let _ = writeln!(
            md,
            "| `{}` | `{}` | {} | {} | {:.1} | ({:.2}, {:.2}) | {:.2} | {} | {} | {} |",
            f.algorithm,
            f.scenario,
            f.trial,
            f.outcome,
            f.time_s,
            f.position[0],
            f.position[1],
            f.goal_distance_m,
            f.mode,
            f.cause,
            match f.known_future_s {
                Some(t) => format!("{t:.1}"),
                None if f.known_future_skipped => "not computed".to_string(),
                None => "none in the limit".to_string(),
            }
        );
    }
    md.push('\n');
    md
}

/// The table of one scenario: a row per combination of `combos` that has a
/// block in `blocks` (in that order), and per combination the notes on its
/// failure causes, its known-future yardstick and its repeated runs; with
/// every failure, classified on its run's world (see [`failures`]).
pub fn state_table(
    scenario: &Scenario,
    blocks: &[Block],
    combos: &[Combo],
    variant: Option<Variant>,
    id: String,
    title: String,
) -> (Table, Vec<Failure>) {
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    let mut all_failures = Vec::new();
    for &combo in combos {
        let Some(block) = blocks
            .iter()
            .find(|b| b.scenario == scenario.name && b.combo == combo)
        else {
            continue;
        };
        let fails = failures(scenario, block, variant);
        notes.push(format!(
            "`{}` failures: {}.",
            combo.name(),
            cause_counts(&fails)
        ));
        notes.push(yardstick_note(block));
        notes.extend(repeat_note(block));
        all_failures.extend(fails);
        rows.push(row(block));
    }
    let table = Table {
        id,
        title,
        scenario: scenario.name.clone(),
        rows,
        notes,
    };
    (table, all_failures)
}

/// [`state_table`] of every scenario with [`ALGORITHMS`]; `label(name)` is
/// the id and title of the table of the scenario `name`.
pub fn state_tables(
    scenarios: &[Scenario],
    blocks: &[Block],
    variant: Option<Variant>,
    label: impl Fn(&str) -> (String, String),
) -> (Vec<Table>, Vec<Failure>) {
    let mut tables = Vec::new();
    let mut all_failures = Vec::new();
    for sc in scenarios {
        let (id, title) = label(&sc.name);
        let (table, fails) = state_table(sc, blocks, &ALGORITHMS, variant, id, title);
        tables.push(table);
        all_failures.extend(fails);
    }
    (tables, all_failures)
}

/// The per-state tables of Table 7 from the blocks of `scenarios` x
/// [`ALGORITHMS`]: [`state_tables`] with the paper's claims checked first in
/// the notes, and in State 1 the paper's IACO-QDWA success rate (Table 8).
pub fn tables(scenarios: &[Scenario], blocks: &[Block]) -> (Vec<Table>, Vec<Failure>) {
    tables_labelled(scenarios, blocks, |name| {
        let (id, title) = state_label(name);
        (
            format!("table7-{id}"),
            format!("Table 7: ACO-DWA, PSO-DWA and IACO-QDWA on the dense dynamic map, {title}"),
        )
    })
}

/// The tables of the yielding navigator (beyond the paper), like [`tables`].
pub fn yield_tables(scenarios: &[Scenario], blocks: &[Block]) -> (Vec<Table>, Vec<Failure>) {
    tables_labelled(scenarios, blocks, |name| {
        let (id, title) = state_label(name);
        (
            format!("table7-yield-{id}"),
            format!("Beyond the paper: Table 7 with the yielding navigator, {title}"),
        )
    })
}

/// [`tables`] with the ids and titles of `label`.
fn tables_labelled(
    scenarios: &[Scenario],
    blocks: &[Block],
    label: impl Fn(&str) -> (String, String),
) -> (Vec<Table>, Vec<Failure>) {
    let (mut tables, fails) = state_tables(scenarios, blocks, None, label);
    for t in &mut tables {
        let state1 = is_state1(&t.scenario);
        if state1 {
            for r in t.rows.iter_mut().filter(|r| r.algorithm == "iaco-qdwa") {
                r.paper
                    .insert("success_rate".to_string(), PAPER_IACO_QDWA_SUCCESS);
            }
        }
        let mut notes = claims(&t.rows);
        notes.append(&mut t.notes);
        if state1 {
            notes.push(format!(
                "Paper (Table 8, same protocol): IACO-QDWA success {:.1}% in State 1. Ours: {}.",
                100.0 * PAPER_IACO_QDWA_SUCCESS,
                t.rows.iter().find(|r| r.algorithm == "iaco-qdwa").map_or(
                    "-".to_string(),
                    |r| format!(
                        "{:.1}% [{:.1}, {:.1}]",
                        100.0 * r.success_rate,
                        100.0 * r.success_ci95[0],
                        100.0 * r.success_ci95[1]
                    )
                )
            ));
        }
        t.notes = notes;
    }
    (tables, fails)
}

/// Figure 9: run 0 of each block.
pub fn figures(scenarios: &[Scenario], blocks: &[Block], prefix: &str) -> Result<Vec<OutputFile>> {
    let mut files = Vec::new();
    for b in blocks {
        let Some(sc) = scenarios.iter().find(|s| s.name == b.scenario) else {
            continue;
        };
        if let Some(r) = b.runs.first() {
            let state = b.scenario.trim_start_matches("dynamic-");
            files.extend(figure_files(
                sc,
                &r.episode,
                &format!("{prefix}{state}-{}", b.combo.name()),
            )?);
        }
    }
    Ok(files)
}

/// The training counters of the QDWA blocks, for the report.
pub fn training_note(blocks: &[Block]) -> Option<String> {
    let parts: Vec<String> = blocks
        .iter()
        .filter_map(|b| {
            let t = b.training.as_ref()?;
            Some(format!(
                "`{}` on `{}`: {} episodes ({} reached the goal), {}, {:.0} ms",
                b.combo.name(),
                b.scenario,
                t.episodes,
                t.successes,
                match t.settled_at {
                    Some(e) => format!("settled at episode {e}"),
                    None => "did not settle".to_string(),
                },
                t.train_ms
            ))
        })
        .collect();
    if parts.is_empty() {
        return None;
    }
    Some(format!(
        "QDWA training (once per scenario and combination, from the base seed; every measured run starts from that table and goes on learning online): {}.",
        parts.join("; ")
    ))
}

/// Runs the protocol (see the module documentation).
pub fn run(cfg: &ExperimentConfig) -> Result<ExperimentOutput> {
    let runs = run_count(cfg)?;
    let scenarios = load_states(cfg)?;
    let blocks = run_blocks(cfg, &table7_pairs(&scenarios), runs)?;
    let yield_blocks = run_yield_blocks(cfg, &scenarios, runs, None, &[])?;
    let mut out = output(cfg, runs, &scenarios, &blocks, &yield_blocks)?;
    append_fig8a(cfg, runs, &mut out)?;
    Ok(out)
}

/// The scenario of Figure 8a: the dense map with unknown static blocks on
/// the route and no movers.
pub const FIG8A_SCENARIO: &str = "dynamic-unknown-static";

/// The combination Figure 8a shows.
pub const FIG8A_COMBO: Combo = Combo::new(PlannerKind::Iaco, LocalKind::Qdwa);

/// The paper's Figure 8a, as runs: `iaco-qdwa` on [`FIG8A_SCENARIO`], `runs`
/// runs with the protocol of Table 7, under Algorithm 1 (table `fig8a`)
/// and, beyond the paper, replanning when sensed cells block the route
/// (table `fig8a-replan`, `docs/algorithms.md` "Replanning"); failures in
/// the series `fig8a/failures`, run 0's trajectories as `fig8a-*.svg`.
/// Appended to `out`'s tables, series, report and files.
pub fn append_fig8a(cfg: &ExperimentConfig, runs: usize, out: &mut ExperimentOutput) -> Result<()> {
    let sc = cfg.load(FIG8A_SCENARIO)?;
    let replanning = Navigator {
        params: NavParams {
            replan: crate::nav::Replan::Blocked,
            ..NavParams::default()
        },
    };
    let pairs = [(&sc, FIG8A_COMBO)];
    let mut md = String::from(concat!(
        "## Figure 8a: unknown static obstacles\n\n",
        "The paper shows IACO-QDWA avoiding unknown static obstacles on the dense map and reaching the goal ",
        "(Section 5.3, Figure 8a; no number is given, and the layout is lost: ours places three one-cell blocks ",
        "on the route, docs/scenarios.md). The protocol of Table 7, under Algorithm 1 and, beyond the paper, ",
        "with the route planned again when sensed cells block it.\n\n",
    ));
    let mut fails = Vec::new();
    for (nav, id, stem) in [
        (&Navigator::default(), "fig8a", "fig8a-"),
        (&replanning, "fig8a-replan", "fig8a-replan-"),
    ] {
        let blocks = run_blocks_with(cfg, &pairs, runs, None, &[], nav)?;
        let title = if nav.params.replan == crate::nav::Replan::Never {
            "Figure 8a: IACO-QDWA among unknown static obstacles (Algorithm 1)".to_string()
        } else {
            "Beyond the paper: Figure 8a with replanning".to_string()
        };
        let (mut table, f) = state_table(&sc, &blocks, &[FIG8A_COMBO], None, id.to_string(), title);
        if let Some(r) = table.rows.first() {
            let ok = (r.success_rate * r.n as f64).round() as usize;
            let verdict = if ok == r.n {
                "holds"
            } else if ok > 0 {
                "holds in part"
            } else {
                "does not hold"
            };
            table.notes.insert(
                0,
                format!(
                    "Paper (Section 5.3, Figure 8a): IACO-QDWA avoids the unknown static obstacles and reaches the goal. Ours{}: {ok}/{} = {:.1}% [{:.1}, {:.1}]: {verdict}.",
                    if nav.params.replan == crate::nav::Replan::Never {
                        ", under Algorithm 1"
                    } else {
                        ", replanning (beyond the paper)"
                    },
                    r.n,
                    100.0 * r.success_rate,
                    100.0 * r.success_ci95[0],
                    100.0 * r.success_ci95[1]
                ),
            );
        }
        md.push_str(&table_markdown(&table, &METRICS));
        out.files
            .extend(figures(std::slice::from_ref(&sc), &blocks, stem)?);
        out.results.tables.push(table);
        fails.extend(f);
        if let Some(n) = training_note(&blocks) {
            let _ = writeln!(md, "{n}\n");
        }
    }
    md.push_str("### Failures\n\n");
    md.push_str(&failures_markdown(&fails));
    md.push_str("Trajectories (run 0): `fig8a-unknown-static-iaco-qdwa.svg` and `fig8a-replan-unknown-static-iaco-qdwa.svg`, with run files beside them.\n");
    out.markdown.push('\n');
    out.markdown.push_str(&md);
    out.results
        .series
        .insert("fig8a/failures".to_string(), json!(fails));
    Ok(())
}

/// The scenarios of [`STATES`], with the config's overrides applied.
pub fn load_states(cfg: &ExperimentConfig) -> Result<Vec<Scenario>> {
    STATES.iter().map(|s| cfg.load(s)).collect()
}

/// Every (state, algorithm) pair of Table 7.
pub fn table7_pairs(scenarios: &[Scenario]) -> Vec<(&Scenario, Combo)> {
    scenarios
        .iter()
        .flat_map(|s| ALGORITHMS.map(|c| (s, c)))
        .collect()
}

/// The output of the protocol from its blocks (`yield_blocks`: those of
/// the yielding navigator on [`YIELD_STATES`]).
pub fn output(
    cfg: &ExperimentConfig,
    runs: usize,
    scenarios: &[Scenario],
    blocks: &[Block],
    yield_blocks: &[Block],
) -> Result<ExperimentOutput> {
    let (tables, fails) = tables(scenarios, blocks);
    let mut files = figures(scenarios, blocks, "fig9-")?;
    let yielding = yield_states(scenarios);
    let (ytables, yfails) = yield_tables(&yielding, yield_blocks);
    files.extend(figures(&yielding, yield_blocks, "fig9-yield-")?);
    let mut md = format!(
        "# Experiment `dynamic`: the hybrid planners on the dense dynamic map (Section 5.3)\n\n\
         {}, {runs} runs per algorithm and state, base seed {}. \
         Run i of every algorithm uses seed derive_seed(seed, i); QDWA's table is trained once per state inside the experiment (at most {TRAIN_EPISODES} episodes, from the base seed) and every run goes on learning online from it. \
         Success: goal without collision within {} s. Lengths and times to goal over successful runs.\n\n",
        states_text(scenarios),
        cfg.seed,
        time_limit_text(scenarios)
    );
    md.push_str(&report_body(&tables, &fails, blocks));
    md.push_str("Figure 9 (run 0 of each algorithm and state): `fig9-*.svg`, with run files `fig9-*.json`.\n");
    let mut out = state_output("dynamic", cfg, runs, tables, &fails, md, files);
    append_yield(&mut out, ytables, &yfails, yield_blocks, "fig9-yield-");
    Ok(out)
}

/// The report section of the yielding navigator's tables.
/// `prefix`: the file prefix of its trajectories, empty when none are written.
pub fn yield_section(
    tables: &[Table],
    fails: &[Failure],
    blocks: &[Block],
    prefix: &str,
) -> String {
    let mut md = String::from(
        "## Beyond the paper: the yielding navigator\n\n\
         The same protocol with `avoid = \"yield\"` (`docs/algorithms.md`, \"Yielding to moving obstacles\"): while only moving \
         obstacles are sensed and the robot is on its route, it keeps to the route and chooses its speed so that it \
         can always brake to a stop clear of them (predicted at constant velocity), braking hard when it cannot \
         unless an obstacle comes toward it along the route; the local planner (DWA or QDWA) takes that case, \
         and takes over off the route and for obstacles that stand still. On the default \
         layout only. Its failures are the series `yield/failures`.\n\n",
    );
    md.push_str(&report_body(tables, fails, blocks));
    if !prefix.is_empty() {
        let _ = writeln!(
            md,
            "Trajectories (run 0 of each algorithm and state): `{prefix}*.svg`, with run files `{prefix}*.json`.\n"
        );
    }
    md
}

/// The output of a hybrid protocol: its tables, its failure list as the
/// series `failures`, its report and files.
pub fn state_output(
    experiment: &str,
    cfg: &ExperimentConfig,
    runs: usize,
    tables: Vec<Table>,
    fails: &[Failure],
    markdown: String,
    files: Vec<OutputFile>,
) -> ExperimentOutput {
    let mut series = BTreeMap::new();
    series.insert("failures".to_string(), json!(fails));
    ExperimentOutput {
        results: Results::new(experiment, cfg, runs, tables, series),
        markdown,
        files,
    }
}

/// The scenarios of a hybrid protocol, for a report's intro.
pub fn states_text(scenarios: &[Scenario]) -> String {
    let names: Vec<String> = scenarios.iter().map(|s| format!("`{}`", s.name)).collect();
    format!(
        "States {} (the default layout, placed by the rule of docs/scenarios.md, then the centred layout with each route crossing in the middle of its patrol)",
        names.join(", ")
    )
}

/// The time limit of the scenarios' runs, for a report's intro (seconds, the
/// first scenario's; the states share it).
pub fn time_limit_text(scenarios: &[Scenario]) -> String {
    scenarios
        .first()
        .map_or("-".to_string(), |s| format!("{}", s.spec.sim.time_limit))
}

/// The tables, the training note and the failure list in markdown.
pub fn report_body(tables: &[Table], fails: &[Failure], blocks: &[Block]) -> String {
    let mut md = String::new();
    for t in tables {
        md.push_str(&table_markdown(t, &METRICS));
    }
    if let Some(n) = training_note(blocks) {
        let _ = writeln!(md, "{n}\n");
    }
    md.push_str("## Failures\n\n");
    md.push_str(&failures_markdown(fails));
    md
}
