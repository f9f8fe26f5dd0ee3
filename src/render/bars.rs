//! Bar charts of one metric of an experiment table across algorithms: the
//! mean as a bar, the 95% confidence interval of the mean as an error bar, and
//! the paper's value as a diamond where one survives.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::canvas::{
    self, DESC_PX, DrawError, Figure, Format, LegendEntry, Marker, Symbol, TICK_PX, TITLE_PX,
    TickAxis,
};
use super::map::{nice_step, tick_label, ticks};
use crate::error::{Error, Result};
use crate::results::Table;

/// The unit of a metric named in docs/design.md, for the axis label.
pub fn metric_unit(metric: &str) -> &'static str {
    match metric {
        "length" => "cells",
        "turns" => "turning points",
        "time_ms" | "compute_ms" => "ms",
        "iterations" => "iterations",
        "time_to_goal_s" => "s",
        "path_length_m" => "m",
        _ => "",
    }
}

/// The axis label of a metric: its name in words with its unit
/// (`time_to_goal_s` is "time to goal (s)"); an unknown metric as named.
pub fn metric_label(metric: &str) -> String {
    let words = match metric {
        "time_to_goal_s" => "time to goal",
        "path_length_m" => "path length",
        "compute_ms" => "compute time",
        "time_ms" => "planning time",
        "iterations" => "iterations to converge",
        "turns" => "turns",
        "length" => "length",
        other => return other.to_string(),
    };
    format!("{words} ({})", metric_unit(metric))
}

/// One bar.
#[derive(Debug, Clone, PartialEq)]
struct Bar {
    algorithm: String,
    /// `(mean, ci_lo, ci_hi)` when the metric is defined for the row.
    value: Option<(f64, f64, f64)>,
    paper: Option<f64>,
    n: usize,
}

struct BarFigure {
    title: String,
    subtitle: String,
    metric: String,
    bars: Vec<Bar>,
    /// Each bar's label says its `n` (the bars' counts differ); otherwise
    /// the subtitle says it once.
    label_n: bool,
}

const SLOT: u32 = 110;
const PLOT_H: u32 = 420;
const TITLE_H: u32 = 96;
const LEFT: u32 = 96;

impl BarFigure {
    fn legend(&self) -> Vec<LegendEntry> {
        let mut e = vec![
            LegendEntry::new(Symbol::Patch(canvas::series_colour(0)), "mean"),
            LegendEntry::new(Symbol::Line(BLACK, 2, false), "95% CI of the mean"),
        ];
        if self.bars.iter().any(|b| b.paper.is_some()) {
            e.push(LegendEntry::new(
                Symbol::Mark(Marker::Diamond, RGBColor(200, 0, 0)),
                "paper",
            ));
        }
        e
    }

    fn plot_w(&self) -> u32 {
        (SLOT * self.bars.len() as u32).max(420)
    }
}

