//! `iaco-qdwa render INPUT.json --out FILE.(svg|png|html|csv) [--figure NAME]`:
//! a figure or the HTML replay of a saved run, or its data as CSV
//! ([`iaco_qdwa::render::csv`]).
//!
//! INPUT is told apart by its keys: a `navigate --json` run (`trace`), one or
//! more `plan --json` lines (`planner`), an experiment's `results.json`
//! (`tables`) or a convergence file (`series`). The default figure is the map
//! for runs and plans (the replay for an `.html` output), the bar chart for
//! results and the curves for a convergence file.

use std::path::PathBuf;

use iaco_qdwa::Error;
use iaco_qdwa::io::write_output_file;
use iaco_qdwa::io::{MapLoadOptions, load_map};
use iaco_qdwa::render::{
    self, Band, ConvergenceSeries, Format, MapData, PlanFigure, RenderInput, parse_input,
};

/// The figure to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FigureKind {
    /// The map with paths, trajectory and obstacles (runs and plans).
    Map,
    /// Speed, yaw rate and heading over time (runs).
    Speed,
    /// The animated HTML replay (runs; `.html` output).
    Replay,
    /// Convergence curves (a convergence file; or results.json: its `series.convergence`, else
    /// the curves `experiment static` keeps per map, `series.MAP-convergence`, `--table MAP`).
    Convergence,
    /// A bar chart of one metric of a results table.
    Bars,
}

/// The band of the convergence curves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BandArg {
    /// Smallest to largest run value.
    MinMax,
    /// Mean +- one standard deviation.
    Std,
    /// The 10 % to the 90 % quantile of the run values.
    #[value(name = "p10-p90")]
    P10P90,
}

/// Arguments of `render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The input: navigate --json run, plan --json lines, results.json or a convergence file.
    pub input: PathBuf,
    /// The file to write (replaced atomically): .svg, .png, .html, or .csv for
    /// the input's data (a run's trace, plan paths, convergence curves, result tables).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Which figure (default: map for runs and plans, replay for .html, bars for results).
    #[arg(long, value_enum)]
    pub figure: Option<FigureKind>,
    /// The map of plan results that do not carry one (.map or ROS .yaml).
    #[arg(long, value_name = "FILE")]
    pub map: Option<PathBuf>,
    /// Bars: the metric (default `length` when present, else the first one).
    #[arg(long, value_name = "NAME")]
    pub metric: Option<String>,
    /// Bars: the table id of results.json (default: the first table). Convergence of
    /// results.json: the map whose curves to draw (`static-simple`; default: the first).
    #[arg(long, value_name = "ID")]
    pub table: Option<String>,
    /// Speed: more runs to draw on the same axes (repeatable), one colour each.
    #[arg(long = "with", value_name = "RUN.json")]
    pub with: Vec<PathBuf>,
    /// Convergence: the shaded band (overrides the file's `band`).
    #[arg(long, value_enum)]
    pub band: Option<BandArg>,
}

/// The output kind of `--out`.
enum Output {
    Figure(Format),
    Html,
}

/// Whether `--out` names a CSV file.
fn is_csv(args: &RenderArgs) -> bool {
    args.out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
}

fn output_kind(args: &RenderArgs) -> Result<Output, Error> {
    if let Some(f) = Format::from_path(&args.out) {
        return Ok(Output::Figure(f));
    }
    let ext = args.out.extension().and_then(|e| e.to_str());
    let is = |name: &str| ext.is_some_and(|e| e.eq_ignore_ascii_case(name));
    if is("html") || is("htm") {
        Ok(Output::Html)
    } else {
        Err(Error::bad_input(format!(
            "{} has no known extension, expected .svg, .png, .html or .csv",
            args.out.display()
        ))
        .with_field("--out"))
    }
}

fn figure_mismatch(figure: FigureKind, input: &RenderInput, expected: &str) -> Error {
    Error::bad_input(format!(
        "figure {:?} cannot be drawn from {}, expected {expected}",
        format!("{figure:?}").to_lowercase(),
        input.kind()
    ))
    .with_field("--figure")
}

