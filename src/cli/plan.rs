//! `iaco-qdwa plan`: global planning queries on a map, one at a time or from
//! a MovingAI `.scen` file.
//!
//! ```text
//! iaco-qdwa plan --map FILE --planner NAME (--start X,Y --goal X,Y | --scen FILE [--limit N]) [--seed S] [--json]
//! ```
//!
//! With `--json` every query prints one JSON object on its own line (see
//! docs/design.md); otherwise one short line per query and, for a `.scen` file, a
//! summary. Exit status 0 when every query found a path, 1 when one did not
//! (still printed), 2 on bad input (checked before any query runs).

use std::path::PathBuf;
use std::time::Instant;

use clap::{ArgGroup, Args};
use iaco_qdwa::api::PlanRecord;
use iaco_qdwa::global::registry::{PlannerParams, planner};
use iaco_qdwa::global::{PlannerKind, check_endpoints};
use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::{check_scen, read_scen};
use iaco_qdwa::io::write_output_file;
use iaco_qdwa::io::{MapLoadOptions, load_map};
use iaco_qdwa::render::{Format, MapData, PlanFigure, PlanResult, render_plan_map};
use iaco_qdwa::{Error, Result};

/// Flags of `plan`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("query").required(true).args(["start", "scen"])))]
pub struct PlanArgs {
    /// The map: MovingAI .map or ROS map_server .yaml.
    #[arg(long, value_name = "FILE")]
    pub map: PathBuf,
    /// The planner: aco, iaco, aco-elitist, pso, astar, theta-star, any-angle.
    #[arg(long, value_name = "NAME")]
    pub planner: PlannerKind,
    /// Start cell, column then row from the top (MovingAI convention).
    #[arg(long, value_name = "X,Y", value_parser = parse_cell, allow_hyphen_values = true, requires = "goal", conflicts_with = "scen")]
    pub start: Option<Cell>,
    /// Goal cell, column then row from the top.
    #[arg(long, value_name = "X,Y", value_parser = parse_cell, allow_hyphen_values = true, requires = "start", conflicts_with = "scen")]
    pub goal: Option<Cell>,
    /// A MovingAI .scen file: one query per line, with its optimal length.
    #[arg(long, value_name = "FILE")]
    pub scen: Option<PathBuf>,
    /// Run only the first N queries of the .scen file.
    #[arg(long, value_name = "N", requires = "scen")]
    pub limit: Option<usize>,
    /// Seed of the stochastic planners (the exact planners ignore it).
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// One JSON object per query, one per line.
    #[arg(long)]
    pub json: bool,
    /// Draw the map with the paths and explored cells (the paper's Figures 4-5)
    /// to FILE.svg or FILE.png (one query: its path; a .scen: its first query).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Parses `X,Y` into a cell.
fn parse_cell(s: &str) -> std::result::Result<Cell, String> {
    let expected = "expected X,Y with an integer column and row, for example 3,7";
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("{s:?} has no comma, {expected}"))?;
    let x: i32 = x.trim().parse().map_err(|_| {
        format!(
            "column {x:?} is not an integer in [0, {}], {expected}",
            i32::MAX
        )
    })?;
    let y: i32 = y.trim().parse().map_err(|_| {
        format!(
            "row {y:?} is not an integer in [0, {}], {expected}",
            i32::MAX
        )
    })?;
    Ok(Cell::new(x, y))
}

/// One query: endpoints and, from a .scen file, its line and optimal length.
struct Query {
    start: Cell,
    goal: Cell,
    optimal: Option<f64>,
}

/// Runs `plan`: `Ok(true)` when every query found a path.
pub fn run(args: &PlanArgs) -> Result<bool> {
    let kind = args.planner;
    let planner = planner(kind, &PlannerParams::default())?;
    let grid = load_map(&args.map, &MapLoadOptions::default())?;

    let queries = queries_of(args, &grid)?;

    let mut out = super::Lines::new();
    let figure_format = figure_format_of(args, &grid)?;
    let mut figure_plan = None;
    let mut all_found = true;
    let (mut found, mut total_ms, mut worst_gap) = (0usize, 0.0f64, 0.0f64);
    for q in &queries {
        let t0 = Instant::now();
        let plan = planner.plan(&grid, q.start, q.goal, args.seed)?;
        let time_ms = t0.elapsed().as_secs_f64() * 1e3;
        if figure_format.is_some() && figure_plan.is_none() {
            figure_plan = Some(PlanResult {
                time_ms: Some(time_ms),
                optimal: q.optimal,
                ..PlanResult::from_plan(kind.name(), &plan, q.start, q.goal)
            });
        }
        total_ms += time_ms;
        all_found &= plan.found;
        if plan.found {
            found += 1;
            if let Some(opt) = q.optimal {
                worst_gap = worst_gap.max((plan.length - opt).abs());
            }
        }
        out.line(&query_line(args.json, kind, q, &plan, time_ms)?)?;
    }
    if !args.json && args.scen.is_some() {
        out.line(&format!(
            "{} queries, {found} found, largest |length - optimal| {worst_gap:.2e}, total {total_ms:.1} ms",
            queries.len()
        ))?;
    }
    out.flush()?;
    if let (Some(path), Some(format), Some(plan)) = (&args.out, figure_format, figure_plan) {
        let figure = PlanFigure {
            title: String::new(),
            map: MapData::from_grid(&grid),
            plans: vec![plan],
        };
        write_output_file(path, &render_plan_map(&figure, format)?)?;
    }
    Ok(all_found)
}

