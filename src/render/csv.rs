//! Comma-separated values (RFC 4180) of saved runs, plans and results, for
//! spreadsheets, pandas, R or MATLAB (`render INPUT --out FILE.csv`, and
//! `trace.csv` beside `navigate --out`'s `run.json`).
//!
//! Every file has one header line; lines end with CRLF as RFC 4180 asks
//! (every reader named above accepts it). Numbers are written in Rust's
//! shortest round-trip form, so a value read back is the value written; an
//! absent value is an empty field. A field holding a comma, a quote, a
//! carriage return or a newline is quoted, its quotes doubled.
//!
//! | input | one line per | columns |
//! | --- | --- | --- |
//! | a navigation run | trace step | `t, x, y, theta, v, omega, mode`, then `obstacleI_x, obstacleI_y` for each obstacle I (from 0) |
//! | plan results | path point of a query | `query, planner, start_x, start_y, goal_x, goal_y, found, length, optimal, point, x, y` (a query without a path: one line, `point` empty) |
//! | convergence curves | iteration of a run | `algorithm, run, iteration, best` (from 0; a non-finite value, nothing found yet, is empty) |
//! | experiment results | metric of a table row | `table, scenario, algorithm, n, success_rate, success_ci95_lo, success_ci95_hi, failures, metric, mean, std, median, ci95_lo, ci95_hi, metric_n, paper` (a row without metrics: one line, `metric` empty) |

use crate::error::Result;
use crate::render::schema::{ConvergenceSeries, PlanResult, RunFile};
use crate::results::Results;

/// The end of a CSV line (RFC 4180).
const EOL: &str = "\r\n";

