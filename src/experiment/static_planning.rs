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
//! as data and as a figure, and a map figure of every colony planner's path
//! in trial 0 over the cells the ants explored. Both figures are drawn by
//! [`crate::render`] (`render_convergence_labelled`, `render_plan_map`) as
//! `<map>-convergence.svg` and `<map>-paths.svg`. A colony planner that never
//! reached the goal in any run has no curve: the convergence figure leaves it
//! out and says so in its title and a table note (no figure at all when no
//! colony planner has a curve).

use std::collections::BTreeMap;
use std::time::Instant;

use serde_json::json;

use crate::error::{Error, Result};
use crate::experiment::{
    ExperimentConfig, ExperimentOutput, MAX_RUNS, OutputFile, Results, Row, Table, derive_seed,
    run_trials, table_markdown,
};
use crate::global::{Plan, PlannerKind};
use crate::grid::Grid;
use crate::render::{
    self, Band, ConvergenceSeries, Format, MapData, PlanFigure, PlanResult,
    convergence::curve_stats,
};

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

/// The scenarios of the protocol, in table order.
pub fn scenarios() -> Vec<&'static str> {
    MAPS.iter().map(|m| m.scenario).collect()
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

/// One convergence curve: per iteration the mean and the 10 % / 90 %
/// quantiles (nearest rank) of the best length over the runs where some ant
/// arrived, NaN where none did: the statistics the figure draws
/// ([`render::convergence::curve_stats`] with [`Band::P10P90`]), indexed by
/// iteration.
#[derive(Debug, Clone, PartialEq)]
struct Curve {
    mean: Vec<f64>,
    p10: Vec<f64>,
    p90: Vec<f64>,
}

fn curve_of(runs: &[Vec<f64>]) -> Curve {
    let its = runs.iter().map(Vec::len).max().unwrap_or(0);
    let mut c = Curve {
        mean: vec![f64::NAN; its],
        p10: vec![f64::NAN; its],
        p90: vec![f64::NAN; its],
    };
    let s = curve_stats(runs, Band::P10P90);
    for (k, &it) in s.iteration.iter().enumerate() {
        // Iterations are 1-based and at most `its`.
        let i = it as usize - 1;
        c.mean[i] = s.mean[k];
        c.p10[i] = s.lower[k];
        c.p90[i] = s.upper[k];
    }
    c
}

pub use crate::results::curves::{CONVERGENCE_Y_LABEL, curves_key, kept_curves};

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

/// The convergence figure of a map (SVG): per colony planner the mean best
/// length of each iteration over the `runs` runs and its 10-90 % band.
///
/// A planner none of whose runs ever reached the goal has no curve: it is
/// left out of the figure and named in its title, and returned in the second
/// value. When no planner has a curve there is no figure (`None`).
fn convergence_figure(
    scenario: &str,
    runs: usize,
    series: &[ConvergenceSeries],
) -> Result<(Option<Vec<u8>>, Vec<String>)> {
    let (drawn, left_out): (Vec<&ConvergenceSeries>, Vec<&ConvergenceSeries>) = series
        .iter()
        .partition(|s| s.runs.iter().flatten().any(|v| v.is_finite()));
    let left_out: Vec<String> = left_out.iter().map(|s| s.algorithm.clone()).collect();
    if drawn.is_empty() {
        return Ok((None, left_out));
    }
    let drawn: Vec<ConvergenceSeries> = drawn.into_iter().cloned().collect();
    let mut title =
        format!("{scenario}: best length per iteration (mean, 10-90% band, {runs} runs)");
    if !left_out.is_empty() {
        title.push_str(&format!("; no path in any run: {}", left_out.join(", ")));
    }
    let svg = render::render_convergence_labelled(
        &drawn,
        Band::P10P90,
        &title,
        CONVERGENCE_Y_LABEL,
        Format::Svg,
    )?;
    Ok((Some(svg), left_out))
}

/// The paths figure of a map (SVG, the paper's Figures 4-5 on one map): each
/// planner's path in its own colour with its length and turns in the legend,
/// start, goal, and the cells any of the planners explored in grey.
fn paths_figure(scenario: &str, grid: &Grid, plans: Vec<PlanResult>) -> Result<Vec<u8>> {
    render::render_plan_map(
        &PlanFigure {
            title: format!("{scenario}: planned paths of trial 0 (grey: explored by any planner)"),
            map: MapData::from_grid(grid),
            plans,
        },
        Format::Svg,
    )
}

/// Percentage change from `a` to `b`.
fn change(a: f64, b: f64) -> f64 {
    100.0 * (b - a) / a
}

