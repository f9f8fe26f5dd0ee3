//! `experiment local`: DWA vs QDWA (Section 5.2 of the paper, Table 6 and
//! Figure 7) on the embedded scenario `local-20x20`: a free 20 x 20 map with 10
//! circular obstacles of radius 0.5 m unknown to it, robot radius 0.5 m,
//! v_max 2 m/s, omega_max pi/4 rad/s, a_max 0.3 m/s^2.
//!
//! Protocol (our reading; the paper's is in one paragraph):
//!
//! - Section 5.2 tests the local planners alone, so the global path is the
//!   straight start-goal segment ([`crate::nav::StraightLine`]; the map is free). The
//!   navigator (Algorithm 1) tracks it and hands every cycle with an obstacle
//!   sensed to the local planner under test.
//! - Run `i` (of 30 by default) has seed `derive_seed(seed, i)`.
//! - `dwa`: one navigation episode with DWA.
//! - `qdwa`: QDWA **trained per run** from that run's seed (Section 3.2.5,
//!   [`crate::pipeline::learning::train`], at most [`TRAIN_EPISODES`] episodes, stopping early when the
//!   moving-average reward settles), then one measured episode that goes on
//!   learning online (epsilon-greedy with the Eq. 23 update), as the paper's
//!   QDWA is "trained online during navigation". The paper's "different random
//!   seed to reduce the stochastic variability introduced by Q-learning" is the
//!   training seed.
//! - Metrics of the measured episode: `time_to_goal_s` and `path_length_m`
//!   (successful runs), `compute_ms` = wall-clock time in the planners only
//!   (global + local + tracker, not the simulator; for QDWA not the training),
//!   and the success rate.
//! - A second table measures the coupling choice (`projected` vs `gated`, see
//!   `docs/algorithms.md`) on the same seeds.
//! - Figure 7: linear speed and heading over time for run 0 of each planner,
//!   in `results.json` series `figure7` and `figure7.csv`.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde_json::json;

use crate::error::Result;
use crate::experiment::{
    ExperimentConfig, ExperimentOutput, MAX_RUNS, OutputFile, Results, Row, Table, derive_seed,
    fmt_num, run_trials, table_markdown,
};

use crate::local::Dwa;
use crate::local::qdwa_params::Coupling;
use crate::nav::{Episode, StraightLine};
use crate::scenario::Scenario;
use crate::sim::Outcome;
use crate::{Error, error};

/// The scenario of Section 5.2.
pub const SCENARIO: &str = "local-20x20";
/// Runs per planner (the paper's 30).
pub const DEFAULT_RUNS: usize = 30;
/// Most training episodes per QDWA run.
pub const TRAIN_EPISODES: usize = 60;

/// The couplings measured against each other.
pub const COUPLINGS: [Coupling; 3] = [Coupling::Scored, Coupling::Projected, Coupling::Gated];

/// The paper's Table 6 numbers: (algorithm, metric, value). "Running time"
/// 11.212 s vs 4.622 s is read as computation time, in milliseconds.
pub const PAPER: [(&str, &str, f64); 4] = [
    ("dwa", "time_to_goal_s", 37.235),
    ("qdwa", "time_to_goal_s", 20.413),
    ("dwa", "compute_ms", 11_212.0),
    ("qdwa", "compute_ms", 4_622.0),
];

pub use crate::pipeline::{RunResult, run_qdwa_with};

/// One DWA run on `scenario` with seed `seed` (its navigator the scenario's `[nav]`).
pub fn run_dwa(scenario: &Scenario, seed: u64) -> Result<RunResult> {
    let nav = crate::pipeline::navigate::navigator(scenario)?;
    let mut dwa = Dwa::new(scenario.spec.dwa.clone());
    let episode = nav.run_with(scenario, &StraightLine, &mut dwa, seed)?;
    Ok(RunResult {
        episode,
        training: Vec::new(),
        settled_at: None,
        train_ms: 0.0,
    })
}

/// One QDWA run: train from the biased table with `seed` (at most `episodes`
/// episodes), then one measured episode that goes on learning online (the
/// paper's QDWA is "trained online during navigation").
pub fn run_qdwa(scenario: &Scenario, seed: u64, episodes: usize) -> Result<RunResult> {
    let nav = crate::pipeline::navigate::navigator(scenario)?;
    run_qdwa_with(scenario, &nav, seed, episodes)
}

