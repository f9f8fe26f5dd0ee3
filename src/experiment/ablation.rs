//! `experiment ablation`: the contribution of each component (Section 5.4 of
//! the paper, Table 8) on State 1 of the dense dynamic map.
//!
//! The variants `aco-dwa` (baseline), `iaco-dwa` (improved global planner),
//! `aco-qdwa` (learning local planner) and `iaco-qdwa` (both) run under the
//! protocol of [`crate::experiment::dynamic`]: run `i` of every variant has
//! seed `derive_seed(seed, i)`, QDWA is trained once per state inside the pipeline,
//! success is the goal without collision within 45 s. Because every run
//! depends only on its algorithm, scenario and seed, the `aco-dwa` and
//! `iaco-qdwa` rows equal those of `experiment dynamic` State 1 (apart from
//! timings).
//!
//! The paper's surviving numbers are beside ours: path length 48.597 /
//! 42.834 / - / 40.235 m, time to goal 36.247 / - / 27.417 / 25.235 s,
//! success 96.7% for IACO-QDWA and 90.0-93.3% for the partial variants
//! (which of them has which is lost; the range is a note).

use std::collections::BTreeMap;

use serde_json::json;

use crate::error::Result;
use crate::experiment::dynamic::{
    Block, figures, mean, report_body, run_blocks, run_count, state_table,
};
use crate::experiment::{ExperimentConfig, ExperimentOutput, Results, Row, Table, fmt_num};
use crate::pipeline::{COMBOS, Combo};
use crate::scenario::Scenario;

/// The scenario of the ablation (State 1).
pub const SCENARIO: &str = "dynamic-state1";

/// The variants of Table 8, in order.
pub const VARIANTS: [Combo; 4] = [COMBOS[0], COMBOS[1], COMBOS[2], COMBOS[3]];

/// The paper's Table 8 numbers: (algorithm, metric, value).
pub const PAPER: [(&str, &str, f64); 6] = [
    ("aco-dwa", "path_length_m", 48.597),
    ("iaco-dwa", "path_length_m", 42.834),
    ("iaco-qdwa", "path_length_m", 40.235),
    ("aco-dwa", "time_to_goal_s", 36.247),
    ("aco-qdwa", "time_to_goal_s", 27.417),
    ("iaco-qdwa", "time_to_goal_s", 25.235),
];

/// The paper's success rate of the full framework.
pub const PAPER_FULL_SUCCESS: f64 = crate::experiment::dynamic::PAPER_IACO_QDWA_SUCCESS;
/// The paper's range of the partial variants' success rates.
pub const PAPER_PARTIAL_SUCCESS: (f64, f64) = (0.900, 0.933);

/// A row of Table 8 with the paper's numbers of its algorithm.
pub fn with_paper(mut r: Row) -> Row {
    for (alg, metric, value) in PAPER {
        if alg == r.algorithm {
            r = r.with_paper(metric, value);
        }
    }
    if r.algorithm == "iaco-qdwa" {
        r = r.with_paper("success_rate", PAPER_FULL_SUCCESS);
    }
    r
}

