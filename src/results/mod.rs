//! The results of an experiment, the contents of `results.json` (docs/design.md):
//! its tables, their rows and the summaries of their metrics. The
//! experiments ([`crate::experiment`]) build these; the renderers
//! ([`crate::render`]) and the CSV writer read them, and depend on this
//! module, not on the experiments.

pub mod curves;
pub mod run;
pub mod stats;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use stats::{Summary, summarize, wilson95};

/// One metric's summary in `results.json`.
pub type MetricSummary = Summary;

/// One row of a table: one algorithm on one scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Algorithm id (`aco`, `iaco`, `dwa`, `iaco-qdwa`, ...).
    pub algorithm: String,
    /// Number of runs.
    pub n: usize,
    /// Metric summaries by name (`length`, `turns`, `time_ms`, ...), over the runs
    /// where the metric is defined (for example successful runs for lengths).
    pub metrics: BTreeMap<String, MetricSummary>,
    /// Fraction of successful runs.
    pub success_rate: f64,
    /// Wilson 95% interval of the success rate.
    pub success_ci95: [f64; 2],
    /// Number of failed runs.
    pub failures: usize,
    /// The paper's number for each metric, where one survives.
    pub paper: BTreeMap<String, f64>,
}

impl Row {
    /// A row from per-run outcomes: `successes` of `n`, metric values by name.
    pub fn new(algorithm: &str, n: usize, successes: usize, metrics: &[(&str, Vec<f64>)]) -> Self {
        Row {
            algorithm: algorithm.to_string(),
            n,
            metrics: metrics
                .iter()
                .filter_map(|(name, v)| summarize(v).map(|s| (name.to_string(), s)))
                .collect(),
            success_rate: if n == 0 {
                0.0
            } else {
                successes as f64 / n as f64
            },
            success_ci95: wilson95(successes, n),
            failures: n - successes.min(n),
            paper: BTreeMap::new(),
        }
    }

    /// Adds the paper's value of a metric.
    #[must_use]
    pub fn with_paper(mut self, metric: &str, value: f64) -> Self {
        self.paper.insert(metric.to_string(), value);
        self
    }
}

/// One table of results (one of the paper's tables, or one per scenario).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// Stable id (`table3`, `table6-local`, ...).
    pub id: String,
    /// Human title.
    pub title: String,
    /// The scenario the table was measured on.
    pub scenario: String,
    /// One row per algorithm.
    pub rows: Vec<Row>,
    /// Notes: the paper's claims and whether they hold, caveats.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// The contents of `results.json` (docs/design.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// Experiment name (`static`, `local`, `dynamic`, `ablation`, `paper`,
    /// and beyond the paper `dynamic-phases`, `sensing`).
    pub experiment: String,
    /// Base seed.
    pub seed: u64,
    /// Runs per algorithm and scenario.
    pub runs: usize,
    /// The tables.
    pub tables: Vec<Table>,
    /// Extra series (convergence curves, velocity profiles) by name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub series: BTreeMap<String, serde_json::Value>,
    /// Extension: the `--set SECTION.KEY=VALUE` overrides applied to every
    /// scenario of the experiment (always written; empty by default).
    #[serde(default)]
    pub overrides: Vec<String>,
}
