//! `iaco-qdwa experiment NAME`: run one of the paper's protocols and write
//! `results.json`, `report.md` and the figures, under the output-directory
//! rule of [`iaco_qdwa::io::output_dir`] (checked before the run).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use iaco_qdwa::Error;
use iaco_qdwa::experiment::DEFAULT_SEED;
use iaco_qdwa::experiment::{self, ExperimentConfig, MAX_RUNS, Progress};
use iaco_qdwa::io::output_dir::{OutputSpec, Prepared};

/// Arguments of `experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// The protocol: static, local, dynamic, ablation, paper (all of them), or beyond the paper dynamic-phases (random mover phases), sensing (the sensing range swept), compare (your scenarios and combinations, with --scenario), benchmark (a suite of generated worlds) or merge (shards of a benchmark).
    pub name: String,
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
    /// `compare` only: a scenario to compare on, a TOML file or an embedded
    /// name (repeatable; a table each).
    #[arg(long, value_name = "SCENARIO")]
    pub scenario: Vec<String>,
    /// `compare` only: the combinations, GLOBAL-LOCAL, comma-separated
    /// (default aco-dwa,iaco-dwa,aco-qdwa,iaco-qdwa,pso-dwa; any planner of
    /// `plan` with dwa or qdwa, such as astar-dwa).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub algorithms: Vec<String>,
    /// `compare` only: the avoid branch, `local` (Algorithm 1, default) or
    /// `yield` (the yielding navigator).
    #[arg(long, value_name = "local|yield")]
    pub avoid: Option<String>,
    /// `compare` only: when to plan again, `never` (Algorithm 1, default) or
    /// `blocked` (when sensed unknown cells block the route).
    #[arg(long, value_name = "never|blocked")]
    pub replan: Option<String>,
    /// `compare` only: the movers' phases, `fixed` (as the scenario writes
    /// them, default) or `random` (drawn per run, the same for every
    /// combination).
    #[arg(long, value_name = "fixed|random")]
    pub phases: Option<String>,
    /// `compare` only: K unknown static blocks (one cell each) added in each
    /// run at random on the route, the same for every combination (default 0).
    #[arg(long, value_name = "K")]
    pub unknown_blocks: Option<usize>,
    /// `benchmark` only: the suite of generated worlds (default v1; docs/worlds.md).
    #[arg(long)]
    pub suite: Option<String>,
    /// `benchmark` only: only the worlds of this family.
    #[arg(long)]
    pub family: Option<String>,
    /// `benchmark` only: only the first N worlds of each family.
    #[arg(long, value_name = "N")]
    pub limit: Option<usize>,
    /// `benchmark` only: run the K-th of N disjoint slices of the worlds
    /// (`experiment merge` combines the N outputs).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// `merge` only: the output directories of the shards.
    #[arg(value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
}

