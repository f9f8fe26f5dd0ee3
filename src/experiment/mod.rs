//! The seeded experiment runner: trial scheduling, statistics, the results
//! file of docs/design.md and the markdown report.
//!
//! Trial `i` of an experiment with base seed `s` draws only from
//! [`derive_seed`]`(s, i)`, and [`run_trials`] returns results in trial order,
//! so an experiment gives the same numbers for every `--jobs` value (only the
//! measured times differ).

pub mod ablation;
pub mod benchmark;
pub mod compare;
pub mod dynamic;
pub mod local_planning;
pub mod paper;
pub mod phases;
pub mod placement;
pub mod sensing;
pub mod static_planning;

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use crate::error::{Error, Result};
/// QDWA's episodic training, now [`crate::pipeline::learning`].
pub use crate::pipeline::learning as training;
pub use crate::results::stats::{self, Summary, summarize, wilson95};
pub use crate::results::{MetricSummary, Results, Row, Table};
pub use crate::rng::derive_seed;
use crate::scenario::Scenario;
use crate::scenario::overrides::{self, Override};

/// The base seed of every reported table (`--seed` default). Parameter choices
/// were probed on other seeds (seed 1 and 1-4 for QDWA's coupling and R3
/// readings, 1000-1009 for the hybrid's corridor, other maps for ACO), so this
/// stream was fixed before any table was measured with it and never tuned on.
pub const DEFAULT_SEED: u64 = 2026;

/// How an experiment is run: the command line's `--runs`, `--seed`, `--jobs`,
/// `--set`, `--out`.
#[derive(Clone)]
pub struct ExperimentConfig {
    /// Runs per algorithm and scenario; `None` uses the protocol's default (the paper's count).
    pub runs: Option<usize>,
    /// Base seed.
    pub seed: u64,
    /// Worker threads (at least 1).
    pub jobs: usize,
    /// Where finished trials are reported (a progress bar on a terminal), if anywhere.
    pub progress: Option<Arc<dyn Progress + Send>>,
    /// `--set SECTION.KEY=VALUE` overrides applied to every scenario the
    /// experiment loads ([`ExperimentConfig::load`]), in order.
    pub overrides: Vec<Override>,
    /// What `experiment compare` compares (its scenarios, combinations,
    /// avoid branch, replanning, mover phases and random blocks); the other
    /// protocols ignore it.
    pub compare: compare::CompareSpec,
}

impl std::fmt::Debug for ExperimentConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExperimentConfig")
            .field("runs", &self.runs)
            .field("seed", &self.seed)
            .field("jobs", &self.jobs)
            .field("progress", &self.progress.is_some())
            .field("overrides", &overrides::texts(&self.overrides))
            .field("compare", &self.compare)
            .finish()
    }
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            runs: None,
            seed: DEFAULT_SEED,
            jobs: default_jobs(),
            progress: None,
            overrides: Vec::new(),
            compare: compare::CompareSpec::default(),
        }
    }
}

impl ExperimentConfig {
    /// The run count: `--runs` when given, else the protocol default.
    pub fn runs_or(&self, default: usize) -> usize {
        self.runs.unwrap_or(default)
    }

    /// The progress reporter to hand to [`run_trials`].
    pub fn progress(&self) -> Option<&dyn Progress> {
        self.progress.as_deref().map(|p| p as &dyn Progress)
    }

    /// Loads a scenario by path or embedded name ([`crate::scenario::load`])
    /// with the config's overrides applied: every protocol loads its
    /// scenarios through this.
    pub fn load(&self, name: &str) -> Result<Scenario> {
        overrides::load(name, &self.overrides)
    }

    /// The option texts of the overrides, as `results.json` records them.
    pub fn override_texts(&self) -> Vec<String> {
        overrides::texts(&self.overrides)
    }
}

