//! The map figure (the paper's Figs. 4, 5, 8 and 9): the occupancy map with
//! blocked cells black, static obstacles unknown to the robot yellow, explored
//! cells grey, start and goal, the global path dashed, the executed trajectory
//! solid, moving obstacles with their tracks, the sensing range, a collision
//! marked with an X, and a legend beside the map. Axes are metres for a
//! navigation run and cells (rows counted from the top) for a plan; both axes
//! have the same scale.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{
    self, DESC_PX, DrawError, Figure, Format, LegendEntry, Marker, Symbol, TICK_PX, TITLE_PX,
    TickAxis,
};
use super::schema::{CheckedMap, ObstacleData, PlanFigure, RunFile};
use crate::error::Result;

/// Colour of blocked cells.
pub(crate) const BLOCKED: RGBColor = RGBColor(0, 0, 0);
/// Colour of static obstacle cells unknown to the robot.
pub(crate) const UNKNOWN: RGBColor = RGBColor(240, 190, 0);
/// Colour of explored cells.
pub(crate) const EXPLORED: RGBColor = RGBColor(205, 205, 205);
/// Colour of the global path.
pub(crate) const GLOBAL: RGBColor = RGBColor(220, 20, 20);
/// Colour of the executed trajectory.
pub(crate) const TRAJECTORY: RGBColor = RGBColor(0, 90, 200);
/// Colour of the routes planned again during a run.
pub(crate) const REPLANNED: RGBColor = RGBColor(230, 130, 0);
/// Colour of moving obstacles and their tracks.
pub(crate) const OBSTACLE: RGBColor = RGBColor(140, 40, 160);
/// Colour of unknown static circles.
pub(crate) const STATIC_CIRCLE: RGBColor = RGBColor(190, 140, 200);
/// Colour of the sensing range.
pub(crate) const SENSING: RGBColor = RGBColor(0, 150, 90);
/// Colour of the start marker.
pub(crate) const START: RGBColor = RGBColor(20, 170, 60);
/// Colour of the goal marker.
pub(crate) const GOAL: RGBColor = RGBColor(230, 40, 40);

/// Units of the axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Unit {
    /// World metres, y up.
    Metres,
    /// Cells, rows counted from the top (drawn top row up).
    Cells,
}

/// A polyline layer.
#[derive(Debug, Clone)]
struct PathLayer {
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    dashed: bool,
    label: String,
}

/// Everything the map figure draws, in scene coordinates (metres, or cells
/// with y flipped so the top row is at the top).
#[derive(Debug, Clone)]
struct Scene {
    title: String,
    subtitle: String,
    unit: Unit,
    /// Map height in cells (labels of the cell axis).
    rows: usize,
    bounds: (f64, f64, f64, f64),
    map: Option<CheckedMap>,
    unknown: Vec<[i64; 2]>,
    explored: Vec<[i64; 2]>,
    paths: Vec<PathLayer>,
    robot: Option<((f64, f64), f64, f64)>,
    obstacles: Vec<ObstacleData>,
    sensing_range: f64,
    sensing_at: Vec<(f64, f64)>,
    starts: Vec<(f64, f64)>,
    goals: Vec<(f64, f64)>,
    collision: Option<(f64, f64)>,
    /// Where recovery steps started (`recoveries` of a run).
    recoveries: Vec<(f64, f64)>,
}

/// Colour of the recovery markers.
const RECOVERY: RGBColor = RGBColor(122, 31, 162);

/// Longest side of the map's plotting area, pixels.
const LONG_SIDE: f64 = 720.0;
/// Shortest side of the plotting area, pixels (a strip of a map gets padding).
const SHORT_SIDE: f64 = 220.0;
const MARGIN: u32 = 14;
const Y_LABELS: u32 = 64;
const X_LABELS: u32 = 50;
const TITLE_H: u32 = 62;

/// Layout of a scene: scale and pixel sizes.
#[derive(Debug, Clone, Copy)]
struct Layout {
    bounds: (f64, f64, f64, f64),
    /// Pixels per scene unit.
    scale: f64,
    plot_w: u32,
    plot_h: u32,
    legend_w: u32,
    legend_h: u32,
}

