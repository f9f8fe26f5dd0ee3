//! What every figure shares: the output formats, the embedded font, PNG
//! encoding, the palette, markers and the legend panel.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{Error, Result};

/// The format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics (text as `<text>` elements, font family `sans-serif`).
    Svg,
    /// A PNG bitmap, text drawn with the embedded DejaVu Sans font.
    Png,
}

impl Format {
    /// The format of a file name's extension (`.svg`, `.png`), if it is one.
    pub fn from_path(path: &std::path::Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "svg" => Some(Format::Svg),
            "png" => Some(Format::Png),
            _ => None,
        }
    }
}

/// DejaVu Sans (Bitstream Vera licence, see `assets/fonts/DejaVuSans-LICENSE.txt`):
/// embedded so PNG text renders the same on a machine without any system font.
pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The font family every figure uses; SVG viewers substitute their own sans-serif.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the embedded font with plotters once.
fn ensure_font() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT_BYTES).is_ok()
            && plotters::style::register_font(FAMILY, FontStyle::Bold, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(Error::failed("the embedded font could not be loaded"))
    }
}

/// The error type of drawing code (any backend's error, boxed).
pub(crate) type DrawError = Box<dyn std::error::Error + Send + Sync>;

/// A figure: its size in pixels and how to draw it on any plotters backend.
pub(crate) trait Figure {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static;
}

/// Largest canvas side, pixels.
pub(crate) const MAX_SIDE: u32 = 8000;

/// Draws `fig` as SVG text or PNG bytes.
pub(crate) fn render<F: Figure>(fig: &F, format: Format) -> Result<Vec<u8>> {
    ensure_font()?;
    let (w, h) = fig.size();
    let (w, h) = (w.clamp(16, MAX_SIDE), h.clamp(16, MAX_SIDE));
    let fail = |e: DrawError| Error::failed(format!("cannot draw the figure: {e}"));
    match format {
        Format::Svg => {
            let mut s = String::new();
            {
                let root = SVGBackend::with_string(&mut s, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(|e| fail(e.into()))?;
                fig.draw(&root).map_err(fail)?;
                root.present().map_err(|e| fail(e.into()))?;
            }
            Ok(s.into_bytes())
        }
        Format::Png => {
            let mut buf = vec![255u8; (w as usize) * (h as usize) * 3];
            {
                let root = super::text::GlyphBackend(BitMapBackend::with_buffer(&mut buf, (w, h)))
                    .into_drawing_area();
                root.fill(&WHITE).map_err(|e| fail(e.into()))?;
                fig.draw(&root).map_err(fail)?;
                root.present().map_err(|e| fail(e.into()))?;
            }
            encode_png(&buf, w, h)
        }
    }
}

/// Encodes 8-bit RGB pixels as a PNG file.
pub(crate) fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    let fail = |e: png::EncodingError| Error::failed(format!("cannot encode PNG: {e}"));
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(fail)?;
        writer.write_image_data(rgb).map_err(fail)?;
        writer.finish().map_err(fail)?;
    }
    Ok(out)
}

/// Colours of the series (algorithms), distinguishable in colour and in grey.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(100, 100, 100), // grey
    RGBColor(0, 0, 0),       // black
];

/// The palette colour of series `i`.
pub(crate) fn series_colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Font sizes, pixels.
pub(crate) const TITLE_PX: f64 = 20.0;
/// Axis tick labels.
pub(crate) const TICK_PX: f64 = 15.0;
/// Axis descriptions.
pub(crate) const DESC_PX: f64 = 16.0;
/// Legend entries.
pub(crate) const LEGEND_PX: f64 = 15.0;

/// A text style of the figures' family.
pub(crate) fn font(px: f64) -> TextStyle<'static> {
    (FAMILY, px).into_font().color(&BLACK)
}

/// A point marker drawn in pixel coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Marker {
    /// A circle; `filled` or an outline.
    Circle { filled: bool },
    /// An upward triangle.
    Triangle,
    /// A five-pointed star.
    Star,
    /// A diamond outline.
    Diamond,
    /// A diagonal cross.
    Cross,
}