impl Figure for BarFigure {
    fn size(&self) -> (u32, u32) {
        let text = canvas::text_width(&self.title, TITLE_PX)
            .max(canvas::text_width(&self.subtitle, DESC_PX - 1.0))
            .max(0) as u32
            + 40;
        ((self.plot_w() + LEFT + 40).max(text), TITLE_H + PLOT_H + 90)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = self.size();
        canvas::draw_title(root, &self.title, (w as i32 / 2, 8), TITLE_PX)?;
        canvas::draw_title(root, &self.subtitle, (w as i32 / 2, 36), DESC_PX - 1.0)?;
        super::timeseries::draw_row_legend(root, (w as i32 - 20, 60), &self.legend())?;
        let (_, body) = root.split_vertically(TITLE_H);
        let n = self.bars.len() as f64;
        let mut hi = 0.0f64;
        let mut lo = 0.0f64;
        for b in &self.bars {
            if let Some((m, l, h)) = b.value {
                hi = hi.max(m).max(h);
                lo = lo.min(m).min(l);
            }
            if let Some(p) = b.paper {
                hi = hi.max(p);
                lo = lo.min(p);
            }
        }
        if hi - lo <= 0.0 {
            hi = lo + 1.0;
        }
        let span = hi - lo;
        let (lo, hi) = (
            if lo < 0.0 { lo - 0.08 * span } else { 0.0 },
            hi + 0.1 * span,
        );
        let ystep = nice_step(hi - lo, 8.0);
        let mut chart = ChartBuilder::on(&body)
            .margin(14)
            .margin_right(24)
            .x_label_area_size(56)
            .y_label_area_size(LEFT)
            .build_cartesian_2d(
                TickAxis::new(
                    0.0,
                    n,
                    (0..self.bars.len()).map(|i| i as f64 + 0.5).collect(),
                ),
                TickAxis::new(lo, hi, ticks(lo, hi, ystep)),
            )?;
        let names: Vec<String> = self.bars.iter().map(|b| b.algorithm.clone()).collect();
        let fx = move |v: &f64| {
            let i = v.floor();
            if i >= 0.0 && (i as usize) < names.len() {
                names[i as usize].clone()
            } else {
                String::new()
            }
        };
        let fy = move |v: &f64| tick_label(*v, ystep);
        let ydesc = metric_label(&self.metric);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(230, 230, 230))
            .y_desc(ydesc)
            .x_desc("algorithm")
            .label_style(canvas::font(TICK_PX))
            .axis_desc_style(canvas::font(DESC_PX))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        let fill = canvas::series_colour(0);
        for (i, b) in self.bars.iter().enumerate() {
            let x = i as f64;
            match b.value {
                Some((m, l, h)) => {
                    let r = [(x + 0.2, 0.0f64.max(lo)), (x + 0.8, m)];
                    chart
                        .draw_series(std::iter::once(Rectangle::new(r, fill.mix(0.85).filled())))?;
                    chart.draw_series(std::iter::once(Rectangle::new(r, BLACK.stroke_width(1))))?;
                    let s = BLACK.stroke_width(2);
                    chart.draw_series([
                        PathElement::new(vec![(x + 0.5, l), (x + 0.5, h)], s),
                        PathElement::new(vec![(x + 0.4, l), (x + 0.6, l)], s),
                        PathElement::new(vec![(x + 0.4, h), (x + 0.6, h)], s),
                    ])?;
                    // Above the error bar and the paper's diamond, whichever is higher.
                    let top = b.paper.map_or(h.max(m), |p| p.max(h).max(m));
                    let (px, py) = chart.backend_coord(&(x + 0.5, top));
                    let lift = if b.paper.is_some_and(|p| p >= h.max(m)) {
                        10
                    } else {
                        0
                    };
                    let style =
                        canvas::font(TICK_PX - 2.0).pos(Pos::new(HPos::Center, VPos::Bottom));
                    let mut y = py - 6 - lift;
                    if self.label_n {
                        root.draw(&Text::new(format!("n={}", b.n), (px, y), style.clone()))?;
                        y -= (TICK_PX - 2.0) as i32 + 2;
                    }
                    root.draw(&Text::new(short(m), (px, y), style))?;
                }
                None => {
                    let (px, py) = chart.backend_coord(&(x + 0.5, 0.0f64.max(lo)));
                    root.draw(&Text::new(
                        "no data".to_string(),
                        (px, py - 6),
                        canvas::font(TICK_PX - 2.0).pos(Pos::new(HPos::Center, VPos::Bottom)),
                    ))?;
                }
            }
            if let Some(p) = b.paper {
                let c = chart.backend_coord(&(x + 0.5, p));
                canvas::draw_marker(root, c, Marker::Diamond, 8, RGBColor(200, 0, 0))?;
            }
        }
        Ok(())
    }
}

/// A number to 3 significant figures for a bar's label.
fn short(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else if v.abs() >= 10.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

/// A bar chart of `metric` across the rows of `table`, with 95% CI error bars.
pub fn render_bars(table: &Table, metric: &str, format: Format) -> Result<Vec<u8>> {
    if table.rows.is_empty() {
        return Err(Error::bad_input(format!(
            "table {:?} has no rows, expected one per algorithm",
            table.id
        ))
        .with_field("rows"));
    }
    if !table.rows.iter().any(|r| r.metrics.contains_key(metric)) {
        let mut names: Vec<&str> = table
            .rows
            .iter()
            .flat_map(|r| r.metrics.keys().map(String::as_str))
            .collect();
        names.sort_unstable();
        names.dedup();
        return Err(Error::bad_input(format!(
            "no row of table {:?} has metric {metric:?}, expected one of: {}",
            table.id,
            names.join(", ")
        ))
        .with_field("--metric"));
    }
    let bars = table
        .rows
        .iter()
        .map(|r| Bar {
            algorithm: r.algorithm.clone(),
            value: r
                .metrics
                .get(metric)
                .filter(|s| s.mean.is_finite())
                .map(|s| {
                    let lo = if s.ci95[0].is_finite() {
                        s.ci95[0]
                    } else {
                        s.mean
                    };
                    let hi = if s.ci95[1].is_finite() {
                        s.ci95[1]
                    } else {
                        s.mean
                    };
                    (s.mean, lo, hi)
                }),
            paper: r.paper.get(metric).copied().filter(|v| v.is_finite()),
            n: r.metrics.get(metric).map_or(0, |s| s.n),
        })
        .collect();
    let bars: Vec<Bar> = bars;
    let counts: std::collections::BTreeSet<usize> = bars
        .iter()
        .filter(|b| b.value.is_some())
        .map(|b| b.n)
        .collect();
    let label_n = counts.len() > 1;
    let runs = match counts.iter().next() {
        Some(n) if !label_n => format!(" ({n} per bar)"),
        _ => String::new(),
    };
    let fig = BarFigure {
        title: if table.title.is_empty() {
            table.id.clone()
        } else {
            table.title.clone()
        },
        subtitle: format!(
            "{metric} on scenario {}: mean and 95% CI over runs{runs}",
            table.scenario
        ),
        metric: metric.to_string(),
        bars,
        label_n,
    };
    canvas::render(&fig, format)
}