fn row(algorithm: &str, runs: &[RunResult]) -> Row {
    let ok: Vec<&Episode> = runs
        .iter()
        .map(|r| &r.episode)
        .filter(|e| e.outcome == Outcome::Success)
        .collect();
    let mut row = Row::new(
        algorithm,
        runs.len(),
        ok.len(),
        &[
            (
                "time_to_goal_s",
                ok.iter().filter_map(|e| e.metrics.time_to_goal_s).collect(),
            ),
            (
                "path_length_m",
                ok.iter().map(|e| e.metrics.path_length_m).collect(),
            ),
            (
                "compute_ms",
                runs.iter().map(|r| r.episode.metrics.compute_ms).collect(),
            ),
        ],
    );
    for (alg, metric, value) in PAPER {
        if alg == algorithm {
            row = row.with_paper(metric, value);
        }
    }
    row
}

/// "3 collision, 2 timeout" for the runs that failed.
fn outcomes(runs: &[RunResult]) -> String {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for r in runs {
        *counts.entry(r.episode.outcome.name()).or_default() += 1;
    }
    counts
        .iter()
        .map(|(k, n)| format!("{n} {k}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Mean local-planner milliseconds per avoid cycle over the runs.
fn per_cycle_ms(runs: &[RunResult]) -> f64 {
    let (ms, cycles) = runs.iter().fold((0.0, 0usize), |(m, c), r| {
        (
            m + r.episode.metrics.local_ms,
            c + r.episode.metrics.avoid_steps,
        )
    });
    if cycles == 0 {
        f64::NAN
    } else {
        ms / cycles as f64
    }
}

fn profile(e: &Episode) -> serde_json::Value {
    json!({
        "outcome": e.outcome.name(),
        "t": e.trace.t,
        "v": e.trace.v,
        "theta": e.trace.theta,
        "mode": e.trace.mode.iter().map(|m| m.name()).collect::<Vec<_>>(),
    })
}

fn comparison(metric: &str, lower_is_better: bool, dwa: &Row, qdwa: &Row) -> Option<String> {
    let (a, b) = (dwa.metrics.get(metric)?, qdwa.metrics.get(metric)?);
    let better = if lower_is_better {
        b.ci95[1] < a.ci95[0]
    } else {
        b.ci95[0] > a.ci95[1]
    };
    let worse = if lower_is_better {
        b.ci95[0] > a.ci95[1]
    } else {
        b.ci95[1] < a.ci95[0]
    };
    let change = if a.mean != 0.0 {
        format!(" ({:+.1}%)", 100.0 * (b.mean - a.mean) / a.mean)
    } else {
        String::new()
    };
    let verdict = if a.n < 2 || b.n < 2 {
        // One value has no interval to compare (its `ci95` is the value).
        "too few values to compare (a 95% interval needs two)"
    } else if better {
        "QDWA is better (95% intervals apart)"
    } else if worse {
        "QDWA is worse (95% intervals apart)"
    } else {
        "no clear difference (95% intervals overlap)"
    };
    Some(format!(
        "`{metric}`: DWA {} vs QDWA {}{change}: {verdict}.",
        fmt_num(a.mean),
        fmt_num(b.mean)
    ))
}

/// The plain-words verdict of the report.
fn verdict(dwa: &Row, qdwa: &Row, per_cycle: (Option<f64>, Option<f64>)) -> String {
    let mut out = String::new();
    let (ds, qs) = (dwa.success_rate, qdwa.success_rate);
    let apart_better = qdwa.success_ci95[0] > dwa.success_ci95[1];
    let apart_worse = qdwa.success_ci95[1] < dwa.success_ci95[0];
    let _ = writeln!(
        out,
        "- Success: QDWA {:.1}% vs DWA {:.1}%: {}.",
        100.0 * qs,
        100.0 * ds,
        if apart_better {
            "QDWA is better (Wilson 95% intervals apart)"
        } else if apart_worse {
            "QDWA is worse (Wilson 95% intervals apart)"
        } else {
            "no clear difference (Wilson 95% intervals overlap)"
        }
    );
    for (m, what) in [
        ("time_to_goal_s", "time to goal"),
        ("path_length_m", "path length"),
        ("compute_ms", "planner computation time per run"),
    ] {
        match comparison(m, true, dwa, qdwa) {
            Some(c) => {
                let _ = writeln!(out, "- {what}: {c}");
            }
            None => {
                let _ = writeln!(
                    out,
                    "- {what}: not comparable (no successful run of {}).",
                    if dwa.metrics.contains_key(m) {
                        "QDWA"
                    } else {
                        "DWA"
                    }
                );
            }
        }
    }
    if let (Some(d), Some(q)) = per_cycle {
        let _ = writeln!(
            out,
            "- Local planner time per control cycle: DWA {} ms, QDWA {} ms ({:.2} x). Per run, `compute_ms` also depends on how long the episode lasts (a collision ends it early).",
            fmt_num(d),
            fmt_num(q),
            q / d
        );
    }
    if let (Some(q), Some(&p)) = (
        qdwa.metrics.get("time_to_goal_s"),
        qdwa.paper.get("time_to_goal_s"),
    ) {
        let _ = writeln!(
            out,
            "- Against the paper: our QDWA reaches the goal in {} s on average, the paper's in {} s{}.",
            fmt_num(q.mean),
            fmt_num(p),
            if q.mean > p { " (ours is slower)" } else { "" }
        );
    }
    out
}

/// Runs the protocol (see the module documentation).
pub fn run(cfg: &ExperimentConfig) -> Result<crate::experiment::ExperimentOutput> {
    let scenario = cfg.load(SCENARIO)?;
    let runs = cfg.runs_or(DEFAULT_RUNS);
    if runs == 0 || runs > MAX_RUNS {
        return Err(Error::out_of_range_count(
            "runs",
            runs as u64,
            &format!("[1, {MAX_RUNS}]"),
        ));
    }
    let default_coupling = scenario.spec.qdwa.coupling;
    let others: Vec<Coupling> = COUPLINGS
        .into_iter()
        .filter(|&c| c != default_coupling)
        .collect();
    let results = run_all(cfg, &scenario, &others, runs)?;
    let blocks: Vec<&[RunResult]> = results.chunks(runs).collect();
    let (dwa_runs, qdwa_runs) = (blocks[0], blocks[1]);

    let dwa_row = row("dwa", dwa_runs);
    let qdwa_row = row("qdwa", qdwa_runs);
    let notes = table6_notes(runs, (dwa_runs, qdwa_runs), (&dwa_row, &qdwa_row));
    let table6 = Table {
        id: "table6-local".to_string(),
        title: "Table 6: DWA vs QDWA (Section 5.2)".to_string(),
        scenario: scenario.name.clone(),
        rows: vec![dwa_row.clone(), qdwa_row.clone()],
        notes,
    };
    let coupling = coupling_table(
        &scenario,
        default_coupling,
        &others,
        &qdwa_row,
        &blocks[2..],
    );

    let mut series = BTreeMap::new();
    series.insert(
        "figure7".to_string(),
        json!({
            "dwa": profile(&dwa_runs[0].episode),
            "qdwa": profile(&qdwa_runs[0].episode),
        }),
    );
    series.insert(
        "qdwa_training_run0".to_string(),
        json!(qdwa_runs[0].training),
    );
    let csv = figure7_csv(&dwa_runs[0], &qdwa_runs[0]);

    let metrics = ["time_to_goal_s", "path_length_m", "compute_ms"];
    let mut md = format!(
        "# Experiment `local`: DWA vs QDWA (Section 5.2)\n\nScenario `{}`, {runs} runs per planner, base seed {}. QDWA is trained per run (at most {TRAIN_EPISODES} episodes) and measured on one more episode, still learning online. Global path: the straight start-goal segment.\n\n",
        scenario.name, cfg.seed
    );
    md.push_str(&table_markdown(&table6, &metrics));
    md.push_str("## Where QDWA beats DWA, and where not\n\n");
    let finite = |x: f64| x.is_finite().then_some(x);
    md.push_str(&verdict(
        &dwa_row,
        &qdwa_row,
        (
            finite(per_cycle_ms(dwa_runs)),
            finite(per_cycle_ms(qdwa_runs)),
        ),
    ));
    md.push('\n');
    md.push_str(&table_markdown(&coupling, &metrics));
    md.push_str("Figure 6 (trajectories of run 0): `fig6-dwa.svg`, `fig6-qdwa.svg`. Figure 7 (speed and heading over time, run 0 of each): `fig7-speed-heading.svg`, data in `figure7.csv` and `results.json` series `figure7`.\n");

    let results = Results::new("local", cfg, runs, vec![table6, coupling], series);
    let files = figure_files(&scenario, csv, &dwa_runs[0], &qdwa_runs[0])?;
    Ok(ExperimentOutput {
        results,
        markdown: md,
        files,
    })
}

/// Every run of the protocol, in blocks of `runs`: block 0 DWA, block 1
/// QDWA (the scenario's coupling), then one block per coupling of
/// `others`; run i of every block has the same seed.
fn run_all(
    cfg: &ExperimentConfig,
    scenario: &Scenario,
    others: &[Coupling],
    runs: usize,
) -> Result<Vec<RunResult>> {
    let variant = |c: Coupling| {
        let mut s = scenario.clone();
        s.spec.qdwa.coupling = c;
        s
    };
    let variants: Vec<Scenario> = others.iter().map(|&c| variant(c)).collect();
    let results: Vec<error::Result<RunResult>> =
        run_trials((2 + variants.len()) * runs, cfg.jobs, cfg.progress(), |k| {
            let (which, i) = (k / runs, k % runs);
            let seed = derive_seed(cfg.seed, i as u64);
            match which {
                0 => run_dwa(scenario, seed),
                1 => run_qdwa(scenario, seed, TRAIN_EPISODES),
                w => run_qdwa(&variants[w - 2], seed, TRAIN_EPISODES),
            }
        });
    results.into_iter().collect()
}

/// The notes of Table 6: the comparisons, outcomes, per-cycle times and
/// QDWA's training.
fn table6_notes(
    runs: usize,
    (dwa_runs, qdwa_runs): (&[RunResult], &[RunResult]),
    (dwa_row, qdwa_row): (&Row, &Row),
) -> Vec<String> {
    let mut notes: Vec<String> = ["time_to_goal_s", "path_length_m", "compute_ms"]
        .iter()
        .filter_map(|m| comparison(m, true, dwa_row, qdwa_row))
        .collect();
    if !dwa_row.metrics.contains_key("time_to_goal_s")
        || !qdwa_row.metrics.contains_key("time_to_goal_s")
    {
        notes.push(
            "`time_to_goal_s` and `path_length_m` are over successful runs only; a planner with no success has none, so they cannot be compared."
                .to_string(),
        );
    }
    notes.push(format!(
        "success: DWA {:.1}% ({}) vs QDWA {:.1}% ({}).",
        100.0 * dwa_row.success_rate,
        outcomes(dwa_runs),
        100.0 * qdwa_row.success_rate,
        outcomes(qdwa_runs)
    ));
    notes.push(format!(
        "local planner time per control cycle (avoid mode): DWA {} ms, QDWA {} ms.",
        fmt_num(per_cycle_ms(dwa_runs)),
        fmt_num(per_cycle_ms(qdwa_runs))
    ));
    if crate::experiment::dynamic::distinct_episodes(dwa_runs.iter().map(|r| &r.episode)) == 1 {
        notes.push(
            "DWA is deterministic and the scenario's obstacles are static, so every DWA run is the same episode (only its measured time differs)."
                .to_string(),
        );
    }
    let settled: Vec<usize> = qdwa_runs.iter().filter_map(|r| r.settled_at).collect();
    notes.push(format!(
        "QDWA training: {} of {runs} runs settled (mean episode {}), the others ran {TRAIN_EPISODES} episodes; compute_ms excludes training.",
        settled.len(),
        if settled.is_empty() {
            "-".to_string()
        } else {
            fmt_num(settled.iter().sum::<usize>() as f64 / settled.len() as f64)
        }
    ));
    notes.push(
        "The paper's compute figures (11.212 s vs 4.622 s, MATLAB) are whole-run times on other hardware; only the direction of the change is comparable."
            .to_string(),
    );
    notes
}

/// The table of QDWA's couplings: the scenario's (Table 6's `qdwa` row)
/// and each of `others` on the same seeds.
fn coupling_table(
    scenario: &Scenario,
    default_coupling: Coupling,
    others: &[Coupling],
    qdwa_row: &Row,
    blocks: &[&[RunResult]],
) -> Table {
    let mut coupling_rows = vec![{
        let mut r = qdwa_row.clone();
        r.algorithm = format!("qdwa-{}", default_coupling.name());
        r.paper.clear();
        r
    }];
    for (c, runs) in others.iter().zip(blocks) {
        coupling_rows.push(row(&format!("qdwa-{}", c.name()), runs));
    }
    Table {
        id: "local-coupling".to_string(),
        title: "QDWA coupling choice (same seeds)".to_string(),
        scenario: scenario.name.clone(),
        rows: coupling_rows,
        notes: vec![format!(
            "`projected`: the admissible sample nearest to (v + dv, omega + domega); `gated`: the sample nearest to it if admissible, else DWA's command; `scored`: the admissible sample maximising J + q_weight Q(S, region). The table's `qdwa` row uses `{}`.",
            default_coupling.name()
        )],
    }
}

/// `figure7.csv`: run 0's speed and heading of each planner.
fn figure7_csv(dwa: &RunResult, qdwa: &RunResult) -> String {
    let mut csv = String::from("planner,t,v,theta,mode\n");
    for (name, r) in [("dwa", dwa), ("qdwa", qdwa)] {
        let tr = &r.episode.trace;
        for k in 0..tr.len() {
            let _ = writeln!(
                csv,
                "{name},{:.3},{:.6},{:.6},{}",
                tr.t[k],
                tr.v[k],
                tr.theta[k],
                tr.mode[k].name()
            );
        }
    }
    csv
}

/// The files of Figures 6 and 7 (run 0 of each planner) and `figure7.csv`.
fn figure_files(
    scenario: &Scenario,
    csv: String,
    dwa: &RunResult,
    qdwa: &RunResult,
) -> Result<Vec<OutputFile>> {
    // Figures 6 and 7 from run 0 of each planner.
    let dwa_file = crate::experiment::dynamic::run_file(scenario, &dwa.episode)?;
    let qdwa_file = crate::experiment::dynamic::run_file(scenario, &qdwa.episode)?;
    let svg = crate::render::Format::Svg;
    Ok(vec![
        OutputFile {
            name: "figure7.csv".to_string(),
            contents: csv.into_bytes(),
        },
        OutputFile {
            name: "fig6-dwa.svg".to_string(),
            contents: crate::render::render_run_map(&dwa_file, svg)?,
        },
        OutputFile {
            name: "fig6-qdwa.svg".to_string(),
            contents: crate::render::render_run_map(&qdwa_file, svg)?,
        },
        OutputFile {
            name: "fig7-speed-heading.svg".to_string(),
            contents: crate::render::render_speed_compare(&[dwa_file, qdwa_file], svg)?,
        },
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_qdwa_run_is_deterministic_in_its_seed() {
        let mut sc = crate::scenario::load(SCENARIO).unwrap();
        sc.spec.sim.time_limit = 12.0;
        let a = run_qdwa(&sc, 5, 2).unwrap();
        let b = run_qdwa(&sc, 5, 2).unwrap();
        assert_eq!(a.episode.local, "qdwa");
        assert_eq!(a.training.len(), 2);
        assert_eq!(a.training, b.training);
        assert_eq!(a.episode.trace.x, b.episode.trace.x);
        assert_eq!(a.episode.outcome, b.episode.outcome);
        let d = run_dwa(&sc, 5).unwrap();
        assert_eq!(d.episode.local, "dwa");
        assert!(d.training.is_empty());
    }

    #[test]
    fn one_value_is_not_compared_as_an_interval() {
        let dwa = Row::new("dwa", 3, 3, &[("time_to_goal_s", vec![40.0, 40.1, 39.9])]);
        let one = Row::new("qdwa", 3, 1, &[("time_to_goal_s", vec![30.0])]);
        let text = comparison("time_to_goal_s", true, &dwa, &one).unwrap();
        assert!(text.contains("too few values to compare"), "{text}");
        let two = Row::new("qdwa", 3, 2, &[("time_to_goal_s", vec![30.0, 30.2])]);
        let text = comparison("time_to_goal_s", true, &dwa, &two).unwrap();
        assert!(
            text.contains("QDWA is better (95% intervals apart)"),
            "{text}"
        );
    }

    #[test]
    fn rows_carry_the_paper_numbers_and_success_counts() {
        let mut sc = crate::scenario::load(SCENARIO).unwrap();
        sc.spec.sim.time_limit = 3.0;
        let runs = vec![run_dwa(&sc, 1).unwrap()];
        let r = row("dwa", &runs);
        assert_eq!(r.n, 1);
        assert_eq!(r.paper.get("time_to_goal_s"), Some(&37.235));
        assert_eq!(r.paper.get("compute_ms"), Some(&11_212.0));
        assert_eq!(r.success_rate, 0.0, "3 s is too short to reach the goal");
        assert!(r.metrics.contains_key("compute_ms"));
        assert!(!r.metrics.contains_key("time_to_goal_s"));
        assert_eq!(outcomes(&runs), "1 timeout");
    }
}