/// Draws `marker` of half-size `r` pixels centred on `(px, py)` of `area`.
pub(crate) fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (px, py): (i32, i32),
    marker: Marker,
    r: i32,
    colour: RGBColor,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let outline = BLACK.stroke_width(1);
    match marker {
        Marker::Circle { filled } => {
            if filled {
                area.draw(&Circle::new((px, py), r, colour.filled()))?;
                area.draw(&Circle::new((px, py), r, outline))?;
            } else {
                area.draw(&Circle::new((px, py), r, colour.stroke_width(2)))?;
            }
        }
        Marker::Triangle => {
            let pts = vec![
                (px, py - r),
                (px + r, py + r * 3 / 4),
                (px - r, py + r * 3 / 4),
            ];
            area.draw(&Polygon::new(pts.clone(), colour.filled()))?;
            let mut closed = pts;
            closed.push((px, py - r));
            area.draw(&PathElement::new(closed, outline))?;
        }
        Marker::Star => {
            let mut pts = Vec::with_capacity(11);
            for i in 0..10 {
                let a = std::f64::consts::PI * (i as f64) / 5.0 - std::f64::consts::FRAC_PI_2;
                let rr = if i % 2 == 0 {
                    r as f64
                } else {
                    r as f64 * 0.45
                };
                pts.push((
                    px + (rr * a.cos()).round() as i32,
                    py + (rr * a.sin()).round() as i32,
                ));
            }
            area.draw(&Polygon::new(pts.clone(), colour.filled()))?;
            pts.push(pts[0]);
            area.draw(&PathElement::new(pts, outline))?;
        }
        Marker::Diamond => {
            let pts = vec![
                (px, py - r),
                (px + r, py),
                (px, py + r),
                (px - r, py),
                (px, py - r),
            ];
            area.draw(&PathElement::new(pts, colour.stroke_width(2)))?;
        }
        Marker::Cross => {
            let s = colour.stroke_width(3);
            area.draw(&PathElement::new(
                vec![(px - r, py - r), (px + r, py + r)],
                s,
            ))?;
            area.draw(&PathElement::new(
                vec![(px - r, py + r), (px + r, py - r)],
                s,
            ))?;
        }
    }
    Ok(())
}

/// The symbol of a legend entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Symbol {
    /// A line sample: colour, width, dashed.
    Line(RGBColor, u32, bool),
    /// A filled patch with a thin outline.
    Patch(RGBColor),
    /// A marker with its colour.
    Mark(Marker, RGBColor),
    /// A ring (an outline circle larger than a marker).
    Ring(RGBColor, bool),
}

/// One legend entry.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegendEntry {
    /// Its symbol.
    pub symbol: Symbol,
    /// Its text.
    pub label: String,
}

impl LegendEntry {
    /// An entry.
    pub fn new(symbol: Symbol, label: impl Into<String>) -> Self {
        LegendEntry {
            symbol,
            label: label.into(),
        }
    }
}

/// Height of one legend line, pixels.
pub(crate) const LEGEND_LINE: i32 = 24;
/// Width of the symbol column, pixels.
pub(crate) const LEGEND_SYMBOL: i32 = 34;

/// Width in pixels of `text` at em size `px` (the embedded font's metrics).
pub(crate) fn text_width(text: &str, px: f64) -> i32 {
    super::text::width(text, px)
        .unwrap_or(text.chars().count() as f64 * px * 0.6)
        .ceil() as i32
}

/// The pixel size of a legend of `entries` laid out in one column.
pub(crate) fn legend_size(entries: &[LegendEntry]) -> (i32, i32) {
    let w = entries
        .iter()
        .map(|e| text_width(&e.label, LEGEND_PX))
        .max()
        .unwrap_or(0);
    (
        LEGEND_SYMBOL + 8 + w + 16,
        entries.len() as i32 * LEGEND_LINE + 12,
    )
}

/// Draws a framed legend with its top-left corner at `(x, y)` of `area`.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    entries: &[LegendEntry],
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    if entries.is_empty() {
        return Ok(());
    }
    let (w, h) = legend_size(entries);
    area.draw(&Rectangle::new([(x, y), (x + w, y + h)], WHITE.filled()))?;
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))?;
    let style = font(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
    for (i, e) in entries.iter().enumerate() {
        let cy = y + 6 + LEGEND_LINE / 2 + i as i32 * LEGEND_LINE;
        let sx = x + 8;
        let mid = sx + LEGEND_SYMBOL / 2;
        match e.symbol {
            Symbol::Line(c, width, dashed) => {
                let s = c.stroke_width(width);
                if dashed {
                    for k in 0..3 {
                        let a = sx + k * 12;
                        area.draw(&PathElement::new(vec![(a, cy), (a + 7, cy)], s))?;
                    }
                } else {
                    area.draw(&PathElement::new(
                        vec![(sx, cy), (sx + LEGEND_SYMBOL, cy)],
                        s,
                    ))?;
                }
            }
            Symbol::Patch(c) => {
                let r = [(mid - 9, cy - 7), (mid + 9, cy + 7)];
                area.draw(&Rectangle::new(r, c.filled()))?;
                area.draw(&Rectangle::new(r, RGBColor(80, 80, 80).stroke_width(1)))?;
            }
            Symbol::Mark(m, c) => draw_marker(area, (mid, cy), m, 7, c)?,
            Symbol::Ring(c, dashed) => {
                if dashed {
                    draw_dashed_ring(area, (mid, cy), 9, c)?;
                } else {
                    area.draw(&Circle::new((mid, cy), 9, c.stroke_width(2)))?;
                }
            }
        }
        area.draw(&Text::new(
            e.label.clone(),
            (sx + LEGEND_SYMBOL + 8, cy),
            style.clone(),
        ))?;
    }
    Ok(())
}

