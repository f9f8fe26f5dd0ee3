//! The static global-planning experiment of the paper's Section 5.1 (Tables 3
//! and 4, Figures 4 and 5): classic ACO, the elitist stand-in for ACO-\[26\]
//! and IACO on the simple and the complex 20 x 30 map, `runs` seeded runs each
//! (50 in the paper), with the exact planners (A*, Theta*, the any-angle
//! optimum) as reference rows.
//!
//! Trial i of a planner is seeded with `derive_seed(seed, i)`. Metrics per
//! row: `length`, `turns`, `iterations` (the iteration where the best length
//! was last improved, `converged_at`) over the successful runs, `time_ms`
//! over all runs, and the success rate. The paper's surviving numbers sit
//! beside ours (`paper`); its percentage claims are notes. The output also
//! holds, per map, the convergence curves (best grid-walk length per
//! iteration, before IACO's pruning: mean and 10-90 % band over the runs)
//! as data and as an SVG figure, and an SVG of each planner's path in trial 0
//! over the cells its ants explored.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Instant;

use serde_json::json;

use crate::error::{Error, Result};
use crate::experiment::{
    ExperimentConfig, ExperimentOutput, MAX_RUNS, OutputFile, Results, Row, Table, derive_seed,
    run_trials, table_markdown,
};
use crate::global::{Plan, PlannerKind};
use crate::grid::{Cell, Grid};

/// The paper's run count per planner and map.
pub const PAPER_RUNS: usize = 50;

/// The colony planners compared, in table order.
const COLONIES: [PlannerKind; 3] = [PlannerKind::Aco, PlannerKind::AcoElitist, PlannerKind::Iaco];

/// The exact reference planners.
const EXACT: [PlannerKind; 3] = [
    PlannerKind::Astar,
    PlannerKind::ThetaStar,
    PlannerKind::AnyAngle,
];

/// One map of the experiment with the paper's surviving numbers.
struct MapSpec {
    scenario: &'static str,
    table: &'static str,
    title: &'static str,
    /// (algorithm, metric, value) from the paper's text.
    paper: &'static [(&'static str, &'static str, f64)],
    /// The paper's IACO-vs-ACO length reduction, percent.
    paper_length_cut: f64,
}

const MAPS: [MapSpec; 2] = [
    MapSpec {
        scenario: "static-simple",
        table: "table3",
        title: "Table 3: three ACO planners on the simple static map",
        paper: &[
            ("aco", "length", 36.382),
            ("iaco", "length", 31.537),
            ("aco", "time_ms", 3642.0),
            ("iaco", "time_ms", 1754.0),
            ("iaco", "turns", 3.0),
        ],
        paper_length_cut: 13.3,
    },
    MapSpec {
        scenario: "static-complex",
        table: "table4",
        title: "Table 4: three ACO planners on the complex static map",
        paper: &[
            ("aco", "time_ms", 7256.0),
            ("iaco", "time_ms", 3892.0),
            ("iaco", "turns", 5.0),
        ],
        paper_length_cut: 20.6,
    },
];

/// What one trial keeps of its plan.
struct Trial {
    found: bool,
    length: f64,
    turns: f64,
    converged_at: Option<usize>,
    time_ms: f64,
    best_per_iteration: Vec<f64>,
}

impl Trial {
    fn of(plan: &Plan, time_ms: f64) -> Self {
        Trial {
            found: plan.found,
            length: plan.length,
            turns: plan.turns as f64,
            converged_at: plan.converged_at,
            time_ms,
            best_per_iteration: plan.best_per_iteration.clone(),
        }
    }
}

/// The row of a planner's trials.
fn row_of(name: &str, trials: &[Trial]) -> Row {
    let ok: Vec<&Trial> = trials.iter().filter(|t| t.found).collect();
    let mut metrics = vec![
        ("length", ok.iter().map(|t| t.length).collect::<Vec<f64>>()),
        ("turns", ok.iter().map(|t| t.turns).collect()),
        ("time_ms", trials.iter().map(|t| t.time_ms).collect()),
    ];
    let its: Vec<f64> = ok
        .iter()
        .filter_map(|t| t.converged_at.map(|c| c as f64))
        .collect();
    if !its.is_empty() {
        metrics.push(("iterations", its));
    }
    Row::new(name, trials.len(), ok.len(), &metrics)
}