/// The queries of `plan`: the `.scen` file's (its first `--limit`), or
/// `--start`/`--goal`; each checked on `grid`.
fn queries_of(args: &PlanArgs, grid: &Grid) -> Result<Vec<Query>> {
    let mut queries = Vec::new();
    if let Some(scen) = &args.scen {
        if args.limit == Some(0) {
            return Err(Error::out_of_range(
                "--limit",
                0.0,
                "an integer in [1, inf): the number of queries to run",
            ));
        }
        let entries = read_scen(scen)?;
        check_scen(&entries, grid, scen)?;
        for e in entries.iter().take(args.limit.unwrap_or(usize::MAX)) {
            check_endpoints(grid, e.start, e.goal)
                .map_err(|err| err.with_file(scen).with_line(e.line))?;
            queries.push(Query {
                start: e.start,
                goal: e.goal,
                optimal: Some(e.optimal),
            });
        }
    } else if let (Some(start), Some(goal)) = (args.start, args.goal) {
        check_endpoints(grid, start, goal).map_err(|err| err.with_file(&args.map))?;
        queries.push(Query {
            start,
            goal,
            optimal: None,
        });
    } else {
        return Err(Error::bad_input(
            "expected --start X,Y --goal X,Y or --scen FILE",
        ));
    }
    Ok(queries)
}

/// The figure format of `--out` (checked: writable, an SVG only for a map
/// small enough), `None` without `--out`.
fn figure_format_of(args: &PlanArgs, grid: &Grid) -> Result<Option<Format>> {
    Ok(match &args.out {
        None => None,
        Some(path) => {
            let format = figure_format(path)?;
            iaco_qdwa::io::check_output_file(path)?;
            let rects = iaco_qdwa::render::map::svg_cell_rects(grid, &[]);
            let most = iaco_qdwa::render::map::MAX_SVG_CELL_RUNS;
            if format == Format::Svg && rects > most {
                return Err(Error::bad_input(format!(
                    "the map's cells need {rects} rectangles in an SVG, more than {most}; \
                     expected a .png for this map"
                ))
                .with_field("--out"));
            }
            Some(format)
        }
    })
}

/// The output line of one query: its JSON record, or a line of text.
fn query_line(
    json: bool,
    kind: PlannerKind,
    q: &Query,
    plan: &iaco_qdwa::global::Plan,
    time_ms: f64,
) -> Result<String> {
    if json {
        let record = PlanRecord::of(kind, q.start, q.goal, plan, time_ms, q.optimal);
        serde_json::to_string(&record)
            .map_err(|e| Error::failed(format!("cannot encode the result as JSON: {e}")))
    } else {
        let opt = q
            .optimal
            .map(|o| format!(" (optimal {o:.6})"))
            .unwrap_or_default();
        Ok(if plan.found {
            format!(
                "{kind} {} -> {}: length {:.6}{opt}, {} turns, {} waypoints, {} cells explored, {time_ms:.3} ms",
                q.start,
                q.goal,
                plan.length,
                plan.turns,
                plan.path.len(),
                plan.explored.len()
            )
        } else {
            format!(
                "{kind} {} -> {}: no path{opt}, {} cells explored, {time_ms:.3} ms",
                q.start,
                q.goal,
                plan.explored.len()
            )
        })
    }
}

/// The figure format of `--out`, from its extension.
fn figure_format(path: &std::path::Path) -> Result<Format> {
    Format::from_path(path).ok_or_else(|| {
        Error::bad_input(format!(
            "{} has no .svg or .png extension, expected FILE.svg or FILE.png",
            path.display()
        ))
        .with_field("--out")
    })
}