/// A dashed circle in pixel coordinates (legend sample of the sensing range).
fn draw_dashed_ring<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (cx, cy): (i32, i32),
    r: i32,
    c: RGBColor,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    for k in 0..8 {
        let a0 = std::f64::consts::TAU * k as f64 / 8.0;
        let pts: Vec<(i32, i32)> = (0..=4)
            .map(|j| {
                let a = a0 + j as f64 * std::f64::consts::TAU / 8.0 * 0.6 / 4.0;
                (
                    cx + (r as f64 * a.cos()).round() as i32,
                    cy + (r as f64 * a.sin()).round() as i32,
                )
            })
            .collect();
        area.draw(&PathElement::new(pts, c.stroke_width(2)))?;
    }
    Ok(())
}

/// Draws `text` centred horizontally at `(cx, y)` (top) of `area`.
pub(crate) fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    (cx, y): (i32, i32),
    px: f64,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let style = font(px).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw(&Text::new(text.to_string(), (cx, y), style))?;
    Ok(())
}

/// A linear axis with ticks exactly where given (plotters' own f64 axis picks
/// its ticks itself).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TickAxis {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl TickAxis {
    /// An axis over `[lo, hi]` with ticks at `ticks`.
    pub fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        let hi = if hi > lo { hi } else { lo + 1.0 };
        TickAxis { lo, hi, ticks }
    }
}

impl plotters::coord::ranged1d::Ranged for TickAxis {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let f = (value - self.lo) / (self.hi - self.lo);
        let px = limit.0 as f64 + f * (limit.1 - limit.0) as f64;
        px.round().clamp(-1e9, 1e9) as i32
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, _hint: Hint) -> Vec<f64> {
        self.ticks.clone()
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// Splits a dashed polyline into dash segments of `dash` on, `gap` off (in the
/// points' units), so a dashed path is exact in SVG and PNG alike.
pub(crate) fn dashes(points: &[(f64, f64)], dash: f64, gap: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if points.len() < 2 || !(dash > 0.0 && gap > 0.0) {
        return out;
    }
    let period = dash + gap;
    let mut phase = 0.0; // distance into the current period
    let mut current: Vec<(f64, f64)> = vec![points[0]];
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        if len == 0.0 {
            continue;
        }
        let mut s = 0.0;
        while s < len {
            let on = phase < dash;
            let left = if on { dash - phase } else { period - phase };
            let step = left.min(len - s);
            s += step;
            phase += step;
            let f = s / len;
            let p = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
            if on {
                current.push(p);
            }
            if on && phase >= dash - 1e-12 {
                if current.len() >= 2 {
                    out.push(std::mem::take(&mut current));
                }
                current.clear();
            }
            if phase >= period - 1e-12 {
                phase = 0.0;
                current = vec![p];
            }
        }
    }
    if phase < dash && current.len() >= 2 {
        out.push(current);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dashes_cover_the_on_parts() {
        let d = dashes(&[(0.0, 0.0), (10.0, 0.0)], 2.0, 1.0);
        // On parts [0,2], [3,5], [6,8], [9,10].
        assert_eq!(d.len(), 4);
        assert!((d[0][0].0 - 0.0).abs() < 1e-9 && (d[0].last().unwrap().0 - 2.0).abs() < 1e-9);
        assert!((d[1][0].0 - 3.0).abs() < 1e-9 && (d[1].last().unwrap().0 - 5.0).abs() < 1e-9);
        assert!((d[3][0].0 - 9.0).abs() < 1e-9 && (d[3].last().unwrap().0 - 10.0).abs() < 1e-9);
        // A dash carries over a corner.
        let d = dashes(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], 1.5, 1.0);
        assert_eq!(d[0].len(), 3);
        assert!(dashes(&[(0.0, 0.0)], 1.0, 1.0).is_empty());
        assert!(dashes(&[(0.0, 0.0), (1.0, 1.0)], 0.0, 1.0).is_empty());
        assert!(dashes(&[(0.0, 0.0), (1.0, 1.0)], 1.0, 0.0).is_empty());
    }

    #[test]
    fn text_width_grows_with_text() {
        assert!(text_width("a long legend label", 15.0) > text_width("short", 15.0));
        assert!(text_width("short", 15.0) > 10);
    }
}