/// Quantile `q` in [0, 1] of sorted values (nearest rank).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

/// One convergence curve: per iteration the mean and the 10 % / 90 %
/// quantiles of the best length over the runs where some ant arrived.
#[derive(Debug, Clone, PartialEq)]
struct Curve {
    mean: Vec<f64>,
    p10: Vec<f64>,
    p90: Vec<f64>,
}

fn curve_of(trials: &[Trial]) -> Curve {
    let its = trials
        .iter()
        .map(|t| t.best_per_iteration.len())
        .max()
        .unwrap_or(0);
    let mut c = Curve {
        mean: Vec::with_capacity(its),
        p10: Vec::with_capacity(its),
        p90: Vec::with_capacity(its),
    };
    let mut col = Vec::with_capacity(trials.len());
    for i in 0..its {
        col.clear();
        col.extend(
            trials
                .iter()
                .filter_map(|t| t.best_per_iteration.get(i).copied())
                .filter(|v| v.is_finite()),
        );
        col.sort_by(f64::total_cmp);
        let mean = if col.is_empty() {
            f64::NAN
        } else {
            col.iter().sum::<f64>() / col.len() as f64
        };
        c.mean.push(mean);
        c.p10.push(quantile(&col, 0.1));
        c.p90.push(quantile(&col, 0.9));
    }
    c
}

/// Finite values as numbers, the rest as null (JSON has no infinity).
fn json_series(v: &[f64]) -> serde_json::Value {
    serde_json::Value::Array(
        v.iter()
            .map(|&x| {
                if x.is_finite() {
                    json!(x)
                } else {
                    serde_json::Value::Null
                }
            })
            .collect(),
    )
}

const COLOURS: [&str; 3] = ["#d62728", "#1f77b4", "#2ca02c"];

/// SVG line chart of the convergence curves of one map.
fn convergence_svg(title: &str, curves: &[(&str, Curve)]) -> String {
    let (w, h, ml, mr, mt, mb) = (720.0, 420.0, 60.0, 150.0, 40.0, 50.0);
    let its = curves
        .iter()
        .map(|(_, c)| c.mean.len())
        .max()
        .unwrap_or(1)
        .max(2);
    let vals = curves
        .iter()
        .flat_map(|(_, c)| c.p10.iter().chain(&c.p90).chain(&c.mean))
        .copied()
        .filter(|v| v.is_finite());
    let (mut lo, mut hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        hi = lo + 1.0;
    }
    let pad = 0.05 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let x = |i: usize| ml + (w - ml - mr) * i as f64 / (its - 1) as f64;
    let y = |v: f64| mt + (h - mt - mb) * (hi - v) / (hi - lo);
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n\
         <text x=\"{ml}\" y=\"24\" font-size=\"14\">{title}</text>\n"
    );
    let _ = writeln!(
        s,
        "<rect x=\"{ml}\" y=\"{mt}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>",
        w - ml - mr,
        h - mt - mb
    );
    for k in 0..=4 {
        let v = lo + (hi - lo) * k as f64 / 4.0;
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{v:.1}</text>",
            ml - 6.0,
            y(v) + 4.0
        );
        let i = (its - 1) * k / 4;
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            x(i),
            h - mb + 16.0,
            i + 1
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">iteration</text>\n\
         <text x=\"14\" y=\"{:.1}\" transform=\"rotate(-90 14 {:.1})\" text-anchor=\"middle\">best grid walk of the iteration (cells, before pruning)</text>",
        (ml + w - mr) / 2.0,
        h - 12.0,
        (mt + h - mb) / 2.0,
        (mt + h - mb) / 2.0
    );
    for (k, (name, c)) in curves.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let mut band = String::new();
        for (i, v) in c.p90.iter().enumerate().filter(|(_, v)| v.is_finite()) {
            let _ = write!(band, "{:.1},{:.1} ", x(i), y(*v));
        }
        for (i, v) in c
            .p10
            .iter()
            .enumerate()
            .rev()
            .filter(|(_, v)| v.is_finite())
        {
            let _ = write!(band, "{:.1},{:.1} ", x(i), y(*v));
        }
        let _ = writeln!(
            s,
            "<polygon points=\"{band}\" fill=\"{colour}\" fill-opacity=\"0.15\" stroke=\"none\"/>"
        );
        let mut line = String::new();
        for (i, v) in c.mean.iter().enumerate().filter(|(_, v)| v.is_finite()) {
            let _ = write!(line, "{:.1},{:.1} ", x(i), y(*v));
        }
        let _ = writeln!(
            s,
            "<polyline points=\"{line}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\"/>"
        );
        let ly = mt + 20.0 + 20.0 * k as f64;
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"{colour}\" stroke-width=\"2\"/>\
             <text x=\"{}\" y=\"{}\">{name}</text>",
            w - mr + 10.0,
            w - mr + 34.0,
            w - mr + 40.0,
            ly + 4.0
        );
    }
    s.push_str("</svg>\n");
    s
}