impl Scene {
    fn legend(&self) -> Vec<LegendEntry> {
        let mut e = Vec::new();
        if self
            .map
            .as_ref()
            .is_some_and(|m| m.blocked.iter().any(|b| *b))
        {
            e.push(LegendEntry::new(
                Symbol::Patch(BLOCKED),
                "obstacle (known map)",
            ));
        }
        if !self.unknown.is_empty() {
            e.push(LegendEntry::new(
                Symbol::Patch(UNKNOWN),
                "unknown static obstacle",
            ));
        }
        if !self.explored.is_empty() {
            e.push(LegendEntry::new(Symbol::Patch(EXPLORED), "explored cell"));
        }
        for p in &self.paths {
            e.push(LegendEntry::new(
                Symbol::Line(p.colour, if p.dashed { 2 } else { 3 }, p.dashed),
                p.label.clone(),
            ));
        }
        if self.obstacles.iter().any(ObstacleData::moves) {
            e.push(LegendEntry::new(
                Symbol::Line(OBSTACLE, 2, false),
                "moving obstacle track",
            ));
            e.push(LegendEntry::new(
                Symbol::Ring(OBSTACLE, false),
                "moving obstacle at start",
            ));
            e.push(LegendEntry::new(
                Symbol::Mark(Marker::Circle { filled: true }, OBSTACLE),
                "moving obstacle at end",
            ));
        }
        if self.obstacles.iter().any(|o| !o.moves()) {
            e.push(LegendEntry::new(
                Symbol::Mark(Marker::Circle { filled: true }, STATIC_CIRCLE),
                "unknown static circle",
            ));
        }
        if !self.sensing_at.is_empty() && self.sensing_range > 0.0 {
            e.push(LegendEntry::new(
                Symbol::Ring(SENSING, true),
                format!("sensing range {} m", trim(self.sensing_range)),
            ));
        }
        if self.robot.is_some() {
            e.push(LegendEntry::new(
                Symbol::Ring(TRAJECTORY, false),
                "robot at end (heading)",
            ));
        }
        if !self.starts.is_empty() {
            e.push(LegendEntry::new(
                Symbol::Mark(Marker::Triangle, START),
                "start",
            ));
        }
        if !self.goals.is_empty() {
            e.push(LegendEntry::new(Symbol::Mark(Marker::Star, GOAL), "goal"));
        }
        if self.collision.is_some() {
            e.push(LegendEntry::new(
                Symbol::Mark(Marker::Cross, RGBColor(200, 0, 0)),
                "collision",
            ));
        }
        if !self.recoveries.is_empty() {
            e.push(LegendEntry::new(
                Symbol::Mark(Marker::Diamond, RECOVERY),
                format!("recovery ({} steps)", self.recoveries.len()),
            ));
        }
        e
    }

    fn layout(&self) -> Layout {
        let (mut x0, mut x1, mut y0, mut y1) = self.bounds;
        let (w, h) = ((x1 - x0).max(1e-9), (y1 - y0).max(1e-9));
        let scale = LONG_SIDE / w.max(h);
        // Pad the short side of a strip so the plot stays readable; the scale is kept.
        if w * scale < SHORT_SIDE {
            let pad = (SHORT_SIDE / scale - w) / 2.0;
            x0 -= pad;
            x1 += pad;
        }
        if h * scale < SHORT_SIDE {
            let pad = (SHORT_SIDE / scale - h) / 2.0;
            y0 -= pad;
            y1 += pad;
        }
        let plot_w = ((x1 - x0) * scale).round().max(1.0) as u32;
        let plot_h = ((y1 - y0) * scale).round().max(1.0) as u32;
        let (lw, lh) = canvas::legend_size(&self.legend());
        Layout {
            bounds: (x0, x1, y0, y1),
            scale,
            plot_w,
            plot_h,
            legend_w: lw.max(0) as u32,
            legend_h: lh.max(0) as u32,
        }
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `n` ticks over `span`.
pub(crate) fn nice_step(span: f64, n: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / n.max(1.0);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let k = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    k * p
}

/// Ticks at multiples of `step` within `[lo, hi]`.
pub(crate) fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let mut out = Vec::new();
    if !(step > 0.0 && lo.is_finite() && hi.is_finite()) {
        return out;
    }
    let mut k = (lo / step).ceil();
    while k * step <= hi + step * 1e-9 && out.len() < 1000 {
        out.push(k * step);
        k += 1.0;
    }
    out
}

/// Formats a tick value without float noise.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{:.*}", decimals, v);
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".to_string()
    } else {
        s
    }
}