fn mean_of(row: &Row, metric: &str) -> f64 {
    row.metrics.get(metric).map_or(f64::NAN, |s| s.mean)
}

/// The notes of a map's table: the convergence figure's gaps and IACO
/// against ACO and the any-angle optimum.
fn map_notes(spec: &MapSpec, rows: &[Row], no_figure: bool, left_out: &[String]) -> Vec<String> {
    let find = |name: &str| rows.iter().find(|r| r.algorithm == name);
    let mut notes = Vec::new();
    if no_figure {
        notes.push("no convergence figure: no colony planner found a path in any run".to_string());
    } else if !left_out.is_empty() {
        notes.push(format!(
            "left out of the convergence figure (no path in any run): {}",
            left_out.join(", ")
        ));
    }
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
    notes
}

/// The convergence curves kept in `results.json` (`series.MAP-convergence`,
/// [`kept_curves`]): per algorithm, the mean and 10-90 % band of each
/// iteration's best.
fn kept_curve_json(convergence: &[ConvergenceSeries]) -> serde_json::Value {
    let mut curve_json = serde_json::Map::new();
    for s in convergence {
        let c = curve_of(&s.runs);
        curve_json.insert(
            s.algorithm.clone(),
            json!({
                "best_mean": json_series(&c.mean),
                "best_p10": json_series(&c.p10),
                "best_p90": json_series(&c.p90),
            }),
        );
    }
    serde_json::Value::Object(curve_json)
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
        let sc = cfg.load(spec.scenario)?;
        let grid = &sc.known;
        let start = sc
            .start_cell()
            .ok_or_else(|| Error::bad_input("start is off the map").with_field("robot.start"))?;
        let goal = sc
            .goal_cell()
            .ok_or_else(|| Error::bad_input("goal is off the map").with_field("goal.position"))?;
        let mut rows = Vec::new();
        let mut convergence = Vec::new();
        let mut first_plans = Vec::new();
        for kind in COLONIES {
            let planner = crate::pipeline::global_planner(kind, &sc)?;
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
                    first_plans.push(PlanResult {
                        time_ms: Some(t.time_ms),
                        ..PlanResult::from_plan(kind.name(), &p, start, goal)
                    });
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
            convergence.push(ConvergenceSeries {
                algorithm: kind.name().to_string(),
                runs: trials.into_iter().map(|t| t.best_per_iteration).collect(),
            });
        }
        for kind in EXACT {
            let planner = crate::pipeline::global_planner(kind, &sc)?;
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

        let conv_name = format!("{}-convergence.svg", spec.scenario);
        let (conv_svg, left_out) = convergence_figure(spec.scenario, runs, &convergence)?;
        let notes = map_notes(spec, &rows, conv_svg.is_none(), &left_out);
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
        let paths_name = format!("{}-paths.svg", spec.scenario);
        if conv_svg.is_some() {
            markdown.push_str(&format!("![convergence]({conv_name})\n\n"));
        }
        markdown.push_str(&format!("![paths, trial 0]({paths_name})\n\n"));
        series.insert(curves_key(spec.scenario), kept_curve_json(&convergence));
        if let Some(contents) = conv_svg {
            files.push(OutputFile {
                name: conv_name,
                contents,
            });
        }
        files.push(OutputFile {
            name: paths_name,
            contents: paths_figure(spec.scenario, grid, first_plans)?,
        });
        tables.push(table);
    }
    Ok(ExperimentOutput {
        results: Results::new("static", cfg, runs, tables, series),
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
        let runs: Vec<Vec<f64>> = t.iter().map(|t| t.best_per_iteration.clone()).collect();
        let c = curve_of(&runs);
        assert_eq!(c.mean, vec![12.0, 11.0]);
        assert_eq!((c.p10[1], c.p90[1]), (10.0, 12.0));
        assert_eq!(
            json_series(&[1.0, f64::INFINITY])[1],
            serde_json::Value::Null
        );
        // An iteration no run reached is NaN (null in JSON), not dropped.
        let c = curve_of(&[vec![f64::INFINITY, 9.0], vec![f64::INFINITY, 7.0]]);
        assert!(c.mean[0].is_nan() && c.p10[0].is_nan());
        assert_eq!((c.mean[1], c.p10[1], c.p90[1]), (8.0, 7.0, 9.0));
    }

    /// The `<text>` contents of an SVG, joined.
    fn svg_text(svg: &[u8]) -> String {
        let s = std::str::from_utf8(svg).unwrap();
        s.split("<text")
            .skip(1)
            .filter_map(|t| t.split_once('>').and_then(|(_, r)| r.split_once("</text>")))
            .map(|(text, _)| text.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn figures_draw_every_planner() {
        let sc = crate::scenario::load("static-simple").unwrap();
        let (start, goal) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
        let mut plans = Vec::new();
        let mut series = Vec::new();
        for kind in [PlannerKind::Aco, PlannerKind::Iaco, PlannerKind::ThetaStar] {
            let planner = crate::pipeline::global_planner(kind, &sc).unwrap();
            let plan = planner.plan(&sc.known, start, goal, 7).unwrap();
            // More than two vertices: a legend line (two points) cannot pass for the path.
            assert!(plan.found && plan.path.len() > 2);
            if !plan.best_per_iteration.is_empty() {
                series.push(ConvergenceSeries {
                    algorithm: kind.name().to_string(),
                    runs: vec![plan.best_per_iteration.clone()],
                });
            }
            plans.push(PlanResult::from_plan(kind.name(), &plan, start, goal));
        }
        assert_eq!(series.len(), 2, "the colonies have curves");

        let svg = paths_figure("static-simple", &sc.known, plans.clone()).unwrap();
        let s = std::str::from_utf8(&svg).unwrap();
        assert!(s.starts_with("<svg"));
        let text = svg_text(&svg);
        for want in [
            "start",
            "goal",
            "explored cell",
            "static-simple: planned paths",
        ] {
            assert!(text.contains(want), "lacks {want:?} in {text}");
        }
        // One polyline per planner in its series colour and the path width,
        // through all of its path's vertices, and one legend entry per
        // planner with its length and turns. The colour and width tell the
        // path from the start and goal markers' outlines (black, width 1)
        // and the vertex count from its legend sample (two points).
        let lines: Vec<&str> = s.split("<polyline").skip(1).collect();
        let attr = |l: &str, name: &str| -> String {
            let v = l.split(&format!(" {name}=\"")).nth(1).unwrap_or("");
            v.split('"').next().unwrap_or("").to_string()
        };
        for (i, p) in plans.iter().enumerate() {
            let label = format!(
                "{}, length {:.2}, {} turns",
                p.planner,
                p.length.unwrap(),
                p.turns.unwrap()
            );
            assert!(text.contains(&label), "lacks {label:?} in {text}");
            let c = render::series_colour(i);
            let colour = format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2);
            let n = lines
                .iter()
                .filter(|l| {
                    attr(l, "stroke").to_ascii_lowercase() == colour
                        // Several plans are drawn solid, 3 px wide (render::map).
                        && attr(l, "stroke-width") == "3"
                        && attr(l, "points").split_whitespace().count() == p.path.len()
                })
                .count();
            assert!(
                n >= 1,
                "no {colour} polyline of {} ({} points)",
                p.planner,
                p.path.len()
            );
        }

        let (svg, left_out) = convergence_figure("static-simple", 1, &series).unwrap();
        assert!(left_out.is_empty());
        let svg = svg.expect("a figure");
        let s = std::str::from_utf8(&svg).unwrap();
        assert_eq!(s.matches("<polygon").count(), 2, "one band per colony");
        let text = svg_text(&svg);
        for want in [
            "aco (mean of 1 runs)",
            "iaco (mean of 1 runs)",
            "10 % to 90 % quantile",
            "iteration",
            CONVERGENCE_Y_LABEL,
        ] {
            assert!(text.contains(want), "lacks {want:?} in {text}");
        }
    }

    #[test]
    fn a_colony_that_never_arrived_is_left_out_of_the_figure() {
        let series = |name: &str, runs: Vec<Vec<f64>>| ConvergenceSeries {
            algorithm: name.to_string(),
            runs,
        };
        let never = vec![vec![f64::NAN; 3], vec![f64::INFINITY; 3]];
        let c = curve_of(&never);
        assert!(
            c.mean
                .iter()
                .chain(&c.p10)
                .chain(&c.p90)
                .all(|v| v.is_nan())
        );
        assert_eq!(c.mean.len(), 3);

        let both = [
            series("aco", never.clone()),
            series(
                "iaco",
                vec![vec![12.0, 10.0, 10.0], vec![f64::NAN, 11.0, 9.0]],
            ),
        ];
        let (svg, left_out) = convergence_figure("m", 2, &both).unwrap();
        assert_eq!(left_out, ["aco"]);
        let text = svg_text(&svg.expect("a figure of the colony that arrived"));
        assert!(text.contains("iaco (mean of 2 runs)"), "{text}");
        assert!(!text.lines().any(|l| l.starts_with("aco (mean")), "{text}");
        assert!(text.contains("no path in any run: aco"), "{text}");

        let (svg, left_out) = convergence_figure("m", 2, &both[..1]).unwrap();
        assert!(svg.is_none());
        assert_eq!(left_out, ["aco"]);
    }
}
