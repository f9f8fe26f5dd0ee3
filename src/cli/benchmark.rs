//! `iaco-qdwa experiment benchmark` (combinations on a suite of generated
//! worlds, optionally one shard of it) and `iaco-qdwa experiment merge
//! DIR...` (the shards' outputs combined), [`iaco_qdwa::experiment::benchmark`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use iaco_qdwa::Error;
use iaco_qdwa::combos::COMBOS;
use iaco_qdwa::experiment::benchmark::{self, BenchSpec};
use iaco_qdwa::experiment::{self, ExperimentConfig, Progress, Results};
use iaco_qdwa::io::output_dir::{OutputSpec, Prepared};
use iaco_qdwa::worlds::Family;

use super::experiment::{BenchmarkArgs, MergeArgs};

/// The benchmark's spec from the command line, checked.
fn spec(args: &BenchmarkArgs) -> Result<BenchSpec, Error> {
    let algorithms = if args.algorithms.is_empty() {
        COMBOS.to_vec()
    } else {
        args.algorithms
            .iter()
            .map(|a| {
                a.trim()
                    .parse()
                    .map_err(|e: Error| Error::bad_input(e.message()).with_field("--algorithms"))
            })
            .collect::<Result<Vec<_>, Error>>()?
    };
    for (i, c) in algorithms.iter().enumerate() {
        if algorithms[..i].contains(c) {
            return Err(Error::bad_input(format!(
                "{} is given twice, expected each combination once",
                c.name()
            ))
            .with_field("--algorithms"));
        }
    }
    Ok(BenchSpec {
        suite: args.suite.clone().unwrap_or_else(|| "v1".to_string()),
        family: args
            .family
            .as_deref()
            .map(|f| Family::parse(f, "--family"))
            .transpose()?,
        limit: args.limit,
        shard: args
            .shard
            .as_deref()
            .map(benchmark::parse_shard)
            .transpose()?,
        algorithms,
        avoid: args.policy.avoid.unwrap_or_default(),
        replan: args.policy.replan.unwrap_or_default(),
    })
}

/// The manifest arguments of a benchmark.
fn manifest_args(
    args: &BenchmarkArgs,
    spec: &BenchSpec,
    overrides: &[iaco_qdwa::scenario::overrides::Override],
) -> Vec<String> {
    let mut manifest = vec![
        "--suite".to_string(),
        spec.suite.clone(),
        "--seed".to_string(),
        args.common.seed.to_string(),
    ];
    for (flag, v) in [
        ("--family", args.family.clone()),
        ("--limit", args.limit.map(|l| l.to_string())),
        ("--shard", args.shard.clone()),
        ("--avoid", args.policy.avoid.map(|a| a.name().to_string())),
        ("--replan", args.policy.replan.map(|r| r.name().to_string())),
    ] {
        if let Some(v) = v {
            manifest.extend([flag.to_string(), v]);
        }
    }
    let names: Vec<String> = spec.algorithms.iter().map(|c| c.name()).collect();
    manifest.extend(["--algorithms".to_string(), names.join(",")]);
    for s in overrides {
        manifest.extend(["--set".to_string(), s.to_string()]);
    }
    manifest
}

