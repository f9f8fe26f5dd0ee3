//! `iaco-qdwa experiment NAME`: run one of the paper's protocols and write
//! `results.json`, `report.md` and the figures, under the output-directory
//! rule of [`iaco_qdwa::io::output_dir`] (checked before the run).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;

use clap::{Args, Subcommand};
use iaco_qdwa::Error;
use iaco_qdwa::experiment::DEFAULT_SEED;
use iaco_qdwa::experiment::compare::Phases;
use iaco_qdwa::experiment::{self, ExperimentConfig, MAX_RUNS, Progress};
use iaco_qdwa::io::output_dir::{OutputSpec, Prepared};

/// Arguments of `experiment`: a protocol by name, or the `compare`
/// subcommand with its own options.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct ExperimentArgs {
    /// `experiment compare`, `benchmark` or `merge`, each with its own options.
    #[command(subcommand)]
    pub command: Option<ExperimentCommand>,
    /// The protocol: static, local, dynamic, ablation, paper (all of them), or beyond the paper dynamic-phases (random mover phases), sensing (the sensing range swept), compare (your scenarios and combinations, with --scenario; `experiment compare --help`), benchmark (a suite of generated worlds) or merge (shards of a benchmark).
    #[arg(required = true)]
    pub name: Option<String>,
    /// The options every protocol takes.
    #[command(flatten)]
    pub common: CommonArgs,
}

/// The subcommands of `experiment`.
#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// Your scenarios and combinations, a table each (beyond the paper).
    Compare(CompareArgs),
    /// Combinations on a suite of generated worlds, by family, against the
    /// oracle's labels (docs/worlds.md).
    Benchmark(BenchmarkArgs),
    /// The outputs of `experiment benchmark --shard K/N` combined into the
    /// unsharded result.
    Merge(MergeArgs),
}

/// Arguments of `experiment benchmark`.
#[derive(Debug, Args)]
pub struct BenchmarkArgs {
    /// The options every protocol takes.
    #[command(flatten)]
    pub common: CommonArgs,
    /// The combinations, GLOBAL-LOCAL, comma-separated (default
    /// aco-dwa,iaco-dwa,aco-qdwa,iaco-qdwa,pso-dwa).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub algorithms: Vec<String>,
    /// `--avoid local|yield`, `--replan never|blocked` (as `navigate`).
    #[command(flatten)]
    pub policy: super::PolicyArgs,
    /// The suite of generated worlds (default v1; docs/worlds.md).
    #[arg(long)]
    pub suite: Option<String>,
    /// Only the worlds of this family.
    #[arg(long)]
    pub family: Option<String>,
    /// Only the first N worlds of each family.
    #[arg(long, value_name = "N")]
    pub limit: Option<usize>,
    /// Run the K-th of N disjoint slices of the worlds (`experiment merge`
    /// combines the N outputs).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
}

/// Arguments of `experiment merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The output directories of the shards.
    #[arg(value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Output directory (default out/benchmark).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print results.json on stdout (one line) instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write into a non-empty output directory that was not written by
    /// iaco-qdwa (no `.iaco-qdwa-output.json`); its other files are kept.
    #[arg(long)]
    pub force: bool,
}

/// The options of every protocol.
#[derive(Debug, Args)]
pub struct CommonArgs {
    /// Runs per algorithm and scenario (default: the paper's count).
    #[arg(long)]
    pub runs: Option<usize>,
    /// Base seed; trial i uses a stream derived from (seed, i) only.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output directory (default out/NAME).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print results.json on stdout (one line) instead of the per-table summary.
    #[arg(long)]
    pub json: bool,
    /// `--set SECTION.KEY=VALUE` (repeatable).
    #[command(flatten)]
    pub set: super::SetArgs,
    /// Write into a non-empty output directory that was not written by
    /// iaco-qdwa (no `.iaco-qdwa-output.json`); its other files are kept.
    #[arg(long)]
    pub force: bool,
}