/// One field, quoted when it must be.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\r', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A number in its shortest round-trip form: plain between 1e-5 and 1e16,
/// else in exponent form (`4.2e-14`); empty when it is not finite (JSON's
/// `null`).
fn num(v: f64) -> String {
    if !v.is_finite() {
        String::new()
    } else if v == 0.0 || (1e-5..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An optional number; empty when absent.
fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

/// Appends one line of fields.
fn line(out: &mut String, fields: &[String]) {
    out.push_str(&fields.join(","));
    out.push_str(EOL);
}

/// The trace of a navigation run, a line per step (checked first, as every
/// figure of a run is).
pub fn run_csv(run: &RunFile) -> Result<String> {
    run.validate()?;
    let tr = &run.trace;
    let mut header: Vec<String> = ["t", "x", "y", "theta", "v", "omega", "mode"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for i in 0..run.obstacles.len() {
        header.push(format!("obstacle{i}_x"));
        header.push(format!("obstacle{i}_y"));
    }
    let mut out = String::new();
    line(&mut out, &header);
    for k in 0..tr.len() {
        let mut f = vec![
            num(tr.t[k]),
            num(tr.x[k]),
            num(tr.y[k]),
            num(tr.theta[k]),
            num(tr.v[k]),
            num(tr.omega[k]),
            field(tr.mode.get(k).map_or("", |m| m.name())),
        ];
        for o in &run.obstacles {
            match o.at(k) {
                Some([x, y]) => {
                    f.push(num(x));
                    f.push(num(y));
                }
                None => f.extend([String::new(), String::new()]),
            }
        }
        line(&mut out, &f);
    }
    Ok(out)
}

/// Plan results, a line per path point of each query (numbered from 0 in
/// file order).
pub fn plans_csv(plans: &[PlanResult]) -> String {
    let mut out = String::new();
    let header = [
        "query", "planner", "start_x", "start_y", "goal_x", "goal_y", "found", "length", "optimal",
        "point", "x", "y",
    ];
    line(&mut out, &header.map(String::from));
    for (q, p) in plans.iter().enumerate() {
        let head = [
            q.to_string(),
            field(&p.planner),
            p.start[0].to_string(),
            p.start[1].to_string(),
            p.goal[0].to_string(),
            p.goal[1].to_string(),
            p.found.to_string(),
            opt(p.length),
            opt(p.optimal),
        ];
        if p.path.is_empty() {
            let mut f = head.to_vec();
            f.extend([String::new(), String::new(), String::new()]);
            line(&mut out, &f);
        }
        for (i, [x, y]) in p.path.iter().enumerate() {
            let mut f = head.to_vec();
            f.extend([i.to_string(), num(*x), num(*y)]);
            line(&mut out, &f);
        }
    }
    out
}

/// Convergence curves, a line per iteration of each run.
pub fn convergence_csv(series: &[ConvergenceSeries]) -> String {
    let mut out = String::new();
    line(
        &mut out,
        &["algorithm", "run", "iteration", "best"].map(String::from),
    );
    for s in series {
        for (r, run) in s.runs.iter().enumerate() {
            for (i, v) in run.iter().enumerate() {
                line(
                    &mut out,
                    &[field(&s.algorithm), r.to_string(), i.to_string(), num(*v)],
                );
            }
        }
    }
    out
}

/// An experiment's tables in long form: a line per metric of each row, with
/// the paper's number for that metric beside it (a metric the paper gives and
/// we do not measure gets a line with our fields empty).
pub fn results_csv(results: &Results) -> String {
    let mut out = String::new();
    let header = [
        "table",
        "scenario",
        "algorithm",
        "n",
        "success_rate",
        "success_ci95_lo",
        "success_ci95_hi",
        "failures",
        "metric",
        "mean",
        "std",
        "median",
        "ci95_lo",
        "ci95_hi",
        "metric_n",
        "paper",
    ];
    line(&mut out, &header.map(String::from));
    for t in &results.tables {
        for r in &t.rows {
            let head = [
                field(&t.id),
                field(&t.scenario),
                field(&r.algorithm),
                r.n.to_string(),
                num(r.success_rate),
                num(r.success_ci95[0]),
                num(r.success_ci95[1]),
                r.failures.to_string(),
            ];
            let mut names: Vec<&String> = r.metrics.keys().chain(r.paper.keys()).collect();
            names.sort();
            names.dedup();
            if names.is_empty() {
                let mut f = head.to_vec();
                f.extend(std::iter::repeat_n(String::new(), 8));
                line(&mut out, &f);
            }
            for name in names {
                let mut f = head.to_vec();
                f.push(field(name));
                match r.metrics.get(name) {
                    Some(m) => f.extend([
                        num(m.mean),
                        num(m.std),
                        num(m.median),
                        num(m.ci95[0]),
                        num(m.ci95[1]),
                        m.n.to_string(),
                    ]),
                    None => f.extend(std::iter::repeat_n(String::new(), 6)),
                }
                f.push(opt(r.paper.get(name).copied()));
                line(&mut out, &f);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Splits CSV text into records of fields (RFC 4180, quoted fields allowed):
    /// the reader the tests use to check what the writers write.
    fn parse(text: &str) -> Vec<Vec<String>> {
        let mut records = Vec::new();
        let mut record = Vec::new();
        let mut cur = String::new();
        let mut quoted = false;
        let mut chars = text.chars().peekable();
        let mut any = false;
        while let Some(c) = chars.next() {
            any = true;
            match (quoted, c) {
                (true, '"') if chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                (true, '"') => quoted = false,
                (true, c) => cur.push(c),
                (false, '"') => quoted = true,
                (false, ',') => record.push(std::mem::take(&mut cur)),
                (false, '\r') if chars.peek() == Some(&'\n') => {}
                (false, '\n') => {
                    record.push(std::mem::take(&mut cur));
                    records.push(std::mem::take(&mut record));
                    any = false;
                }
                (false, c) => cur.push(c),
            }
        }
        if any {
            record.push(cur);
            records.push(record);
        }
        records
    }

    #[test]
    fn fields_are_quoted_only_when_they_must_be() {
        assert_eq!(field("iaco-qdwa"), "iaco-qdwa");
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(field("two\nlines"), "\"two\nlines\"");
        // What `line` writes, a reader gives back field for field.
        let records = [
            vec!["a".to_string(), "b,c".into(), "d\"e".into()],
            vec!["1".to_string(), String::new(), "x\ny\r".into()],
        ];
        let mut out = String::new();
        for r in &records {
            line(&mut out, &r.iter().map(|f| field(f)).collect::<Vec<_>>());
        }
        assert_eq!(out.matches(EOL).count(), 2);
        assert_eq!(parse(&out), records);
    }

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.1,
            1.0 / 3.0,
            -2.5e-12,
            1e300,
            0.0,
            4.26688009257526e-14,
            12345.678,
        ] {
            assert_eq!(num(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
            assert!(num(v).len() <= 24, "{}", num(v));
        }
        assert_eq!(num(1e-14), "1e-14");
        assert_eq!(num(f64::NAN), "");
        assert_eq!(opt(None), "");
    }
}