/// The parts of a polyline inside `bounds` `(x0, x1, y0, y1)`: each segment
/// is cut where it crosses the edge (plotters would clamp outside points to
/// the edge instead, bending the line along it).
pub(crate) fn clip_polyline(
    points: &[(f64, f64)],
    bounds: (f64, f64, f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let (x0, x1, y0, y1) = bounds;
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    // Liang-Barsky: the part of segment a-b inside the box, if any.
    let clip = |a: (f64, f64), b: (f64, f64)| -> Option<((f64, f64), (f64, f64))> {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        (t0 <= t1).then_some((
            (a.0 + t0 * dx, a.1 + t0 * dy),
            (a.0 + t1 * dx, a.1 + t1 * dy),
        ))
    };
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        match clip(w[0], w[1]) {
            Some((a, b)) => {
                if current.is_empty() {
                    current.push(a);
                }
                current.push(b);
                if !inside(w[1]) {
                    out.push(std::mem::take(&mut current));
                }
            }
            None => {
                if current.len() >= 2 {
                    out.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() >= 2 {
        out.push(current);
    }
    out.retain(|p| p.len() >= 2);
    out
}

/// Points of a circle polygon in scene units.
fn circle_points((cx, cy): (f64, f64), r: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            (cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

/// Rectangles covering `cells` merged into horizontal runs, scene units.
fn cell_runs(map: &CheckedMap, pred: impl Fn(usize, usize) -> bool) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    let r = map.resolution;
    let [ox, oy] = map.origin;
    for y in 0..map.height {
        let bottom = oy + (map.height - 1 - y) as f64 * r;
        let mut x = 0;
        while x < map.width {
            if pred(x, y) {
                let start = x;
                while x < map.width && pred(x, y) {
                    x += 1;
                }
                out.push([
                    (ox + start as f64 * r, bottom),
                    (ox + x as f64 * r, bottom + r),
                ]);
            } else {
                x += 1;
            }
        }
    }
    out
}

impl Figure for Scene {
    fn size(&self) -> (u32, u32) {
        let l = self.layout();
        let chart_w = l.plot_w + 2 * MARGIN + Y_LABELS;
        let chart_h = l.plot_h + 2 * MARGIN + X_LABELS;
        let text = canvas::text_width(&self.title, TITLE_PX)
            .max(canvas::text_width(&self.subtitle, DESC_PX - 1.0))
            .max(0) as u32
            + 40;
        (
            (chart_w + l.legend_w + 16).max(text),
            TITLE_H + chart_h.max(l.legend_h + 2 * MARGIN),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        let l = self.layout();
        let (w, _) = self.size();
        canvas::draw_title(root, &self.title, (w as i32 / 2, 8), TITLE_PX)?;
        canvas::draw_title(root, &self.subtitle, (w as i32 / 2, 36), DESC_PX - 1.0)?;
        let chart_w = l.plot_w + 2 * MARGIN + Y_LABELS;
        let chart_h = l.plot_h + 2 * MARGIN + X_LABELS;
        let (_, body) = root.split_vertically(TITLE_H);
        let (chart_area, _) = body.split_horizontally(chart_w);
        let (chart_area, _) = chart_area.split_vertically(chart_h);
        let (x0, x1, y0, y1) = l.bounds;
        let step = nice_step((x1 - x0).max(y1 - y0), 8.0);
        let rows = self.rows as f64;
        let (xt, yt) = match self.unit {
            Unit::Metres => (ticks(x0, x1, step), ticks(y0, y1, step)),
            // Cell axis: ticks at round row numbers counted from the top.
            Unit::Cells => (
                ticks(x0, x1, step),
                ticks(rows - y1, rows - y0, step)
                    .into_iter()
                    .map(|r| rows - r)
                    .rev()
                    .collect(),
            ),
        };
        let mut chart = ChartBuilder::on(&chart_area)
            .margin(MARGIN)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(TickAxis::new(x0, x1, xt), TickAxis::new(y0, y1, yt))?;
        let unit = self.unit;
        let fx = move |v: &f64| tick_label(*v, step);
        let fy = move |v: &f64| match unit {
            Unit::Metres => tick_label(*v, step),
            Unit::Cells => tick_label(rows - *v, step),
        };
        let (xd, yd) = match self.unit {
            Unit::Metres => ("x (m)", "y (m)"),
            Unit::Cells => ("x (column)", "y (row from the top)"),
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(xd)
            .y_desc(yd)
            .label_style(canvas::font(TICK_PX))
            .axis_desc_style(canvas::font(DESC_PX))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;

        self.draw_cells(&mut chart)?;
        self.draw_obstacles(&mut chart, l.scale)?;
        self.draw_sensing(&mut chart, l.bounds, l.scale)?;
        self.draw_paths(&mut chart, l.scale)?;
        self.draw_robot(&mut chart, l.scale)?;
        let to_px = |p: (f64, f64)| chart.backend_coord(&p);
        for s in &self.starts {
            canvas::draw_marker(root, to_px(*s), Marker::Triangle, 9, START)?;
        }
        for g in &self.goals {
            canvas::draw_marker(root, to_px(*g), Marker::Star, 11, GOAL)?;
        }
        if let Some(c) = self.collision {
            canvas::draw_marker(root, to_px(c), Marker::Cross, 9, RGBColor(200, 0, 0))?;
        }
        for &r in &self.recoveries {
            canvas::draw_marker(root, to_px(r), Marker::Diamond, 7, RECOVERY)?;
        }
        canvas::draw_legend(
            root,
            (chart_w as i32 + 4, TITLE_H as i32 + MARGIN as i32),
            &self.legend(),
        )?;
        Ok(())
    }
}

/// The chart a map figure draws on: metres or cells on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<TickAxis, TickAxis>>;

impl Scene {
    /// Cells: explored, blocked, unknown, and the map's frame.
    fn draw_cells<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        // Cells: explored, blocked, unknown.
        if let Some(map) = &self.map {
            let explored = cell_set(map, &self.explored);
            chart.draw_series(
                cell_runs(map, |x, y| {
                    explored[y * map.width + x] && !map.is_blocked(x, y)
                })
                .into_iter()
                .map(|r| Rectangle::new(r, EXPLORED.filled())),
            )?;
            chart.draw_series(
                cell_runs(map, |x, y| map.is_blocked(x, y))
                    .into_iter()
                    .map(|r| Rectangle::new(r, BLOCKED.filled())),
            )?;
            let unknown = cell_set(map, &self.unknown);
            chart.draw_series(
                cell_runs(map, |x, y| unknown[y * map.width + x])
                    .into_iter()
                    .map(|r| Rectangle::new(r, UNKNOWN.filled())),
            )?;
            let r = map.resolution;
            let [ox, oy] = map.origin;
            let frame = [
                (ox, oy),
                (ox + map.width as f64 * r, oy + map.height as f64 * r),
            ];
            chart.draw_series(std::iter::once(Rectangle::new(
                frame,
                RGBColor(90, 90, 90).stroke_width(1),
            )))?;
        }
        Ok(())
    }

    /// Obstacles: track, start ring, end disc (`scale`: pixels per unit).
    fn draw_obstacles<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        scale: f64,
    ) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        // Obstacles: track, start ring, end disc.
        for o in &self.obstacles {
            let n = o.x.len().min(o.y.len());
            if n == 0 {
                continue;
            }
            let pts: Vec<(f64, f64)> = (0..n).map(|k| (o.x[k], o.y[k])).collect();
            let first = pts[0];
            let last = pts[n - 1];
            let radius = o.radius.max(2.5 / scale);
            if o.moves() {
                chart.draw_series(std::iter::once(PathElement::new(
                    pts,
                    OBSTACLE.mix(0.8).stroke_width(2),
                )))?;
                chart.draw_series(std::iter::once(PathElement::new(
                    circle_points(first, radius, 48),
                    OBSTACLE.stroke_width(2),
                )))?;
                chart.draw_series(std::iter::once(Polygon::new(
                    circle_points(last, radius, 48),
                    OBSTACLE.mix(0.85).filled(),
                )))?;
            } else {
                chart.draw_series(std::iter::once(Polygon::new(
                    circle_points(last, radius, 48),
                    STATIC_CIRCLE.filled(),
                )))?;
            }
        }
        Ok(())
    }

    /// The sensing range at a few instants, cut at the plot's `bounds`.
    fn draw_sensing<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        bounds: (f64, f64, f64, f64),
        scale: f64,
    ) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        // Sensing range at a few instants, cut at the plot's edge.
        if self.sensing_range > 0.0 {
            for c in &self.sensing_at {
                let circle = circle_points(*c, self.sensing_range, 96);
                let inside = clip_polyline(&circle, bounds);
                for d in inside
                    .iter()
                    .flat_map(|p| canvas::dashes(p, 6.0 / scale, 4.0 / scale))
                {
                    chart.draw_series(std::iter::once(PathElement::new(
                        d,
                        SENSING.stroke_width(2),
                    )))?;
                }
            }
        }
        Ok(())
    }

    /// The paths: dashed ones under solid ones.
    fn draw_paths<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        scale: f64,
    ) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        // Paths: dashed ones under solid ones.
        for p in self.paths.iter().filter(|p| p.dashed) {
            for d in canvas::dashes(&p.points, 10.0 / scale, 6.0 / scale) {
                chart.draw_series(std::iter::once(PathElement::new(
                    d,
                    p.colour.stroke_width(2),
                )))?;
            }
        }
        for p in self.paths.iter().filter(|p| !p.dashed) {
            chart.draw_series(std::iter::once(PathElement::new(
                p.points.clone(),
                p.colour.stroke_width(3),
            )))?;
        }
        Ok(())
    }

    /// The robot at the end, with its heading.
    fn draw_robot<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        scale: f64,
    ) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        // The robot at the end, with its heading.
        if let Some((c, r, theta)) = self.robot {
            let r = r.max(3.0 / scale);
            chart.draw_series(std::iter::once(PathElement::new(
                circle_points(c, r, 48),
                TRAJECTORY.stroke_width(2),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![
                    c,
                    (c.0 + 1.6 * r * theta.cos(), c.1 + 1.6 * r * theta.sin()),
                ],
                TRAJECTORY.stroke_width(2),
            )))?;
        }
        Ok(())
    }
}

