//! Convergence curves: the mean over runs as a line and a shaded band
//! (min-max, mean +- one standard deviation, or the 10 % to 90 % quantiles),
//! one colour per algorithm in one figure.
//!
//! `runs[r][i]` is the best path length run `r` found up to iteration
//! `i + 1`, or any per-iteration length (e.g. the best of iteration `i + 1`
//! alone); the y label says which. A run shorter than the longest keeps its
//! last value (a best-so-far curve stays flat once the run stops); a
//! non-finite value means the run had no path (yet) and is left out of that
//! iteration's statistics.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{
    self, DESC_PX, DrawError, Figure, Format, LegendEntry, Symbol, TICK_PX, TITLE_PX, TickAxis,
};
use super::map::{nice_step, tick_label, ticks};
use super::schema::{Band, ConvergenceSeries};
use crate::error::{Error, Result};

pub use crate::results::curves::{Curve, CurveStats};

/// Largest number of iterations drawn.
pub const MAX_ITERATIONS: usize = 1_000_000;

/// The y-axis label of [`render_convergence`].
pub const DEFAULT_Y_LABEL: &str = "best path length so far";

/// Quantile `q` in [0, 1] of `sorted` by nearest rank (the value at index
/// `round((n - 1) q)`); NaN when empty.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

/// The mean and band of `runs` per iteration. The mean sums the values in
/// ascending order.
pub fn curve_stats(runs: &[Vec<f64>], band: Band) -> CurveStats {
    let n = runs
        .iter()
        .map(Vec::len)
        .max()
        .unwrap_or(0)
        .min(MAX_ITERATIONS);
    let mut s = CurveStats {
        iteration: Vec::new(),
        mean: Vec::new(),
        lower: Vec::new(),
        upper: Vec::new(),
    };
    let mut vals = Vec::with_capacity(runs.len());
    for i in 0..n {
        vals.clear();
        for r in runs {
            let v = if i < r.len() {
                r[i]
            } else {
                r.last().copied().unwrap_or(f64::NAN)
            };
            if v.is_finite() {
                vals.push(v);
            }
        }
        if vals.is_empty() {
            continue;
        }
        vals.sort_by(f64::total_cmp);
        let m = vals.iter().sum::<f64>() / vals.len() as f64;
        let (lo, hi) = match band {
            Band::MinMax => (vals[0], vals[vals.len() - 1]),
            Band::Std => {
                let sd = if vals.len() > 1 {
                    (vals.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (vals.len() - 1) as f64)
                        .sqrt()
                } else {
                    0.0
                };
                (m - sd, m + sd)
            }
            Band::P10P90 => (quantile(&vals, 0.1), quantile(&vals, 0.9)),
        };
        s.iteration.push((i + 1) as f64);
        s.mean.push(m);
        s.lower.push(lo);
        s.upper.push(hi);
    }
    s
}

struct ConvergenceFigure<'a> {
    title: String,
    x_label: &'a str,
    /// Where the x axis starts; `None`: at the smallest x.
    x_from: Option<f64>,
    y_label: &'a str,
    /// Per curve: its legend text.
    names: Vec<String>,
    stats: Vec<CurveStats>,
    /// The legend text of the bands.
    band_label: String,
}

const PLOT_W: u32 = 700;
const PLOT_H: u32 = 440;
const TITLE_H: u32 = 44;

impl ConvergenceFigure<'_> {
    fn legend(&self) -> Vec<LegendEntry> {
        let mut e: Vec<LegendEntry> = self
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                LegendEntry::new(
                    Symbol::Line(canvas::series_colour(i), 3, false),
                    name.clone(),
                )
            })
            .collect();
        e.push(LegendEntry::new(
            Symbol::Patch(RGBColor(200, 200, 200)),
            self.band_label.clone(),
        ));
        e
    }
}

/// The legend text of a band of runs.
fn band_label(band: Band) -> &'static str {
    match band {
        Band::MinMax => "band: min to max over runs",
        Band::Std => "band: mean +- 1 std",
        Band::P10P90 => "band: 10 % to 90 % quantile over runs",
    }
}

