//! Speed, yaw rate and heading over time (the paper's Fig. 7): three stacked
//! panels sharing the time axis, with the steps in `avoid` mode (the local
//! planner in charge) shaded.
//!
//! The heading is unwrapped (no jumps of 2 pi where it crosses +-pi) so a
//! turn reads as one continuous curve.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{
    self, DESC_PX, DrawError, Figure, Format, LegendEntry, Symbol, TICK_PX, TITLE_PX, TickAxis,
};
use super::map::{nice_step, run_subtitle, tick_label, ticks};
use super::schema::RunFile;
use crate::error::{Error, Result};

/// Shade of the `avoid` spans.
const AVOID: RGBColor = RGBColor(255, 205, 150);
/// Colour of the curves.
const CURVE: RGBColor = RGBColor(0, 90, 200);

const WIDTH: u32 = 900;
const PANEL_H: u32 = 210;
const TITLE_H: u32 = 96;
const LEFT: u32 = 74;

/// The `avoid` spans of a trace as time intervals: entry `k >= 1` covers
/// `(t[k-1], t[k]]`, the command chosen in mode `mode[k]`.
pub fn avoid_spans(run: &RunFile) -> Vec<(f64, f64)> {
    let tr = &run.trace;
    let mut spans: Vec<(f64, f64)> = Vec::new();
    for k in 1..tr.len() {
        if !tr.is_avoid(k) {
            continue;
        }
        let (a, b) = (tr.t[k - 1], tr.t[k]);
        match spans.last_mut() {
            Some(last) if (last.1 - a).abs() < 1e-9 => last.1 = b,
            _ => spans.push((a, b)),
        }
    }
    // A one-entry trace that starts in avoid mode still shows.
    if tr.len() == 1 && tr.is_avoid(0) {
        spans.push((tr.t[0], tr.t[0] + tr.dt.max(1e-3)));
    }
    spans
}

/// Unwraps angles: adds multiples of 2 pi so consecutive values differ by at most pi.
pub fn unwrap_angles(theta: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(theta.len());
    let mut offset = 0.0;
    for (i, &a) in theta.iter().enumerate() {
        if i > 0 {
            let prev = theta[i - 1];
            let d = a - prev;
            if d > std::f64::consts::PI {
                offset -= std::f64::consts::TAU
                    * ((d + std::f64::consts::PI) / std::f64::consts::TAU).floor();
            } else if d < -std::f64::consts::PI {
                offset += std::f64::consts::TAU
                    * ((-d + std::f64::consts::PI) / std::f64::consts::TAU).floor();
            }
        }
        out.push(a + offset);
    }
    out
}

struct SpeedFigure<'a> {
    runs: Vec<&'a RunFile>,
    /// Unwrapped headings, one per run.
    theta: Vec<Vec<f64>>,
    /// `avoid` spans, shaded when there is one run.
    spans: Vec<(f64, f64)>,
}

impl SpeedFigure<'_> {
    fn colour(&self, i: usize) -> RGBColor {
        if self.runs.len() == 1 {
            CURVE
        } else {
            canvas::series_colour(i)
        }
    }

    fn label(&self, run: &RunFile) -> String {
        let name = format!(
            "{} + {}",
            if run.global.is_empty() {
                "?"
            } else {
                &run.global
            },
            if run.local.is_empty() {
                "?"
            } else {
                &run.local
            }
        );
        let same_scenario = self
            .runs
            .iter()
            .all(|r| r.scenario == self.runs[0].scenario);
        if self.runs.len() == 1 {
            "robot".to_string()
        } else if same_scenario {
            format!("{name}, seed {}", run.seed)
        } else {
            format!("{}: {name}, seed {}", run.scenario, run.seed)
        }
    }

    fn subtitle(&self) -> String {
        if self.runs.len() == 1 {
            run_subtitle(self.runs[0])
        } else {
            format!("{} runs on the same time axis", self.runs.len())
        }
    }
}

fn value_range(v: &[f64], floor_zero: bool) -> (f64, f64) {
    let mut lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let mut hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if floor_zero {
        lo = lo.min(0.0);
    }
    let span = (hi - lo).max(1e-3);
    if hi - lo < 1e-3 {
        lo -= 0.5;
        hi += 0.5;
    } else {
        lo -= 0.08 * span;
        hi += 0.08 * span;
    }
    if floor_zero && v.iter().all(|x| *x >= 0.0) {
        lo = lo.max(0.0);
    }
    (lo, hi)
}