/// Arguments of `experiment compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The options every protocol takes.
    #[command(flatten)]
    pub common: CommonArgs,
    /// A scenario to compare on, a TOML file or an embedded name
    /// (repeatable; a table each).
    #[arg(long, value_name = "SCENARIO")]
    pub scenario: Vec<String>,
    /// The combinations, GLOBAL-LOCAL, comma-separated
    /// (default aco-dwa,iaco-dwa,aco-qdwa,iaco-qdwa,pso-dwa; any planner of
    /// `plan` with dwa or qdwa, such as astar-dwa).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub algorithms: Vec<String>,
    /// `--avoid local|yield`, `--replan never|blocked` (as `navigate`).
    #[command(flatten)]
    pub policy: super::PolicyArgs,
    /// The movers' phases, `fixed` (as the scenario writes them, default)
    /// or `random` (drawn per run, the same for every combination).
    #[arg(long, value_name = "fixed|random")]
    pub phases: Option<Phases>,
    /// K unknown static blocks (one cell each) added in each run at random
    /// on the route, the same for every combination (default 0).
    #[arg(long, value_name = "K")]
    pub unknown_blocks: Option<usize>,
}

/// The `compare` options, parsed.
fn compare_spec(args: &CompareArgs) -> Result<experiment::compare::CompareSpec, Error> {
    let algorithms = args
        .algorithms
        .iter()
        .map(|a| {
            a.trim()
                .parse()
                .map_err(|e: Error| Error::bad_input(e.message()).with_field("--algorithms"))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(experiment::compare::CompareSpec {
        scenarios: args.scenario.clone(),
        algorithms,
        avoid: args.policy.avoid.unwrap_or_default(),
        replan: args.policy.replan.unwrap_or_default(),
        phases: args.phases.unwrap_or_default(),
        blocks: args.unknown_blocks.unwrap_or(0),
    })
}

/// The `compare` options recorded in the output manifest, as given.
fn compare_manifest_args(
    args: &CompareArgs,
    spec: &experiment::compare::CompareSpec,
) -> Vec<String> {
    let mut v = Vec::new();
    for s in &args.scenario {
        v.extend(["--scenario".to_string(), s.clone()]);
    }
    if !spec.algorithms.is_empty() {
        let names: Vec<String> = spec.algorithms.iter().map(|c| c.name()).collect();
        v.extend(["--algorithms".to_string(), names.join(",")]);
    }
    if let Some(a) = args.policy.avoid {
        v.extend(["--avoid".to_string(), a.name().to_string()]);
    }
    if let Some(r) = args.policy.replan {
        v.extend(["--replan".to_string(), r.name().to_string()]);
    }
    if let Some(p) = args.phases {
        v.extend(["--phases".to_string(), p.name().to_string()]);
    }
    if let Some(k) = args.unknown_blocks {
        v.extend(["--unknown-blocks".to_string(), k.to_string()]);
    }
    v
}

/// A terminal progress bar that experiments tick.
pub(super) struct Bar(pub(super) indicatif::ProgressBar);

impl Progress for Bar {
    fn add_total(&self, n: usize) {
        self.0.inc_length(n as u64);
    }
    fn tick(&self) {
        self.0.inc(1);
    }
}

/// Runs the command.
pub fn run(args: ExperimentArgs) -> Result<bool, Error> {
    let (name, common, compare) = match &args.command {
        Some(ExperimentCommand::Benchmark(b)) => return super::benchmark::run(b),
        Some(ExperimentCommand::Merge(m)) => return super::benchmark::merge(m),
        Some(ExperimentCommand::Compare(c)) => ("compare".to_string(), &c.common, Some(c)),
        None => (args.name.clone().unwrap_or_default(), &args.common, None),
    };
    let Some(protocol) = experiment::protocol(&name) else {
        return Err(Error::bad_input(format!(
            "unknown experiment {:?}, expected one of {}, benchmark, merge",
            name,
            experiment::protocol_names().join(", ")
        ))
        .with_field("NAME"));
    };
    let jobs = check_counts(common)?;
    // A bad `--set` or `compare` option is refused before anything is
    // created or run.
    let overrides = common.set.overrides()?;
    experiment::check_overrides(&name, &overrides)?;
    let spec = match compare {
        Some(c) => compare_spec(c)?,
        None => Default::default(),
    };
    if compare.is_some() {
        experiment::compare::check(&spec, &overrides)?;
    }
    let out_dir = common
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&name));
    // The output directory is checked before the (long) run: a refused
    // directory costs nothing and gets nothing written.
    let mut manifest_args = Vec::new();
    if let Some(r) = common.runs {
        manifest_args.extend(["--runs".to_string(), r.to_string()]);
    }
    manifest_args.extend(["--seed".to_string(), common.seed.to_string()]);
    for s in &overrides {
        manifest_args.extend(["--set".to_string(), s.to_string()]);
    }
    if let Some(c) = compare {
        manifest_args.extend(compare_manifest_args(c, &spec));
    }
    let target = Prepared::new(
        &out_dir,
        OutputSpec {
            command: format!("experiment {name}"),
            args: manifest_args,
            force: common.force,
        },
    )?;
    let bar = progress_bar(common.json);
    let cfg = ExperimentConfig {
        runs: common.runs,
        seed: common.seed,
        jobs,
        progress: bar.clone().map(|b| b as Arc<dyn Progress + Send>),
        overrides,
        compare: spec,
    };
    let started = std::time::Instant::now();
    let mut output = protocol(&cfg)?;
    if let Some(b) = &bar {
        b.0.finish_and_clear();
    }
    output.files.extend(bar_charts(&output.results)?);
    if let Some(notice) = target.notice() {
        super::note(&notice);
    }
    let files = experiment::output_files(&output)?;
    target.write(
        files
            .iter()
            .map(|f| (f.name.as_str(), f.contents.as_slice())),
    )?;
    if common.json {
        let json =
            serde_json::to_string(&output.results).map_err(|e| Error::failed(e.to_string()))?;
        super::out(&format!("{json}\n"))?;
    } else {
        let elapsed = started.elapsed().as_secs_f64();
        super::out(&summary(&name, common.seed, &output, &out_dir, elapsed))?;
    }
    Ok(true)
}

