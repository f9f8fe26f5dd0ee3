//! Reads a file handed to `render`: a `navigate --json` run, one or more
//! `plan --json` lines, an experiment's `results.json`, or a convergence file,
//! told apart by their keys. Errors name the file, the line and the column.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde_json::Value;

use super::schema::{ConvergenceFile, PlanResult, RunFile};
use crate::error::{Error, Result};
use crate::experiment::Results;

/// What a render input file holds.
#[derive(Debug, Clone, PartialEq)]
pub enum RenderInput {
    /// A navigation run (`navigate --json`, `run.json`).
    Run(Box<RunFile>),
    /// Plan results, one per line of `plan --json`.
    Plans(Vec<PlanResult>),
    /// An experiment's `results.json`.
    Results(Box<Results>),
    /// Convergence curves.
    Convergence(ConvergenceFile),
}

impl RenderInput {
    /// What the input is, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            RenderInput::Run(_) => "a navigation run",
            RenderInput::Plans(_) => "plan results",
            RenderInput::Results(_) => "experiment results",
            RenderInput::Convergence(_) => "convergence curves",
        }
    }
}

/// A serde_json error as a bad-input error at `path`, its line shifted by
/// `line0` lines and its column by `col0` on the first line.
fn json_error(e: &serde_json::Error, path: &Path, line0: usize, col0: usize, what: &str) -> Error {
    let full = e.to_string();
    let inner = match full.rfind(" at line ") {
        Some(i) if e.line() > 0 => &full[..i],
        _ => full.as_str(),
    };
    let line = line0 + e.line().max(1);
    let column = if e.line() <= 1 {
        col0 + e.column()
    } else {
        e.column()
    };
    Error::bad_input(format!("{inner} (column {column}), expected {what}"))
        .with_file(path)
        .with_line(line)
}

/// The 0-based line and column of byte `offset` of `text`.
fn position(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count();
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1);
    (line, col)
}

/// Deserialises the value at `text[start..end]` as `T`, with positions relative to the file.
fn typed<T: DeserializeOwned>(
    text: &str,
    start: usize,
    end: usize,
    path: &Path,
    what: &str,
) -> Result<T> {
    serde_json::from_str(&text[start..end]).map_err(|e| {
        // Located only on failure: scanning from the start of the text for
        // every value made reading N plan lines take N^2 time.
        let (line0, col0) = position(text, start);
        json_error(&e, path, line0, col0, what)
    })
}

const ANY: &str = "a `navigate --json` run, `plan --json` lines, an experiment results.json \
                   or a convergence file";

/// Reads `text` (the contents of `path`).
pub fn parse_input(text: &str, path: &Path) -> Result<RenderInput> {
    let mut values: Vec<(usize, usize, Value)> = Vec::new();
    let mut stream = serde_json::Deserializer::from_str(text).into_iter::<Value>();
    let mut start = 0;
    while let Some(item) = stream.next() {
        let v = item.map_err(|e| json_error(&e, path, 0, 0, ANY))?;
        let end = stream.byte_offset();
        let lead = text[start..end].len() - text[start..end].trim_start().len();
        values.push((start + lead, end, v));
        start = end;
    }
    let Some((s0, e0, first)) = values.first() else {
        return Err(
            Error::bad_input(format!("the file holds no JSON value, expected {ANY}"))
                .with_file(path),
        );
    };
    let has = |k: &str| first.get(k).is_some();
    let (line, _) = position(text, *s0);
    if !first.is_object() {
        return Err(Error::bad_input(format!(
            "a JSON value that is not an object, expected {ANY}"
        ))
        .with_file(path)
        .with_line(line + 1));
    }
    if values.len() > 1 && !has("planner") {
        let (l2, _) = position(text, values[1].0);
        return Err(Error::bad_input(
            "a second JSON value after the first; only `plan --json` output has one object per line",
        )
        .with_file(path)
        .with_line(l2 + 1));
    }
    if has("trace") {
        let run: RunFile = typed(text, *s0, *e0, path, "a `navigate --json` run")?;
        return Ok(RenderInput::Run(Box::new(run)));
    }
    if has("planner") {
        let mut plans = Vec::with_capacity(values.len());
        for (s, e, _) in &values {
            plans.push(typed(text, *s, *e, path, "a `plan --json` object")?);
        }
        return Ok(RenderInput::Plans(plans));
    }
    if has("tables") {
        let r: Results = typed(text, *s0, *e0, path, "an experiment results.json")?;
        return Ok(RenderInput::Results(Box::new(r)));
    }
    if has("series") {
        let c: ConvergenceFile = typed(text, *s0, *e0, path, "a convergence file")?;
        return Ok(RenderInput::Convergence(c));
    }
    Err(Error::bad_input(format!(
        "a JSON object with none of the keys `trace`, `planner`, `tables`, `series`, expected {ANY}"
    ))
    .with_file(path)
    .with_line(line + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_carry_line_and_column() {
        let p = Path::new("run.json");
        let e = parse_input("{\n  \"trace\": {\"t\": [0.0,]}\n}", p).unwrap_err();
        assert_eq!(e.line(), Some(2));
        assert_eq!(e.file(), Some(p));
        assert!(e.message().contains("column"), "{e}");
        // A type error inside the second plan line is reported on line 2.
        let two = "{\"planner\":\"astar\",\"start\":[0,0],\"goal\":[1,1]}\n\
                   {\"planner\":\"aco\",\"start\":[0,\"x\"],\"goal\":[1,1]}\n";
        let e = parse_input(two, p).unwrap_err();
        assert_eq!(e.line(), Some(2), "{e}");
        let ok = parse_input(&two.replace("\"x\"", "0"), p).unwrap();
        assert!(matches!(ok, RenderInput::Plans(v) if v.len() == 2));
        let e = parse_input("", p).unwrap_err();
        assert!(e.message().contains("no JSON value"));
        let e = parse_input("{\"a\":1}", p).unwrap_err();
        assert!(e.message().contains("none of the keys"));
        let e = parse_input("[1]", p).unwrap_err();
        assert!(e.message().contains("not an object"));
        let e = parse_input("{\"trace\":{\"t\":[]}}{\"trace\":{}}", p).unwrap_err();
        assert!(e.message().contains("second JSON value"), "{e}");
    }
}
