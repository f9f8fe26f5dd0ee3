//! The input types of the renderers: plain data, deserialised from the
//! project's JSON (`navigate --json`, `plan --json`, `results.json`, a
//! convergence file), so every figure can be drawn and tested without the
//! simulator or a planner.
//!
//! [`RunFile`] is the canonical schema of a saved navigation run: every field
//! of docs/design.md's `navigate --json` object plus the extension fields the
//! pictures need (`map`, `unknown_cells`, `sensing_range`, `start`, `goal`,
//! `collision`), all `#[serde(default)]` so an older run still renders.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::global::Plan;
use crate::grid::{Cell, Grid, cell_char};
use crate::nav::RunRecord;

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

/// The `"trace"` object of a run: one entry per simulation step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TraceData {
    /// Step, seconds.
    #[serde(default)]
    pub dt: f64,
    /// Robot radius, metres.
    #[serde(default)]
    pub robot_radius: f64,
    /// Time of each entry, seconds.
    pub t: Vec<f64>,
    /// Robot x, metres.
    pub x: Vec<f64>,
    /// Robot y, metres.
    pub y: Vec<f64>,
    /// Heading, radians.
    pub theta: Vec<f64>,
    /// Linear speed, m/s.
    pub v: Vec<f64>,
    /// Yaw rate, rad/s.
    pub omega: Vec<f64>,
    /// Who chose the command of each step: `track` (path tracker) or `avoid` (local planner).
    #[serde(default)]
    pub mode: Vec<String>,
}

impl TraceData {
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no entries.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Whether entry `k` was chosen by the local planner (`avoid` mode).
    pub fn is_avoid(&self, k: usize) -> bool {
        self.mode.get(k).is_some_and(|m| m == "avoid")
    }
}

/// One obstacle of a run: its radius and its position at every trace step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleData {
    /// Radius, metres (0: a point obstacle).
    #[serde(default)]
    pub radius: f64,
    /// x at each step, metres.
    pub x: Vec<f64>,
    /// y at each step, metres.
    pub y: Vec<f64>,
}

impl ObstacleData {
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
    /// sensed, `local` or `yield` (empty in older runs).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub avoid: String,
    /// The run seed (`navigate --seed`), which reproduces the run.
    #[serde(default)]
    pub seed: u64,
    /// `success`, `collision`, `timeout` or `no_path`.
    #[serde(default)]
    pub outcome: String,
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
    pub replans: Vec<crate::nav::Replanned>,
    /// Extension: the recovery steps run (`crate::nav::recovery`), in
    /// order; absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub recoveries: Vec<crate::nav::recovery::RecoveryEvent>,
    /// Extension: the lidar's perception (`[sensing] model = "lidar"`):
    /// its parameters, the tracking figures and the tracks and scans at
    /// every decision; absent with the exact sensor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perception: Option<crate::perception::metrics::PerceptionRun>,
}

fn finite_all(field: &str, v: &[f64]) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Error::out_of_range(
            &format!("{field}[{i}]"),
            v[i],
            "a finite number",
        )),
        None => Ok(()),
    }
}