/// A membership table of `cells` on `map` (cells off the map are ignored).
fn cell_set(map: &CheckedMap, cells: &[[i64; 2]]) -> Vec<bool> {
    marked_cells(map.width, map.height, cells.iter().map(|c| (c[0], c[1])))
}

/// A `w` x `h` row-major mask with the cells `(x, y)` of `cells` set
/// (those off the grid ignored).
fn marked_cells(w: usize, h: usize, cells: impl Iterator<Item = (i64, i64)>) -> Vec<bool> {
    let mut set = vec![false; w * h];
    for (x, y) in cells {
        if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
            set[y as usize * w + x as usize] = true;
        }
    }
    set
}

/// Grows `b` to hold `p`.
fn include(b: &mut Option<(f64, f64, f64, f64)>, p: (f64, f64)) {
    if !(p.0.is_finite() && p.1.is_finite()) {
        return;
    }
    *b = Some(match *b {
        None => (p.0, p.0, p.1, p.1),
        Some((x0, x1, y0, y1)) => (x0.min(p.0), x1.max(p.0), y0.min(p.1), y1.max(p.1)),
    });
}

/// The map extent, grown by whatever lies outside it plus a small margin.
fn scene_bounds(map: Option<&CheckedMap>, points: &[(f64, f64)], pad: f64) -> (f64, f64, f64, f64) {
    let mut inner = None;
    if let Some(m) = map {
        let [ox, oy] = m.origin;
        include(&mut inner, (ox, oy));
        include(
            &mut inner,
            (
                ox + m.width as f64 * m.resolution,
                oy + m.height as f64 * m.resolution,
            ),
        );
    }
    let mut all = inner;
    for p in points {
        include(&mut all, *p);
    }
    let (x0, x1, y0, y1) = all.unwrap_or((0.0, 1.0, 0.0, 1.0));
    match inner {
        Some((ix0, ix1, iy0, iy1)) if x0 >= ix0 && x1 <= ix1 && y0 >= iy0 && y1 <= iy1 => {
            (x0, x1, y0, y1)
        }
        _ => {
            let pad = if map.is_some() {
                pad
            } else {
                pad.max(0.05 * (x1 - x0).max(y1 - y0)).max(0.5)
            };
            (x0 - pad, x1 + pad, y0 - pad, y1 + pad)
        }
    }
}

