//! The convergence curves an experiment keeps in `results.json`
//! (`series["MAP-convergence"]`, written by `experiment static` and
//! `experiment paper`): their key, their statistics and the reader that
//! `render` uses, so the command line draws them without the experiment's
//! internals.

use crate::error::{Error, Result};
use crate::results::Results;

/// Per-iteration statistics of one algorithm's runs.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveStats {
    /// Iteration numbers (1-based) with at least one finite value.
    pub iteration: Vec<f64>,
    /// Mean over runs.
    pub mean: Vec<f64>,
    /// Lower edge of the band.
    pub lower: Vec<f64>,
    /// Upper edge of the band.
    pub upper: Vec<f64>,
}

/// One algorithm's convergence curve already reduced to its statistics, as
/// an experiment's `results.json` keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Algorithm id.
    pub algorithm: String,
    /// The number of runs behind the statistics (for the legend).
    pub runs: usize,
    /// Per iteration: mean and band.
    pub stats: CurveStats,
}

/// The y axis of the kept convergence figure: the series are each
/// iteration's best, not the best so far.
pub const CONVERGENCE_Y_LABEL: &str = "best grid walk of the iteration (cells, before pruning)";

/// See [`curves_key`].
const CURVES_SUFFIX: &str = "-convergence";

/// The key of a map's convergence curves in `results.json`'s `series`
/// (`static-simple-convergence`), written by `experiment static` and read by
/// [`kept_curves`].
pub fn curves_key(map: &str) -> String {
    format!("{map}{CURVES_SUFFIX}")
}

/// The convergence curves `experiment static` keeps in `results.json`:
/// `series["MAP-convergence"]` = `{ALGORITHM: {"best_mean": [...],
/// "best_p10": [...], "best_p90": [...]}}`, one value per iteration, `null`
/// where no run had a path. `map` is a map name or the id of a table
/// measured on it (`--table`; default the first map). Returns the figure's
/// title and the curves.
pub fn kept_curves(results: &Results, map: Option<&str>) -> Result<(String, Vec<Curve>)> {
    let map = kept_map(results, map)?;
    let bad = |at: String, what: String| {
        Error::bad_input(what).with_field(format!("series.{}{at}", curves_key(map)))
    };
    let serde_json::Value::Object(algorithms) = &results.series[&curves_key(map)] else {
        return Err(bad(
            String::new(),
            "is not an object, expected {ALGORITHM: {best_mean, best_p10, best_p90}}".into(),
        ));
    };
    let mut curves = Vec::new();
    for (algorithm, curve) in algorithms {
        let stats = curve_stats(algorithm, curve, &bad)?;
        // A planner that never reached the goal has no curve (as in the
        // experiment's own figure).
        if !stats.iteration.is_empty() {
            // The runs behind it: the row of the map's table.
            let runs = results
                .tables
                .iter()
                .filter(|t| t.scenario == map)
                .flat_map(|t| &t.rows)
                .find(|r| &r.algorithm == algorithm)
                .map_or(results.runs, |r| r.n);
            curves.push(Curve {
                algorithm: algorithm.clone(),
                runs,
                stats,
            });
        }
    }
    let title = format!("{map}: best length per iteration (mean, 10-90% band)");
    Ok((title, curves))
}

/// The map whose kept curves are drawn: `map` when the results keep its
/// curves, else the map of the table with that id, else (no `map`) the
/// first map with curves.
fn kept_map<'a>(results: &'a Results, map: Option<&'a str>) -> Result<&'a str> {
    let available: Vec<&str> = results
        .series
        .keys()
        .filter_map(|k| k.strip_suffix(CURVES_SUFFIX))
        .collect();
    // A map name, or the id of a table measured on that map (`table3`).
    let of_table = |id: &str| {
        results
            .tables
            .iter()
            .find(|t| t.id == id)
            .map(|t| t.scenario.as_str())
            .filter(|s| available.contains(s))
    };
    match map {
        Some(m) if available.contains(&m) => Ok(m),
        Some(m) => of_table(m).ok_or_else(|| {
            Error::bad_input(format!(
                "the results hold no convergence curves of {m:?}, expected a map or the id of \
                 a table measured on it: {}",
                if available.is_empty() {
                    "(none)".to_string()
                } else {
                    available.join(", ")
                }
            ))
            .with_field("--table")
        }),
        None => available.first().copied().ok_or_else(|| {
            Error::bad_input(
                "the results hold no convergence curves (`series.convergence` or \
                 `series.MAP-convergence`), expected the results of `experiment static` or \
                 `experiment paper`",
            )
            .with_field("series")
        }),
    }
}

/// One algorithm's kept statistics: its `best_mean`, `best_p10` and
/// `best_p90` columns, the iterations where all three are finite.
fn curve_stats(
    algorithm: &str,
    curve: &serde_json::Value,
    bad: &dyn Fn(String, String) -> Error,
) -> Result<CurveStats> {
    let column = |key: &str| -> Result<Vec<f64>> {
        let values = curve.get(key).and_then(|v| v.as_array()).ok_or_else(|| {
            bad(
                format!(".{algorithm}"),
                format!("no array {key:?}, expected best_mean, best_p10 and best_p90"),
            )
        })?;
        values
            .iter()
            .enumerate()
            .map(|(i, v)| match v {
                serde_json::Value::Null => Ok(f64::NAN),
                v => v.as_f64().filter(|x| x.abs() <= 1e12).ok_or_else(|| {
                    bad(
                        format!(".{algorithm}.{key}[{i}]"),
                        format!("{v} is not a length, expected a number of at most 1e12 or null"),
                    )
                }),
            })
            .collect()
    };
    let (mean, p10, p90) = (
        column("best_mean")?,
        column("best_p10")?,
        column("best_p90")?,
    );
    if mean.len() != p10.len() || mean.len() != p90.len() {
        return Err(bad(
            format!(".{algorithm}"),
            format!(
                "best_mean, best_p10 and best_p90 have {}, {} and {} values, expected one \
                 per iteration each",
                mean.len(),
                p10.len(),
                p90.len()
            ),
        ));
    }
    let mut stats = CurveStats {
        iteration: Vec::new(),
        mean: Vec::new(),
        lower: Vec::new(),
        upper: Vec::new(),
    };
    for (i, ((&m, &lo), &hi)) in mean.iter().zip(&p10).zip(&p90).enumerate() {
        if m.is_finite() && lo.is_finite() && hi.is_finite() {
            stats.iteration.push((i + 1) as f64);
            stats.mean.push(m);
            stats.lower.push(lo);
            stats.upper.push(hi);
        }
    }
    Ok(stats)
}