impl Figure for ConvergenceFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let (lw, lh) = canvas::legend_size(&self.legend());
        (
            PLOT_W + 110 + lw.max(0) as u32 + 20,
            TITLE_H + (PLOT_H + 80).max(lh.max(0) as u32 + 20),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = self.size();
        canvas::draw_title(root, &self.title, (w as i32 / 2, 10), TITLE_PX)?;
        let (_, body) = root.split_vertically(TITLE_H);
        let (area, _) = body.split_horizontally(PLOT_W + 110);
        let (area, _) = area.split_vertically(PLOT_H + 80);
        let x0 = self
            .stats
            .iter()
            .filter_map(|s| s.iteration.first().copied())
            .fold(f64::INFINITY, f64::min);
        let x0 = match self.x_from {
            Some(x) => x,
            None if x0.is_finite() => x0,
            None => 1.0,
        };
        let x1 = self
            .stats
            .iter()
            .filter_map(|s| s.iteration.last().copied())
            .fold(x0, f64::max);
        let lo = self
            .stats
            .iter()
            .flat_map(|s| s.lower.iter().copied())
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .stats
            .iter()
            .flat_map(|s| s.upper.iter().copied())
            .fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() && hi.is_finite() {
            let pad = ((hi - lo) * 0.06).max(0.5);
            (lo - pad, hi + pad)
        } else {
            (0.0, 1.0)
        };
        let x1 = x1.max(x0 + 1.0);
        let xstep = nice_step(x1 - x0, 10.0).max(1.0);
        let ystep = nice_step(hi - lo, 8.0);
        let mut chart = ChartBuilder::on(&area)
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(
                TickAxis::new(x0, x1, ticks(x0, x1, xstep)),
                TickAxis::new(lo, hi, ticks(lo, hi, ystep)),
            )?;
        let fx = move |v: &f64| tick_label(*v, xstep);
        let fy = move |v: &f64| tick_label(*v, ystep);
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(230, 230, 230))
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .label_style(canvas::font(TICK_PX))
            .axis_desc_style(canvas::font(DESC_PX))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        for (i, s) in self.stats.iter().enumerate() {
            let c = canvas::series_colour(i);
            if s.iteration.is_empty() {
                continue;
            }
            let mut poly: Vec<(f64, f64)> = s
                .iteration
                .iter()
                .copied()
                .zip(s.upper.iter().copied())
                .collect();
            poly.extend(
                s.iteration
                    .iter()
                    .copied()
                    .zip(s.lower.iter().copied())
                    .rev(),
            );
            chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.18).filled())))?;
        }
        for (i, s) in self.stats.iter().enumerate() {
            let c = canvas::series_colour(i);
            chart.draw_series(LineSeries::new(
                s.iteration.iter().copied().zip(s.mean.iter().copied()),
                c.stroke_width(3),
            ))?;
        }
        canvas::draw_legend(
            root,
            (PLOT_W as i32 + 110, TITLE_H as i32 + 14),
            &self.legend(),
        )?;
        Ok(())
    }
}

/// Convergence curves of several algorithms in one figure, the y axis
/// labelled [`DEFAULT_Y_LABEL`].
pub fn render_convergence(
    series: &[ConvergenceSeries],
    band: Band,
    title: &str,
    format: Format,
) -> Result<Vec<u8>> {
    render_convergence_labelled(series, band, title, DEFAULT_Y_LABEL, format)
}

/// Convergence curves of several algorithms in one figure, the y axis
/// labelled `y_label` (say what the runs' values are, e.g. the best length
/// of each iteration rather than the best so far).
pub fn render_convergence_labelled(
    series: &[ConvergenceSeries],
    band: Band,
    title: &str,
    y_label: &str,
    format: Format,
) -> Result<Vec<u8>> {
    // (An empty list is refused by `render_curve_stats`.)
    for (i, s) in series.iter().enumerate() {
        if s.runs.iter().all(|r| r.iter().all(|v| !v.is_finite())) {
            return Err(Error::bad_input(format!(
                "algorithm {:?} has no finite value in any run, expected best lengths",
                s.algorithm
            ))
            .with_field(format!("series[{i}].runs")));
        }
    }
    let curves: Vec<Curve> = series
        .iter()
        .map(|s| Curve {
            algorithm: s.algorithm.clone(),
            runs: s.runs.len(),
            stats: curve_stats(&s.runs, band),
        })
        .collect();
    render_curve_stats(&curves, band, title, y_label, format)
}

