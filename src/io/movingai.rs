//! MovingAI grid benchmarks: `.map` files and `.scen` scenario files.
//!
//! Format reference: N. Sturtevant, "Benchmarks for Grid-Based Pathfinding",
//! IEEE Transactions on Computational Intelligence and AI in Games 4(2), 2012,
//! and <https://movingai.com/benchmarks/formats.html>. The exact rules this
//! reader applies (and the quirks it tolerates) are listed in `docs/formats.md`.
//!
//! A `.map` file is four header lines, `type octile`, `height H`, `width W`,
//! `map`, then `H` rows of `W` characters: `.`, `G`, `S` passable, `@`, `O`,
//! `T`, `W` blocked (`#` is accepted as blocked too, as in the project's own
//! text maps). A `.scen` file is a `version 1` line, then one query per line:
//! bucket, map, width, height, start x, start y, goal x, goal y, optimal length.

use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::{Cell, Grid, MAX_CELLS, cell_char};

/// The characters a map row may hold, for error messages.
const MAP_CHARS: &str = ". G S (free) or @ O T W # (blocked)";

/// Splits text into lines with their 1-based numbers, accepting `\n` and
/// `\r\n` line ends and skipping a leading UTF-8 byte order mark.
fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // A final line end ends the last line; it does not start an empty one.
    let text = text.strip_suffix('\n').unwrap_or(text);
    text.split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .enumerate()
        .map(|(i, l)| (i + 1, l))
}

/// Parses a header size (`height` or `width`): a positive decimal integer.
fn parse_size(value: &str, key: &str, file: &Path, line: usize) -> Result<usize> {
    let bad = || {
        Error::bad_input(format!(
            "`{value}` is not a valid map {key}, expected a positive integer"
        ))
        .with_file(file)
        .with_line(line)
        .with_field(key)
    };
    if value.is_empty() || !value.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    match value.parse::<usize>() {
        Ok(0) => Err(
            Error::bad_input(format!("map {key} is 0, expected a positive integer"))
                .with_file(file)
                .with_line(line)
                .with_field(key),
        ),
        Ok(n) => Ok(n),
        // All digits but does not fit: certainly too large for a grid.
        Err(_) => Err(Error::bad_input(format!(
            "map {key} {value} is too large, the limit is {MAX_CELLS} cells"
        ))
        .with_file(file)
        .with_line(line)
        .with_field(key)),
    }
}

/// Parses the header line `key VALUE` expected at `line`.
fn header_value<'a>(
    found: Option<(usize, &'a str)>,
    key: &str,
    example: &str,
    file: &Path,
    expected_line: usize,
) -> Result<(usize, &'a str)> {
    let Some((line, text)) = found else {
        return Err(Error::bad_input(format!(
            "file ends before the `{key}` header line, expected `{example}` on line {expected_line}"
        ))
        .with_file(file)
        .with_line(expected_line)
        .with_field(key));
    };
    let mut words = text.split_whitespace();
    match (words.next(), words.next(), words.next()) {
        (Some(k), Some(v), None) if k == key => Ok((line, v)),
        _ => Err(Error::bad_input(format!(
            "expected the header line `{example}`, found `{}`",
            text.trim()
        ))
        .with_file(file)
        .with_line(line)
        .with_field(key)),
    }
}