/// `--runs` and `--jobs` checked; the thread count.
fn check_counts(common: &CommonArgs) -> Result<usize, Error> {
    if let Some(r) = common.runs
        && !(1..=MAX_RUNS).contains(&r)
    {
        return Err(Error::out_of_range_count(
            "--runs",
            r as u64,
            &format!("an integer in [1, {MAX_RUNS}]"),
        ));
    }
    let jobs = common.jobs.unwrap_or_else(experiment::default_jobs);
    if !(1..=1024).contains(&jobs) {
        return Err(Error::out_of_range_count(
            "--jobs",
            jobs as u64,
            "an integer in [1, 1024]",
        ));
    }
    Ok(jobs)
}

/// The progress bar, on a terminal and without `--json`.
fn progress_bar(json: bool) -> Option<Arc<Bar>> {
    progress_bar_of(json, "trials")
}

/// A progress bar counting `what` on a terminal, none with `--json` or
/// when stderr is not a terminal.
pub(super) fn progress_bar_of(json: bool, what: &str) -> Option<Arc<Bar>> {
    (std::io::stderr().is_terminal() && !json).then(|| {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "[{{elapsed_precise}}] [{{bar:40}}] {{pos}}/{{len}} {what}"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Arc::new(Bar(bar))
    })
}

/// The per-table summary printed without `--json`.
fn summary(
    name: &str,
    seed: u64,
    output: &experiment::ExperimentOutput,
    out_dir: &std::path::Path,
    elapsed: f64,
) -> String {
    let mut text = format!(
        "experiment {}: {} table(s), {}, seed {}, {:.1} s wall time\n",
        name,
        output.results.tables.len(),
        runs_text(&output.results),
        seed,
        elapsed
    );
    if !output.results.overrides.is_empty() {
        text += &format!(
            "parameters changed from the scenarios' values: {}\n",
            output.results.overrides.join(", ")
        );
    }
    text += &headlines(&output.results);
    let report = if name == "compare" {
        "report.md"
    } else {
        "report.md (the claims of the paper checked, every table beside the paper's numbers)"
    };
    text += &format!(
        "wrote {}/results.json, results.csv, {report} and {} figure/data file(s)\n",
        out_dir.display(),
        output.files.len()
    );
    text
}

