//! ROS map_server maps: a YAML description plus a PGM image.
//!
//! The YAML is the flat `key: value` file written by `map_saver`:
//!
//! ```yaml
//! image: warehouse.pgm        # relative to this file
//! resolution: 0.05            # metres per pixel
//! origin: [-10.0, -10.0, 0.0] # x, y, yaw of the bottom-left pixel's corner
//! negate: 0
//! occupied_thresh: 0.65
//! free_thresh: 0.196
//! mode: trinary               # optional: trinary (default), scale, raw
//! ```
//!
//! Pixels are classified exactly as map_server does (ROS 1 `image_loader.cpp`,
//! ROS 2 `nav2_map_server`): with `v` the sample and `m` the PGM maxval, the
//! occupancy probability is `p = (m - v) / m`, or `p = v / m` when `negate` is
//! set; a pixel is occupied when `p > occupied_thresh`, free when
//! `p < free_thresh`, otherwise unknown (trinary) or of intermediate occupancy
//! (scale). The binary grid blocks occupied and intermediate cells, and blocks
//! unknown cells unless [`MapLoadOptions::unknown_is_free`] is set. In `raw`
//! mode the (negated) sample scaled to 0..=255 is the occupancy in percent:
//! 0..=100 is thresholded as `p = value / 100`, above 100 (255 is ROS's -1)
//! is unknown. The top image row is the top map row. Rotated maps (yaw != 0)
//! are refused. The full rules are in `docs/formats.md`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::MapLoadOptions;
use crate::error::{Error, Result};
use crate::grid::{Grid, Point};

/// How map_server turns pixel values into occupancy (`mode` in the YAML).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapMode {
    /// Occupied, free or unknown by the two thresholds (the default).
    #[default]
    Trinary,
    /// Occupied or free by the thresholds, an intermediate occupancy between them.
    Scale,
    /// The pixel value is the occupancy in percent; above 100 is unknown.
    Raw,
}

/// The contents of a map_server YAML file.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMapYaml {
    /// The image file as written (relative to the YAML file unless absolute).
    pub image: PathBuf,
    /// The 1-based line of the `image` key, for messages about the image.
    pub image_line: usize,
    /// Metres per pixel.
    pub resolution: f64,
    /// World pose `[x, y, yaw]` of the bottom-left corner of the image.
    pub origin: [f64; 3],
    /// Dark pixels are free and light ones occupied (the reverse of the default).
    pub negate: bool,
    /// Occupancy probability above which a pixel is occupied, in `[0, 1]`.
    pub occupied_thresh: f64,
    /// Occupancy probability below which a pixel is free, in `[0, 1]`.
    pub free_thresh: f64,
    /// How pixel values map to occupancy.
    pub mode: MapMode,
}

/// The occupancy of one pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Occupancy {
    /// Below `free_thresh`.
    Free,
    /// Above `occupied_thresh`.
    Occupied,
    /// Between the thresholds in scale mode: known, partly occupied (blocked on a grid).
    Intermediate,
    /// Unknown: between the thresholds in trinary mode, above 100 in raw mode.
    Unknown,
}

/// A greyscale image read from a PGM file (P5 binary or P2 plain).
#[derive(Debug, Clone, PartialEq)]
pub struct Pgm {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Largest sample value, 1..=65535 (white).
    pub maxval: u16,
    /// Samples, row-major from the top row.
    pub samples: Vec<u16>,
}

/// A YAML value: a scalar (unquoted text) or a sequence of scalars.
#[derive(Debug, Clone)]
enum Value {
    Scalar(String),
    Seq(Vec<String>),
}

/// Removes a `#` comment (one at the start or after a blank, outside quotes).
/// A quote opens a quoted scalar only where a scalar starts (after a blank,
/// `:`, `[`, `,` or `-`), so `robot's map.pgm` is plain text.
fn strip_comment(line: &str) -> &str {
    let mut quote: Option<char> = None;
    let mut prev = ' ';
    for (i, ch) in line.char_indices() {
        let at_start = matches!(prev, ' ' | '\t' | ':' | '[' | ',' | '-');
        match quote {
            Some(q) if ch == q => quote = None,
            Some(_) => {}
            None if (ch == '"' || ch == '\'') && at_start => quote = Some(ch),
            None if ch == '#' && matches!(prev, ' ' | '\t') => return &line[..i],
            None => {}
        }
        prev = ch;
    }
    line
}