/// The scenarios the protocol `name` loads (the union for `paper`), or
/// `None` for an unknown name.
pub fn protocol_scenarios(name: &str) -> Option<Vec<&'static str>> {
    let statics = || static_planning::scenarios().into_iter();
    let v: Vec<&'static str> = match name {
        "static" => statics().collect(),
        "local" => vec![local_planning::SCENARIO],
        "dynamic" => {
            let mut v = dynamic::STATES.to_vec();
            v.push(dynamic::FIG8A_SCENARIO);
            v
        }
        "dynamic-phases" => dynamic::STATES.to_vec(),
        "sensing" => dynamic::YIELD_STATES.to_vec(),
        "ablation" => vec![ablation::SCENARIO],
        "paper" => {
            let mut v: Vec<&'static str> = statics().collect();
            v.push(local_planning::SCENARIO);
            v.extend(dynamic::STATES);
            v.push(dynamic::FIG8A_SCENARIO);
            if !v.contains(&ablation::SCENARIO) {
                v.push(ablation::SCENARIO);
            }
            v
        }
        // The user's scenarios (`--scenario`), checked by `compare::load_scenarios`.
        "compare" => Vec::new(),
        _ => return None,
    };
    Some(v)
}

/// Checks `overrides` against every scenario the protocol `name` loads, so a
/// bad `--set` is refused before the run and before anything is written.
pub fn check_overrides(name: &str, overrides: &[Override]) -> Result<()> {
    if overrides.is_empty() {
        return Ok(());
    }
    if name == "sensing" {
        sensing::check_overrides(overrides)?;
    }
    // `compare` loads the user's scenarios: `compare::load_scenarios` checks
    // the overrides on them.
    for sc in protocol_scenarios(name).unwrap_or_default() {
        overrides::load(sc, overrides)?;
    }
    Ok(())
}

/// The report's notice on overrides, or `None` when there are none: the
/// paper's numbers printed beside ours are then not a like-for-like comparison.
pub fn overrides_notice(overrides: &[String]) -> Option<String> {
    if overrides.is_empty() {
        return None;
    }
    let list: Vec<String> = overrides.iter().map(|o| format!("`{o}`")).collect();
    Some(format!(
        "> **Parameters changed from the scenarios' values:** {} (`--set`). \
         The paper's numbers beside ours are not a like-for-like comparison.\n",
        list.join(", ")
    ))
}

/// The report with the overrides notice of [`overrides_notice`] after its
/// first heading line (at the very top when it has none).
pub fn report_with_notice(markdown: &str, overrides: &[String]) -> String {
    let Some(notice) = overrides_notice(overrides) else {
        return markdown.to_string();
    };
    match markdown.split_once('\n') {
        Some((first, rest)) if first.starts_with('#') => {
            format!("{first}\n\n{notice}{}", rest)
        }
        _ => format!("{notice}\n{markdown}"),
    }
}

/// The number of cores, the default `--jobs`.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Largest run count an experiment accepts.
pub const MAX_RUNS: usize = 100_000;

impl Results {
    /// The results of `experiment` run under `cfg` (its seed and overrides).
    pub fn new(
        experiment: &str,
        cfg: &ExperimentConfig,
        runs: usize,
        tables: Vec<Table>,
        series: BTreeMap<String, serde_json::Value>,
    ) -> Self {
        Results {
            experiment: experiment.to_string(),
            seed: cfg.seed,
            runs,
            tables,
            series,
            overrides: cfg.override_texts(),
        }
    }
}

/// A file an experiment writes besides `results.json` and `report.md` (figures, traces).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFile {
    /// File name relative to the output directory.
    pub name: String,
    /// Contents.
    pub contents: Vec<u8>,
}

/// What an experiment produces.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentOutput {
    /// The results file.
    pub results: Results,
    /// The markdown report.
    pub markdown: String,
    /// Figures and other files.
    pub files: Vec<OutputFile>,
}

/// A progress reporter shared by the trial workers.
pub trait Progress: Sync {
    /// `n` more trials are scheduled ([`run_trials`] calls this on start).
    fn add_total(&self, n: usize);
    /// One more trial finished.
    fn tick(&self);
}

/// An experiment protocol: runs the trials and builds the tables, report and figures.
pub type Protocol = fn(&ExperimentConfig) -> Result<ExperimentOutput>;

