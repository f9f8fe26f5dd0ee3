//! The run record: the one schema of `run.json` and of the `navigate --json`
//! object (docs/design.md), typed ([`Outcome`], [`AvoidPolicy`], [`Mode`]
//! serialise to the contract's strings). [`crate::pipeline::record::run_file`]
//! builds it from the scenario and the episode; the renderers, the CSV writer,
//! the experiments' figures and the Python bindings read it.
//!
//! The extension fields the pictures need (`map`, `unknown_cells`,
//! `sensing_range`, `start`, `goal`, `collision`, ...) default, so an older
//! run still renders.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::grid::{Grid, cell_char};
use crate::model::{Mode, Outcome};
use crate::nav::{AvoidPolicy, Replanned};
use crate::sim::{ObstacleTrack, Trace};

/// Largest map side (cells) a figure accepts: keeps a hostile file from asking
/// for an unbounded canvas.
pub const MAX_MAP_SIDE: usize = 100_000;

/// An occupancy map as text rows, the `"map"` object of a run or plan file.
///
/// Cell `(x, y)` is column `x` of row `y`, rows counted from the top; the
/// bottom-left corner of the bottom row is at `origin` (world metres) and
/// every cell is `resolution` metres wide.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapData {
    /// Columns (0: take it from the rows).
    #[serde(default)]
    pub width: usize,
    /// Rows (0: take it from the rows).
    #[serde(default)]
    pub height: usize,
    /// Metres per cell (default 1).
    #[serde(default = "one")]
    pub resolution: f64,
    /// World position of the bottom-left corner, metres (default `[0, 0]`).
    #[serde(default)]
    pub origin: [f64; 2],
    /// Text rows, top first: `.` free, `@` blocked (also `# O T W` blocked,
    /// `G S` free, and `X` a static obstacle cell unknown to the robot).
    pub rows: Vec<String>,
}

fn one() -> f64 {
    1.0
}

/// A map checked by [`MapData::validate`]: blocked and unknown cells by row.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedMap {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Metres per cell.
    pub resolution: f64,
    /// World position of the bottom-left corner.
    pub origin: [f64; 2],
    /// `blocked[y * width + x]`.
    pub blocked: Vec<bool>,
    /// Cells written `X` in the rows: static obstacles unknown to the robot.
    pub unknown: Vec<[i64; 2]>,
}

impl CheckedMap {
    /// Whether cell `(x, y)` is blocked (outside counts as free here: only drawing).
    pub fn is_blocked(&self, x: usize, y: usize) -> bool {
        x < self.width && y < self.height && self.blocked[y * self.width + x]
    }
}

impl MapData {
    /// The rows, resolution and origin of a grid (`.` free, `@` blocked).
    pub fn from_grid(grid: &Grid) -> Self {
        let o = grid.origin();
        MapData {
            width: grid.width(),
            height: grid.height(),
            resolution: grid.resolution(),
            origin: [o.x, o.y],
            rows: grid.to_rows(),
        }
    }

    /// Checks the rows against `width`/`height` and reads every character.
    /// `field` names the map in messages (`map`).
    pub fn validate(&self, field: &str) -> Result<CheckedMap> {
        let height = self.rows.len();
        if height == 0 {
            return Err(
                Error::bad_input("the map has no rows, expected at least one")
                    .with_field(format!("{field}.rows")),
            );
        }
        let width = self.rows[0].chars().count();
        if width == 0 {
            return Err(
                Error::bad_input("the first map row is empty, expected cells")
                    .with_field(format!("{field}.rows")),
            );
        }
        if width > MAX_MAP_SIDE || height > MAX_MAP_SIDE {
            return Err(Error::bad_input(format!(
                "the map is {width} x {height} cells, expected at most {MAX_MAP_SIDE} a side"
            ))
            .with_field(format!("{field}.rows")));
        }
        if self.height != 0 && self.height != height {
            return Err(Error::bad_input(format!(
                "height is {} but there are {height} rows",
                self.height
            ))
            .with_field(format!("{field}.height")));
        }
        if self.width != 0 && self.width != width {
            return Err(Error::bad_input(format!(
                "width is {} but the first row has {width} cells",
                self.width
            ))
            .with_field(format!("{field}.width")));
        }
        if !(self.resolution.is_finite() && self.resolution > 0.0) {
            return Err(Error::out_of_range(
                &format!("{field}.resolution"),
                self.resolution,
                "(0, inf)",
            ));
        }
        for (i, v) in self.origin.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::out_of_range(
                    &format!("{field}.origin[{i}]"),
                    *v,
                    "a finite number",
                ));
            }
        }
        let mut blocked = Vec::with_capacity(width * height);
        let mut unknown = Vec::new();
        for (y, row) in self.rows.iter().enumerate() {
            let n = row.chars().count();
            if n != width {
                return Err(Error::bad_input(format!(
                    "row {y} has {n} cells, expected {width} like the first row"
                ))
                .with_field(format!("{field}.rows[{y}]")));
            }
            for (x, ch) in row.chars().enumerate() {
                if ch == 'X' {
                    unknown.push([x as i64, y as i64]);
                    blocked.push(false);
                    continue;
                }
                match cell_char(ch) {
                    Some(b) => blocked.push(b),
                    None => {
                        return Err(Error::bad_input(format!(
                            "unknown map character {ch:?} at column {x}, expected . or @ \
                             (also # O T W blocked, G S free, X unknown obstacle)"
                        ))
                        .with_field(format!("{field}.rows[{y}]")));
                    }
                }
            }
        }
        Ok(CheckedMap {
            width,
            height,
            resolution: self.resolution,
            origin: self.origin,
            blocked,
            unknown,
        })
    }
}