/// How many runs the rows hold: `30 runs per row`, or per count the tables
/// (`50 runs per row in table3, table4; 30 in the others`).
fn runs_text(results: &experiment::Results) -> String {
    let mut by_n: std::collections::BTreeMap<usize, Vec<&str>> = Default::default();
    for t in &results.tables {
        for n in t
            .rows
            .iter()
            .map(|r| r.n)
            .collect::<std::collections::BTreeSet<_>>()
        {
            by_n.entry(n).or_default().push(&t.id);
        }
    }
    let plural = |n: usize| if n == 1 { "run" } else { "runs" };
    match by_n.len() {
        0 => "no rows".to_string(),
        1 => {
            let n = *by_n.keys().next().unwrap_or(&0);
            format!("{n} {} per row", plural(n))
        }
        _ => {
            // The most common count last, as "the others".
            let mut counts: Vec<(usize, Vec<&str>)> = by_n.into_iter().collect();
            counts.sort_by_key(|(n, ids)| (ids.len(), std::cmp::Reverse(*n)));
            let (common, _) = counts.pop().unwrap_or((0, Vec::new()));
            let named: Vec<String> = counts
                .iter()
                .map(|(n, ids)| format!("{n} {} per row in {}", plural(*n), ids.join(", ")))
                .collect();
            format!("{}; {common} in the others", named.join("; "))
        }
    }
}

/// One line per table: each row's successes out of its runs and, where the
/// row has it, the mean path length or time to goal.
fn headlines(results: &experiment::Results) -> String {
    let width = results.tables.iter().map(|t| t.id.len()).max().unwrap_or(0);
    let mut text = String::new();
    for t in &results.tables {
        let rows: Vec<String> = t
            .rows
            .iter()
            .map(|r| {
                let ok = (r.success_rate * r.n as f64).round() as usize;
                let metric = ["length", "time_to_goal_s"]
                    .iter()
                    .find_map(|m| r.metrics.get(*m).map(|s| (m, s.mean)));
                match metric {
                    Some((&"length", mean)) => {
                        format!(
                            "{} {ok}/{} (length {})",
                            r.algorithm,
                            r.n,
                            experiment::fmt_num(mean)
                        )
                    }
                    Some((_, mean)) => format!(
                        "{} {ok}/{} (time to goal {} s)",
                        r.algorithm,
                        r.n,
                        experiment::fmt_num(mean)
                    ),
                    None => format!("{} {ok}/{}", r.algorithm, r.n),
                }
            })
            .collect();
        text += &format!("  {:width$}  {}\n", t.id, rows.join(", "));
    }
    text
}

/// A bar chart with 95% CI error bars for every metric of every table, as
/// `bars/TABLE-METRIC.svg`.
fn bar_charts(results: &experiment::Results) -> Result<Vec<experiment::OutputFile>, Error> {
    let mut files = Vec::new();
    for table in &results.tables {
        let mut metrics: Vec<&String> = table.rows.iter().flat_map(|r| r.metrics.keys()).collect();
        metrics.sort();
        metrics.dedup();
        for metric in metrics {
            let svg =
                iaco_qdwa::render::render_bars(table, metric, iaco_qdwa::render::Format::Svg)?;
            files.push(experiment::OutputFile {
                name: format!("bars/{}-{metric}.svg", table.id),
                contents: svg,
            });
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn results(counts: &[(&str, usize)]) -> experiment::Results {
        let tables: Vec<serde_json::Value> = counts
            .iter()
            .map(|(id, n)| {
                serde_json::json!({"id": id, "title": id, "scenario": "s", "notes": [],
                    "rows": [{"algorithm": "iaco", "n": n, "metrics": {
                        "length": {"mean": 31.25, "std": 0.1, "ci95": [31.2, 31.3], "median": 31.25, "n": n}},
                        "success_rate": 1.0, "success_ci95": [0.9, 1.0], "failures": 0, "paper": {}}]})
            })
            .collect();
        serde_json::from_value(
            serde_json::json!({"experiment": "paper", "seed": 1, "runs": 30,
            "tables": tables, "series": {}, "overrides": []}),
        )
        .unwrap()
    }

    #[test]
    fn the_run_counts_are_said_per_table_when_they_differ() {
        assert_eq!(
            runs_text(&results(&[("a", 30), ("b", 30)])),
            "30 runs per row"
        );
        assert_eq!(
            runs_text(&results(&[
                ("table3", 50),
                ("table4", 50),
                ("t6", 30),
                ("t7", 30),
                ("t8", 30)
            ])),
            "50 runs per row in table3, table4; 30 in the others"
        );
        assert!(
            headlines(&results(&[("table3", 50)])).contains("table3  iaco 50/50 (length 31.250)")
        );
    }
}