/// Convergence curves already reduced to their statistics, each with the
/// band `band`.
pub fn render_curve_stats(
    curves: &[Curve],
    band: Band,
    title: &str,
    y_label: &str,
    format: Format,
) -> Result<Vec<u8>> {
    if curves.is_empty() {
        return Err(
            Error::bad_input("no convergence series, expected at least one").with_field("series"),
        );
    }
    for c in curves {
        let (name, s) = (&c.algorithm, &c.stats);
        let field = || format!("series.{name}");
        if s.iteration.is_empty() {
            return Err(Error::bad_input(format!(
                "algorithm {name:?} has no finite value, expected best lengths"
            ))
            .with_field(field()));
        }
        if [s.mean.len(), s.lower.len(), s.upper.len()] != [s.iteration.len(); 3] {
            return Err(Error::bad_input(format!(
                "algorithm {name:?} has {} iterations, {} means, {} lower and {} upper band \
                 values, expected as many of each",
                s.iteration.len(),
                s.mean.len(),
                s.lower.len(),
                s.upper.len()
            ))
            .with_field(field()));
        }
        if s.iteration.len() > MAX_ITERATIONS {
            return Err(Error::bad_input(format!(
                "algorithm {name:?} has {} iterations, expected at most {MAX_ITERATIONS}",
                s.iteration.len()
            ))
            .with_field(field()));
        }
        let all = s
            .iteration
            .iter()
            .chain(&s.mean)
            .chain(&s.lower)
            .chain(&s.upper);
        if let Some(v) = all.copied().find(|v| !v.is_finite() || v.abs() > 1e12) {
            return Err(Error::bad_input(format!(
                "algorithm {name:?} has the value {}, expected finite lengths of at most 1e12",
                crate::error::number(v)
            ))
            .with_field(field()));
        }
    }
    let fig = ConvergenceFigure {
        title: if title.is_empty() {
            "convergence: best length per iteration".to_string()
        } else {
            title.to_string()
        },
        y_label: if y_label.is_empty() {
            DEFAULT_Y_LABEL
        } else {
            y_label
        },
        x_label: "iteration",
        x_from: Some(1.0),
        names: curves
            .iter()
            .map(|c| format!("{} (mean of {} runs)", c.algorithm, c.runs))
            .collect(),
        stats: curves.iter().map(|c| c.stats.clone()).collect(),
        band_label: band_label(band).to_string(),
    };
    canvas::render(&fig, format)
}

/// One labelled line of [`render_lines`]; `stats.iteration` holds its x
/// values.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// The legend text.
    pub label: String,
    /// Per x: the value and its band.
    pub stats: CurveStats,
}

