//! `experiment sensing`, beyond the paper: Table 7 at each sensing range
//! R_s of [`RANGES`], with Algorithm 1 and with the yielding navigator, with
//! random mover phases and with the movers as written.
//!
//! The paper gives no R_s; the dense maps use 4 m (`docs/scenarios.md`,
//! "Sensing range"). This protocol measures what the choice costs or buys:
//! on the default layout's two states, with `sensing.range` set to each
//! value of [`RANGES`] and every other parameter at the scenario's value (or
//! the command line's `--set`), the protocol of `dynamic-phases` (run `i` of
//! every algorithm and range has seed `derive_seed(seed, i)` and the same
//! mover phases, [`phase_seed`]) and the paper's (`dynamic`: the movers start
//! where the scenario has them). Under the sensing speed limit (on by
//! default) the cruise speed grows with the range
//! ([`crate::local::tracker::sensing_safe_speed`]), so a longer range is also
//! a faster robot that can still stop the same distance inside what it
//! senses. QDWA's table is trained once per state, range and navigator, on
//! the scenario as written.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde_json::json;

use crate::error::{Error, Result};
use crate::experiment::dynamic::{
    self, Block, PAPER_IACO_QDWA_SUCCESS, YIELD_STATES, run_blocks_with, state_label, table7_pairs,
    yield_navigator,
};
use crate::experiment::phases::{phase_seed, with_random_phases};
use crate::experiment::{ExperimentConfig, ExperimentOutput, OutputFile, Results, Table};
use crate::local::tracker::Tracker;
use crate::nav::{NavParams, Navigator};
use crate::render::Format;
use crate::render::convergence::{CurveStats, Line, render_lines};
use crate::scenario::Scenario;
use crate::scenario::overrides;

/// The sensing ranges measured, metres (the dense maps' own is 4 m).
pub const RANGES: [f64; 4] = [3.0, 4.0, 5.0, 6.0];

/// One measured combination of mover phases and navigator at each range.
#[derive(Debug, Clone, Copy)]
struct MeasuredVariant {
    /// Random mover phases (`dynamic-phases`), else the movers as written
    /// (the paper's protocol).
    random_phases: bool,
    /// The yielding navigator, else Algorithm 1.
    yielding: bool,
}

impl MeasuredVariant {
    /// The id stem of its tables at range `r`: `sensing-4m`,
    /// `sensing-4m-yield`, `sensing-4m-fixed`, `sensing-4m-fixed-yield`.
    fn stem(self, r: f64) -> String {
        let mut s = range_id(r);
        if !self.random_phases {
            s.push_str("-fixed");
        }
        if self.yielding {
            s.push_str("-yield");
        }
        s
    }

    fn protocol_text(self) -> &'static str {
        if self.random_phases {
            "with random mover phases"
        } else {
            "with the movers as written (the paper's protocol)"
        }
    }

    fn navigator_text(self) -> &'static str {
        if self.yielding {
            "the yielding navigator"
        } else {
            "Algorithm 1"
        }
    }
}

/// The variants measured at each range, in the report's order; the
/// fixed-phase ones come after the random-phase ones of the same navigator,
/// whose QDWA training they reuse.
const VARIANTS: [MeasuredVariant; 4] = [
    MeasuredVariant {
        random_phases: true,
        yielding: false,
    },
    MeasuredVariant {
        random_phases: true,
        yielding: true,
    },
    MeasuredVariant {
        random_phases: false,
        yielding: false,
    },
    MeasuredVariant {
        random_phases: false,
        yielding: true,
    },
];

