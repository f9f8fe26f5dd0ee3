//! The input types of the renderers: plain data, deserialised from the
//! project's JSON (`navigate --json`, `plan --json`, `results.json`, a
//! convergence file), so every figure can be drawn and tested without the
//! simulator or a planner.
//!
//! The schema of a saved navigation run, [`RunFile`], is the results layer's
//! ([`crate::results::run`]), re-exported here with its map and trace types.

use serde::{Deserialize, Serialize};

pub use crate::results::run::{
    CheckedMap, MAX_MAP_SIDE, MapData, ObstacleData, RunFile, TraceData,
};
pub(crate) use crate::results::run::{check_cells, finite_point};

use crate::error::{Error, Result};
use crate::global::Plan;
use crate::grid::Cell;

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