/// SVG of the map (black blocked, grey explored) with each planner's path
/// (dashed), start yellow and goal green, as in the paper's Figures 4-5.
fn paths_svg(title: &str, grid: &Grid, start: Cell, goal: Cell, plans: &[(&str, Plan)]) -> String {
    let cell = 20.0;
    let (gw, gh) = (grid.width() as f64 * cell, grid.height() as f64 * cell);
    let panel_w = gw + 20.0;
    let (w, h) = (panel_w * plans.len().max(1) as f64 + 20.0, gh + 60.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"13\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n<text x=\"20\" y=\"18\">{title}</text>"
    );
    for (k, (name, plan)) in plans.iter().enumerate() {
        let ox = 20.0 + panel_w * k as f64;
        let oy = 40.0;
        let _ = writeln!(s, "<g transform=\"translate({ox} {oy})\">");
        let _ = writeln!(
            s,
            "<text x=\"0\" y=\"-6\">{name}: length {:.2}, {} turns</text>",
            plan.length, plan.turns
        );
        for c in &plan.explored {
            let _ = writeln!(
                s,
                "<rect x=\"{}\" y=\"{}\" width=\"{cell}\" height=\"{cell}\" fill=\"#ccc\"/>",
                f64::from(c.x) * cell,
                f64::from(c.y) * cell
            );
        }
        for i in 0..grid.width() * grid.height() {
            let c = grid.cell_of(i);
            if grid.is_blocked(c) {
                let _ = writeln!(
                    s,
                    "<rect x=\"{}\" y=\"{}\" width=\"{cell}\" height=\"{cell}\" fill=\"black\"/>",
                    f64::from(c.x) * cell,
                    f64::from(c.y) * cell
                );
            }
        }
        for (c, colour) in [(start, "#f2c500"), (goal, "#2ca02c")] {
            let _ = writeln!(
                s,
                "<rect x=\"{}\" y=\"{}\" width=\"{cell}\" height=\"{cell}\" fill=\"{colour}\"/>",
                f64::from(c.x) * cell,
                f64::from(c.y) * cell
            );
        }
        let _ = writeln!(
            s,
            "<rect width=\"{gw}\" height=\"{gh}\" fill=\"none\" stroke=\"#444\"/>"
        );
        let mut pts = String::new();
        for c in &plan.path {
            let _ = write!(
                pts,
                "{:.1},{:.1} ",
                (f64::from(c.x) + 0.5) * cell,
                (f64::from(c.y) + 0.5) * cell
            );
        }
        let _ = writeln!(
            s,
            "<polyline points=\"{pts}\" fill=\"none\" stroke=\"red\" stroke-width=\"2.5\" stroke-dasharray=\"6 4\"/>\n</g>"
        );
    }
    s.push_str("</svg>\n");
    s
}