/// Runs `render`: `Ok(true)` when the file was written.
pub fn run(args: &RenderArgs) -> Result<bool, Error> {
    // None: a CSV of the input's data, not a figure.
    let out = (!is_csv(args)).then(|| output_kind(args)).transpose()?;
    iaco_qdwa::io::check_output_file(&args.out)?;
    let text = iaco_qdwa::io::read_text(&args.input)?;
    let input = parse_input(&text, &args.input)?;
    let Some(out) = out else {
        return write_csv(args, &input);
    };
    let figure = match (args.figure, &out, &input) {
        (Some(f), _, _) => f,
        (None, Output::Html, _) => FigureKind::Replay,
        (None, _, RenderInput::Run(_) | RenderInput::Plans(_)) => FigureKind::Map,
        (None, _, RenderInput::Results(_)) => FigureKind::Bars,
        (None, _, RenderInput::Convergence(_)) => FigureKind::Convergence,
    };
    check_options(args, figure, &input)?;
    let format = format_of(&out, figure)?;
    let bytes = draw(args, figure, format, &input)?;
    write_output_file(&args.out, &bytes)?;
    super::out(&format!(
        "wrote {} ({} of {}, {} bytes)\n",
        args.out.display(),
        format!("{figure:?}").to_lowercase(),
        input.kind(),
        bytes.len()
    ))?;
    Ok(true)
}

/// Refuses an option the figure does not read: a mistake worth saying.
fn check_options(args: &RenderArgs, figure: FigureKind, input: &RenderInput) -> Result<(), Error> {
    let figure_name = format!("{figure:?}").to_lowercase();
    let unused = |given: bool, option: &str, applies: &str| -> Result<(), Error> {
        if given {
            return Err(Error::bad_input(format!(
                "applies to {applies} only, not to figure {figure_name}"
            ))
            .with_field(option.to_string()));
        }
        Ok(())
    };
    unused(
        args.metric.is_some() && figure != FigureKind::Bars,
        "--metric",
        "the bars of results",
    )?;
    // Convergence reads --table only from the curves an experiment keeps.
    let kept_curves =
        matches!(input, RenderInput::Results(r) if !r.series.contains_key("convergence"));
    unused(
        args.table.is_some()
            && !(figure == FigureKind::Bars || figure == FigureKind::Convergence && kept_curves),
        "--table",
        "the bars of results and the convergence curves an experiment keeps",
    )?;
    unused(
        !args.with.is_empty() && figure != FigureKind::Speed,
        "--with",
        "the speed figure (--figure speed)",
    )?;
    unused(
        args.band.is_some() && figure != FigureKind::Convergence,
        "--band",
        "convergence curves",
    )?;
    unused(
        args.map.is_some() && !matches!(input, RenderInput::Plans(_)),
        "--map",
        "plan results (plan --json lines)",
    )
}

/// The image format of `out` for `figure` (`None`: the HTML replay).
fn format_of(out: &Output, figure: FigureKind) -> Result<Option<Format>, Error> {
    match (out, figure) {
        (Output::Html, FigureKind::Replay) => Ok(None),
        (Output::Figure(f), FigureKind::Replay) => Err(Error::bad_input(format!(
            "the replay is an HTML page, not a .{} file; expected --out FILE.html",
            if *f == Format::Svg { "svg" } else { "png" }
        ))
        .with_field("--out")),
        (Output::Html, other) => Err(Error::bad_input(format!(
            "an .html file is the replay only; expected .svg or .png for figure {}",
            format!("{other:?}").to_lowercase()
        ))
        .with_field("--out")),
        (Output::Figure(f), _) => Ok(Some(*f)),
    }
}