/// Unquotes a YAML scalar (`'..'` with `''` escapes, `".."` with backslash escapes).
fn unquote(s: &str) -> Option<String> {
    let s = s.trim();
    if let Some(inner) = s.strip_prefix('\'') {
        return inner.strip_suffix('\'').map(|i| i.replace("''", "'"));
    }
    if let Some(inner) = s.strip_prefix('"') {
        let inner = inner.strip_suffix('"')?;
        let mut out = String::new();
        let mut chars = inner.chars();
        while let Some(c) = chars.next() {
            if c == '\\' {
                match chars.next()? {
                    'n' => out.push('\n'),
                    't' => out.push('\t'),
                    other => out.push(other),
                }
            } else {
                out.push(c);
            }
        }
        return Some(out);
    }
    Some(s.to_string())
}

/// Parses the flat YAML subset map_server files use: `key: value` lines,
/// `#` comments, quoted strings, `[a, b, c]` flow sequences and `- item`
/// block sequences. Returns each key with its value and 1-based line.
fn parse_flat_yaml(text: &str, file: &Path) -> Result<HashMap<String, (usize, Value)>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut map: HashMap<String, (usize, Value)> = HashMap::new();
    let mut open_seq: Option<String> = None; // key whose block sequence is being read
    for (i, raw) in text.split('\n').enumerate() {
        let line = i + 1;
        let raw = raw.strip_suffix('\r').unwrap_or(raw);
        let content = strip_comment(raw);
        let trimmed = content.trim();
        if trimmed.is_empty() || trimmed == "---" || trimmed == "..." {
            continue;
        }
        let err = |msg: String| Error::bad_input(msg).with_file(file).with_line(line);
        if let Some(item) = trimmed
            .strip_prefix('-')
            .filter(|r| r.is_empty() || r.starts_with([' ', '\t']))
        {
            let Some(key) = &open_seq else {
                return Err(err(
                    "a `- item` line outside a sequence, expected flat `key: value` lines".into(),
                ));
            };
            let item = unquote(item).ok_or_else(|| err("unterminated quoted string".into()))?;
            if let Some((_, Value::Seq(items))) = map.get_mut(key) {
                items.push(item);
            }
            continue;
        }
        open_seq = None;
        if content.starts_with([' ', '\t']) {
            return Err(err(format!(
                "indented line `{trimmed}`: nested YAML is not supported, expected flat `key: value` lines"
            )));
        }
        let colon = trimmed.char_indices().find(|&(i, c)| {
            c == ':'
                && trimmed[i + 1..]
                    .chars()
                    .next()
                    .is_none_or(|n| n == ' ' || n == '\t')
        });
        let Some((colon, _)) = colon else {
            return Err(err(format!("`{trimmed}` is not a `key: value` line")));
        };
        let key =
            unquote(&trimmed[..colon]).ok_or_else(|| err("unterminated quoted key".into()))?;
        let key = key.trim().to_string();
        let value = trimmed[colon + 1..].trim();
        if let Some((first, _)) = map.get(&key) {
            return Err(err(format!(
                "key `{key}` is given twice (first on line {first})"
            ))
            .with_field(key));
        }
        let value = if value.is_empty() {
            open_seq = Some(key.clone());
            Value::Seq(Vec::new())
        } else if let Some(inner) = value.strip_prefix('[') {
            let inner = inner.strip_suffix(']').ok_or_else(|| {
                err(format!("`{value}` is missing its closing `]`")).with_field(key.clone())
            })?;
            let mut items = Vec::new();
            if !inner.trim().is_empty() {
                for item in inner.split(',') {
                    items.push(unquote(item).ok_or_else(|| {
                        err("unterminated quoted string".into()).with_field(key.clone())
                    })?);
                }
            }
            Value::Seq(items)
        } else {
            Value::Scalar(unquote(value).ok_or_else(|| {
                err(format!("`{value}` is an unterminated quoted string")).with_field(key.clone())
            })?)
        };
        map.insert(key, (line, value));
    }
    Ok(map)
}

/// Parses a finite number, or explains what was expected.
fn number(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The keys of a map_server YAML file, for its checks: each error names
/// the file, the key's line and the key.
struct YamlKeys<'a> {
    map: &'a HashMap<String, (usize, Value)>,
    file: &'a Path,
}