/// The notes checking the paper's Table 8 claims.
pub fn claims(rows: &[Row]) -> Vec<String> {
    let find = |name: &str| rows.iter().find(|r| r.algorithm == name);
    let mut notes = Vec::new();
    let cmp = |a: &Row, b: &Row, metric: &str| -> String {
        match (mean(a, metric), mean(b, metric)) {
            (Some(x), Some(y)) => format!(
                "{} -> {} ({:+.1}%)",
                fmt_num(x),
                fmt_num(y),
                100.0 * (y - x) / x
            ),
            _ => "cannot be measured (no successful runs on one side)".to_string(),
        }
    };
    if let (Some(base), Some(i), Some(q), Some(full)) = (
        find("aco-dwa"),
        find("iaco-dwa"),
        find("aco-qdwa"),
        find("iaco-qdwa"),
    ) {
        notes.push(format!(
            "Paper: IACO mainly shortens the path, 48.597 -> 42.834 m (-11.9%). Ours, ACO-DWA -> IACO-DWA path_length_m: {}; planned path: {}.",
            cmp(base, i, "path_length_m"),
            cmp(base, i, "plan_length_m")
        ));
        notes.push(format!(
            "Paper: Q-learning shortens the time to goal, 36.247 -> 27.417 s (-24.4%), and raises success. Ours, ACO-DWA -> ACO-QDWA time_to_goal_s: {}; success {:.1}% -> {:.1}%.",
            cmp(base, q, "time_to_goal_s"),
            100.0 * base.success_rate,
            100.0 * q.success_rate
        ));
        let best = |metric: &str, lower: bool| -> &'static str {
            let Some(v) = mean(full, metric) else {
                return "cannot be checked";
            };
            let others = [base, i, q];
            let all = others
                .iter()
                .all(|o| mean(o, metric).is_none_or(|w| if lower { v <= w } else { v >= w }));
            if all { "holds" } else { "does not hold" }
        };
        let success_best = [base, i, q]
            .iter()
            .all(|o| full.success_rate >= o.success_rate);
        notes.push(format!(
            "Paper: the full IACO-QDWA is best on all three (40.235 m, 25.235 s, 96.7%). Ours: shortest path {}, lowest time to goal {}, highest success {} ({:.1}%).",
            best("path_length_m", true),
            best("time_to_goal_s", true),
            if success_best { "holds" } else { "does not hold" },
            100.0 * full.success_rate
        ));
        let (lo, hi) = PAPER_PARTIAL_SUCCESS;
        notes.push(format!(
            "Paper: partial variants succeed in {:.1}-{:.1}% of runs. Ours: ACO-DWA {:.1}%, IACO-DWA {:.1}%, ACO-QDWA {:.1}%.",
            100.0 * lo,
            100.0 * hi,
            100.0 * base.success_rate,
            100.0 * i.success_rate,
            100.0 * q.success_rate
        ));
    }
    notes
}

/// Table 8 from the blocks of State 1: [`state_table`] of [`VARIANTS`] with
/// the paper's numbers in the rows and its claims checked first in the notes.
pub fn table(scenario: &Scenario, blocks: &[Block]) -> (Table, Vec<crate::pipeline::Failure>) {
    let (mut table, fails) = state_table(
        scenario,
        blocks,
        &VARIANTS,
        None,
        "table8".to_string(),
        "Table 8: ablation on the dense dynamic map, State 1".to_string(),
    );
    table.rows = std::mem::take(&mut table.rows)
        .into_iter()
        .map(with_paper)
        .collect();
    let mut notes = claims(&table.rows);
    notes.append(&mut table.notes);
    table.notes = notes;
    (table, fails)
}

/// Runs the protocol (see the module documentation).
pub fn run(cfg: &ExperimentConfig) -> Result<ExperimentOutput> {
    let runs = run_count(cfg)?;
    let scenario = cfg.load(SCENARIO)?;
    let pairs: Vec<(&Scenario, Combo)> = VARIANTS.iter().map(|&c| (&scenario, c)).collect();
    let blocks = run_blocks(cfg, &pairs, runs)?;
    let (table, fails) = table(&scenario, &blocks);
    let files = figures(std::slice::from_ref(&scenario), &blocks, "ablation-")?;
    let mut md = format!(
        "# Experiment `ablation` (Section 5.4, Table 8)\n\nScenario `{SCENARIO}`, {runs} runs per variant, base seed {}, the protocol of `experiment dynamic`.\n\n",
        cfg.seed
    );
    md.push_str(&report_body(std::slice::from_ref(&table), &fails, &blocks));
    md.push_str("Trajectories of run 0: `ablation-state1-*.svg` (run files `.json`).\n");
    let mut series = BTreeMap::new();
    series.insert("failures".to_string(), json!(fails));
    Ok(ExperimentOutput {
        results: Results::new("ablation", cfg, runs, vec![table], series),
        markdown: md,
        files,
    })
}