/// The bytes of `figure` drawn from `input`.
fn draw(
    args: &RenderArgs,
    figure: FigureKind,
    format: Option<Format>,
    input: &RenderInput,
) -> Result<Vec<u8>, Error> {
    let at_input = |e: Error| e.with_file(&args.input);
    Ok(match (figure, input) {
        (FigureKind::Replay, RenderInput::Run(run)) => {
            render::replay_html(run).map_err(at_input)?.into_bytes()
        }
        (FigureKind::Map, RenderInput::Run(run)) => {
            render::render_run_map(run, fmt(format)).map_err(at_input)?
        }
        (FigureKind::Speed, RenderInput::Run(run)) => {
            run.validate().map_err(at_input)?;
            let runs = speed_runs(args, run)?;
            render::render_speed_compare(&runs, fmt(format)).map_err(at_input)?
        }
        (FigureKind::Map, RenderInput::Plans(plans)) => {
            let fig = plan_figure(args, plans)?;
            render::render_plan_map(&fig, fmt(format)).map_err(at_input)?
        }
        (FigureKind::Bars, RenderInput::Results(results)) => {
            let table = bars_table(args, results)?;
            let metric = match &args.metric {
                Some(m) => m.clone(),
                None => default_metric(table),
            };
            render::render_bars(table, &metric, fmt(format)).map_err(at_input)?
        }
        (FigureKind::Convergence, RenderInput::Convergence(c)) => {
            let band = args.band.map_or(c.band, band_of);
            render::render_convergence(&c.series, band, &c.title, fmt(format)).map_err(at_input)?
        }
        (FigureKind::Convergence, RenderInput::Results(results))
            if !results.series.contains_key("convergence") =>
        {
            kept_convergence(args, results, fmt(format))?
        }
        (FigureKind::Convergence, RenderInput::Results(results)) => {
            series_convergence(args, results, fmt(format))?
        }
        (f, input) => {
            let expected = match f {
                FigureKind::Map => "a navigation run or plan results",
                FigureKind::Speed | FigureKind::Replay => "a navigation run",
                FigureKind::Bars => "experiment results",
                FigureKind::Convergence => "a convergence file or experiment results",
            };
            return Err(figure_mismatch(f, input, expected));
        }
    })
}

/// The runs of the speed figure: `run`, then every `--with` run, each checked.
fn speed_runs(args: &RenderArgs, run: &render::RunFile) -> Result<Vec<render::RunFile>, Error> {
    let mut runs = vec![run.clone()];
    for path in &args.with {
        let text = iaco_qdwa::io::read_text(path)?;
        match parse_input(&text, path)? {
            RenderInput::Run(r) => {
                r.validate().map_err(|e| e.with_file(path))?;
                runs.push(*r);
            }
            other => {
                return Err(Error::bad_input(format!(
                    "{} given to --with, expected a navigation run",
                    other.kind()
                ))
                .with_file(path)
                .with_field("--with"));
            }
        }
    }
    Ok(runs)
}

/// The table of the bars: `--table`, else the first.
fn bars_table<'a>(
    args: &RenderArgs,
    results: &'a iaco_qdwa::results::Results,
) -> Result<&'a iaco_qdwa::results::Table, Error> {
    match &args.table {
        Some(id) => results.tables.iter().find(|t| &t.id == id).ok_or_else(|| {
            let ids: Vec<&str> = results.tables.iter().map(|t| t.id.as_str()).collect();
            Error::bad_input(format!(
                "no table {id:?} in the results, expected one of: {}",
                ids.join(", ")
            ))
            .with_field("--table")
        }),
        None => results.tables.first().ok_or_else(|| {
            Error::bad_input("the results hold no table, expected at least one")
                .with_file(&args.input)
                .with_field("tables")
        }),
    }
}

/// The convergence curves an experiment keeps (`series.MAP-convergence`,
/// [`iaco_qdwa::results::curves::kept_curves`]), with their 10-90 % band.
fn kept_convergence(
    args: &RenderArgs,
    results: &iaco_qdwa::results::Results,
    format: Format,
) -> Result<Vec<u8>, Error> {
    use iaco_qdwa::results::curves::{CONVERGENCE_Y_LABEL, kept_curves};
    let at_input = |e: Error| e.with_file(&args.input);
    let (title, curves) = kept_curves(results, args.table.as_deref()).map_err(at_input)?;
    if args.band.is_some_and(|b| b != BandArg::P10P90) {
        return Err(Error::bad_input(
            "the results keep the 10-90 % band only, expected --band p10-p90 or none",
        )
        .with_field("--band"));
    }
    render::convergence::render_curve_stats(
        &curves,
        Band::P10P90,
        &title,
        CONVERGENCE_Y_LABEL,
        format,
    )
    .map_err(at_input)
}