/// Parses the text of a MovingAI `.map` file. `file` is used only in messages.
///
/// Accepts any word after `type` (the benchmarks use `octile`), CRLF line ends
/// and any text after the last map row. A size above [`MAX_CELLS`] fails before
/// anything is allocated.
pub fn parse_map(text: &str, file: &Path) -> Result<Grid> {
    if text.trim().is_empty() {
        return Err(Error::bad_input(
            "file is empty, expected a MovingAI map starting with the line `type octile`",
        )
        .with_file(file)
        .with_line(1));
    }
    let mut lines = numbered_lines(text);
    header_value(lines.next(), "type", "type octile", file, 1)?;
    let (hline, hval) = header_value(lines.next(), "height", "height H", file, 2)?;
    let height = parse_size(hval, "height", file, hline)?;
    let (wline, wval) = header_value(lines.next(), "width", "width W", file, 3)?;
    let width = parse_size(wval, "width", file, wline)?;
    match lines.next() {
        Some((_, l)) if l.trim() == "map" => {}
        Some((line, l)) => {
            return Err(Error::bad_input(format!(
                "expected the header line `map`, found `{}`",
                l.trim()
            ))
            .with_file(file)
            .with_line(line)
            .with_field("map"));
        }
        None => {
            return Err(Error::bad_input(
                "file ends before the `map` header line, expected `map` on line 4",
            )
            .with_file(file)
            .with_line(4)
            .with_field("map"));
        }
    }
    // Fails fast on a huge header, before anything is allocated; then reads
    // the rows into a vector that grows only with the text actually present,
    // so a small file claiming a large map never reserves the large map.
    crate::grid::check_size(width, height)
        .map_err(|e| e.with_file(file).with_line(hline).with_field("height"))?;
    let mut blocked = Vec::with_capacity((width * height).min(text.len()));
    for y in 0..height {
        let Some((line, row)) = lines.next() else {
            return Err(Error::bad_input(format!(
                "the map has {y} rows, expected {height} (the `height` on line {hline})"
            ))
            .with_file(file)
            .with_line(hline)
            .with_field("height"));
        };
        let mut n = 0usize;
        for (x, ch) in row.chars().enumerate() {
            n = x + 1;
            if x >= width {
                continue; // counted for the "too long" message below
            }
            match cell_char(ch) {
                Some(b) => blocked.push(b),
                None => {
                    return Err(Error::bad_input(format!(
                        "map row {}, column {} (cell x={x}, y={y}): unknown map character {ch:?}, expected one of {MAP_CHARS}",
                        y + 1,
                        x + 1
                    ))
                    .with_file(file)
                    .with_line(line));
                }
            }
        }
        if n != width {
            let what = if n < width { "short" } else { "long" };
            return Err(Error::bad_input(format!(
                "map row {} is too {what}: {n} characters, expected {width} (the `width` on line {wline})",
                y + 1
            ))
            .with_file(file)
            .with_line(line));
        }
    }
    super::grid_from_cells(width, height, &blocked).map_err(|e| e.with_file(file))
}

/// Reads a MovingAI `.map` file.
pub fn read_map(path: &Path) -> Result<Grid> {
    let text = super::read_text(path)?;
    parse_map(&text, path)
}

/// Writes a grid as a MovingAI `.map` file: the four header lines, then one
/// row per line, `.` free and `@` blocked. Resolution and origin are not part
/// of the format and are dropped.
pub fn write_map(grid: &Grid) -> String {
    let mut out = String::with_capacity(40 + (grid.width() + 1) * grid.height());
    out.push_str(&format!(
        "type octile\nheight {}\nwidth {}\nmap\n",
        grid.height(),
        grid.width()
    ));
    for (i, &b) in grid.blocked_cells().iter().enumerate() {
        out.push(if b { '@' } else { '.' });
        if (i + 1) % grid.width() == 0 {
            out.push('\n');
        }
    }
    out
}

/// One query of a MovingAI `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenEntry {
    /// The bucket (queries of similar optimal length share a bucket).
    pub bucket: u32,
    /// The map file named by the line, as written.
    pub map: String,
    /// Width of the map the query was made for.
    pub width: usize,
    /// Height of the map the query was made for.
    pub height: usize,
    /// Start cell (x = column, y = row from the top).
    pub start: Cell,
    /// Goal cell.
    pub goal: Cell,
    /// Optimal octile path length (diagonal sqrt 2, no corner cutting), in cells.
    pub optimal: f64,
    /// The 1-based line of the file the query came from.
    pub line: usize,
}

/// Names of the nine columns of a `.scen` line, for messages.
const SCEN_COLUMNS: [&str; 9] = [
    "bucket",
    "map",
    "width",
    "height",
    "start x",
    "start y",
    "goal x",
    "goal y",
    "optimal length",
];

/// Splits a `.scen` line into fields: on tabs when the line has the nine
/// tab-separated fields (so a map name may hold spaces), else on runs of blanks.
fn scen_fields(line: &str) -> Vec<&str> {
    let tabbed: Vec<&str> = line
        .split('\t')
        .map(str::trim)
        .filter(|f| !f.is_empty())
        .collect();
    if tabbed.len() == SCEN_COLUMNS.len() {
        tabbed
    } else {
        line.split_whitespace().collect()
    }
}