/// The `"trace"` object of a run: the simulator's [`Trace`], one entry per
/// simulation step (its obstacle tracks are the run's `obstacles`).
pub type TraceData = Trace;

impl Trace {
    /// Whether entry `k` was chosen by the local planner (`avoid` mode).
    pub fn is_avoid(&self, k: usize) -> bool {
        self.mode.get(k) == Some(&Mode::Avoid)
    }
}

/// One obstacle of a run: the simulator's [`ObstacleTrack`], its radius and
/// its position at every trace step.
pub type ObstacleData = ObstacleTrack;

impl ObstacleTrack {
    /// The position at step `k`, clamped to the recorded steps; `None` when empty.
    pub fn at(&self, k: usize) -> Option<[f64; 2]> {
        let n = self.x.len().min(self.y.len());
        if n == 0 {
            return None;
        }
        let k = k.min(n - 1);
        Some([self.x[k], self.y[k]])
    }

    /// Whether it ever moves.
    pub fn moves(&self) -> bool {
        let n = self.x.len().min(self.y.len());
        (1..n).any(|k| self.x[k] != self.x[0] || self.y[k] != self.y[0])
    }
}

/// A saved navigation run: `navigate --json` of docs/design.md plus the extension
/// fields the figures and the replay use. This is the canonical schema of
/// `run.json`; the extension fields default so that older runs still load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFile {
    /// Scenario name.
    #[serde(default)]
    pub scenario: String,
    /// Global planner name.
    #[serde(default)]
    pub global: String,
    /// Local planner name.
    #[serde(default)]
    pub local: String,
    /// Extension: who commanded the robot while an unknown obstacle was
    /// sensed, `local` or `yield` (absent in older runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub avoid: Option<AvoidPolicy>,
    /// The run seed (`navigate --seed`), which reproduces the run.
    #[serde(default)]
    pub seed: u64,
    /// `success`, `collision`, `timeout` or `no_path`.
    pub outcome: Outcome,
    /// Seconds to the goal (null unless the run succeeded).
    #[serde(default)]
    pub time_to_goal_s: Option<f64>,
    /// Distance travelled, metres.
    #[serde(default)]
    pub path_length_m: f64,
    /// Length of the global path, metres.
    #[serde(default)]
    pub global_path_length_m: f64,
    /// Planner compute time, milliseconds.
    #[serde(default)]
    pub compute_ms: f64,
    /// Simulation steps.
    #[serde(default)]
    pub steps: usize,
    /// The global path, world metres: the route the robot tracks (for a
    /// navigation run, the planner's path pruned and refined for the disc).
    #[serde(default)]
    pub global_path: Vec<[f64; 2]>,
    /// Extension: the global planner's own path on the known map, cell
    /// centres in world metres, before pruning and refinement (absent when
    /// it found none, and in older runs).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plan_path: Vec<[f64; 2]>,
    /// Extension: the length of `plan_path`, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan_length_m: Option<f64>,
    /// The trace.
    pub trace: TraceData,
    /// Unknown circles: radius and positions at every trace step.
    #[serde(default)]
    pub obstacles: Vec<ObstacleData>,
    /// Extension: the robot's known map.
    #[serde(default)]
    pub map: Option<MapData>,
    /// Extension: static obstacle cells unknown to the robot (`[x, y]` cells, rows from the top).
    #[serde(default)]
    pub unknown_cells: Vec<[i64; 2]>,
    /// Extension: the sensing range R_s, metres.
    #[serde(default)]
    pub sensing_range: Option<f64>,
    /// Extension: the goal position, metres.
    #[serde(default)]
    pub goal: Option<[f64; 2]>,
    /// Extension: the start position, metres.
    #[serde(default)]
    pub start: Option<[f64; 2]>,
    /// Extension: where the collision happened, metres (absent unless the
    /// run ended in a collision).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<[f64; 2]>,
    /// Extension: the `--set SECTION.KEY=VALUE` overrides the run's scenario
    /// was changed by (empty when it ran as its file gives it).
    #[serde(default)]
    pub overrides: Vec<String>,
    /// Extension: the routes planned again during the run (`navigate
    /// --replan blocked`), in order; absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub replans: Vec<Replanned>,
    /// Extension: the recovery steps run (`crate::nav::recovery`), in
    /// order; absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub recoveries: Vec<crate::nav::recovery::RecoveryEvent>,
    /// Extension: the holds before narrow passages that a mover occupied
    /// (`crate::nav::passage`), in order; absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub passage_waits: Vec<crate::nav::passage::PassageWait>,
    /// Extension: the lidar's perception (`[sensing] model = "lidar"`):
    /// its parameters, the tracking figures and the tracks and scans at
    /// every decision; absent with the exact sensor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perception: Option<crate::perception::metrics::PerceptionRun>,
}