/// A line of the report's summary: range, variant, its two state tables.
type SummaryRow = (f64, MeasuredVariant, Vec<Table>);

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
    let world = |sc: &Scenario, i: usize| with_random_phases(sc, phase_seed(cfg.seed, i as u64));
    let mut tables = Vec::new();
    let mut series = BTreeMap::new();
    let mut sections = String::new();
    let mut summary: Vec<SummaryRow> = Vec::new();
    for (&r, states) in RANGES.iter().zip(&worlds) {
        let pairs = table7_pairs(states);
        // Random phases first; the movers as written reuse their QDWA
        // training (the same scenario, seed and navigator: the same table).
        // The blocks run so far at this range, by variant.
        let mut done: Vec<(MeasuredVariant, Vec<Block>)> = Vec::new();
        for variant in &VARIANTS {
            let nav = if variant.yielding {
                yield_navigator()
            } else {
                Navigator::default()
            };
            let blocks = if variant.random_phases {
                run_blocks_with(cfg, &pairs, runs, Some(&world), &[], &nav)?
            } else {
                let trained = done
                    .iter()
                    .find(|(v, _)| v.random_phases && v.yielding == variant.yielding)
                    .map_or(&[][..], |(_, b)| b.as_slice());
                run_blocks_with(cfg, &pairs, runs, None, trained, &nav)?
            };
            let stem = variant.stem(r);
            let phases: Option<dynamic::Variant> = if variant.random_phases {
                Some(&world)
            } else {
                None
            };
            let (mut ts, fails) = dynamic::state_tables(states, &blocks, phases, |name| {
                let (id, title) = state_label(name);
                (
                    format!("{stem}-{id}"),
                    format!(
                        "Beyond the paper: Table 7 {}, R_s = {r} m, {}, {title}",
                        variant.protocol_text(),
                        variant.navigator_text()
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
            let _ = writeln!(
                sections,
                "## R_s = {r} m, {}, {}\n",
                variant.protocol_text(),
                variant.navigator_text()
            );
            sections.push_str(&dynamic::report_body(&ts, &fails, &blocks));
            series.insert(format!("{stem}/failures"), json!(fails));
            summary.push((r, *variant, ts.clone()));
            tables.extend(ts);
            done.push((*variant, blocks));
        }
    }
    let robot = &worlds[0][0].spec.robot;
    let mut md = format!(
        "# Experiment `sensing`: the sensing range R_s (beyond the paper)\n\n\
         Table 7 on the default layout's States 1 and 2 with `{RANGE_KEY}` set to each of {} (the scenarios' own value \
         is 4 m), under Algorithm 1 (`avoid = \"local\"`) and the yielding navigator (`avoid = \"yield\"`), with random \
         mover phases (the protocol of `dynamic-phases`: run i of every algorithm and range uses seed derive_seed(seed, i) \
         and the same mover phases) and with the movers as written (the paper's protocol, as `dynamic`). {runs} runs per row, base seed {}. With the sensing speed limit the cruise speed is \
         sqrt(2 * 0.8 a_max (R_s - r - 0.5)): a longer range is also a faster robot. QDWA's table is trained once per \
         state, range and navigator, on the scenario as written. Success: goal without collision within {} s.\n\n",
        range_list(),
        cfg.seed,
        dynamic::time_limit_text(&worlds[0])
    );
    md.push_str(&summary_markdown(&summary, robot));
    let figure = success_figure(&summary, runs)?;
    let _ = writeln!(
        md,
        "Figure: `{FIGURE}`, the IACO-QDWA success rate by sensing range with random mover phases, with its Wilson 95% interval.\n"
    );
    md.push_str(&sections);
    Ok(ExperimentOutput {
        results: Results::new("sensing", cfg, runs, tables, series),
        markdown: md,
        files: vec![OutputFile {
            name: FIGURE.to_string(),
            contents: figure,
        }],
    })
}

/// The file of the success figure: IACO-QDWA's random-phase success rate by
/// range, one line per navigator and state, the Wilson 95% interval as the band.
pub const FIGURE: &str = "sensing-success.svg";

/// The success rate of IACO-QDWA by range, one line per navigator and
/// state, with random mover phases, its Wilson 95% interval as the band.
fn success_figure(summary: &[SummaryRow], runs: usize) -> Result<Vec<u8>> {
    let mut lines: Vec<Line> = Vec::new();
    for variant in VARIANTS.iter().filter(|v| v.random_phases) {
        for state in 0..YIELD_STATES.len() {
            let mut stats = CurveStats {
                iteration: Vec::new(),
                mean: Vec::new(),
                lower: Vec::new(),
                upper: Vec::new(),
            };
            let mut label = String::new();
            for (r, v, tables) in summary {
                if (v.random_phases, v.yielding) != (variant.random_phases, variant.yielding) {
                    continue;
                }
                let Some(t) = tables.get(state) else { continue };
                let Some(row) = t.rows.iter().find(|row| row.algorithm == "iaco-qdwa") else {
                    continue;
                };
                label = format!(
                    "iaco-qdwa, {}, {}",
                    variant.navigator_text().trim_start_matches("the "),
                    state_label(&t.scenario).1
                );
                stats.iteration.push(*r);
                stats.mean.push(100.0 * row.success_rate);
                stats.lower.push(100.0 * row.success_ci95[0]);
                stats.upper.push(100.0 * row.success_ci95[1]);
            }
            if !stats.iteration.is_empty() {
                lines.push(Line { label, stats });
            }
        }
    }
    render_lines(
        &lines,
        &format!("IACO-QDWA by sensing range, random mover phases ({runs} runs per point)"),
        "sensing range R_s, m",
        "success rate, %",
        "band: Wilson 95% interval",
        Format::Svg,
    )
}

/// `3, 4, 5 and 6 m`.
fn range_list() -> String {
    let v: Vec<String> = RANGES.iter().map(|r| r.to_string()).collect();
    format!("{} and {} m", v[..v.len() - 1].join(", "), v[v.len() - 1])
}

/// The report's first table: successes by range, navigator, state and
/// algorithm.
fn summary_markdown(summary: &[SummaryRow], robot: &crate::model::RobotSpec) -> String {
    let mut md = String::from(
        "## Successes by sensing range\n\n| R_s | cruise | mover phases | navigator |",
    );
    let mut sep = String::from("| --- | --- | --- | --- |");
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
    for (r, variant, tables) in summary {
        let cruise = Tracker::new(NavParams::default().tracker).cruise_speed(robot, *r);
        let phases = if variant.random_phases {
            "random"
        } else {
            "as written"
        };
        let navigator = if variant.yielding {
            "yielding"
        } else {
            "Algorithm 1"
        };
        let _ = write!(md, "| {r} m | {cruise:.2} m/s | {phases} | {navigator} |");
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
        "\nSuccesses of the runs, with the Wilson 95% interval. Mover phases \"as written\" is the paper's protocol: every run \
         starts the movers where the scenario does, so a DWA row is one episode repeated (`docs/experiments.md`). \
         The paper's IACO-QDWA: {:.1}% in State 1 (Table 8, at an R_s it does not give). \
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