/// Parses the text of a MovingAI `.scen` file. `file` is used only in messages.
///
/// The first line should be `version 1` (`version 1.0` is accepted); a file
/// without a version line (older benchmark files) is read as the same nine
/// columns. Blank lines are skipped. Coordinates must lie inside the width and
/// height given on their line; compare with the map using [`check_scen`].
/// A file without a single query (empty, or only the `version` line) is
/// refused.
pub fn parse_scen(text: &str, file: &Path) -> Result<Vec<ScenEntry>> {
    if text.trim().is_empty() {
        return Err(Error::bad_input(
            "file is empty, expected a MovingAI scenario starting with the line `version 1`",
        )
        .with_file(file)
        .with_line(1));
    }
    let mut entries = Vec::new();
    for (line, raw) in numbered_lines(text) {
        let mut words = raw.split_whitespace();
        let Some(first) = words.next() else {
            continue;
        };
        if first == "version" {
            let v = words.next();
            let more = words.next();
            if line != 1 || !matches!(v, Some("1" | "1.0")) || more.is_some() {
                let msg = if line != 1 {
                    "a `version` line may only be the first line".to_string()
                } else {
                    format!(
                        "unsupported scenario version `{}`, expected `version 1`",
                        raw.trim()
                    )
                };
                return Err(Error::bad_input(msg)
                    .with_file(file)
                    .with_line(line)
                    .with_field("version"));
            }
            continue;
        }
        let fields = scen_fields(raw);
        if fields.len() != SCEN_COLUMNS.len() {
            let what = if fields.len() < SCEN_COLUMNS.len() {
                "few"
            } else {
                "many"
            };
            return Err(Error::bad_input(format!(
                "too {what} columns: {} found, expected 9 separated by tabs: {}",
                fields.len(),
                SCEN_COLUMNS.join(", ")
            ))
            .with_file(file)
            .with_line(line));
        }
        entries.push(parse_scen_line(&fields, file, line)?);
    }
    if entries.is_empty() {
        // Only a `version` line (and blank lines): a scenario without a
        // query is refused like an empty file, not run as zero queries.
        return Err(Error::bad_input(format!(
            "the file has no queries (only the `version` line), expected at least one query line after it: {}",
            SCEN_COLUMNS.join(", ")
        ))
        .with_file(file)
        .with_line(1));
    }
    Ok(entries)
}

/// Parses the nine fields of one `.scen` line.
fn parse_scen_line(fields: &[&str], file: &Path, line: usize) -> Result<ScenEntry> {
    let err = |col: usize, what: &str| {
        Error::bad_input(format!("`{}` {what}", fields[col]))
            .with_file(file)
            .with_line(line)
            .with_field(SCEN_COLUMNS[col])
    };
    let int = |col: usize| -> Result<u64> {
        let f = fields[col];
        if f.is_empty() || !f.bytes().all(|b| b.is_ascii_digit()) {
            return Err(err(col, "is not a non-negative integer"));
        }
        f.parse::<u64>().map_err(|_| err(col, "is too large"))
    };
    let bucket = u32::try_from(int(0)?).map_err(|_| err(0, "is too large"))?;
    let map = fields[1].to_string();
    let size = |col: usize| -> Result<usize> {
        match int(col)? {
            0 => Err(err(
                col,
                "is not a valid map size, expected a positive integer",
            )),
            n => usize::try_from(n).map_err(|_| err(col, "is too large")),
        }
    };
    let width = size(2)?;
    let height = size(3)?;
    let coord = |col: usize, limit: usize, axis: &str| -> Result<i32> {
        let v = int(col)?;
        if v >= limit as u64 {
            return Err(Error::bad_input(format!(
                "{} {v} is outside the map: {axis} must be in 0..{limit} for the {width} x {height} map of this line",
                SCEN_COLUMNS[col]
            ))
            .with_file(file)
            .with_line(line)
            .with_field(SCEN_COLUMNS[col]));
        }
        i32::try_from(v).map_err(|_| err(col, "is too large"))
    };
    let start = Cell::new(coord(4, width, "x")?, coord(5, height, "y")?);
    let goal = Cell::new(coord(6, width, "x")?, coord(7, height, "y")?);
    let optimal: f64 = fields[8]
        .parse()
        .map_err(|_| err(8, "is not a number, expected the optimal path length"))?;
    if !(optimal.is_finite() && optimal >= 0.0) {
        return Err(err(
            8,
            "is not a valid length, expected a finite number >= 0",
        ));
    }
    Ok(ScenEntry {
        bucket,
        map,
        width,
        height,
        start,
        goal,
        optimal,
        line,
    })
}