pub(crate) fn finite_all(field: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Error::out_of_range(
            &format!("{field}[{i}]"),
            v[i],
            "a finite number",
        )),
        None => Ok(()),
    }
}

pub(crate) fn finite_point(field: &str, p: &[f64; 2]) -> Result<()> {
    finite_all(field, p)
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(field, v, "[0, inf)"))
    }
}

impl RunFile {
    /// Checks what the renderers rely on: trace arrays of one length, finite
    /// numbers, obstacle tracks with as many x as y, a well-formed map and
    /// unknown cells inside it. Returns the checked map, if there is one.
    pub fn validate(&self) -> Result<Option<CheckedMap>> {
        let tr = &self.trace;
        let n = tr.t.len();
        if n == 0 {
            return Err(
                Error::bad_input("the trace is empty, expected at least the start entry")
                    .with_field("trace.t"),
            );
        }
        for (name, v) in [
            ("x", &tr.x),
            ("y", &tr.y),
            ("theta", &tr.theta),
            ("v", &tr.v),
            ("omega", &tr.omega),
        ] {
            if v.len() != n {
                return Err(Error::bad_input(format!(
                    "{} values, expected {n} (one per trace.t entry)",
                    v.len()
                ))
                .with_field(format!("trace.{name}")));
            }
            finite_all(&format!("trace.{name}"), v)?;
        }
        finite_all("trace.t", &tr.t)?;
        if !tr.mode.is_empty() && tr.mode.len() != n {
            return Err(Error::bad_input(format!(
                "{} values, expected {n} (one per trace.t entry) or none",
                tr.mode.len()
            ))
            .with_field("trace.mode"));
        }
        non_negative("trace.dt", tr.dt)?;
        non_negative("trace.robot_radius", tr.robot_radius)?;
        for (i, p) in self.global_path.iter().enumerate() {
            finite_point(&format!("global_path[{i}]"), p)?;
        }
        for (k, r) in self.replans.iter().enumerate() {
            finite_all(&format!("replans[{k}].t"), &[r.t])?;
            for (i, p) in r.path.iter().enumerate() {
                finite_point(&format!("replans[{k}].path[{i}]"), p)?;
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            non_negative(&format!("obstacles[{i}].radius"), o.radius)?;
            if o.x.len() != o.y.len() {
                return Err(Error::bad_input(format!(
                    "{} x values but {} y values, expected one of each per step",
                    o.x.len(),
                    o.y.len()
                ))
                .with_field(format!("obstacles[{i}]")));
            }
            finite_all(&format!("obstacles[{i}].x"), &o.x)?;
            finite_all(&format!("obstacles[{i}].y"), &o.y)?;
        }
        if let Some(r) = self.sensing_range {
            non_negative("sensing_range", r)?;
        }
        for (name, p) in [
            ("goal", &self.goal),
            ("start", &self.start),
            ("collision", &self.collision),
        ] {
            if let Some(p) = p {
                finite_point(name, p)?;
            }
        }
        let map = match &self.map {
            Some(m) => Some(m.validate("map")?),
            None => None,
        };
        if let Some(m) = &map {
            check_cells("unknown_cells", &self.unknown_cells, m)?;
        }
        Ok(map)
    }

    /// The start: `start` when given, else the first trace position.
    pub fn start_point(&self) -> Option<[f64; 2]> {
        self.start.or_else(|| {
            self.trace
                .x
                .first()
                .zip(self.trace.y.first())
                .map(|(x, y)| [*x, *y])
        })
    }

    /// The goal: `goal` when given, else the end of the global path.
    pub fn goal_point(&self) -> Option<[f64; 2]> {
        self.goal.or_else(|| self.global_path.last().copied())
    }

    /// The executed trajectory as points.
    pub fn trajectory(&self) -> Vec<[f64; 2]> {
        self.trace
            .x
            .iter()
            .zip(&self.trace.y)
            .map(|(x, y)| [*x, *y])
            .collect()
    }
}

/// Checks that every cell lies on the map.
pub(crate) fn check_cells(field: &str, cells: &[[i64; 2]], map: &CheckedMap) -> Result<()> {
    for (i, c) in cells.iter().enumerate() {
        if c[0] < 0 || c[1] < 0 || c[0] >= map.width as i64 || c[1] >= map.height as i64 {
            return Err(Error::bad_input(format!(
                "cell [{}, {}] is off the {} x {} map, expected x in 0..{} and y in 0..{}",
                c[0], c[1], map.width, map.height, map.width, map.height
            ))
            .with_field(format!("{field}[{i}]")));
        }
    }
    Ok(())
}