/// The steps at which the sensing range is drawn: the first step of each of
/// the first three `avoid` spans, and the last step.
pub(crate) fn sensing_instants(run: &RunFile) -> Vec<usize> {
    let n = run.trace.len();
    let mut out = Vec::new();
    for k in 0..n {
        if run.trace.is_avoid(k) && (k == 0 || !run.trace.is_avoid(k - 1)) && out.len() < 3 {
            out.push(k);
        }
    }
    if n > 0 && !out.contains(&(n - 1)) {
        out.push(n - 1);
    }
    out
}

/// The subtitle of a run: planners, seed, outcome and the headline numbers.
pub(crate) fn run_subtitle(run: &RunFile) -> String {
    let mut s = format!(
        "{} + {}, seed {}: {}",
        if run.global.is_empty() {
            "?"
        } else {
            &run.global
        },
        if run.local.is_empty() {
            "?"
        } else {
            &run.local
        },
        run.seed,
        run.outcome.name()
    );
    if let Some(t) = run.time_to_goal_s {
        s.push_str(&format!(", {t:.1} s to goal"));
    }
    s.push_str(&format!(", travelled {:.2} m", run.path_length_m));
    if run.avoid == Some(crate::nav::AvoidPolicy::Yield) {
        s.push_str(" (yielding)");
    }
    s
}