impl Figure for SpeedFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (WIDTH, TITLE_H + 3 * PANEL_H + 30)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        let first = self.runs[0];
        let same_scenario = self.runs.iter().all(|r| r.scenario == first.scenario);
        let title = if first.scenario.is_empty() || !same_scenario {
            "speed and heading".to_string()
        } else {
            format!("{}: speed and heading", first.scenario)
        };
        canvas::draw_title(root, &title, (WIDTH as i32 / 2, 8), TITLE_PX)?;
        canvas::draw_title(
            root,
            &self.subtitle(),
            (WIDTH as i32 / 2, 36),
            DESC_PX - 1.0,
        )?;
        let mut legend: Vec<LegendEntry> = self
            .runs
            .iter()
            .enumerate()
            .map(|(i, r)| LegendEntry::new(Symbol::Line(self.colour(i), 2, false), self.label(r)))
            .collect();
        if !self.spans.is_empty() {
            legend.push(LegendEntry::new(
                Symbol::Patch(AVOID),
                "avoid mode (local planner in charge)",
            ));
        }
        draw_row_legend(root, (WIDTH as i32 - 24, 58), &legend)?;
        let (_, body) = root.split_vertically(TITLE_H);
        let panels = body.split_evenly((3, 1));
        let t0 = self
            .runs
            .iter()
            .filter_map(|r| r.trace.t.first().copied())
            .fold(f64::INFINITY, f64::min);
        let t0 = if t0.is_finite() { t0 } else { 0.0 };
        let t1 = self
            .runs
            .iter()
            .filter_map(|r| r.trace.t.last().copied())
            .fold(t0 + 1e-3, f64::max);
        let tstep = nice_step(t1 - t0, 10.0);
        let names = ["v (m/s)", "omega (rad/s)", "theta (rad)"];
        for (i, (panel, name)) in panels.iter().zip(names).enumerate() {
            let values = |k: usize| -> &[f64] {
                match i {
                    0 => &self.runs[k].trace.v,
                    1 => &self.runs[k].trace.omega,
                    _ => &self.theta[k],
                }
            };
            let all: Vec<f64> = (0..self.runs.len())
                .flat_map(|k| values(k).iter().copied())
                .collect();
            let (lo, hi) = value_range(&all, i == 0);
            let ystep = nice_step(hi - lo, 5.0);
            let last = i == 2;
            let mut chart = ChartBuilder::on(panel)
                .margin_left(10)
                .margin_right(24)
                .margin_top(8)
                .margin_bottom(if last { 4 } else { 8 })
                .x_label_area_size(if last { 46 } else { 22 })
                .y_label_area_size(LEFT)
                .build_cartesian_2d(
                    TickAxis::new(t0, t1, ticks(t0, t1, tstep)),
                    TickAxis::new(lo, hi, ticks(lo, hi, ystep)),
                )?;
            let fx = move |v: &f64| tick_label(*v, tstep);
            let fy = move |v: &f64| tick_label(*v, ystep);
            // Shading first, then the grid over it, then the curves.
            chart.draw_series(
                self.spans
                    .iter()
                    .map(|(a, b)| Rectangle::new([(*a, lo), (*b, hi)], AVOID.filled())),
            )?;
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(TRANSPARENT)
                .bold_line_style(RGBColor(200, 200, 200).mix(0.6))
                .y_desc(name)
                .label_style(canvas::font(TICK_PX))
                .axis_desc_style(canvas::font(DESC_PX))
                .x_label_formatter(&fx)
                .y_label_formatter(&fy);
            if last {
                mesh.x_desc("t (s)");
            }
            mesh.draw()?;
            // The zero line.
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(t0, 0.0_f64.clamp(lo, hi)), (t1, 0.0_f64.clamp(lo, hi))],
                RGBColor(150, 150, 150).stroke_width(1),
            )))?;
            for (k, run) in self.runs.iter().enumerate() {
                chart.draw_series(LineSeries::new(
                    run.trace.t.iter().copied().zip(values(k).iter().copied()),
                    self.colour(k).stroke_width(2),
                ))?;
            }
        }
        Ok(())
    }
}

/// A legend laid out in one row ending at `right`, its top at `y`.
pub(crate) fn draw_row_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (right, y): (i32, i32),
    entries: &[LegendEntry],
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let widths: Vec<i32> = entries
        .iter()
        .map(|e| canvas::legend_size(std::slice::from_ref(e)).0)
        .collect();
    let total: i32 = widths.iter().sum::<i32>() + 8 * (entries.len() as i32 - 1).max(0);
    let mut cx = right - total;
    for (e, w) in entries.iter().zip(widths) {
        canvas::draw_legend(root, (cx, y), std::slice::from_ref(e))?;
        cx += w + 8;
    }
    Ok(())
}

/// Speed, yaw rate and heading over time of a navigation run, with the
/// `avoid` spans shaded.
pub fn render_speed(run: &RunFile, format: Format) -> Result<Vec<u8>> {
    render_speed_compare(std::slice::from_ref(run), format)
}

/// Speed, yaw rate and heading of several runs on one time axis, one colour
/// per run (the paper's Fig. 7 compares DWA and QDWA this way). With one run
/// the `avoid` spans are shaded; with several they would overlap, so not.
pub fn render_speed_compare(runs: &[RunFile], format: Format) -> Result<Vec<u8>> {
    if runs.is_empty() {
        return Err(Error::bad_input("no run to draw, expected at least one"));
    }
    for (i, r) in runs.iter().enumerate() {
        r.validate().map_err(|e| {
            if runs.len() > 1 {
                e.in_section(&format!("runs[{i}]"))
            } else {
                e
            }
        })?;
    }
    let fig = SpeedFigure {
        runs: runs.iter().collect(),
        theta: runs.iter().map(|r| unwrap_angles(&r.trace.theta)).collect(),
        spans: if runs.len() == 1 {
            avoid_spans(&runs[0])
        } else {
            Vec::new()
        },
    };
    canvas::render(&fig, format)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_removes_jumps() {
        let pi = std::f64::consts::PI;
        let u = unwrap_angles(&[3.0, -3.0, -2.9, 3.1]);
        assert!((u[1] - (-3.0 + 2.0 * pi)).abs() < 1e-12);
        assert!((u[2] - (-2.9 + 2.0 * pi)).abs() < 1e-12);
        assert!((u[3] - 3.1).abs() < 1e-12);
        for w in u.windows(2) {
            assert!((w[1] - w[0]).abs() <= pi);
        }
        assert_eq!(unwrap_angles(&[0.1, 0.2]), vec![0.1, 0.2]);
    }
}