/// Lines with shaded bands in one figure, drawn as the convergence curves
/// are but over any x: the x axis labelled `x_label` from the smallest x,
/// the bands' legend `band_label` (say what they are, for example a
/// confidence interval).
pub fn render_lines(
    lines: &[Line],
    title: &str,
    x_label: &str,
    y_label: &str,
    band_label: &str,
    format: Format,
) -> Result<Vec<u8>> {
    if lines.is_empty() {
        return Err(Error::bad_input("no lines, expected at least one").with_field("lines"));
    }
    for l in lines {
        let s = &l.stats;
        let n = s.iteration.len();
        let all = || {
            s.iteration
                .iter()
                .chain(&s.mean)
                .chain(&s.lower)
                .chain(&s.upper)
        };
        if n == 0
            || [s.mean.len(), s.lower.len(), s.upper.len()] != [n; 3]
            || n > MAX_ITERATIONS
            || all().any(|v| !v.is_finite() || v.abs() > 1e12)
        {
            return Err(Error::bad_input(format!(
                "line {:?} has {n} x values, {} values, {} lower and {} upper band values, \
                 expected as many of each (1 to {MAX_ITERATIONS}), finite and at most 1e12",
                l.label,
                s.mean.len(),
                s.lower.len(),
                s.upper.len()
            ))
            .with_field(format!("lines.{}", l.label)));
        }
    }
    let fig = ConvergenceFigure {
        title: title.to_string(),
        x_label,
        x_from: None,
        y_label,
        names: lines.iter().map(|l| l.label.clone()).collect(),
        stats: lines.iter().map(|l| l.stats.clone()).collect(),
        band_label: band_label.to_string(),
    };
    canvas::render(&fig, format)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_take_any_x_and_refuse_what_they_cannot_draw() {
        let line = |x: Vec<f64>, y: Vec<f64>| Line {
            label: "a".to_string(),
            stats: CurveStats {
                iteration: x,
                lower: y.iter().map(|v| v - 1.0).collect(),
                upper: y.iter().map(|v| v + 1.0).collect(),
                mean: y,
            },
        };
        let svg = render_lines(
            &[line(vec![3.0, 4.0, 5.0], vec![10.0, 50.0, 90.0])],
            "t",
            "range, m",
            "rate, %",
            "band: interval",
            Format::Svg,
        )
        .unwrap();
        let svg = String::from_utf8(svg).unwrap();
        assert!(svg.contains("range, m") && svg.contains("band: interval"));
        let draw = |lines: &[Line]| render_lines(lines, "t", "x", "y", "b", Format::Svg);
        assert!(draw(&[]).is_err());
        assert!(draw(&[line(vec![], vec![])]).is_err());
        assert!(draw(&[line(vec![1.0, 2.0], vec![1.0])]).is_err());
        assert!(draw(&[line(vec![1.0], vec![f64::NAN])]).is_err());
    }

    #[test]
    fn stats_carry_forward_and_skip_unfound() {
        let runs = vec![vec![f64::NAN, 10.0, 8.0], vec![12.0, 9.0]];
        let s = curve_stats(&runs, Band::MinMax);
        assert_eq!(s.iteration, vec![1.0, 2.0, 3.0]);
        assert_eq!(s.mean, vec![12.0, 9.5, 8.5]);
        assert_eq!(s.lower, vec![12.0, 9.0, 8.0]);
        assert_eq!(s.upper, vec![12.0, 10.0, 9.0]);
        let s = curve_stats(&runs, Band::Std);
        let sd = (0.5f64).sqrt();
        assert!((s.upper[1] - (9.5 + sd)).abs() < 1e-12);
        assert!((s.lower[1] - (9.5 - sd)).abs() < 1e-12);
        assert!(curve_stats(&[], Band::Std).mean.is_empty());
    }

    #[test]
    fn quantile_band_takes_the_nearest_rank() {
        // Eleven runs 0..=10 at one iteration, given out of order, one unfound.
        let mut runs: Vec<Vec<f64>> = (0..=10).rev().map(|v| vec![f64::from(v)]).collect();
        runs.push(vec![f64::INFINITY]);
        let s = curve_stats(&runs, Band::P10P90);
        assert_eq!((s.lower[0], s.mean[0], s.upper[0]), (1.0, 5.0, 9.0));
        // Four values: ranks round((4 - 1) * 0.1) = 0 and round(2.7) = 3.
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.1), 1.0);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.9), 4.0);
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn mean_does_not_depend_on_the_order_of_runs() {
        // Summed in input order the permutations differ: (1e16 + 1) - 1e16
        // = 0 but (1e16 - 1e16) + 1 = 1.
        let vals = [1e16, 1.0, -1e16];
        let perms = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        let means: Vec<f64> = perms
            .iter()
            .map(|p| {
                let runs: Vec<Vec<f64>> = p.iter().map(|&k| vec![vals[k]]).collect();
                curve_stats(&runs, Band::P10P90).mean[0]
            })
            .collect();
        for m in &means {
            assert_eq!(m.to_bits(), means[0].to_bits(), "{means:?}");
        }
    }
}
