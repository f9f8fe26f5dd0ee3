//! `experiment sensing`, beyond the paper: Table 7 with random mover phases
//! at each sensing range R_s of [`RANGES`], with Algorithm 1 and with the
//! yielding navigator.
//!
//! The paper gives no R_s; the dense maps use 4 m (`docs/scenarios.md`,
//! "Sensing range"). This protocol measures what the choice costs or buys:
//! the protocol of `dynamic-phases` (run `i` of every algorithm and range
//! has seed `derive_seed(seed, i)` and the same mover phases,
//! [`phase_seed`]) on the default layout's two states, with `sensing.range`
//! set to each value of [`RANGES`] and every other parameter at the
//! scenario's value (or the command line's `--set`). Under the sensing speed
//! limit (on by default) the cruise speed grows with the range
//! ([`crate::local::tracker::sensing_safe_speed`]), so a longer range is also a faster robot that can
//! still stop the same distance inside what it senses. QDWA's table is trained
//! once per state and range, on the scenario as written.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde_json::json;

use crate::error::{Error, Result};
use crate::experiment::dynamic::{
    self, ALGORITHMS, Block, PAPER_IACO_QDWA_SUCCESS, YIELD_STATES, run_blocks_with, state_label,
    table7_pairs, yield_navigator,
};
use crate::experiment::phases::{phase_seed, with_random_phases};
use crate::experiment::{ExperimentConfig, ExperimentOutput, Results, Table};
use crate::local::tracker::Tracker;
use crate::nav::{NavParams, Navigator};
use crate::scenario::Scenario;
use crate::scenario::overrides;

/// The sensing ranges measured, metres (the dense maps' own is 4 m).
pub const RANGES: [f64; 4] = [3.0, 4.0, 5.0, 6.0];

/// The key this protocol sets; a `--set` of it is refused.
const RANGE_KEY: &str = "sensing.range";

/// The id stem of the tables of range `r`: `sensing-4m`.
pub fn range_id(r: f64) -> String {
    format!("sensing-{r}m")
}

/// Refuses a `--set` of the range this protocol sets itself.
pub fn check_overrides(set: &[overrides::Override]) -> Result<()> {
    match set.iter().find(|o| o.field() == RANGE_KEY) {
        Some(o) => Err(Error::bad_input(format!(
            "`--set {o}`: `experiment sensing` sets {RANGE_KEY} itself, to each of {}",
            range_list()
        ))
        .with_field(RANGE_KEY)),
        None => Ok(()),
    }
}

/// The two states of the default layout with `sensing.range = r`, the
/// config's overrides applied first.
fn states_at(cfg: &ExperimentConfig, r: f64) -> Result<Vec<Scenario>> {
    let set = overrides::parse_all(&[format!("{RANGE_KEY}={r}")])?;
    YIELD_STATES
        .iter()
        .map(|name| {
            let mut sc = cfg.load(name)?;
            overrides::apply(&mut sc, &set)?;
            Ok(sc)
        })
        .collect()
}