fn finite_point(field: &str, p: &[f64; 2]) -> Result<()> {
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
    /// The run file of a `navigate --json` record, field for field (what
    /// serialising the record and reading it back gives), with the
    /// extension fields empty.
    pub fn from_record(record: RunRecord) -> Self {
        let tr = record.trace;
        RunFile {
            scenario: record.scenario,
            global: record.global,
            local: record.local,
            avoid: record.avoid.name().to_string(),
            seed: record.seed,
            outcome: record.outcome.name().to_string(),
            time_to_goal_s: record.time_to_goal_s,
            path_length_m: record.path_length_m,
            global_path_length_m: record.global_path_length_m,
            compute_ms: record.compute_ms,
            steps: record.steps,
            global_path: record.global_path,
            plan_path: Vec::new(),
            plan_length_m: None,
            trace: TraceData {
                dt: tr.dt,
                robot_radius: tr.robot_radius,
                t: tr.t,
                x: tr.x,
                y: tr.y,
                theta: tr.theta,
                v: tr.v,
                omega: tr.omega,
                mode: tr.mode.iter().map(|m| m.name().to_string()).collect(),
            },
            obstacles: record
                .obstacles
                .into_iter()
                .map(|o| ObstacleData {
                    radius: o.radius,
                    x: o.x,
                    y: o.y,
                })
                .collect(),
            map: None,
            unknown_cells: Vec::new(),
            sensing_range: None,
            goal: None,
            start: None,
            collision: None,
            overrides: Vec::new(),
            replans: record.replans,
            recoveries: record.recoveries,
            perception: None,
        }
    }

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
        if let Some((i, m)) = tr
            .mode
            .iter()
            .enumerate()
            .find(|(_, m)| !matches!(m.as_str(), "track" | "avoid" | "recover"))
        {
            return Err(Error::bad_input(format!(
                "mode {m:?}, expected \"track\", \"avoid\" or \"recover\""
            ))
            .with_field(format!("trace.mode[{i}]")));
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

/// One `plan --json` object of docs/design.md, plus the extension fields
/// `explored` (cells the planner expanded or ants visited) and `map`.
/// Positions are cells `[x, y]`, rows counted from the top.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanResult {
    /// Planner name.
    pub planner: String,
    /// Start cell.
    pub start: [i64; 2],
    /// Goal cell.
    pub goal: [i64; 2],
    /// Whether a path was found.
    #[serde(default)]
    pub found: bool,
    /// The path, cells.
    #[serde(default)]
    pub path: Vec<[f64; 2]>,
    /// Path length, cells.
    #[serde(default)]
    pub length: Option<f64>,
    /// Turning points.
    #[serde(default)]
    pub turns: Option<u64>,
    /// Iterations run (null for planners without iterations).
    #[serde(default)]
    pub iterations: Option<u64>,
    /// Iteration at which the best length was first reached.
    #[serde(default)]
    pub converged_at: Option<u64>,
    /// Planning time, milliseconds.
    #[serde(default)]
    pub time_ms: Option<f64>,
    /// The `.scen` optimum, when known.
    #[serde(default)]
    pub optimal: Option<f64>,
    /// Extension: explored cells.
    #[serde(default)]
    pub explored: Vec<[i64; 2]>,
    /// Extension: the map the planner ran on.
    #[serde(default)]
    pub map: Option<MapData>,
}

impl PlanResult {
    /// The result of `plan` from `start` to `goal` by `planner`: the fields
    /// of a `plan --json` line (length and turns only when a path was
    /// found), with the explored cells and without `time_ms`, `optimal` or
    /// `map`.
    pub fn from_plan(planner: &str, plan: &Plan, start: Cell, goal: Cell) -> Self {
        let cell = |c: &Cell| [i64::from(c.x), i64::from(c.y)];
        PlanResult {
            planner: planner.to_string(),
            start: cell(&start),
            goal: cell(&goal),
            found: plan.found,
            path: plan
                .path
                .iter()
                .map(|c| [f64::from(c.x), f64::from(c.y)])
                .collect(),
            length: plan.found.then_some(plan.length),
            turns: plan.found.then_some(plan.turns as u64),
            iterations: plan.iterations.map(|v| v as u64),
            converged_at: plan.converged_at.map(|v| v as u64),
            time_ms: None,
            optimal: None,
            explored: plan.explored.iter().map(cell).collect(),
            map: None,
        }
    }

    /// Checks the path's numbers and the cells against `map`: every path
    /// point, explored cell, start and goal on the map, and a path when
    /// `found` is true.
    pub fn validate(&self, index: usize, map: &CheckedMap) -> Result<()> {
        let f = |name: &str| format!("plans[{index}].{name}");
        if self.found && self.path.is_empty() {
            return Err(Error::bad_input(
                "`found` is true but the path is empty, expected the path's cells from start to goal (or `found: false`)",
            )
            .with_field(f("path")));
        }
        // Path points are cell coordinates (cell centres for a planner's
        // path); fractional points are allowed between the centres.
        let (xmax, ymax) = (map.width as f64 - 1.0, map.height as f64 - 1.0);
        for (i, p) in self.path.iter().enumerate() {
            let field = f(&format!("path[{i}]"));
            finite_point(&field, p)?;
            if !(0.0..=xmax).contains(&p[0]) || !(0.0..=ymax).contains(&p[1]) {
                return Err(Error::bad_input(format!(
                    "point [{}, {}] is off the {} x {} map, expected x in [0, {xmax}] and y in [0, {ymax}]",
                    crate::error::number(p[0]),
                    crate::error::number(p[1]),
                    map.width,
                    map.height
                ))
                .with_field(field));
            }
        }
        check_cells(&f("explored"), &self.explored, map)?;
        check_cells(&f("start"), &[self.start], map)?;
        check_cells(&f("goal"), &[self.goal], map)
    }
}

/// The input of the plan map figure: one map and one or more plan results on it
/// (one line of `plan --json` per planner, drawn on top of each other).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFigure {
    /// A title; empty: made from the planners' names.
    #[serde(default)]
    pub title: String,
    /// The map (cells; resolution and origin are ignored, axes are in cells).
    pub map: MapData,
    /// The plans to draw.
    pub plans: Vec<PlanResult>,
}