/// Reads a MovingAI `.scen` file.
pub fn read_scen(path: &Path) -> Result<Vec<ScenEntry>> {
    let text = super::read_text(path)?;
    parse_scen(&text, path)
}

/// Checks scenario entries against the map they are used with: the width and
/// height of every line must equal the map's, and start and goal must lie on
/// the map. `file` (the `.scen` file) is used in messages.
pub fn check_scen(entries: &[ScenEntry], grid: &Grid, file: &Path) -> Result<()> {
    for e in entries {
        if e.width != grid.width() || e.height != grid.height() {
            return Err(Error::bad_input(format!(
                "the scenario is for a {} x {} map (width x height), but the map is {} x {}",
                e.width,
                e.height,
                grid.width(),
                grid.height()
            ))
            .with_file(file)
            .with_line(e.line)
            .with_field("width"));
        }
        for (what, c) in [("start", e.start), ("goal", e.goal)] {
            if !grid.contains(c) {
                return Err(Error::bad_input(format!(
                    "{what} {c} is outside the {} x {} map",
                    grid.width(),
                    grid.height()
                ))
                .with_file(file)
                .with_line(e.line)
                .with_field(what));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_map_has_one_line_per_row_and_reads_back() {
        let g = Grid::from_rows(&["..#.", "#...", "...."]).unwrap();
        let text = write_map(&g);
        assert_eq!(
            text,
            "type octile\nheight 3\nwidth 4\nmap\n..@.\n@...\n....\n"
        );
        let back = parse_map(&text, Path::new("w.map")).unwrap();
        assert_eq!((back.width(), back.height()), (4, 3));
        assert_eq!(back.blocked_cells(), g.blocked_cells());
    }

    /// The header's sizes are digits only, and the fourth line is `map`.
    #[test]
    fn a_size_with_a_sign_and_a_missing_map_line_are_refused() {
        let f = Path::new("w.map");
        for bad in ["+3", "3x", "-3", ""] {
            let text = format!("type octile\nheight {bad}\nwidth 4\nmap\n....\n....\n....\n");
            let e = parse_map(&text, f).unwrap_err();
            assert_eq!(e.field(), Some("height"), "{bad:?}: {e}");
        }
        // `+3` reads as 3 to Rust's integer parser: the digits test refuses it.
        let e = parse_map(
            "type octile\nheight +3\nwidth 4\nmap\n....\n....\n....\n",
            f,
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("`+3` is not a valid map height"),
            "{e}"
        );
        let text = "type octile\nheight 1\nwidth 4\nmaps\n....\n";
        let e = parse_map(text, f).unwrap_err();
        assert!(
            e.to_string().contains("expected the header line `map`"),
            "{e}"
        );
    }

    #[test]
    fn scenario_lines_read_by_tabs_or_blanks_and_are_checked_against_the_map() {
        let f = Path::new("t.scen");
        let text = "version 1\n\n0\tmy map.map\t4\t3\t0\t1\t3\t2\t3.41421356\n2 other.map 4 3 3 0 0 0 4.5\n";
        let e = parse_scen(text, f).unwrap();
        assert_eq!(e.len(), 2);
        assert_eq!(
            (e[0].bucket, e[0].map.as_str(), e[0].width, e[0].height),
            (0, "my map.map", 4, 3)
        );
        assert_eq!(
            (e[0].start, e[0].goal, e[0].optimal, e[0].line),
            (Cell::new(0, 1), Cell::new(3, 2), 3.41421356, 3)
        );
        assert_eq!(
            (
                e[1].bucket,
                e[1].map.as_str(),
                e[1].start,
                e[1].goal,
                e[1].line
            ),
            (2, "other.map", Cell::new(3, 0), Cell::new(0, 0), 4)
        );
        // Without a version line the same columns are read.
        assert_eq!(
            parse_scen("1 m.map 4 3 0 0 1 1 1.5\n", f).unwrap()[0].bucket,
            1
        );
        let g = Grid::from_rows(&["....", "....", "...."]).unwrap();
        assert!(check_scen(&e, &g, f).is_ok());
        let wide = Grid::from_rows(&[".....", ".....", "....."]).unwrap();
        let err = check_scen(&e, &wide, f).unwrap_err().to_string();
        assert!(err.contains("4 x 3 map") && err.contains("5 x 3"), "{err}");
        let tall = Grid::from_rows(&["....", "....", "....", "...."]).unwrap();
        assert!(check_scen(&e, &tall, f).is_err());
    }

    #[test]
    fn bad_scenario_lines_are_refused_with_their_field() {
        let f = Path::new("t.scen");
        let refused = |text: &str, needle: &str| {
            let e = parse_scen(text, f).unwrap_err().to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        };
        refused(
            "version 2\n0 m.map 4 3 0 0 1 1 1.5\n",
            "unsupported scenario version",
        );
        refused(
            "version 1 extra\n0 m.map 4 3 0 0 1 1 1.5\n",
            "unsupported scenario version",
        );
        refused(
            "0 m.map 4 3 0 0 1 1 1.5\nversion 1\n",
            "may only be the first line",
        );
        refused("version 1\n", "no queries");
        refused("version 1\n0 m.map 4 3 0 0 1 1\n", "too few columns");
        refused("version 1\n0 m.map 4 3 0 0 1 1 1.5 9\n", "too many columns");
        refused(
            "version 1\n0 m.map 4 3 4 0 1 1 1.5\n",
            "start x 4 is outside the map",
        );
        refused(
            "version 1\n0 m.map 4 3 0 3 1 1 1.5\n",
            "start y 3 is outside the map",
        );
        refused(
            "version 1\n0 m.map 4 3 0 0 1 2.5 1.5\n",
            "not a non-negative integer",
        );
        refused(
            "version 1\n0 m.map 0 3 0 0 1 1 1.5\n",
            "not a valid map size",
        );
        refused("version 1\n0 m.map 4 3 0 0 1 1 -1\n", "not a valid length");
        refused("version 1\n0 m.map 4 3 0 0 1 1 inf\n", "not a valid length");
        assert_eq!(
            parse_scen("version 1.0\n0 m.map 4 3 3 2 0 0 0\n", f).unwrap()[0].start,
            Cell::new(3, 2)
        );
    }

    #[test]
    fn a_map_header_names_the_key_it_expects() {
        let f = Path::new("t.map");
        let g = parse_map("type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n", f).unwrap();
        assert_eq!((g.width(), g.height(), g.count_blocked()), (3, 2, 1));
        let e = parse_map("type octile\nwidth 3\nheight 2\nmap\n.@.\n...\n", f).unwrap_err();
        assert!(e.to_string().contains("found `width 3`"), "{e}");
        // A row of the wrong length is named short or long.
        let e = parse_map("type octile\nheight 2\nwidth 3\nmap\n.@\n...\n", f).unwrap_err();
        assert!(e.to_string().contains("row 1 is too short: 2"), "{e}");
        let e = parse_map("type octile\nheight 2\nwidth 3\nmap\n.@.\n....\n", f).unwrap_err();
        assert!(e.to_string().contains("row 2 is too long: 4"), "{e}");
    }

    #[test]
    fn a_scenario_file_reads_as_its_text_parses() {
        let dir = crate::io::scratch_dir("scen");
        let path = dir.join("t.scen");
        let text = "version 1\n0 m.map 4 3 0 0 1 1 1.5\n3 m.map 4 3 2 1 0 2 2.5\n";
        std::fs::write(&path, text).unwrap();
        let read = read_scen(&path);
        std::fs::remove_dir_all(&dir).unwrap();
        let read = read.unwrap();
        assert_eq!(read.len(), 2);
        assert_eq!(read, parse_scen(text, &path).unwrap());
        assert_eq!((read[1].bucket, read[1].start), (3, Cell::new(2, 1)));
        assert!(read_scen(&dir.join("missing.scen")).is_err());
    }
}