fn run_scene(run: &RunFile) -> Result<Scene> {
    let map = run.validate()?;
    let traj: Vec<(f64, f64)> = run.trajectory().into_iter().map(|p| (p[0], p[1])).collect();
    let global: Vec<(f64, f64)> = run.global_path.iter().map(|p| (p[0], p[1])).collect();
    let mut unknown = run.unknown_cells.clone();
    if let Some(m) = &map {
        unknown.extend(m.unknown.iter().copied());
    }
    let sensing_range = run.sensing_range.unwrap_or(0.0);
    let sensing_at: Vec<(f64, f64)> = sensing_instants(run).into_iter().map(|k| traj[k]).collect();
    let n = run.trace.len();
    let end = traj[n - 1];
    let mut all: Vec<(f64, f64)> = traj.iter().chain(&global).copied().collect();
    for o in &run.obstacles {
        all.extend(o.x.iter().zip(&o.y).map(|(x, y)| (*x, *y)));
    }
    let start = run.start_point().map(|p| (p[0], p[1]));
    let goal = run.goal_point().map(|p| (p[0], p[1]));
    all.extend(start);
    all.extend(goal);
    let collision = run
        .collision
        .map(|p| (p[0], p[1]))
        .or_else(|| (run.outcome == crate::sim::Outcome::Collision).then_some(end));
    let mut paths = Vec::new();
    if global.len() >= 2 {
        paths.push(PathLayer {
            points: global,
            colour: GLOBAL,
            dashed: true,
            label: format!(
                "global path{} ({:.2} m)",
                match (run.global.is_empty(), run.plan_path.is_empty()) {
                    (true, _) => String::new(),
                    (false, true) => format!(", {}", run.global),
                    // The route tracked is made from the planner's path.
                    (false, false) => format!(", route from the {} plan", run.global),
                },
                run.global_path_length_m
            ),
        });
    }
    for r in run.replans.iter().take(MAX_REPLAN_LAYERS) {
        let pts: Vec<crate::grid::Point> = r
            .path
            .iter()
            .map(|p| crate::grid::Point::new(p[0], p[1]))
            .collect();
        let points: Vec<(f64, f64)> = pts.iter().map(|p| (p.x, p.y)).collect();
        all.extend(points.iter().copied());
        paths.push(PathLayer {
            points,
            colour: REPLANNED,
            dashed: true,
            label: format!(
                "route planned again at {:.1} s ({:.2} m)",
                r.t,
                crate::grid::polyline_length(&pts)
            ),
        });
    }
    paths.push(PathLayer {
        points: traj,
        colour: TRAJECTORY,
        dashed: false,
        label: format!("executed trajectory ({:.2} m)", run.path_length_m),
    });
    let pad = run.trace.robot_radius + 0.5;
    Ok(Scene {
        title: if run.scenario.is_empty() {
            "navigation run".to_string()
        } else {
            run.scenario.clone()
        },
        subtitle: run_subtitle(run),
        unit: Unit::Metres,
        rows: map.as_ref().map_or(0, |m| m.height),
        bounds: scene_bounds(map.as_ref(), &all, pad),
        map,
        unknown,
        explored: Vec::new(),
        paths,
        robot: Some((end, run.trace.robot_radius, run.trace.theta[n - 1])),
        obstacles: run.obstacles.clone(),
        sensing_range,
        sensing_at,
        starts: start.into_iter().collect(),
        goals: goal.into_iter().collect(),
        collision,
        recoveries: run
            .recoveries
            .iter()
            .filter(|r| r.step < n)
            .map(|r| (run.trace.x[r.step], run.trace.y[r.step]))
            .collect(),
    })
}

