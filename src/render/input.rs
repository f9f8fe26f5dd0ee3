//! Reads a file handed to `render`: a `navigate --json` run, one or more
//! `plan --json` lines, an experiment's `results.json`, or a convergence file,
//! told apart by their keys. Errors name the file, the line and the column.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde_json::Value;

use super::schema::{ConvergenceFile, PlanResult, RunFile};
use crate::error::{Error, Result};
use crate::results::Results;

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
    // Located only on failure: scanning from the start of the text for
    // every value made reading N plan lines take N^2 time.
    let fail = |e: &serde_json::Error, field: Option<String>| {
        let (line0, col0) = position(text, start);
        let err = json_error(e, path, line0, col0, what);
        match field {
            Some(f) => err.with_field(f),
            None => err,
        }
    };
    let mut de = serde_json::Deserializer::from_str(&text[start..end]);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        // The field that is wrong, as a path (`trace.x[3]`, `tables[2].rows`).
        let field = e.path().to_string();
        fail(
            e.inner(),
            (!field.is_empty() && field != ".").then_some(field),
        )
    })?;
    de.end().map_err(|e| fail(&e, None))?;
    Ok(value)
}

/// Whether `v` is a `plan --json` object (it has the key `planner`).
fn is_plan(v: &Value) -> bool {
    v.get("planner").is_some()
}

/// The error `e` of reading the value that begins at or after byte `from`
/// (after blanks), placed on the right line.
///
/// - `plan --json` output is one object per line. JSON itself does not care
///   about line ends, so an object cut short at the end of its line N runs on
///   into the object of line N + 1, and the parser fails there. When the
///   file is plan lines (an earlier value or the next line is a plan object)
///   and line N alone is an unfinished value, the error is reported on line N.
/// - The end of the file is reported on the last line that has any text, not
///   on the empty line after the final line end.
fn stream_error(
    e: &serde_json::Error,
    text: &str,
    from: usize,
    first_is_plan: bool,
    path: &Path,
) -> Error {
    let rest = &text[from.min(text.len())..];
    let value_start = from + (rest.len() - rest.trim_start().len());
    let (line0, col0) = position(text, value_start);
    if e.line() > line0 + 1 {
        let line_end = text[value_start..]
            .find('\n')
            .map_or(text.len(), |i| value_start + i);
        let own_line = &text[value_start..line_end];
        let own_line = own_line.strip_suffix('\r').unwrap_or(own_line);
        let next_is_plan = || {
            text[line_end..]
                .lines()
                .find(|l| !l.trim().is_empty())
                .and_then(|l| serde_json::from_str::<Value>(l).ok())
                .is_some_and(|v| is_plan(&v))
        };
        if (first_is_plan || next_is_plan())
            && let Err(alone) = serde_json::from_str::<Value>(own_line)
            && alone.is_eof()
        {
            let column = col0 + own_line.trim_end().len();
            return Error::bad_input(format!(
                "the JSON object on this line is cut short: it is still open at the end of the line (column {column}), expected one complete `plan --json` object per line"
            ))
            .with_file(path)
            .with_line(line0 + 1);
        }
    }
    if e.is_eof() {
        let content = text.trim_end();
        if !content.is_empty() {
            let (line, col) = position(text, content.len());
            let full = e.to_string();
            let inner = full
                .rfind(" at line ")
                .map_or(full.as_str(), |i| &full[..i]);
            return Error::bad_input(format!(
                "{inner}: the file ends at column {col} of this line, expected {ANY}"
            ))
            .with_file(path)
            .with_line(line + 1);
        }
    }
    json_error(e, path, 0, 0, ANY)
}

const ANY: &str = "a `navigate --json` run, `plan --json` lines, an experiment results.json \
                   or a convergence file";

/// Reads `text` (the contents of `path`).
pub fn parse_input(text: &str, path: &Path) -> Result<RenderInput> {
    let mut values: Vec<(usize, usize, Value)> = Vec::new();
    let mut stream = serde_json::Deserializer::from_str(text).into_iter::<Value>();
    let mut start = 0;
    while let Some(item) = stream.next() {
        let first_is_plan = values.first().is_some_and(|(_, _, v)| is_plan(v));
        let v = item.map_err(|e| stream_error(&e, text, start, first_is_plan, path))?;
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

    /// A plan line cut short at the end of line N is reported on line N, not
    /// on line N + 1 where the parser notices; the end of the file on the
    /// last line with text.
    #[test]
    fn a_cut_plan_line_is_reported_on_its_own_line() {
        let p = Path::new("p.jsonl");
        let good = "{\"planner\":\"astar\",\"start\":[0,0],\"goal\":[1,1]}";
        let cut = "{\"planner\": \"astar\", \"start\": [0,0]";
        // Third of four lines cut short (the tester's p3.jsonl).
        let text = format!("{good}\n{good}\n{cut}\n{good}\n");
        let e = parse_input(&text, p).unwrap_err();
        assert_eq!(e.line(), Some(3), "{e}");
        assert!(e.message().contains("cut short"), "{e}");
        assert!(e.message().contains("column 35"), "{e}");
        // The first line cut short, the next line a plan.
        let e = parse_input(&format!("{cut}\n\n{good}\n"), p).unwrap_err();
        assert_eq!(e.line(), Some(1), "{e}");
        // Cut inside a string.
        let e = parse_input(&format!("{good}\n{{\"planner\": \"ast\n{good}\n"), p).unwrap_err();
        assert_eq!(e.line(), Some(2), "{e}");
        // The last line cut short, followed by line ends: its own line.
        for tail in ["", "\n", "\n\n\r\n"] {
            let e = parse_input(&format!("{good}\n{cut}{tail}"), p).unwrap_err();
            assert_eq!(e.line(), Some(2), "{tail:?}: {e}");
            assert!(e.message().contains("column 35"), "{e}");
        }
        // A pretty-printed run with an error on line 3 still says line 3.
        let e = parse_input("{\n  \"trace\": {\n    \"t\": [0.0,,]\n  }\n}\n", p).unwrap_err();
        assert_eq!(e.line(), Some(3), "{e}");
        // A pretty-printed run cut short: the last line with text.
        let e = parse_input("{\n  \"trace\": {\n    \"t\": [0.0\n\n", p).unwrap_err();
        assert_eq!(e.line(), Some(3), "{e}");
        // A syntax error inside a complete plan line stays on its line and column.
        let e = parse_input(&format!("{good}\n{{\"planner\":,}}\n{good}\n"), p).unwrap_err();
        assert_eq!(e.line(), Some(2), "{e}");
        assert!(!e.message().contains("cut short"), "{e}");
    }
}