/// Runs `experiment benchmark`.
pub fn run(args: &BenchmarkArgs) -> Result<bool, Error> {
    if args.common.runs.is_some() {
        return Err(Error::bad_input(
            "not an option of `experiment benchmark`: every combination runs once on every world",
        )
        .with_field("--runs"));
    }
    let jobs = jobs(args.common.jobs)?;
    let spec = spec(args)?;
    let overrides = args.common.set.overrides()?;
    // Every check before the output directory is made: the selection
    // generates, and the overrides apply to its first world.
    let (_, worlds) = benchmark::selection(&spec)?;
    if let Some(w) = worlds.first() {
        let mut sc = w.scenario()?;
        iaco_qdwa::scenario::overrides::apply(&mut sc, &overrides)?;
    }
    let out_dir = args.common.out.clone().unwrap_or_else(|| match spec.shard {
        Some((k, n)) => PathBuf::from("out").join(format!("benchmark-{k}-of-{n}")),
        None => PathBuf::from("out").join("benchmark"),
    });
    let target = Prepared::new(
        &out_dir,
        OutputSpec {
            command: "experiment benchmark".to_string(),
            args: manifest_args(args, &spec, &overrides),
            force: args.common.force,
        },
    )?;
    let bar = super::experiment::progress_bar_of(
        args.common.json,
        "labels, trainings, runs and yardsticks",
    );
    let cfg = ExperimentConfig {
        runs: Some(1),
        seed: args.common.seed,
        jobs,
        progress: bar.clone().map(|b| b as Arc<dyn Progress + Send>),
        overrides,
        compare: Default::default(),
    };
    let started = std::time::Instant::now();
    let output = benchmark::run(&cfg, &spec)?;
    if let Some(b) = &bar {
        b.0.finish_and_clear();
    }
    let wall = started.elapsed().as_secs_f64();
    finish(
        "benchmark",
        args.common.json,
        &out_dir,
        target,
        &output,
        Some(wall),
    )
}

fn jobs(jobs: Option<usize>) -> Result<usize, Error> {
    let jobs = jobs.unwrap_or_else(experiment::default_jobs);
    if !(1..=1024).contains(&jobs) {
        return Err(Error::out_of_range_count(
            "--jobs",
            jobs as u64,
            "an integer in [1, 1024]",
        ));
    }
    Ok(jobs)
}

/// Writes the output and prints its summary.
fn finish(
    name: &str,
    json: bool,
    out_dir: &Path,
    target: Prepared,
    output: &experiment::ExperimentOutput,
    wall: Option<f64>,
) -> Result<bool, Error> {
    if let Some(notice) = target.notice() {
        super::note(&notice);
    }
    let files = experiment::output_files(output)?;
    target.write(
        files
            .iter()
            .map(|f| (f.name.as_str(), f.contents.as_slice())),
    )?;
    if json {
        let json =
            serde_json::to_string(&output.results).map_err(|e| Error::failed(e.to_string()))?;
        return super::out(&format!("{json}\n")).map(|()| true);
    }
    let runs = output
        .results
        .series
        .get("benchmark/episodes")
        .and_then(|v| v.as_array())
        .map_or(0, Vec::len);
    let mut text = format!("experiment {name}: {runs} run(s)");
    if let Some(w) = wall {
        text += &format!(
            ", {w:.1} s wall time ({:.1} ms per run, labels and training included)",
            1e3 * w / runs.max(1) as f64
        );
    }
    text.push('\n');
    for t in &output.results.tables {
        let rows: Vec<String> = t
            .rows
            .iter()
            .map(|r| {
                let ok = (r.success_rate * r.n as f64).round() as usize;
                format!("{} {ok}/{}", r.algorithm, r.n)
            })
            .collect();
        text += &format!("  {}  {}\n", t.id, rows.join(", "));
    }
    text += &format!(
        "wrote {}/results.json, results.csv, report.md and {} figure(s)\n",
        out_dir.display(),
        output.files.len()
    );
    super::out(&text)?;
    Ok(true)
}

/// `experiment merge DIR...`.
pub fn merge(args: &MergeArgs) -> Result<bool, Error> {
    if args.dirs.is_empty() {
        return Err(Error::bad_input(
            "experiment merge needs the shards' output directories, expected DIR...",
        )
        .with_field("DIR"));
    }
    let mut parts = Vec::new();
    for dir in &args.dirs {
        let path = dir.join("results.json");
        let text = iaco_qdwa::io::read_text(&path)?;
        let results: Results = serde_json::from_str(&text).map_err(|e| {
            Error::bad_input(format!("not a results file: {e}"))
                .with_file(&path)
                .with_line(e.line())
        })?;
        parts.push((dir.display().to_string(), results));
    }
    let output = benchmark::merge(&parts)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("benchmark"));
    let manifest: Vec<String> = args.dirs.iter().map(|d| d.display().to_string()).collect();
    let target = Prepared::new(
        &out_dir,
        OutputSpec {
            command: "experiment merge".to_string(),
            args: manifest,
            force: args.force,
        },
    )?;
    finish("merge", args.json, &out_dir, target, &output, None)
}