fn plan_scene(fig: &PlanFigure) -> Result<Scene> {
    let mut map = fig.map.validate("map")?;
    // Axes in cells: one unit per cell, the bottom-left corner at the origin.
    map.resolution = 1.0;
    map.origin = [0.0, 0.0];
    let h = map.height as f64;
    let to_scene = |p: [f64; 2]| (p[0] + 0.5, h - p[1] - 0.5);
    let mut explored = Vec::new();
    let mut paths = Vec::new();
    let mut starts: Vec<(f64, f64)> = Vec::new();
    let mut goals: Vec<(f64, f64)> = Vec::new();
    for (i, p) in fig.plans.iter().enumerate() {
        p.validate(i, &map)?;
        explored.extend(p.explored.iter().copied());
        let s = to_scene([p.start[0] as f64, p.start[1] as f64]);
        let g = to_scene([p.goal[0] as f64, p.goal[1] as f64]);
        if !starts.contains(&s) {
            starts.push(s);
        }
        if !goals.contains(&g) {
            goals.push(g);
        }
        let mut label = p.planner.clone();
        if !p.found {
            label.push_str(": no path");
        } else {
            if let Some(len) = p.length {
                label.push_str(&format!(", length {len:.2}"));
            }
            if let Some(t) = p.turns {
                label.push_str(&format!(", {t} turns"));
            }
        }
        let colour = if fig.plans.len() == 1 {
            GLOBAL
        } else {
            canvas::series_colour(i)
        };
        paths.push(PathLayer {
            points: p.path.iter().map(|q| to_scene(*q)).collect(),
            colour,
            // One plan: the paper's dashed red global path; several: solid lines to tell apart.
            dashed: fig.plans.len() == 1,
            label,
        });
    }
    let unknown = map.unknown.clone();
    let title = if !fig.title.is_empty() {
        fig.title.clone()
    } else {
        let names: Vec<&str> = fig.plans.iter().map(|p| p.planner.as_str()).collect();
        format!("global path: {}", names.join(", "))
    };
    let subtitle = match fig.plans.first() {
        Some(p) if fig.plans.len() == 1 || starts.len() == 1 => format!(
            "{} x {} cells, start ({}, {}), goal ({}, {}){}",
            map.width,
            map.height,
            p.start[0],
            p.start[1],
            p.goal[0],
            p.goal[1],
            p.optimal
                .map(|o| format!(", optimal length {o:.2}"))
                .unwrap_or_default()
        ),
        _ => format!(
            "{} x {} cells, {} queries",
            map.width,
            map.height,
            fig.plans.len()
        ),
    };
    let bounds = (0.0, map.width as f64, 0.0, h);
    Ok(Scene {
        title,
        subtitle,
        unit: Unit::Cells,
        rows: map.height,
        bounds,
        map: Some(map),
        unknown,
        explored,
        paths,
        robot: None,
        obstacles: Vec::new(),
        sensing_range: 0.0,
        sensing_at: Vec::new(),
        starts,
        goals,
        collision: None,
        recoveries: Vec::new(),
    })
}

/// Most rectangles of cells (explored, blocked, unknown) an SVG map figure
/// draws (about 80 bytes each in the file): a larger map (a big random one;
/// runs of cells in a row are merged) is refused for SVG, and drawn as PNG
/// instead.
pub const MAX_SVG_CELL_RUNS: usize = 1_000_000;

/// Most replanned routes a run figure draws (the first ones; the legend
/// has a line each).
pub const MAX_REPLAN_LAYERS: usize = 6;

/// The rectangles an SVG map figure draws for the blocked cells of `grid`
/// (the known map) and for `unknown` cells (runs of cells in a row, each
/// layer apart), to compare with [`MAX_SVG_CELL_RUNS`] before any work.
pub fn svg_cell_rects(grid: &crate::grid::Grid, unknown: &[crate::grid::Cell]) -> usize {
    let (w, h) = (grid.width(), grid.height());
    let marked = marked_cells(
        w,
        h,
        unknown.iter().map(|c| (i64::from(c.x), i64::from(c.y))),
    );
    let blocked = |x: usize, y: usize| grid.is_blocked(crate::grid::Cell::new(x as i32, y as i32));
    row_runs(w, h, blocked) + row_runs(w, h, |x, y| marked[y * w + x])
}

/// Runs of cells in a row for which `pred` holds, over a `w` x `h` grid.
fn row_runs(w: usize, h: usize, pred: impl Fn(usize, usize) -> bool) -> usize {
    let mut runs = 0;
    for y in 0..h {
        let mut inside = false;
        for x in 0..w {
            let on = pred(x, y);
            if on && !inside {
                runs += 1;
            }
            inside = on;
        }
    }
    runs
}

/// Refuses an SVG of a map whose cells (explored, blocked, unknown) need more than
/// [`MAX_SVG_CELL_RUNS`] rectangles.
fn check_svg_size(scene: &Scene, format: Format) -> Result<()> {
    let Some(map) = &scene.map else {
        return Ok(());
    };
    if format != Format::Svg {
        return Ok(());
    }
    // Every layer the figure draws cell by cell: explored, blocked, unknown.
    let explored = cell_set(map, &scene.explored);
    let unknown = cell_set(map, &scene.unknown);
    let (w, h) = (map.width, map.height);
    let runs = row_runs(w, h, |x, y| explored[y * w + x] && !map.is_blocked(x, y))
        + row_runs(w, h, |x, y| map.is_blocked(x, y))
        + row_runs(w, h, |x, y| unknown[y * w + x]);
    if runs > MAX_SVG_CELL_RUNS {
        return Err(crate::Error::bad_input(format!(
            "the map's cells need {runs} rectangles in an SVG (about {} MB), expected at \
             most {MAX_SVG_CELL_RUNS}: draw it as .png instead",
            runs * 80 / 1_000_000
        ))
        .with_field("map"));
    }
    Ok(())
}

/// The map figure of a navigation run (axes in metres).
pub fn render_run_map(run: &RunFile, format: Format) -> Result<Vec<u8>> {
    let scene = run_scene(run)?;
    check_svg_size(&scene, format)?;
    canvas::render(&scene, format)
}

