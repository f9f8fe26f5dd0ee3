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
    /// The protocol: static, local, dynamic, ablation, dynamic-phases (beyond the paper) or paper (all of them).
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
    /// Print results.json on stdout instead of the report summary.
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
    let Some(protocol) = experiment::protocol(&args.name) else {
        return Err(Error::bad_input(format!(
            "unknown experiment {:?}, expected one of {}",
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
    // A bad `--set` is refused before anything is created or run.
    let overrides = args.set.overrides()?;
    experiment::check_overrides(&args.name, &overrides)?;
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
            "experiment {}: {} table(s), {} run(s) each, seed {}, {:.1} s wall time\n",
            args.name,
            output.results.tables.len(),
            output.results.runs,
            args.seed,
            started.elapsed().as_secs_f64()
        );
        if !output.results.overrides.is_empty() {
            text += &format!(
                "parameters changed from the scenarios' values: {}\n",
                output.results.overrides.join(", ")
            );
        }
        text += &format!(
            "wrote {}/results.json, report.md and {} figure/data file(s)\n",
            out_dir.display(),
            output.files.len()
        );
        super::out(&text)?;
    }
    Ok(true)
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
