//! The HTML replay of a navigation run: one self-contained file (inline
//! script and style, no network access, the run embedded as JSON) that
//! animates the run on a canvas: the map, the global path, the trail, the
//! robot disc with its heading, the moving obstacles, the sensing circle;
//! play/pause, a time slider, a speed control (0.25x to 8x) and the current
//! t, v, omega, theta and mode as numbers.
//!
//! After drawing the first frame and stepping a few frames the page sets
//! `<body data-status="ok">`; a script error sets `data-status="error"` and
//! writes the message into `<pre id="errors">`. The browser test reads both.

use super::schema::RunFile;
use crate::error::{Error, Result};

/// The page; `__TITLE__` and `__RUN_JSON__` are filled in.
const TEMPLATE: &str = include_str!("replay.html");

/// Escapes text for HTML element content.
fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// JSON made safe inside a `<script>` element: `<`, `>` and `&` as `\u` escapes
/// (valid JSON, and no `</script>` can end the element early).
pub fn script_safe_json(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            _ => out.push(c),
        }
    }
    out
}

/// The replay page of `run`.
pub fn replay_html(run: &RunFile) -> Result<String> {
    run.validate()?;
    let json = serde_json::to_string(run)
        .map_err(|e| Error::failed(format!("cannot encode the run as JSON: {e}")))?;
    let title = if run.scenario.is_empty() {
        "navigation run".to_string()
    } else {
        run.scenario.clone()
    };
    let broken = || Error::failed("the replay template lost a placeholder");
    let (head, rest) = TEMPLATE.split_once("__TITLE__").ok_or_else(broken)?;
    let (middle, rest) = rest.split_once("__SEED__").ok_or_else(broken)?;
    let (middle2, tail) = rest.split_once("__RUN_JSON__").ok_or_else(broken)?;
    let mut out = String::with_capacity(TEMPLATE.len() + json.len() + title.len());
    out.push_str(head);
    out.push_str(&escape_html(&title));
    out.push_str(middle);
    // The seed as text as well: the page's JSON.parse would round it to 53 bits.
    out.push_str(&run.seed.to_string());
    out.push_str(middle2);
    out.push_str(&script_safe_json(&json));
    out.push_str(tail);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seed_is_given_exactly_beside_the_json() {
        let run: RunFile = serde_json::from_str(
            r#"{"seed": 18446744073709551615, "outcome": "success", "trace": {"dt": 0.1, "robot_radius": 0.5,
               "t": [0.0], "x": [1.0], "y": [1.0], "theta": [0.0], "v": [0.0], "omega": [0.0]}}"#,
        )
        .unwrap();
        assert_eq!(run.seed, u64::MAX);
        let html = replay_html(&run).unwrap();
        assert!(html.contains(r#"data-seed="18446744073709551615""#));
        assert!(!html.contains("__"), "every placeholder filled");
    }

    #[test]
    fn json_cannot_close_the_script() {
        let s = script_safe_json(r#"{"scenario":"</script><b>&"}"#);
        assert!(!s.contains("</script>"));
        let v: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(v["scenario"], "</script><b>&");
        assert_eq!(escape_html("a<b&\"c\""), "a&lt;b&amp;&quot;c&quot;");
    }
}