/// The map figure of one or more plan results on their map (axes in cells).
pub fn render_plan_map(fig: &PlanFigure, format: Format) -> Result<Vec<u8>> {
    let scene = plan_scene(fig)?;
    check_svg_size(&scene, format)?;
    canvas::render(&scene, format)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_svg_of_too_many_cells_is_refused_a_png_is_not() {
        // A checkerboard: every blocked cell its own rectangle.
        let side = 1500;
        let mut grid = crate::grid::Grid::new(side, side).unwrap();
        for y in 0..side as i32 {
            for x in (y % 2..side as i32).step_by(2) {
                grid.set_blocked(crate::grid::Cell::new(x, y), true);
            }
        }
        let fig = PlanFigure {
            title: String::new(),
            map: crate::render::MapData::from_grid(&grid),
            plans: Vec::new(),
        };
        let scene = plan_scene(&fig).unwrap();
        let err = check_svg_size(&scene, Format::Svg).unwrap_err();
        assert!(err.to_string().contains("1125000 rectangles"), "{err}");
        assert!(err.to_string().contains("draw it as .png instead"), "{err}");
        check_svg_size(&scene, Format::Png).unwrap();
        assert_eq!(svg_cell_rects(&grid, &[]), 1_125_000);
        // Unknown cells are drawn cell by cell too, and counted.
        let free = crate::grid::Grid::new(side, side).unwrap();
        let unknown: Vec<crate::grid::Cell> = (0..side as i32)
            .flat_map(|y| {
                (y % 2..side as i32)
                    .step_by(2)
                    .map(move |x| crate::grid::Cell::new(x, y))
            })
            .collect();
        assert_eq!(svg_cell_rects(&free, &unknown), 1_125_000);
        assert_eq!(svg_cell_rects(&free, &[]), 0);
    }

    #[test]
    fn nice_steps_and_ticks() {
        assert_eq!(nice_step(30.0, 8.0), 5.0);
        assert_eq!(nice_step(128.0, 8.0), 20.0);
        assert_eq!(nice_step(3.0, 8.0), 0.5);
        assert_eq!(
            ticks(0.0, 30.0, 5.0),
            vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
        );
        assert_eq!(ticks(-0.7, 1.2, 0.5), vec![-0.5, 0.0, 0.5, 1.0]);
        assert_eq!(tick_label(0.5 * 3.0, 0.5), "1.5");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(20.0, 20.0), "20");
    }

    #[test]
    fn the_subtitle_says_when_the_robot_yielded() {
        let mut run: RunFile =
            serde_json::from_str(r#"{"global": "iaco", "local": "qdwa", "outcome": "success", "trace": {"dt": 0.1, "robot_radius": 0.5, "t": [], "x": [], "y": [], "theta": [], "v": [], "omega": [], "mode": []}}"#)
                .unwrap();
        assert!(!run_subtitle(&run).contains("yielding"));
        run.avoid = Some(crate::nav::AvoidPolicy::Yield);
        assert!(
            run_subtitle(&run).ends_with("(yielding)"),
            "{}",
            run_subtitle(&run)
        );
    }

    #[test]
    fn clipping_cuts_at_the_edge() {
        let b = (0.0, 10.0, 0.0, 10.0);
        let parts = clip_polyline(&[(5.0, 5.0), (15.0, 5.0), (15.0, 6.0), (5.0, 6.0)], b);
        assert_eq!(
            parts,
            vec![vec![(5.0, 5.0), (10.0, 5.0)], vec![(10.0, 6.0), (5.0, 6.0)]]
        );
        assert!(clip_polyline(&[(11.0, 0.0), (12.0, 5.0)], b).is_empty());
        let all = clip_polyline(&[(1.0, 1.0), (2.0, 2.0), (3.0, 1.0)], b);
        assert_eq!(all, vec![vec![(1.0, 1.0), (2.0, 2.0), (3.0, 1.0)]]);
    }

    #[test]
    fn cell_runs_merge_rows() {
        let m = super::super::schema::MapData {
            width: 0,
            height: 0,
            resolution: 0.5,
            origin: [1.0, 2.0],
            rows: vec!["@@.@".into(), "....".into()],
        }
        .validate("map")
        .unwrap();
        let r = cell_runs(&m, |x, y| m.is_blocked(x, y));
        // Top row spans y in [2.5, 3.0); two runs: x [1, 2] and [2.5, 3].
        assert_eq!(r, vec![[(1.0, 2.5), (2.0, 3.0)], [(2.5, 2.5), (3.0, 3.0)]]);
    }
}