/// One algorithm's convergence runs: `runs[r][i]` is the best length found by
/// run `r` up to iteration `i + 1`, or any length per iteration (e.g. the
/// best of iteration `i + 1` alone; the figure's y label says which).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceSeries {
    /// Algorithm id.
    pub algorithm: String,
    /// Best length (so far, or of the iteration) per iteration, one vector
    /// per run. A non-finite value (written `null` in JSON) means nothing
    /// found (yet).
    #[serde(deserialize_with = "nullable_runs")]
    pub runs: Vec<Vec<f64>>,
}

/// Reads `[[number or null]]`, `null` as NaN (serde_json writes NaN and inf as `null`).
fn nullable_runs<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<Vec<f64>>, D::Error> {
    let raw: Vec<Vec<Option<f64>>> = Deserialize::deserialize(d)?;
    Ok(raw
        .into_iter()
        .map(|r| r.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
        .collect())
}

/// What the shaded band around a mean convergence curve shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Band {
    /// From the smallest to the largest run value at each iteration.
    #[default]
    MinMax,
    /// The mean plus and minus one sample standard deviation.
    Std,
    /// From the 10 % to the 90 % quantile of the run values at each
    /// iteration (nearest rank: the value at sorted index
    /// `round((n - 1) q)`), written `p10-p90`.
    #[serde(rename = "p10-p90")]
    P10P90,
}

/// A convergence figure file: `{"title", "band", "series": [{"algorithm", "runs"}]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceFile {
    /// Figure title.
    #[serde(default)]
    pub title: String,
    /// The band (default `min-max`).
    #[serde(default)]
    pub band: Band,
    /// One series per algorithm.
    pub series: Vec<ConvergenceSeries>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Mode, ObstacleTrack, Outcome, Trace};

    fn record(outcome: Outcome, time_to_goal_s: Option<f64>) -> RunRecord {
        RunRecord {
            scenario: "s".to_string(),
            global: "iaco".to_string(),
            local: "qdwa".to_string(),
            avoid: crate::nav::AvoidPolicy::Yield,
            seed: u64::MAX - 3,
            outcome,
            time_to_goal_s,
            path_length_m: 0.1 + 0.2,
            global_path_length_m: 1.0 / 3.0,
            compute_ms: 12.345_678_9,
            steps: 2,
            global_path: vec![[0.5, 0.5], [2.0 / 3.0, 1e-17]],
            trace: Trace {
                dt: 0.1,
                robot_radius: 0.25,
                t: vec![0.0, 0.1, 0.2],
                x: vec![0.5, 0.6, std::f64::consts::PI],
                y: vec![0.5, -0.0, 5e-324],
                theta: vec![0.0, 1.0, -2.5],
                v: vec![0.0, 0.3, 0.7],
                omega: vec![0.0, -0.1, 0.2],
                mode: vec![Mode::Track, Mode::Avoid, Mode::Track],
                obstacles: Vec::new(),
            },
            obstacles: vec![ObstacleTrack {
                radius: 0.3,
                x: vec![1.0, 1.1, 1.2],
                y: vec![2.0, 2.0, 1.9],
            }],
            replans: vec![crate::nav::Replanned {
                t: 0.1,
                step: 1,
                path: vec![[0.6, -0.0], [2.0 / 3.0, 1e-17]],
            }],
            recoveries: Vec::new(),
        }
    }

    /// What `from_record` replaces: the record through JSON and back.
    fn round_trip(r: &RunRecord) -> RunFile {
        serde_json::from_value(serde_json::to_value(r).unwrap()).unwrap()
    }

    #[test]
    fn from_record_equals_the_json_round_trip() {
        for r in [
            record(Outcome::Success, Some(0.2)),
            record(Outcome::Collision, None),
            record(Outcome::Timeout, None),
            record(Outcome::NoPath, None),
        ] {
            let direct = RunFile::from_record(r.clone());
            assert_eq!(direct, round_trip(&r));
            // Bit for bit, also the signed zero the comparison above ignores.
            assert_eq!(
                serde_json::to_string(&direct).unwrap(),
                serde_json::to_string(&round_trip(&r)).unwrap()
            );
            assert_eq!(direct.outcome, r.outcome.name());
            assert_eq!(direct.trace.mode, ["track", "avoid", "track"]);
        }
    }

    #[test]
    fn bands_are_written_in_kebab_case() {
        for (text, band) in [
            ("\"min-max\"", Band::MinMax),
            ("\"std\"", Band::Std),
            ("\"p10-p90\"", Band::P10P90),
        ] {
            assert_eq!(serde_json::from_str::<Band>(text).unwrap(), band);
            assert_eq!(serde_json::to_string(&band).unwrap(), text);
        }
        assert!(serde_json::from_str::<Band>("\"p-10-p-90\"").is_err());
    }
}