/// The protocols `experiment` accepts, by name. Each protocol module adds its entry.
pub const PROTOCOLS: &[(&str, Protocol)] = &[
    ("static", static_planning::run),
    ("local", local_planning::run),
    ("dynamic", dynamic::run),
    ("dynamic-phases", phases::run),
    ("ablation", ablation::run),
    ("sensing", sensing::run),
    ("compare", compare::run),
    ("paper", paper::run),
];

/// The protocol of a name.
pub fn protocol(name: &str) -> Option<Protocol> {
    PROTOCOLS.iter().find(|(n, _)| *n == name).map(|(_, p)| *p)
}

/// The names `experiment` accepts.
pub fn protocol_names() -> Vec<&'static str> {
    PROTOCOLS.iter().map(|(n, _)| *n).collect()
}

/// Runs `n` trials on `jobs` threads; `trial(i)` must depend on `i` only (seed it
/// with [`derive_seed`]). Results come back in trial order whatever the thread count.
pub fn run_trials<T, F>(n: usize, jobs: usize, progress: Option<&dyn Progress>, trial: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync,
{
    if let Some(p) = progress {
        p.add_total(n);
    }
    let jobs = jobs.clamp(1, n.max(1));
    if jobs == 1 {
        return (0..n)
            .map(|i| {
                let r = trial(i);
                if let Some(p) = progress {
                    p.tick();
                }
                r
            })
            .collect();
    }
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<T>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    let r = trial(i);
                    if let Ok(mut v) = slots.lock() {
                        v[i] = Some(r);
                    }
                    if let Some(p) = progress {
                        p.tick();
                    }
                }
            });
        }
    });
    slots
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|r| r.expect("every trial index below n is run exactly once"))
        .collect()
}

/// Writes `results.json`, `report.md` and the other files into `dir`, each atomically.
pub fn write_output(dir: &Path, output: &ExperimentOutput) -> Result<()> {
    for f in output_files(output)? {
        crate::io::write_output_file(&dir.join(&f.name), &f.contents)?;
    }
    Ok(())
}

/// Every file of an experiment's output directory in the order they are
/// written: the figures and data files, `report.md`, `results.csv` (every
/// table in long form, [`crate::render::csv::results_csv`]), then
/// `results.json` last (its presence marks a complete run).
pub fn output_files(output: &ExperimentOutput) -> Result<Vec<OutputFile>> {
    let json = serde_json::to_string_pretty(&output.results)
        .map_err(|e| Error::failed(format!("cannot serialise results: {e}")))?;
    let mut files = output.files.clone();
    let report = report_with_notice(&output.markdown, &output.results.overrides);
    files.push(OutputFile {
        name: "report.md".to_string(),
        contents: report.into_bytes(),
    });
    files.push(OutputFile {
        name: "results.csv".to_string(),
        contents: crate::render::csv::results_csv(&output.results).into_bytes(),
    });
    files.push(OutputFile {
        name: "results.json".to_string(),
        contents: json.into_bytes(),
    });
    Ok(files)
}