/// Runs the protocol (see the module documentation).
pub fn run(cfg: &ExperimentConfig) -> Result<ExperimentOutput> {
    check_overrides(&cfg.overrides)?;
    let runs = dynamic::run_count(cfg)?;
    let worlds: Vec<Vec<Scenario>> = RANGES
        .iter()
        .map(|&r| states_at(cfg, r))
        .collect::<Result<_>>()?;
    let all: Vec<Scenario> = worlds.iter().flatten().cloned().collect();
    let pairs = table7_pairs(&all);
    let world = |sc: &Scenario, i: usize| with_random_phases(sc, phase_seed(cfg.seed, i as u64));
    let navigators = [Navigator::default(), yield_navigator()];
    let mut per_nav: Vec<Vec<Block>> = Vec::with_capacity(navigators.len());
    for nav in &navigators {
        per_nav.push(run_blocks_with(cfg, &pairs, runs, Some(&world), &[], nav)?);
    }
    // Blocks come in pair order: range, then state, then algorithm.
    let per_range = YIELD_STATES.len() * ALGORITHMS.len();
    let mut tables = Vec::new();
    let mut series = BTreeMap::new();
    let mut sections = String::new();
    let mut summary: Vec<(f64, &str, Vec<Table>)> = Vec::new();
    for (k, (&r, states)) in RANGES.iter().zip(&worlds).enumerate() {
        for (nav, blocks) in ["local", "yield"].iter().zip(&per_nav) {
            let blocks = &blocks[k * per_range..(k + 1) * per_range];
            let stem = match *nav {
                "local" => range_id(r),
                _ => format!("{}-yield", range_id(r)),
            };
            let navigator = match *nav {
                "local" => "Algorithm 1",
                _ => "the yielding navigator",
            };
            let (mut ts, fails) = dynamic::state_tables(states, blocks, Some(&world), |name| {
                let (id, title) = state_label(name);
                (
                    format!("{stem}-{id}"),
                    format!(
                        "Beyond the paper: Table 7 with random mover phases, R_s = {r} m, {navigator}, {title}"
                    ),
                )
            });
            for t in &mut ts {
                if state_label(&t.scenario).0 == "state1" {
                    for row in t.rows.iter_mut().filter(|row| row.algorithm == "iaco-qdwa") {
                        row.paper
                            .insert("success_rate".to_string(), PAPER_IACO_QDWA_SUCCESS);
                    }
                }
            }
            let _ = writeln!(sections, "## R_s = {r} m, {navigator}\n");
            sections.push_str(&dynamic::report_body(&ts, &fails, blocks));
            series.insert(format!("{stem}/failures"), json!(fails));
            summary.push((r, nav, ts.clone()));
            tables.extend(ts);
        }
    }
    let robot = &worlds[0][0].spec.robot;
    let mut md = format!(
        "# Experiment `sensing`: the sensing range R_s (beyond the paper)\n\n\
         The protocol of `dynamic-phases` (Table 7 with random mover phases: run i of every algorithm and range uses seed \
         derive_seed(seed, i) and the same mover phases) on the default layout's States 1 and 2, with `{RANGE_KEY}` set to \
         each of {} (the scenarios' own value is 4 m), under Algorithm 1 (`avoid = \"local\"`) and the yielding navigator \
         (`avoid = \"yield\"`). {runs} runs per row, base seed {}. With the sensing speed limit the cruise speed is \
         sqrt(2 * 0.8 a_max (R_s - r - 0.5)): a longer range is also a faster robot. QDWA's table is trained once per \
         state and range. Success: goal without collision within {} s.\n\n",
        range_list(),
        cfg.seed,
        dynamic::time_limit_text(&worlds[0])
    );
    md.push_str(&summary_markdown(&summary, robot));
    md.push_str(&sections);
    Ok(ExperimentOutput {
        results: Results::new("sensing", cfg, runs, tables, series),
        markdown: md,
        files: Vec::new(),
    })
}

/// `3, 4, 5 and 6 m`.
fn range_list() -> String {
    let v: Vec<String> = RANGES.iter().map(|r| r.to_string()).collect();
    format!("{} and {} m", v[..v.len() - 1].join(", "), v[v.len() - 1])
}

/// The report's first table: successes by range, navigator, state and
/// algorithm.
fn summary_markdown(
    summary: &[(f64, &str, Vec<Table>)],
    robot: &crate::scenario::RobotSpec,
) -> String {
    let mut md = String::from("## Successes by sensing range\n\n| R_s | cruise | navigator |");
    let mut sep = String::from("| --- | --- | --- |");
    if let Some((_, _, tables)) = summary.first() {
        for t in tables {
            let (_, state) = state_label(&t.scenario);
            for row in &t.rows {
                let _ = write!(md, " {state}: `{}` |", row.algorithm);
                sep.push_str(" --- |");
            }
        }
    }
    let _ = writeln!(md, "\n{sep}");
    for (r, nav, tables) in summary {
        let cruise = Tracker::new(NavParams::default().tracker).cruise_speed(robot, *r);
        let navigator = if *nav == "local" {
            "Algorithm 1"
        } else {
            "yielding"
        };
        let _ = write!(md, "| {r} m | {cruise:.2} m/s | {navigator} |");
        for t in tables {
            for row in &t.rows {
                let k = row.n - row.failures;
                let _ = write!(
                    md,
                    " {k}/{} [{:.0}, {:.0}]% |",
                    row.n,
                    100.0 * row.success_ci95[0],
                    100.0 * row.success_ci95[1]
                );
            }
        }
        md.push('\n');
    }
    let _ = writeln!(
        md,
        "\nSuccesses of the runs, with the Wilson 95% interval. The paper's IACO-QDWA: {:.1}% in State 1 (Table 8, at an R_s it does not give). \
         The cruise speed is the tracker's under the sensing speed limit (`docs/algorithms.md`, \"Sensing speed limit\").\n",
        100.0 * PAPER_IACO_QDWA_SUCCESS
    );
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_name_their_tables_and_set_the_range() {
        assert_eq!(range_id(4.0), "sensing-4m");
        assert_eq!(range_list(), "3, 4, 5 and 6 m");
        let states = states_at(&ExperimentConfig::default(), 5.0).unwrap();
        assert_eq!(states.len(), 2);
        assert!(states.iter().all(|s| s.spec.sensing.range == 5.0));
    }
}