impl YamlKeys<'_> {
    /// The line and value of `key`; `what` describes it when it is missing.
    fn get(&self, key: &str, what: &str) -> Result<(usize, &Value)> {
        self.map.get(key).map(|(l, v)| (*l, v)).ok_or_else(|| {
            Error::bad_input(format!("missing key `{key}`, expected `{key}: {what}`"))
                .with_file(self.file)
                .with_field(key)
        })
    }

    fn bad(&self, line: usize, key: &str, msg: String) -> Error {
        Error::bad_input(msg)
            .with_file(self.file)
            .with_line(line)
            .with_field(key)
    }

    /// The line and non-empty scalar value of `key`.
    fn scalar(&self, key: &str, what: &str) -> Result<(usize, &str)> {
        let (line, v) = self.get(key, what)?;
        match v {
            Value::Scalar(s) if !s.trim().is_empty() => Ok((line, s.as_str())),
            // `key:` with nothing after it (and no `- item` lines).
            Value::Scalar(_) => Err(self.bad(line, key, format!("empty value, expected {what}"))),
            Value::Seq(items) if items.is_empty() => {
                Err(self.bad(line, key, format!("empty value, expected {what}")))
            }
            Value::Seq(_) => Err(self.bad(line, key, format!("expected {what}, found a sequence"))),
        }
    }

    /// `resolution`: metres per pixel, above 0.
    fn resolution(&self) -> Result<f64> {
        let (line, s) = self.scalar("resolution", "metres per pixel")?;
        number(s).filter(|&r| r > 0.0).ok_or_else(|| {
            self.bad(
                line,
                "resolution",
                format!(
                    "`{s}` is not a valid resolution, expected a number > 0 (metres per pixel)"
                ),
            )
        })
    }

    /// `origin`: `[x, y, yaw]` with yaw 0.
    fn origin(&self) -> Result<[f64; 3]> {
        let (line, v) = self.get("origin", "[x, y, yaw]")?;
        let items: Vec<&str> = match v {
            Value::Seq(items) => items.iter().map(String::as_str).collect(),
            Value::Scalar(s) => {
                return Err(self.bad(
                    line,
                    "origin",
                    format!("`{s}` is not a sequence, expected [x, y, yaw]"),
                ));
            }
        };
        let parsed: Vec<Option<f64>> = items.iter().map(|s| number(s)).collect();
        let origin = match parsed.as_slice() {
            [Some(x), Some(y), Some(yaw)] => [*x, *y, *yaw],
            _ => {
                return Err(self.bad(
                    line,
                    "origin",
                    format!(
                        "[{}] is not a valid origin, expected three numbers [x, y, yaw]",
                        items.join(", ")
                    ),
                ));
            }
        };
        if origin[2] != 0.0 {
            return Err(self.bad(
                line,
                "origin",
                format!("yaw {} is not 0: rotated maps are not supported", origin[2]),
            ));
        }
        Ok(origin)
    }

    /// `negate`: 0 or 1 (or a boolean).
    fn negate(&self) -> Result<bool> {
        let (line, s) = self.scalar("negate", "0 or 1")?;
        match s.trim() {
            "0" | "false" | "False" | "FALSE" => Ok(false),
            "1" | "true" | "True" | "TRUE" => Ok(true),
            other => Err(self.bad(
                line,
                "negate",
                format!("`{other}` is not valid, expected 0 or 1"),
            )),
        }
    }

    /// A threshold: its line and a probability in [0, 1].
    fn thresh(&self, key: &str) -> Result<(usize, f64)> {
        let (line, s) = self.scalar(key, "a probability in [0, 1]")?;
        match number(s) {
            Some(t) if (0.0..=1.0).contains(&t) => Ok((line, t)),
            _ => Err(self.bad(
                line,
                key,
                format!("`{s}` is out of range, expected a probability in [0, 1]"),
            )),
        }
    }

    /// `occupied_thresh` and `free_thresh`, free at most occupied.
    fn thresholds(&self) -> Result<(f64, f64)> {
        let (occ_line, occupied_thresh) = self.thresh("occupied_thresh")?;
        let (_, free_thresh) = self.thresh("free_thresh")?;
        if free_thresh > occupied_thresh {
            return Err(self.bad(
                occ_line,
                "occupied_thresh",
                format!(
                    "occupied_thresh {occupied_thresh} is below free_thresh {free_thresh}, expected free_thresh <= occupied_thresh"
                ),
            ));
        }
        Ok((occupied_thresh, free_thresh))
    }

    /// `mode` (optional, default trinary).
    fn mode(&self) -> Result<MapMode> {
        if !self.map.contains_key("mode") {
            return Ok(MapMode::Trinary);
        }
        let (line, s) = self.scalar("mode", "trinary, scale or raw")?;
        match s.trim() {
            "trinary" => Ok(MapMode::Trinary),
            "scale" => Ok(MapMode::Scale),
            "raw" => Ok(MapMode::Raw),
            other => Err(self.bad(
                line,
                "mode",
                format!("`{other}` is not a map mode, expected trinary, scale or raw"),
            )),
        }
    }
}