/// The convergence runs of `series.convergence`, with the band of `--band`.
fn series_convergence(
    args: &RenderArgs,
    results: &iaco_qdwa::results::Results,
    format: Format,
) -> Result<Vec<u8>, Error> {
    let value = &results.series["convergence"];
    let series: Vec<ConvergenceSeries> = serde_json::from_value(value.clone()).map_err(|e| {
        Error::bad_input(format!(
            "{e}, expected [{{\"algorithm\": NAME, \"runs\": [[best length per iteration]]}}]"
        ))
        .with_file(&args.input)
        .with_field("series.convergence")
    })?;
    let title = format!("{} experiment: convergence", results.experiment);
    render::render_convergence(
        &series,
        args.band.map_or(Band::MinMax, band_of),
        &title,
        format,
    )
    .map_err(|e| e.with_file(&args.input))
}

/// `--out FILE.csv`: the input's data as CSV; the figure options do not apply.
fn write_csv(args: &RenderArgs, input: &RenderInput) -> Result<bool, Error> {
    for (given, option) in [
        (args.figure.is_some(), "--figure"),
        (args.metric.is_some(), "--metric"),
        (args.table.is_some(), "--table"),
        (!args.with.is_empty(), "--with"),
        (args.band.is_some(), "--band"),
        (args.map.is_some(), "--map"),
    ] {
        if given {
            return Err(Error::bad_input(
                "applies to figures only; a .csv output is the input's data, expected no figure option",
            )
            .with_field(option));
        }
    }
    let text = match input {
        RenderInput::Run(run) => render::csv::run_csv(run).map_err(|e| e.with_file(&args.input))?,
        RenderInput::Plans(plans) => render::csv::plans_csv(plans),
        RenderInput::Results(results) => render::csv::results_csv(results),
        RenderInput::Convergence(c) => render::csv::convergence_csv(&c.series),
    };
    write_output_file(&args.out, text.as_bytes())?;
    super::out(&format!(
        "wrote {} (CSV of {}, {} lines)\n",
        args.out.display(),
        input.kind(),
        text.lines().count()
    ))?;
    Ok(true)
}

fn fmt(format: Option<Format>) -> Format {
    format.unwrap_or(Format::Svg)
}

fn band_of(b: BandArg) -> Band {
    match b {
        BandArg::MinMax => Band::MinMax,
        BandArg::Std => Band::Std,
        BandArg::P10P90 => Band::P10P90,
    }
}

/// `length` when a row has it, else the first metric of any row.
fn default_metric(table: &iaco_qdwa::results::Table) -> String {
    if table.rows.iter().any(|r| r.metrics.contains_key("length")) {
        return "length".to_string();
    }
    table
        .rows
        .iter()
        .find_map(|r| r.metrics.keys().next().cloned())
        .unwrap_or_else(|| "length".to_string())
}

/// The plan figure: the plans on the map they carry, or on `--map`.
fn plan_figure(args: &RenderArgs, plans: &[render::PlanResult]) -> Result<PlanFigure, Error> {
    let map = match (&args.map, plans.iter().find_map(|p| p.map.clone())) {
        (Some(path), _) => MapData::from_grid(&load_map(path, &MapLoadOptions::default())?),
        (None, Some(m)) => m,
        (None, None) => {
            return Err(Error::bad_input(
                "the plan results carry no map, expected --map FILE (the map they were planned on)",
            )
            .with_file(&args.input)
            .with_field("--map"));
        }
    };
    Ok(PlanFigure {
        title: String::new(),
        map,
        plans: plans.to_vec(),
    })
}