/// Percentage change from `a` to `b`.
fn change(a: f64, b: f64) -> f64 {
    100.0 * (b - a) / a
}

fn mean_of(row: &Row, metric: &str) -> f64 {
    row.metrics.get(metric).map_or(f64::NAN, |s| s.mean)
}

/// Runs the static experiment (Section 5.1): `cfg.runs` (default 50) runs per
/// planner and map.
pub fn run(cfg: &ExperimentConfig) -> Result<ExperimentOutput> {
    let runs = cfg.runs_or(PAPER_RUNS);
    if runs == 0 || runs > MAX_RUNS {
        return Err(Error::bad_input(format!(
            "{runs} runs is out of range, expected an integer in [1, {MAX_RUNS}]"
        ))
        .with_field("runs"));
    }
    let mut tables = Vec::new();
    let mut series = BTreeMap::new();
    let mut files = Vec::new();
    let mut markdown = String::from(
        "# Static global planning (Section 5.1, Tables 3-4)\n\n\
         Classic ACO (`aco`), the elitist improved ACO standing in for the paper's ACO-[26] \
         (`aco-elitist`, not a reproduction) and IACO (`iaco`), each with the scenario's \
         `[aco]` parameters, against the exact planners. Lengths in cells (1 m); \
         `iterations` is the iteration where the best length was last improved. \
         The paper's times are MATLAB 2022a on an i7-11700KF: compare ratios, not values.\n\n",
    );
    for spec in &MAPS {
        let sc = crate::scenario::load(spec.scenario)?;
        let grid = &sc.known;
        let start = sc
            .start_cell()
            .ok_or_else(|| Error::bad_input("start is off the map").with_field("robot.start"))?;
        let goal = sc
            .goal_cell()
            .ok_or_else(|| Error::bad_input("goal is off the map").with_field("goal.position"))?;
        let mut rows = Vec::new();
        let mut curves = Vec::new();
        let mut first_plans = Vec::new();
        for kind in COLONIES {
            let planner = crate::combos::global_planner(kind, &sc)?;
            let outcomes = run_trials(runs, cfg.jobs, cfg.progress(), |i| {
                let seed = derive_seed(cfg.seed, i as u64);
                let t0 = Instant::now();
                let plan = planner.plan(grid, start, goal, seed);
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                plan.map(|p| (Trial::of(&p, ms), (i == 0).then_some(p)))
            });
            let mut trials = Vec::with_capacity(runs);
            for o in outcomes {
                let (t, first) = o?;
                if let Some(p) = first {
                    first_plans.push((kind.name(), p));
                }
                trials.push(t);
            }
            let mut row = row_of(kind.name(), &trials);
            for &(alg, metric, value) in spec.paper {
                if alg == kind.name() {
                    row = row.with_paper(metric, value);
                }
            }
            rows.push(row);
            curves.push((kind.name(), curve_of(&trials)));
        }
        for kind in EXACT {
            let planner = crate::combos::global_planner(kind, &sc)?;
            let outcomes = run_trials(runs, cfg.jobs, cfg.progress(), |i| {
                let seed = derive_seed(cfg.seed, i as u64);
                let t0 = Instant::now();
                let plan = planner.plan(grid, start, goal, seed);
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                plan.map(|p| Trial::of(&p, ms))
            });
            let trials = outcomes.into_iter().collect::<Result<Vec<Trial>>>()?;
            rows.push(row_of(kind.name(), &trials));
        }

        let find = |name: &str| rows.iter().find(|r| r.algorithm == name);
        let mut notes = Vec::new();
        if let (Some(aco), Some(iaco)) = (find("aco"), find("iaco")) {
            notes.push(format!(
                "IACO vs ACO length: {:+.1}% (paper {:+.1}%)",
                change(mean_of(aco, "length"), mean_of(iaco, "length")),
                -spec.paper_length_cut
            ));
            notes.push(format!(
                "IACO vs ACO iterations to converge: {:+.1}% (paper: about -80%)",
                change(mean_of(aco, "iterations"), mean_of(iaco, "iterations"))
            ));
            notes.push(format!(
                "IACO vs ACO time: {:+.1}% (paper {:+.1}%)",
                change(mean_of(aco, "time_ms"), mean_of(iaco, "time_ms")),
                if spec.scenario == "static-simple" {
                    change(3642.0, 1754.0)
                } else {
                    change(7256.0, 3892.0)
                }
            ));
            if let Some(opt) = find("any-angle") {
                notes.push(format!(
                    "IACO mean length / any-angle optimum: {:.4}",
                    mean_of(iaco, "length") / mean_of(opt, "length")
                ));
            }
        }
        let table = Table {
            id: spec.table.to_string(),
            title: spec.title.to_string(),
            scenario: spec.scenario.to_string(),
            rows,
            notes,
        };
        markdown.push_str(&table_markdown(
            &table,
            &["length", "turns", "iterations", "time_ms"],
        ));
        let conv_name = format!("{}-convergence.svg", spec.scenario);
        let paths_name = format!("{}-paths.svg", spec.scenario);
        markdown.push_str(&format!(
            "![convergence]({conv_name})\n\n![paths, trial 0]({paths_name})\n\n"
        ));
        let mut curve_json = serde_json::Map::new();
        for (name, c) in &curves {
            curve_json.insert(
                name.to_string(),
                json!({
                    "best_mean": json_series(&c.mean),
                    "best_p10": json_series(&c.p10),
                    "best_p90": json_series(&c.p90),
                }),
            );
        }
        series.insert(
            format!("{}-convergence", spec.scenario),
            serde_json::Value::Object(curve_json),
        );
        files.push(OutputFile {
            name: conv_name,
            contents: convergence_svg(
                &format!(
                    "{}: best length per iteration (mean, 10-90% band, {runs} runs)",
                    spec.scenario
                ),
                &curves,
            )
            .into_bytes(),
        });
        files.push(OutputFile {
            name: paths_name,
            contents: paths_svg(
                &format!(
                    "{}: planned paths of trial 0 (grey: explored)",
                    spec.scenario
                ),
                grid,
                start,
                goal,
                &first_plans,
            )
            .into_bytes(),
        });
        tables.push(table);
    }
    Ok(ExperimentOutput {
        results: Results {
            experiment: "static".to_string(),
            seed: cfg.seed,
            runs,
            tables,
            series,
        },
        markdown,
        files,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(found: bool, length: f64, conv: Option<usize>, best: Vec<f64>) -> Trial {
        Trial {
            found,
            length,
            turns: 2.0,
            converged_at: conv,
            time_ms: 1.0,
            best_per_iteration: best,
        }
    }

    #[test]
    fn rows_use_successful_runs_for_lengths() {
        let t = [
            trial(true, 10.0, Some(3), vec![12.0, 10.0]),
            trial(true, 12.0, Some(1), vec![12.0, 12.0]),
            trial(false, 0.0, None, vec![f64::INFINITY, f64::INFINITY]),
        ];
        let row = row_of("aco", &t);
        assert_eq!(row.n, 3);
        assert!((row.success_rate - 2.0 / 3.0).abs() < 1e-12);
        assert!((row.metrics["length"].mean - 11.0).abs() < 1e-12);
        assert!((row.metrics["iterations"].mean - 2.0).abs() < 1e-12);
        assert_eq!(row.metrics["time_ms"].n, 3);
        let c = curve_of(&t);
        assert_eq!(c.mean, vec![12.0, 11.0]);
        assert_eq!(
            json_series(&[1.0, f64::INFINITY])[1],
            serde_json::Value::Null
        );
        let svg = convergence_svg("x", &[("aco", c)]);
        assert!(svg.starts_with("<svg") && svg.contains("polyline"));
    }
}