/// Parses the text of a map_server YAML file. `file` is used in messages.
///
/// Required keys (as in map_server): `image`, `resolution`, `origin`,
/// `negate`, `occupied_thresh`, `free_thresh`; `mode` is optional. Other keys
/// are ignored, as map_server ignores them. Checked in that order.
pub fn parse_yaml(text: &str, file: &Path) -> Result<RosMapYaml> {
    if text.trim().is_empty() {
        return Err(Error::bad_input(
            "file is empty, expected a ROS map_server YAML with image, resolution, origin, negate, occupied_thresh and free_thresh",
        )
        .with_file(file)
        .with_line(1));
    }
    let map = parse_flat_yaml(text, file)?;
    if map.is_empty() {
        return Err(Error::bad_input(
            "file has no keys (only comments or blank lines), expected a ROS map_server YAML with image, resolution, origin, negate, occupied_thresh and free_thresh",
        )
        .with_file(file)
        .with_line(1));
    }
    let keys = YamlKeys { map: &map, file };
    let (image_line, image) = keys.scalar("image", "FILE.pgm")?;
    let resolution = keys.resolution()?;
    let origin = keys.origin()?;
    let negate = keys.negate()?;
    let (occupied_thresh, free_thresh) = keys.thresholds()?;
    let mode = keys.mode()?;
    Ok(RosMapYaml {
        image: PathBuf::from(image.trim()),
        image_line,
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

/// Netpbm whitespace: blank, tab, line feed, vertical tab, form feed, carriage return.
fn is_pnm_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r')
}

/// Reads header tokens of a PGM file, tracking lines for messages.
struct PgmReader<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    /// The line of the last byte of the last number read (for end-of-file messages).
    token_line: usize,
    file: &'a Path,
}

impl PgmReader<'_> {
    fn err(&self, msg: String) -> Error {
        Error::bad_input(msg)
            .with_file(self.file)
            .with_line(self.line)
    }

    /// An error at the end of the file, placed on the last line with content.
    fn eof_err(&self, msg: String) -> Error {
        Error::bad_input(msg)
            .with_file(self.file)
            .with_line(self.token_line)
    }

    /// Skips whitespace and `#` comments (to the end of their line).
    fn skip_blanks(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            if b == b'#' {
                while let Some(&c) = self.bytes.get(self.pos) {
                    if c == b'\n' || c == b'\r' {
                        break;
                    }
                    self.pos += 1;
                }
            } else if is_pnm_space(b) {
                if b == b'\n' {
                    self.line += 1;
                }
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    /// Reads an unsigned decimal number after blanks; `what` names it in messages.
    fn number(&mut self, what: &str) -> Result<u64> {
        self.skip_blanks();
        let start = self.pos;
        while self.bytes.get(self.pos).is_some_and(u8::is_ascii_digit) {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(match self.bytes.get(self.pos) {
                None => self.eof_err(format!("truncated image: the file ends before the {what}")),
                Some(&b) => self.err(format!(
                    "unexpected {:?} where the {what} should be, expected a non-negative integer",
                    char::from(b)
                )),
            });
        }
        self.token_line = self.line;
        // Digits only: parsing fails only on overflow.
        let digits = std::str::from_utf8(&self.bytes[start..self.pos]).unwrap_or("");
        digits
            .parse::<u64>()
            .map_err(|_| self.err(format!("the {what} {digits} is too large")))
    }
}

/// Parses a PGM image: P5 (binary, 8-bit for maxval < 256, else 16-bit
/// big-endian) or P2 (plain decimal), with `#` comments in the header and the
/// netpbm whitespace rules. Only the first image of a multi-image file is read.
pub fn parse_pgm(bytes: &[u8], file: &Path) -> Result<Pgm> {
    let mut r = PgmReader {
        bytes,
        pos: 0,
        line: 1,
        token_line: 1,
        file,
    };
    let plain = r.magic()?;
    let (width, height, maxval) = r.header()?;
    let samples = if plain {
        r.plain_raster(width, height, maxval)?
    } else {
        r.binary_raster(width, height, maxval)?
    };
    Ok(Pgm {
        width,
        height,
        maxval,
        samples,
    })
}

impl PgmReader<'_> {
    /// The magic number: whether the image is plain (P2) rather than binary
    /// (P5); other images are refused by name.
    fn magic(&mut self) -> Result<bool> {
        let bytes = self.bytes;
        if bytes.is_empty() {
            return Err(self.err("file is empty, expected a PGM image (P5 or P2)".into()));
        }
        let magic = bytes.get(..2).unwrap_or(bytes);
        let plain = match magic {
            b"P5" => false,
            b"P2" => true,
            b"P1" | b"P4" => {
                return Err(
                    self.err("a PBM (bitmap) image, expected a PGM image (P5 or P2)".into())
                );
            }
            b"P3" | b"P6" => {
                return Err(
                    self.err("a PPM (colour) image, expected a PGM image (P5 or P2)".into())
                );
            }
            _ if bytes.starts_with(b"\x89PNG") => {
                return Err(self.err(
                    "a PNG image, expected a PGM image (P5 or P2); convert it to PGM first".into(),
                ));
            }
            _ => {
                return Err(self.err(
                    "not a PGM image: expected the magic number P5 or P2 at the start".into(),
                ));
            }
        };
        self.pos = 2;
        if !bytes.get(2).is_some_and(|&b| is_pnm_space(b) || b == b'#') {
            return Err(
                self.err("not a PGM image: expected whitespace after the magic number".into())
            );
        }
        Ok(plain)
    }

    /// The header after the magic number: width, height and maxval, checked.
    fn header(&mut self) -> Result<(usize, usize, u16)> {
        let file = self.file;
        // Each header error is reported on the line of the token that is wrong
        // (the header may spread its numbers over several lines and comments).
        let width = self.number("width")?;
        let width_line = self.token_line;
        let height = self.number("height")?;
        let height_line = self.token_line;
        let maxval = self.number("maxval")?;
        let maxval_line = self.token_line;
        let at = |line: usize, field: &str, msg: String| {
            Error::bad_input(msg)
                .with_file(file)
                .with_line(line)
                .with_field(field)
        };
        for (value, line, field) in [
            (width, width_line, "width"),
            (height, height_line, "height"),
        ] {
            if value == 0 {
                return Err(at(
                    line,
                    field,
                    format!("image size {width} x {height} is empty, expected at least 1 x 1"),
                ));
            }
        }
        if !(1..=65535).contains(&maxval) {
            return Err(at(
                maxval_line,
                "maxval",
                format!("maxval {maxval} is out of range, expected 1..=65535"),
            ));
        }
        let maxval = maxval as u16;
        let (width, height) = match (usize::try_from(width), usize::try_from(height)) {
            (Ok(w), Ok(h)) => (w, h),
            (Err(_), _) => {
                return Err(at(
                    width_line,
                    "width",
                    format!("image size {width} x {height} is too large"),
                ));
            }
            (_, Err(_)) => {
                return Err(at(
                    height_line,
                    "height",
                    format!("image size {width} x {height} is too large"),
                ));
            }
        };
        // Too many cells in all: reported on the line of the height, the token
        // that completes the size.
        crate::grid::check_size(width, height).map_err(|e| {
            e.with_file(file)
                .with_line(height_line)
                .with_field("height")
        })?;
        Ok((width, height, maxval))
    }

    /// The pixel values of a plain (P2) image, decimal numbers after the header.
    fn plain_raster(&mut self, width: usize, height: usize, maxval: u16) -> Result<Vec<u16>> {
        let n = width * height;
        let mut samples = Vec::with_capacity(n.min(self.bytes.len() / 2 + 1));
        for i in 0..n {
            self.skip_blanks();
            if self.pos >= self.bytes.len() {
                return Err(self.eof_err(format!(
                    "truncated image: {i} of {n} pixel values ({width} x {height}) before the end of the file"
                )));
            }
            let v = self.number("pixel value")?;
            if v > u64::from(maxval) {
                return Err(self.err(format!(
                    "pixel value {v} at x={}, y={} is above maxval {maxval}",
                    i % width,
                    i / width
                )));
            }
            samples.push(v as u16);
        }
        Ok(samples)
    }

    /// The pixel values of a binary (P5) image: one whitespace byte after
    /// maxval, then 1 byte a pixel (maxval < 256) or 2, big-endian.
    fn binary_raster(&mut self, width: usize, height: usize, maxval: u16) -> Result<Vec<u16>> {
        let (bytes, file) = (self.bytes, self.file);
        let n = width * height;
        // Exactly one whitespace byte separates maxval from the raster.
        match bytes.get(self.pos) {
            Some(&b) if is_pnm_space(b) => self.pos += 1,
            Some(_) => return Err(self.err("expected one whitespace byte after maxval".into())),
            None => {
                return Err(self.err(format!(
                    "truncated image: no pixel data, expected {width} x {height} pixels"
                )));
            }
        }
        let bps = if maxval < 256 { 1 } else { 2 };
        let raster = &bytes[self.pos..];
        let need = n * bps;
        if raster.len() < need {
            return Err(Error::bad_input(format!(
                "truncated image: {} bytes of pixel data, expected {need} ({width} x {height} pixels at {bps} byte(s) each)",
                raster.len()
            ))
            .with_file(file));
        }
        let mut samples = Vec::with_capacity(n);
        for i in 0..n {
            let v = if bps == 1 {
                u16::from(raster[i])
            } else {
                u16::from_be_bytes([raster[2 * i], raster[2 * i + 1]])
            };
            if v > maxval {
                return Err(Error::bad_input(format!(
                    "pixel value {v} at x={}, y={} is above maxval {maxval}",
                    i % width,
                    i / width
                ))
                .with_file(file));
            }
            samples.push(v);
        }
        Ok(samples)
    }
}

/// Classifies one pixel as map_server does (see the module documentation).
pub fn classify(sample: u16, maxval: u16, meta: &RosMapYaml) -> Occupancy {
    let m = f64::from(maxval.max(1));
    let v = f64::from(sample.min(maxval));
    let (p, between) = match meta.mode {
        MapMode::Raw => {
            // ROS 1 applies negate before the raw pass-through; 16-bit images
            // are scaled to 0..=255 first, as nav2_map_server does.
            let v = if meta.negate { m - v } else { v };
            let value = (v * 255.0 / m).round();
            if value > 100.0 {
                return Occupancy::Unknown;
            }
            (value / 100.0, Occupancy::Unknown)
        }
        MapMode::Trinary | MapMode::Scale => {
            let p = if meta.negate { v / m } else { (m - v) / m };
            let between = if meta.mode == MapMode::Scale {
                Occupancy::Intermediate
            } else {
                Occupancy::Unknown
            };
            (p, between)
        }
    };
    if p > meta.occupied_thresh {
        Occupancy::Occupied
    } else if p < meta.free_thresh {
        Occupancy::Free
    } else {
        between
    }
}

/// Builds the grid of a parsed image and YAML: occupied and intermediate
/// pixels blocked, unknown ones blocked unless `opts.unknown_is_free`, with the
/// YAML's resolution and origin.
pub fn to_grid(pgm: &Pgm, meta: &RosMapYaml, opts: &MapLoadOptions) -> Result<Grid> {
    // The class depends on the sample value only: classify each value once.
    let table: Vec<bool> = (0..=pgm.maxval)
        .map(|v| match classify(v, pgm.maxval, meta) {
            Occupancy::Free => false,
            Occupancy::Occupied | Occupancy::Intermediate => true,
            Occupancy::Unknown => !opts.unknown_is_free,
        })
        .collect();
    let blocked: Vec<bool> = pgm
        .samples
        .iter()
        .map(|&s| table.get(usize::from(s)).copied().unwrap_or(true))
        .collect();
    super::grid_from_cells(pgm.width, pgm.height, &blocked)?
        .with_resolution(meta.resolution)?
        .with_origin(Point::new(meta.origin[0], meta.origin[1]))
}

/// Reads a map_server YAML file and the PGM image it names.
pub fn read_ros_map(path: &Path, opts: &MapLoadOptions) -> Result<Grid> {
    let text = super::read_text(path)?;
    let meta = parse_yaml(&text, path)?;
    let image_path = image_path(path, &meta);
    let bytes = super::read_limited(&image_path).map_err(|f| {
        let msg = match f {
            super::ReadFailure::Io(e) => {
                format!("cannot read the image {}: {e}", image_path.display())
            }
            super::ReadFailure::Refused(why) => {
                format!("the image {} {why}", image_path.display())
            }
        };
        Error::bad_input(msg)
            .with_file(path)
            .with_line(meta.image_line)
            .with_field("image")
    })?;
    let pgm = parse_pgm(&bytes, &image_path)?;
    to_grid(&pgm, &meta, opts).map_err(|e| e.with_file(path))
}

/// The image path of a YAML file: relative to the YAML's directory unless absolute.
pub fn image_path(yaml: &Path, meta: &RosMapYaml) -> PathBuf {
    match yaml.parent() {
        Some(dir) => dir.join(&meta.image),
        None => meta.image.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_and_plain_pgm_read_alike_and_other_images_are_refused() {
        let file = Path::new("t.pgm");
        let binary = parse_pgm(b"P5\n3 1\n255\n\x00\x7f\xff", file).unwrap();
        let plain = parse_pgm(b"P2\n3 1\n255\n0 127 255\n", file).unwrap();
        for p in [&binary, &plain] {
            assert_eq!((p.width, p.height, p.maxval), (3, 1, 255));
            assert_eq!(p.samples, vec![0, 127, 255]);
        }
        let e = parse_pgm(b"P6\n1 1\n255\n\x00\x00\x00", file).unwrap_err();
        assert!(e.to_string().contains("PPM"), "{e}");
    }

    #[test]
    fn every_yaml_key_is_read_through_comments_quotes_and_sequences() {
        let text = "# a map_server map\n\
                    image: 'robot''s map.pgm'  # the image\n\
                    resolution: 0.05\n\
                    origin:\n  - -1.5\n  - 2.25 # metres\n  - 0\n\
                    negate: 1\n\
                    occupied_thresh: 0.7\n\
                    free_thresh: 0.2\n\
                    mode: scale\n\
                    unknown_key: ignored\n";
        let m = parse_yaml(text, Path::new("m.yaml")).unwrap();
        assert_eq!(m.image, PathBuf::from("robot's map.pgm"));
        assert_eq!(m.image_line, 2);
        assert_eq!(m.resolution, 0.05);
        assert_eq!(m.origin, [-1.5, 2.25, 0.0]);
        assert!(m.negate);
        assert_eq!((m.occupied_thresh, m.free_thresh), (0.7, 0.2));
        assert_eq!(m.mode, MapMode::Scale);
        let flow = "image: \"a\\\"b.pgm\"\nresolution: 1\norigin: [0, 0.5, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let m = parse_yaml(flow, Path::new("m.yaml")).unwrap();
        assert_eq!(m.image, PathBuf::from("a\"b.pgm"));
        assert_eq!(
            (m.origin, m.negate, m.mode),
            ([0.0, 0.5, 0.0], false, MapMode::Trinary)
        );
        // A colon inside a value is not a key's; a missing key is named.
        let e = parse_yaml("image: c:map.pgm\nresolution: 1\n", Path::new("m.yaml")).unwrap_err();
        assert!(e.to_string().contains("origin"), "{e}");
        let e = parse_yaml("image: m.pgm\nimage: n.pgm\n", Path::new("m.yaml")).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
        // A key with nothing after it, or only blanks, is an empty value.
        for empty in [
            "resolution:\n",
            "resolution:   \n",
            "resolution: ''\n",
            "resolution: \" \"\n",
        ] {
            let text = format!("image: m.pgm\n{empty}origin: [0, 0, 0]\n");
            let e = parse_yaml(&text, Path::new("m.yaml")).unwrap_err();
            assert_eq!(e.field(), Some("resolution"), "{e}");
            assert!(e.to_string().contains("empty value"), "{e}");
        }
    }

    #[test]
    fn pixels_are_classified_by_mode_negate_and_thresholds() {
        let mut meta = parse_yaml(
            "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
            Path::new("m.yaml"),
        )
        .unwrap();
        // Trinary: dark is occupied, light free, between unknown.
        assert_eq!(classify(0, 255, &meta), Occupancy::Occupied);
        assert_eq!(classify(255, 255, &meta), Occupancy::Free);
        assert_eq!(classify(128, 255, &meta), Occupancy::Unknown);
        assert_eq!(classify(60_000, 65_535, &meta), Occupancy::Free);
        meta.mode = MapMode::Scale;
        assert_eq!(classify(128, 255, &meta), Occupancy::Intermediate);
        meta.negate = true;
        assert_eq!(classify(0, 255, &meta), Occupancy::Free);
        assert_eq!(classify(255, 255, &meta), Occupancy::Occupied);
        // Raw: the value is the occupancy in percent, above 100 unknown.
        meta.mode = MapMode::Raw;
        meta.negate = false;
        assert_eq!(classify(90, 255, &meta), Occupancy::Occupied);
        assert_eq!(classify(10, 255, &meta), Occupancy::Free);
        assert_eq!(classify(50, 255, &meta), Occupancy::Unknown);
        assert_eq!(classify(101, 255, &meta), Occupancy::Unknown);
        // 16-bit raw is scaled to 0..=255 first: 65535 * 15 / 255 reads 15.
        assert_eq!(classify(3855, 65_535, &meta), Occupancy::Free);
        assert_eq!(classify(65_535, 65_535, &meta), Occupancy::Unknown);
        // A probability exactly on a threshold is neither occupied nor free
        // (map_server: `p > occupied_thresh`, `p < free_thresh`).
        meta.mode = MapMode::Trinary;
        (meta.occupied_thresh, meta.free_thresh) = (0.75, 0.25);
        assert_eq!(classify(0, 4, &meta), Occupancy::Occupied);
        assert_eq!(classify(1, 4, &meta), Occupancy::Unknown);
        assert_eq!(classify(3, 4, &meta), Occupancy::Unknown);
        assert_eq!(classify(4, 4, &meta), Occupancy::Free);
    }

    #[test]
    fn sixteen_bit_and_commented_headers_read_and_short_rasters_are_refused() {
        let file = Path::new("t.pgm");
        let wide = parse_pgm(
            b"P5\n# two pixels\n2 1\n# deep\n1000\n\x03\xe8\x01\x02",
            file,
        )
        .unwrap();
        assert_eq!((wide.width, wide.height, wide.maxval), (2, 1, 1000));
        assert_eq!(wide.samples, vec![1000, 258]);
        let tall = parse_pgm(b"P2 1 12 65535 1 2 3 4 5 6 7 8 9 10 11 65535", file).unwrap();
        assert_eq!((tall.width, tall.height, tall.maxval), (1, 12, 65_535));
        assert_eq!(tall.samples[11], 65_535);
        let e = parse_pgm(b"P5\n2 1\n255\n\x00", file).unwrap_err();
        assert!(e.to_string().contains("truncated"), "{e}");
        let e = parse_pgm(b"P5\n1 1\n9\n\x0a", file).unwrap_err();
        assert!(e.to_string().contains("above maxval"), "{e}");
    }

    /// A `#` after a blank inside a quoted scalar is part of it, in either
    /// quotes; a tab after a key's colon separates it as a blank does.
    #[test]
    fn a_hash_inside_quotes_is_text_and_a_tab_follows_a_colon() {
        let text = "image: \"map #1.pgm\" # the image\nresolution:\t0.05\norigin:\t[0, 0, 0]\n\
                    negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let m = parse_yaml(text, Path::new("m.yaml")).unwrap();
        assert_eq!(m.image, PathBuf::from("map #1.pgm"));
        assert_eq!(m.resolution, 0.05);
        let text = "image: 'map #2.pgm'\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n\
                    occupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let m = parse_yaml(text, Path::new("m.yaml")).unwrap();
        assert_eq!(m.image, PathBuf::from("map #2.pgm"));
        assert_eq!(strip_comment("a: \"b #c\" # d"), "a: \"b #c\" ");
    }

    /// A binary image of several rows reads every pixel, row by row: 2 x 2
    /// and 2 x 3 (whose width over its height would be 0 pixels).
    #[test]
    fn a_binary_image_of_several_rows_reads_every_pixel() {
        let file = Path::new("t.pgm");
        let square = parse_pgm(b"P5\n2 2\n255\n\x00\x40\x80\xff", file).unwrap();
        assert_eq!((square.width, square.height), (2, 2));
        assert_eq!(square.samples, vec![0, 64, 128, 255]);
        let tall = parse_pgm(b"P5\n2 3\n255\n\x01\x02\x03\x04\x05\x06", file).unwrap();
        assert_eq!(tall.samples, vec![1, 2, 3, 4, 5, 6]);
        let e = parse_pgm(b"P5\n2 2\n255\n\x00\x40\x80", file).unwrap_err();
        assert!(
            e.to_string().contains("3 bytes of pixel data, expected 4"),
            "{e}"
        );
    }

    /// In raw mode a value of exactly 100 is certainly occupied; 101 is
    /// unknown.
    #[test]
    fn a_raw_value_of_100_is_occupied() {
        let mut meta = parse_yaml(
            "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n\
             free_thresh: 0.196\nmode: raw\n",
            Path::new("m.yaml"),
        )
        .unwrap();
        assert_eq!(meta.mode, MapMode::Raw);
        assert_eq!(classify(100, 255, &meta), Occupancy::Occupied);
        assert_eq!(classify(101, 255, &meta), Occupancy::Unknown);
        meta.negate = true;
        assert_eq!(classify(155, 255, &meta), Occupancy::Occupied);
    }
}