/// The `compare` options of `args`, parsed; an error when another protocol
/// is given one.
fn compare_spec(args: &ExperimentArgs) -> Result<experiment::compare::CompareSpec, Error> {
    let given = [
        ("--scenario", !args.scenario.is_empty()),
        ("--algorithms", !args.algorithms.is_empty()),
        ("--avoid", args.avoid.is_some()),
        ("--replan", args.replan.is_some()),
        ("--phases", args.phases.is_some()),
        ("--unknown-blocks", args.unknown_blocks.is_some()),
    ];
    if args.name != "compare" {
        if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
            return Err(Error::bad_input(format!(
                "{flag} is an option of `experiment compare`, not of `experiment {}`",
                args.name
            ))
            .with_field(*flag));
        }
        return Ok(Default::default());
    }
    let algorithms = args
        .algorithms
        .iter()
        .map(|a| {
            a.trim()
                .parse()
                .map_err(|e: Error| Error::bad_input(e.message()).with_field("--algorithms"))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let avoid = match args.avoid.as_deref() {
        None => Default::default(),
        Some(a) => super::navigate::avoid_policy(a)?,
    };
    let replan = match args.replan.as_deref() {
        None => Default::default(),
        Some(r) => super::navigate::replan_policy(r)?,
    };
    let phases = match args.phases.as_deref() {
        None => Default::default(),
        Some(p) => p.parse()?,
    };
    Ok(experiment::compare::CompareSpec {
        scenarios: args.scenario.clone(),
        algorithms,
        avoid,
        replan,
        phases,
        blocks: args.unknown_blocks.unwrap_or(0),
    })
}

struct Bar(indicatif::ProgressBar);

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
    if matches!(args.name.as_str(), "benchmark" | "merge") {
        return super::benchmark::run(args);
    }
    super::benchmark::reject_options(&args)?;
    let Some(protocol) = experiment::protocol(&args.name) else {
        return Err(Error::bad_input(format!(
            "unknown experiment {:?}, expected one of {}, benchmark, merge",
            args.name,
            experiment::protocol_names().join(", ")
        ))
        .with_field("NAME"));
    };
    if let Some(r) = args.runs
        && !(1..=MAX_RUNS).contains(&r)
    {
        return Err(Error::out_of_range_count(
            "--runs",
            r as u64,
            &format!("an integer in [1, {MAX_RUNS}]"),
        ));
    }
    let jobs = args.jobs.unwrap_or_else(experiment::default_jobs);
    if !(1..=1024).contains(&jobs) {
        return Err(Error::out_of_range_count(
            "--jobs",
            jobs as u64,
            "an integer in [1, 1024]",
        ));
    }
    // A bad `--set` or `compare` option is refused before anything is
    // created or run.
    let overrides = args.set.overrides()?;
    experiment::check_overrides(&args.name, &overrides)?;
    let compare = compare_spec(&args)?;
    if args.name == "compare" {
        experiment::compare::check(&compare, &overrides)?;
    }
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&args.name));
    // The output directory is checked before the (long) run: a refused
    // directory costs nothing and gets nothing written.
    let mut manifest_args = Vec::new();
    if let Some(r) = args.runs {
        manifest_args.extend(["--runs".to_string(), r.to_string()]);
    }
    manifest_args.extend(["--seed".to_string(), args.seed.to_string()]);
    for s in &overrides {
        manifest_args.extend(["--set".to_string(), s.to_string()]);
    }
    for s in &args.scenario {
        manifest_args.extend(["--scenario".to_string(), s.clone()]);
    }
    if !compare.algorithms.is_empty() {
        let names: Vec<String> = compare.algorithms.iter().map(|c| c.name()).collect();
        manifest_args.extend(["--algorithms".to_string(), names.join(",")]);
    }
    if let Some(a) = &args.avoid {
        manifest_args.extend(["--avoid".to_string(), a.clone()]);
    }
    if let Some(r) = &args.replan {
        manifest_args.extend(["--replan".to_string(), r.clone()]);
    }
    if let Some(p) = &args.phases {
        manifest_args.extend(["--phases".to_string(), p.clone()]);
    }
    if let Some(k) = args.unknown_blocks {
        manifest_args.extend(["--unknown-blocks".to_string(), k.to_string()]);
    }
    let target = Prepared::new(
        &out_dir,
        OutputSpec {
            command: format!("experiment {}", args.name),
            args: manifest_args,
            force: args.force,
        },
    )?;
    let bar = (std::io::stderr().is_terminal() && !args.json).then(|| {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "[{elapsed_precise}] [{bar:40}] {pos}/{len} trials",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Arc::new(Bar(bar))
    });
    let cfg = ExperimentConfig {
        runs: args.runs,
        seed: args.seed,
        jobs,
        progress: bar.clone().map(|b| b as Arc<dyn Progress + Send>),
        overrides,
        compare,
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
    if args.json {
        let json =
            serde_json::to_string(&output.results).map_err(|e| Error::failed(e.to_string()))?;
        super::out(&format!("{json}\n"))?;
    } else {
        let mut text = format!(
            "experiment {}: {} table(s), {}, seed {}, {:.1} s wall time\n",
            args.name,
            output.results.tables.len(),
            runs_text(&output.results),
            args.seed,
            started.elapsed().as_secs_f64()
        );
        if !output.results.overrides.is_empty() {
            text += &format!(
                "parameters changed from the scenarios' values: {}\n",
                output.results.overrides.join(", ")
            );
        }
        text += &headlines(&output.results);
        let report = if args.name == "compare" {
            "report.md"
        } else {
            "report.md (the claims of the paper checked, every table beside the paper's numbers)"
        };
        text += &format!(
            "wrote {}/results.json, results.csv, {report} and {} figure/data file(s)\n",
            out_dir.display(),
            output.files.len()
        );
        super::out(&text)?;
    }
    Ok(true)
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