/// Formats a number for a report: 3 significant decimals, no `-0.000`.
pub fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return "-".to_string();
    }
    let s = if v.abs() >= 1000.0 {
        format!("{v:.1}")
    } else if v.abs() >= 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    };
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// A markdown table of `table` with the given metrics: mean ± std [95% CI], the
/// paper's value beside each where one survives (a column only for the
/// metrics the paper gives for some row), and the success rate.
pub fn table_markdown(table: &Table, metrics: &[&str]) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "### {}\n\nScenario `{}`. Success: rate [Wilson 95% interval]; each metric: \
         mean ± std [Student's t 95% interval of the mean], over the runs that define it.\n\n",
        table.title, table.scenario
    ));
    let has_paper: Vec<bool> = metrics
        .iter()
        .map(|m| table.rows.iter().any(|r| r.paper.contains_key(*m)))
        .collect();
    out.push_str("| algorithm | n | success |");
    for (m, &p) in metrics.iter().zip(&has_paper) {
        out.push_str(&format!(" {m} (ours) |"));
        if p {
            out.push_str(&format!(" {m} (paper) |"));
        }
    }
    out.push('\n');
    out.push_str("|---|---|---|");
    for &p in &has_paper {
        out.push_str(if p { "---|---|" } else { "---|" });
    }
    out.push('\n');
    for row in &table.rows {
        out.push_str(&format!(
            "| `{}` | {} | {:.1}% [{:.1}, {:.1}] |",
            row.algorithm,
            row.n,
            100.0 * row.success_rate,
            100.0 * row.success_ci95[0],
            100.0 * row.success_ci95[1]
        ));
        for (m, &p) in metrics.iter().zip(&has_paper) {
            match row.metrics.get(*m) {
                Some(s) => out.push_str(&format!(
                    " {} ± {} [{}, {}] |",
                    fmt_num(s.mean),
                    fmt_num(s.std),
                    fmt_num(s.ci95[0]),
                    fmt_num(s.ci95[1])
                )),
                None => out.push_str(" - |"),
            }
            match row.paper.get(*m) {
                Some(v) => out.push_str(&format!(" {} |", fmt_num(*v))),
                None if p => out.push_str(" |"),
                None => {}
            }
        }
        out.push('\n');
    }
    for note in &table.notes {
        out.push_str(&format!("\n- {note}"));
    }
    if !table.notes.is_empty() {
        out.push('\n');
    }
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trials_come_back_in_order_for_any_job_count() {
        let f = |i: usize| derive_seed(42, i as u64);
        let one = run_trials(37, 1, None, f);
        let three = run_trials(37, 3, None, f);
        assert_eq!(one, three);
        assert_eq!(one.len(), 37);
        assert!(run_trials(0, 4, None, f).is_empty());
    }

    #[test]
    fn atomic_write_replaces_whole_file() {
        let dir = std::env::temp_dir().join(format!("iaco-qdwa-atomic-{}", std::process::id()));
        let p = dir.join("a.txt");
        crate::io::write_output_file(&p, b"first").unwrap();
        crate::io::write_output_file(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .collect();
        assert_eq!(leftovers.len(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_config_loads_each_protocol_scenario_with_its_overrides_and_the_report_says_so() {
        let cfg = ExperimentConfig {
            overrides: overrides::parse_all(&["dwa.predict_time=3"]).unwrap(),
            ..ExperimentConfig::default()
        };
        for name in protocol_names().into_iter().filter(|n| *n != "compare") {
            let scenarios = protocol_scenarios(name).unwrap();
            assert!(!scenarios.is_empty(), "{name}");
            for sc in scenarios {
                assert_eq!(cfg.load(sc).unwrap().spec.dwa.predict_time, 3.0, "{sc}");
            }
        }
        assert!(check_overrides("paper", &cfg.overrides).is_ok());
        let bad = overrides::parse_all(&["sim.dt=-1"]).unwrap();
        let e = check_overrides("static", &bad).unwrap_err();
        assert_eq!(e.field(), Some("sim.dt"), "{e}");
        let texts = cfg.override_texts();
        assert_eq!(report_with_notice("# T\n\nbody\n", &[]), "# T\n\nbody\n");
        let md = report_with_notice("# T\n\nbody\n", &texts);
        assert!(
            md.starts_with(
                "# T\n\n> **Parameters changed from the scenarios' values:** `dwa.predict_time=3`"
            ),
            "{md}"
        );
        assert!(md.ends_with("\nbody\n"), "{md}");
        assert!(report_with_notice("body", &texts).starts_with("> **Parameters changed"));
    }

    #[test]
    fn row_and_markdown() {
        let row = Row::new("iaco", 4, 3, &[("length", vec![30.0, 31.0, 32.0])])
            .with_paper("length", 31.537);
        assert_eq!(row.failures, 1);
        assert!((row.success_rate - 0.75).abs() < 1e-12);
        let t = Table {
            id: "t".into(),
            title: "T".into(),
            scenario: "s".into(),
            rows: vec![row],
            notes: vec!["a note".into()],
        };
        let md = table_markdown(&t, &["length", "turns"]);
        assert!(md.contains("| `iaco` | 4 | 75.0%"), "{md}");
        assert!(md.contains("31.000 ± 1.000"), "{md}");
        assert!(md.contains("31.537"), "{md}");
        assert!(md.contains("- a note"));
        let json = serde_json::to_value(&t).unwrap();
        assert_eq!(json["rows"][0]["metrics"]["length"]["mean"], 31.0);
    }
}
