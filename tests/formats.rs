//! The map file formats: MovingAI `.map` / `.scen` and ROS map_server YAML + PGM.

use crate::support;

/// The fuzz targets' checks (`fuzz/fuzz_targets/checks.rs`), run on the
/// property tests' inputs too.
use crate::checks;

use std::path::{Path, PathBuf};

use iaco_qdwa::grid::{Cell, Grid, Point};
use iaco_qdwa::io::movingai::{
    ScenEntry, check_scen, parse_map, parse_scen, read_map, read_scen, write_map,
};
use iaco_qdwa::io::rosmap::{MapMode, parse_pgm, parse_yaml, read_ros_map};
use iaco_qdwa::io::{MapLoadOptions, load_map};
use iaco_qdwa::{Error, ErrorKind};
use support::data;

/// The benchmark maps with their sizes and scenario files.
const BENCH: [(&str, usize, usize, &str); 3] = [
    ("arena.map", 49, 49, "arena.map.scen"),
    (
        "random-32-32-20.map",
        32,
        32,
        "random-32-32-20-random-1.scen",
    ),
    (
        "maze-128-128-10.map",
        128,
        128,
        "maze-128-128-10-even-1.scen",
    ),
];

#[test]
fn benchmark_maps_load_with_their_sizes() {
    for (map, w, h, _) in BENCH {
        let g = read_map(&data(map)).unwrap();
        assert_eq!((g.width(), g.height()), (w, h), "{map}");
        assert!(g.count_blocked() > 0 && g.count_blocked() < w * h, "{map}");
        let via_dispatch = load_map(&data(map), &MapLoadOptions::default()).unwrap();
        assert_eq!(via_dispatch, g);
    }
    // Spot checks against the text: arena's corner is a tree, (3, 1) is free.
    let g = read_map(&data("arena.map")).unwrap();
    assert!(g.is_blocked(Cell::new(0, 0)));
    assert!(g.is_free(Cell::new(3, 1)));
    assert!(g.is_blocked(Cell::new(15, 1)));
}

#[test]
fn every_scen_line_reads_back_in_range() {
    // Data lines per file (the maze file has no `version` line).
    let counts = [130, 409, 1070];
    for ((map, w, h, scen), count) in BENCH.into_iter().zip(counts) {
        let g = read_map(&data(map)).unwrap();
        let entries = read_scen(&data(scen)).unwrap();
        assert_eq!(entries.len(), count, "{scen}");
        check_scen(&entries, &g, &data(scen)).unwrap();
        for e in &entries {
            assert_eq!(e.map, map);
            assert_eq!((e.width, e.height), (w, h));
            assert!(
                g.contains(e.start) && g.contains(e.goal),
                "{scen}:{}",
                e.line
            );
            assert!(g.is_free(e.start) && g.is_free(e.goal), "{scen}:{}", e.line);
            assert!(
                e.optimal >= e.start.octile(e.goal) - 1e-6,
                "{scen}:{}",
                e.line
            );
        }
    }
}

#[test]
fn scen_fields_are_exact() {
    let e = read_scen(&data("arena.map.scen")).unwrap();
    assert_eq!(e[0].line, 2);
    assert_eq!(e[0].bucket, 0);
    assert_eq!(e[0].start, Cell::new(19, 26));
    assert_eq!(e[0].goal, Cell::new(19, 29));
    assert_eq!(e[0].optimal, 3.0);
    assert_eq!(e[1].optimal, 2.41421356);
    // CRLF file: the optimal length parses without the '\r'.
    let r = read_scen(&data("random-32-32-20-random-1.scen")).unwrap();
    assert_eq!(r[0].start, Cell::new(5, 16));
    assert_eq!(r[0].goal, Cell::new(31, 24));
    assert_eq!(r[0].optimal, 31.31370850);
    assert_eq!(r[0].bucket, 7);
    let m = read_scen(&data("maze-128-128-10-even-1.scen")).unwrap();
    assert_eq!(m[0].line, 1);
    assert_eq!(m[0].optimal, 268.85281372);
}

#[test]
fn write_then_parse_round_trips() {
    for (map, _, _, _) in BENCH {
        let g = read_map(&data(map)).unwrap();
        let text = write_map(&g);
        assert!(text.starts_with(&format!(
            "type octile\nheight {}\nwidth {}\nmap\n",
            g.height(),
            g.width()
        )));
        assert_eq!(parse_map(&text, Path::new("x.map")).unwrap(), g);
    }
    let g = Grid::from_rows(&["..@", "@..", "..."]).unwrap();
    assert_eq!(
        write_map(&g),
        "type octile\nheight 3\nwidth 3\nmap\n..@\n@..\n...\n"
    );
}

/// A scratch directory for one test, emptied first.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("formats")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `contents` to `dir/name` and returns the path.
fn put(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

/// Asserts a bad-input error at `file:line` (line `None`: no line) whose
/// message contains `needle`.
#[track_caller]
fn assert_bad(e: &Error, file: &Path, line: Option<usize>, needle: &str) {
    assert_eq!(e.kind(), ErrorKind::BadInput, "{e}");
    assert_eq!(e.file(), Some(file), "{e}");
    assert_eq!(e.line(), line, "{e}");
    assert!(e.message().contains(needle), "`{needle}` not in: {e}");
    // The rendered message leads with the location.
    let shown = e.to_string();
    let loc = match line {
        Some(l) => format!("{}:{l}: ", file.display()),
        None => format!("{}: ", file.display()),
    };
    assert!(shown.starts_with(&loc), "{shown}");
}

fn map_err(text: &str) -> Error {
    parse_map(text, Path::new("bad.map")).unwrap_err()
}

#[test]
fn map_missing_and_empty_files() {
    let dir = scratch("map_missing_and_empty");
    let missing = dir.join("nope.map");
    let e = read_map(&missing).unwrap_err();
    assert_bad(&e, &missing, None, "cannot read file");
    let e = load_map(&missing, &MapLoadOptions::default()).unwrap_err();
    assert_bad(&e, &missing, None, "cannot read file");
    let missing_scen = dir.join("nope.scen");
    assert_bad(
        &read_scen(&missing_scen).unwrap_err(),
        &missing_scen,
        None,
        "cannot read file",
    );
    let missing_yaml = dir.join("nope.yaml");
    let e = load_map(&missing_yaml, &MapLoadOptions::default()).unwrap_err();
    assert_bad(&e, &missing_yaml, None, "cannot read file");
    let empty_scen = put(&dir, "empty.scen", "");
    assert_bad(
        &read_scen(&empty_scen).unwrap_err(),
        &empty_scen,
        Some(1),
        "file is empty",
    );
    let empty_yaml = put(&dir, "empty.yaml", "");
    let e = load_map(&empty_yaml, &MapLoadOptions::default()).unwrap_err();
    assert_bad(&e, &empty_yaml, Some(1), "file is empty");
    let empty = put(&dir, "empty.map", "");
    assert_bad(
        &read_map(&empty).unwrap_err(),
        &empty,
        Some(1),
        "file is empty",
    );
    let blank = put(&dir, "blank.map", "\n\n  \n");
    assert_bad(
        &read_map(&blank).unwrap_err(),
        &blank,
        Some(1),
        "file is empty",
    );
    let binary = put(
        &dir,
        "binary.map",
        b"type octile\nheight 1\nwidth 1\nmap\n\xff\n",
    );
    assert_bad(
        &read_map(&binary).unwrap_err(),
        &binary,
        Some(5),
        "not UTF-8 text (invalid byte at offset 33)",
    );
    // A byte-order mark is skipped, and still counted in the offset.
    let bom = put(
        &dir,
        "bom.map",
        b"\xEF\xBB\xBFtype octile\nheight 1\nwidth 1\nmap\n\xff\n",
    );
    assert_bad(
        &read_map(&bom).unwrap_err(),
        &bom,
        Some(5),
        "not UTF-8 text (invalid byte at offset 36)",
    );
    assert_bad(&read_map(&dir).unwrap_err(), &dir, None, "is a directory");
}

#[test]
fn map_header_errors() {
    let f = Path::new("bad.map");
    let e = map_err("..@\n...\n");
    assert_bad(&e, f, Some(1), "expected the header line `type octile`");
    assert_eq!(e.field(), Some("type"));
    let e = map_err("type octile\nwidth 3\nheight 3\nmap\n...\n");
    assert_bad(
        &e,
        f,
        Some(2),
        "expected the header line `height H`, found `width 3`",
    );
    assert_eq!(e.field(), Some("height"));
    let e = map_err("type octile\nheight 1\nwidth 3\n...\n");
    assert_bad(&e, f, Some(4), "expected the header line `map`");
    let e = map_err("type octile\nheight 1\n");
    assert_bad(&e, f, Some(3), "file ends before the `width` header line");
    let e = map_err("type octile\nheight 1\nwidth 1\n");
    assert_bad(&e, f, Some(4), "file ends before the `map` header line");
    // Any type word is accepted, but the line is required.
    assert!(parse_map("type whatever\nheight 1\nwidth 2\nmap\n.@\n", f).is_ok());
    let e = map_err("type\nheight 1\nwidth 2\nmap\n.@\n");
    assert_bad(&e, f, Some(1), "expected the header line `type octile`");
}

#[test]
fn map_size_errors() {
    let f = Path::new("bad.map");
    let e = map_err("type octile\nheight abc\nwidth 3\nmap\n");
    assert_bad(
        &e,
        f,
        Some(2),
        "`abc` is not a valid map height, expected a positive integer",
    );
    assert_eq!(e.field(), Some("height"));
    let e = map_err("type octile\nheight 2\nwidth -3\nmap\n");
    assert_bad(&e, f, Some(3), "`-3` is not a valid map width");
    assert_eq!(e.field(), Some("width"));
    let e = map_err("type octile\nheight 2.5\nwidth 3\nmap\n");
    assert_bad(&e, f, Some(2), "not a valid map height");
    let e = map_err("type octile\nheight 0\nwidth 3\nmap\n");
    assert_bad(&e, f, Some(2), "map height is 0");
    let e = map_err("type octile\nheight 99999999999999999999999\nwidth 3\nmap\n");
    assert_bad(&e, f, Some(2), "too large");
}

#[test]
fn huge_header_fails_fast() {
    let f = Path::new("bad.map");
    // 10^9 rows: refused on the header, before any allocation.
    let e = map_err("type octile\nheight 1000000000\nwidth 1\nmap\n.\n");
    assert_bad(&e, f, Some(2), "more than the limit");
    let e = map_err("type octile\nheight 1000000000\nwidth 1000000000\nmap\n");
    assert_bad(&e, f, Some(2), "more than the limit");
    // Within the cell limit but the rows are not there: a row-count error,
    // and memory is reserved only for the text present.
    let e = map_err("type octile\nheight 16384\nwidth 16384\nmap\n");
    assert_bad(&e, f, Some(2), "the map has 0 rows, expected 16384");
}

#[test]
fn map_row_errors() {
    let f = Path::new("bad.map");
    let head = "type octile\nheight 3\nwidth 3\nmap\n";
    let e = map_err(&format!("{head}...\n..\n...\n"));
    assert_bad(
        &e,
        f,
        Some(6),
        "map row 2 is too short: 2 characters, expected 3",
    );
    let e = map_err(&format!("{head}...\n...\n....\n"));
    assert_bad(
        &e,
        f,
        Some(7),
        "map row 3 is too long: 4 characters, expected 3",
    );
    let e = map_err(&format!("{head}...\n\n...\n"));
    assert_bad(&e, f, Some(6), "too short: 0 characters");
    let e = map_err(&format!("{head}...\n...\n"));
    assert_bad(&e, f, Some(2), "the map has 2 rows, expected 3");
    assert_eq!(e.field(), Some("height"));
    let e = map_err(&format!("{head}...\n..x\n...\n"));
    assert_bad(
        &e,
        f,
        Some(6),
        "map row 2, column 3 (cell x=2, y=1): unknown map character 'x'",
    );
    // A tab inside a row is not a map character either.
    let e = map_err(&format!("{head}...\n.\t.\n...\n"));
    assert_bad(&e, f, Some(6), "unknown map character '\\t'");
}

#[test]
fn map_quirks_crlf_trailing_text_and_letters() {
    let f = Path::new("ok.map");
    let text =
        "type octile\r\nheight 2\r\nwidth 4\r\nmap\r\n.GS@\r\nOTW#\r\nthis text is ignored\n@@@\n";
    let g = parse_map(text, f).unwrap();
    assert_eq!(g.to_rows(), vec!["...@", "@@@@"]);
    // No final newline.
    let g = parse_map("type octile\nheight 1\nwidth 2\nmap\n.@", f).unwrap();
    assert_eq!(g.to_rows(), vec![".@"]);
    // The CRLF benchmark map text, converted, equals the LF one.
    let lf = std::fs::read_to_string(data("random-32-32-20.map")).unwrap();
    let crlf = lf.replace('\n', "\r\n");
    assert_eq!(parse_map(&crlf, f).unwrap(), parse_map(&lf, f).unwrap());
}

fn scen_err(text: &str) -> Error {
    parse_scen(text, Path::new("bad.scen")).unwrap_err()
}

#[test]
fn scen_errors() {
    let f = Path::new("bad.scen");
    let e = scen_err("");
    assert_bad(&e, f, Some(1), "file is empty");
    let e = scen_err("version 2\n");
    assert_bad(&e, f, Some(1), "unsupported scenario version `version 2`");
    let e = scen_err("version 1\n0\tm.map\t4\t4\t0\t0\t1\n");
    assert_bad(&e, f, Some(2), "too few columns: 7 found, expected 9");
    let e = scen_err("version 1\n0\tm.map\t4\t4\t0\t0\t1\t1\t1.4\t9\n");
    assert_bad(&e, f, Some(2), "too many columns");
    let e = scen_err("version 1\n0\tm.map\t4\t4\t0\t0\t4\t1\t4\n");
    assert_bad(
        &e,
        f,
        Some(2),
        "goal x 4 is outside the map: x must be in 0..4",
    );
    assert_eq!(e.field(), Some("goal x"));
    let e = scen_err("version 1\n\n0\tm.map\t4\t3\t0\t3\t1\t1\t4\n");
    assert_bad(
        &e,
        f,
        Some(3),
        "start y 3 is outside the map: y must be in 0..3",
    );
    let e = scen_err("version 1\n0\tm.map\t4\t4\t-1\t0\t1\t1\t4\n");
    assert_bad(&e, f, Some(2), "`-1` is not a non-negative integer");
    assert_eq!(e.field(), Some("start x"));
    let e = scen_err("version 1\n0\tm.map\tfour\t4\t1\t0\t1\t1\t4\n");
    assert_bad(&e, f, Some(2), "`four` is not a non-negative integer");
    assert_eq!(e.field(), Some("width"));
    let e = scen_err("version 1\n0\tm.map\t4\t4\t1\t0\t1\t1\tfar\n");
    assert_bad(&e, f, Some(2), "`far` is not a number");
    let e = scen_err("version 1\n0\tm.map\t4\t4\t1\t0\t1\t1\tNaN\n");
    assert_bad(&e, f, Some(2), "expected a finite number >= 0");
    let e = scen_err("version 1\nversion 1\n");
    assert_bad(&e, f, Some(2), "may only be the first line");
    // Only the version line (and blank lines): no query, refused like an empty file.
    for text in ["version 1\n", "version 1", "version 1.0\r\n\r\n\n"] {
        let e = scen_err(text);
        assert_bad(&e, f, Some(1), "the file has no queries");
        assert!(
            e.message().contains("expected at least one query line"),
            "{e}"
        );
    }
}

#[test]
fn scen_separators_and_versions() {
    let f = Path::new("ok.scen");
    let spaces = "version 1.0\r\n3   my map.map 4 4 0 1   2 3 3.5\r\n";
    // Runs of spaces: the map name cannot hold a space then.
    assert!(parse_scen(spaces, f).is_err());
    let spaces = "version 1.0\r\n3   m.map 4 4 0 1   2 3 3.5\r\n\r\n";
    let e = parse_scen(spaces, f).unwrap();
    assert_eq!(e.len(), 1);
    assert_eq!((e[0].bucket, e[0].map.as_str(), e[0].line), (3, "m.map", 2));
    assert_eq!(
        (e[0].start, e[0].goal, e[0].optimal),
        (Cell::new(0, 1), Cell::new(2, 3), 3.5)
    );
    // Tabs: a map name may hold spaces.
    let tabs = "version 1\n3\tmy map.map\t4\t4\t0\t1\t2\t3\t3.5\n";
    assert_eq!(parse_scen(tabs, f).unwrap()[0].map, "my map.map");
}

#[test]
fn check_scen_compares_with_the_map() {
    let scen = data("arena.map.scen");
    let entries = read_scen(&scen).unwrap();
    let other = read_map(&data("random-32-32-20.map")).unwrap();
    let e = check_scen(&entries, &other, &scen).unwrap_err();
    assert_bad(
        &e,
        &scen,
        Some(2),
        "the scenario is for a 49 x 49 map (width x height), but the map is 32 x 32",
    );
    assert_eq!(e.field(), Some("width"));
    // Entries built by hand with a point off the map.
    let g = Grid::new(4, 4).unwrap();
    let bad = ScenEntry {
        bucket: 0,
        map: "m.map".into(),
        width: 4,
        height: 4,
        start: Cell::new(0, 0),
        goal: Cell::new(1, 7),
        optimal: 7.0,
        line: 12,
    };
    let e = check_scen(&[bad], &g, Path::new("x.scen")).unwrap_err();
    assert_bad(
        &e,
        Path::new("x.scen"),
        Some(12),
        "goal (1, 7) is outside the 4 x 4 map",
    );
}

fn rows(g: &Grid) -> Vec<String> {
    g.to_rows()
}

fn unknown_free() -> MapLoadOptions {
    MapLoadOptions {
        unknown_is_free: true,
    }
}

#[test]
fn ros_map_p5_trinary() {
    let yaml = data("ros/tiny.yaml");
    let g = load_map(&yaml, &MapLoadOptions::default()).unwrap();
    // 0 occupied, 255 and 254 free, 205 (p = 0.19608 > free_thresh 0.196), 100, 200, 128 unknown.
    assert_eq!(rows(&g), vec!["@.@.", ".@@@", "..@@"]);
    assert_eq!(g.resolution(), 0.05);
    assert_eq!(g.origin(), Point::new(-1.0, 2.0));
    let g = load_map(&yaml, &unknown_free()).unwrap();
    assert_eq!(rows(&g), vec!["@...", ".@..", "..@."]);
    let meta = parse_yaml(&std::fs::read_to_string(&yaml).unwrap(), &yaml).unwrap();
    assert_eq!(meta.mode, MapMode::Trinary);
    assert!(!meta.negate);
    assert_eq!((meta.occupied_thresh, meta.free_thresh), (0.65, 0.196));
}

#[test]
fn ros_map_p2_negated() {
    let yaml = data("ros/tiny_plain.yaml");
    // negate: p = v / 255; occupied above 0.7, free below 0.3.
    let g = read_ros_map(&yaml, &MapLoadOptions::default()).unwrap();
    assert_eq!(rows(&g), vec![".@@@", "@.@@", "@@.@"]);
    assert_eq!(g.resolution(), 0.5);
    let g = read_ros_map(&yaml, &unknown_free()).unwrap();
    assert_eq!(rows(&g), vec![".@@@", "@..@", "@@.."]);
    // The same pixels as the P5 fixture.
    let p2 = parse_pgm(
        &std::fs::read(data("ros/tiny_plain.pgm")).unwrap(),
        Path::new("a"),
    )
    .unwrap();
    let p5 = parse_pgm(
        &std::fs::read(data("ros/tiny.pgm")).unwrap(),
        Path::new("b"),
    )
    .unwrap();
    assert_eq!(p2, p5);
    assert_eq!((p5.width, p5.height, p5.maxval), (4, 3, 255));
    assert_eq!(&p5.samples[..4], &[0, 255, 205, 254]);
}

#[test]
fn ros_map_16_bit_scale() {
    let yaml = data("ros/tiny16.yaml");
    // maxval 1000: p = (1000 - v) / 1000; between the thresholds is blocked in scale mode.
    let g = load_map(&yaml, &MapLoadOptions::default()).unwrap();
    assert_eq!(rows(&g), vec!["@.@.", ".@@.", "..@@"]);
    assert_eq!(load_map(&yaml, &unknown_free()).unwrap(), g);
}

#[test]
fn ros_map_raw_crlf_yml() {
    let yaml = data("ros/raw.yml");
    // Raw: value / 100 against the thresholds; above 100 unknown.
    let g = load_map(&yaml, &MapLoadOptions::default()).unwrap();
    assert_eq!(rows(&g), vec![".@@@", "@@..", "@@@."]);
    let g = load_map(&yaml, &unknown_free()).unwrap();
    assert_eq!(rows(&g), vec![".@..", "@...", "@@@."]);
}

/// A valid YAML with one line replaced (or removed when `with` is empty).
fn yaml_with(key: &str, with: &str) -> String {
    let base = [
        ("image", "image: m.pgm"),
        ("resolution", "resolution: 0.05"),
        ("origin", "origin: [0.0, 0.0, 0.0]"),
        ("negate", "negate: 0"),
        ("occupied_thresh", "occupied_thresh: 0.65"),
        ("free_thresh", "free_thresh: 0.196"),
    ];
    let mut out = String::new();
    for (k, line) in base {
        let line = if k == key { with } else { line };
        if !line.is_empty() {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

fn yaml_err(text: &str) -> Error {
    parse_yaml(text, Path::new("bad.yaml")).unwrap_err()
}

#[test]
fn yaml_errors() {
    let f = Path::new("bad.yaml");
    assert!(parse_yaml(&yaml_with("", ""), f).is_ok());
    for key in [
        "image",
        "resolution",
        "origin",
        "negate",
        "occupied_thresh",
        "free_thresh",
    ] {
        let e = yaml_err(&yaml_with(key, ""));
        assert_bad(&e, f, None, &format!("missing key `{key}`"));
        assert_eq!(e.field(), Some(key));
    }
    let e = yaml_err(&yaml_with("occupied_thresh", "occupied_thresh: 1.5"));
    assert_bad(
        &e,
        f,
        Some(5),
        "`1.5` is out of range, expected a probability in [0, 1]",
    );
    assert_eq!(e.field(), Some("occupied_thresh"));
    let e = yaml_err(&yaml_with("free_thresh", "free_thresh: -0.1"));
    assert_bad(&e, f, Some(6), "`-0.1` is out of range");
    assert_eq!(e.field(), Some("free_thresh"));
    let e = yaml_err(&yaml_with("free_thresh", "free_thresh: 0.9"));
    assert_bad(&e, f, Some(5), "expected free_thresh <= occupied_thresh");
    let e = yaml_err(&yaml_with("origin", "origin: [1.0, 2.0, 0.5]"));
    assert_bad(&e, f, Some(3), "rotated maps are not supported");
    assert_eq!(e.field(), Some("origin"));
    let e = yaml_err(&yaml_with("origin", "origin: [1.0, 2.0]"));
    assert_bad(&e, f, Some(3), "expected three numbers [x, y, yaw]");
    let e = yaml_err(&yaml_with("origin", "origin: [1.0, 2.0, 0"));
    assert_bad(&e, f, Some(3), "missing its closing `]`");
    let e = yaml_err(&yaml_with("resolution", "resolution: 0"));
    assert_bad(&e, f, Some(2), "expected a number > 0");
    let e = yaml_err(&yaml_with("resolution", "resolution: fine"));
    assert_bad(&e, f, Some(2), "`fine` is not a valid resolution");
    let e = yaml_err(&yaml_with("negate", "negate: maybe"));
    assert_bad(&e, f, Some(4), "expected 0 or 1");
    let e = yaml_err(&format!("{}mode: fancy\n", yaml_with("", "")));
    assert_bad(&e, f, Some(7), "`fancy` is not a map mode");
    let e = yaml_err(&format!("{}image: again.pgm\n", yaml_with("", "")));
    assert_bad(
        &e,
        f,
        Some(7),
        "key `image` is given twice (first on line 1)",
    );
    let e = yaml_err(&yaml_with("image", "image:"));
    assert_bad(&e, f, Some(1), "empty value, expected FILE.pgm");
    let e = yaml_err(&yaml_with("image", "image: ''"));
    assert_bad(&e, f, Some(1), "empty value, expected FILE.pgm");
    let e = yaml_err(&format!("{}mode:\n", yaml_with("", "")));
    assert_bad(
        &e,
        f,
        Some(7),
        "empty value, expected trinary, scale or raw",
    );
    let e = yaml_err(&yaml_with("origin", "origin:\n  - 1\n  - 2"));
    assert_bad(&e, f, Some(3), "[1, 2] is not a valid origin");
    let e = yaml_err(&yaml_with("origin", "origin: [a, 0, 0]"));
    assert_bad(&e, f, Some(3), "expected three numbers");
    let ok = yaml_with("image", "image: robot's map.pgm # it's a comment");
    assert_eq!(
        parse_yaml(&ok, f).unwrap().image,
        PathBuf::from("robot's map.pgm")
    );
    let e = yaml_err("image m.pgm\n");
    assert_bad(&e, f, Some(1), "is not a `key: value` line");
    let e = yaml_err(&format!("{}extra:\n  nested: 1\n", yaml_with("", "")));
    assert_bad(&e, f, Some(8), "nested YAML is not supported");
    let e = yaml_err("  \n# only a comment\n\n");
    assert_bad(&e, f, Some(1), "file has no keys");
    // Unknown keys are ignored, as map_server does; comments and quotes are understood.
    let ok = format!(
        "{}extra_key: 'x # not a comment'  # a comment\n",
        yaml_with("image", "image: \"a b.pgm\" # c")
    );
    assert_eq!(parse_yaml(&ok, f).unwrap().image, PathBuf::from("a b.pgm"));
}

#[test]
fn yaml_image_errors_name_the_files() {
    let dir = scratch("yaml_image_errors");
    let yaml = put(&dir, "m.yaml", yaml_with("", ""));
    let e = read_ros_map(&yaml, &MapLoadOptions::default()).unwrap_err();
    assert_bad(&e, &yaml, Some(1), "cannot read the image");
    assert_eq!(e.field(), Some("image"));
    let img = dir.join("m.pgm");
    let cases: [(&[u8], Option<usize>, &str); 9] = [
        (b"", Some(1), "file is empty, expected a PGM image"),
        (
            b"P5\n4 3\n255\n\x00\x01\x02",
            None,
            "truncated image: 3 bytes of pixel data, expected 12",
        ),
        (
            b"P5\n2 1\n65535\n\x00\x01\x02",
            None,
            "expected 4 (2 x 1 pixels at 2 byte(s) each)",
        ),
        (
            b"P5\n4 3\n",
            Some(2),
            "truncated image: the file ends before the maxval",
        ),
        (
            b"P2\n2 2\n255\n1 2\n3\n",
            Some(5),
            "truncated image: 3 of 4 pixel values",
        ),
        (
            b"\x89PNG\r\n\x1a\n",
            Some(1),
            "a PNG image, expected a PGM image",
        ),
        (b"hello", Some(1), "not a PGM image"),
        (
            b"P2\n2 1\n0\n0 0\n",
            Some(3),
            "maxval 0 is out of range, expected 1..=65535",
        ),
        (
            b"P2\n2 1\n# c\n9\n3 10\n",
            Some(5),
            "pixel value 10 at x=1, y=0 is above maxval 9",
        ),
    ];
    for (bytes, line, needle) in cases {
        std::fs::write(&img, bytes).unwrap();
        let e = read_ros_map(&yaml, &MapLoadOptions::default()).unwrap_err();
        assert_bad(&e, &img, line, needle);
    }
    std::fs::write(&img, b"P6\n1 1\n255\n\x00\x00\x00").unwrap();
    let e = read_ros_map(&yaml, &MapLoadOptions::default()).unwrap_err();
    assert_bad(&e, &img, Some(1), "a PPM (colour) image");
    // A huge header fails fast.
    std::fs::write(&img, b"P5 100000 100000 255\n").unwrap();
    let e = read_ros_map(&yaml, &MapLoadOptions::default()).unwrap_err();
    assert_bad(&e, &img, Some(1), "more than the limit");
}

#[test]
fn pgm_header_errors_point_at_the_wrong_token() {
    let f = Path::new("h.pgm");
    // (bytes, line, field, message): the line is the one the offending token
    // stands on, not the line the reader reached after maxval.
    let cases: [(&[u8], usize, &str, &str); 8] = [
        (b"P5\n0 4\n255\n", 2, "width", "image size 0 x 4 is empty"),
        (b"P5\n4\n0\n255\n", 3, "height", "image size 4 x 0 is empty"),
        (b"P2\n# c\n0 4\n# d\n255\n", 3, "width", "is empty"),
        (b"P5\n4\n# c\n0\n255\n", 4, "height", "is empty"),
        (b"P5 0\n4\n255\n", 1, "width", "is empty"),
        (
            b"P2\n2 1\n\n\n0\n0 0\n",
            5,
            "maxval",
            "maxval 0 is out of range",
        ),
        // Too many cells in all: the line of the height token.
        (
            b"P5\n100000\n100000\n255\n",
            3,
            "height",
            "more than the limit",
        ),
        (
            b"P5\n100000\n\n100000 255\n",
            4,
            "height",
            "more than the limit",
        ),
    ];
    for (bytes, line, field, needle) in cases {
        let e = parse_pgm(bytes, f).unwrap_err();
        assert_bad(&e, f, Some(line), needle);
        assert_eq!(e.field(), Some(field), "{e}");
    }
}

#[test]
fn load_map_refuses_other_extensions() {
    let e = load_map(Path::new("map.png"), &MapLoadOptions::default()).unwrap_err();
    assert_bad(
        &e,
        Path::new("map.png"),
        None,
        "unsupported map file (extension `.png`), expected .map (MovingAI) or .yaml/.yml",
    );
    let e = load_map(Path::new("map"), &MapLoadOptions::default()).unwrap_err();
    assert_bad(&e, Path::new("map"), None, "no extension");
    // Extensions are case-insensitive.
    let dir = scratch("load_map_ext");
    let p = put(&dir, "M.MAP", "type octile\nheight 1\nwidth 1\nmap\n.\n");
    assert!(load_map(&p, &MapLoadOptions::default()).is_ok());
}

/// Runs the binary; returns (exit code, stdout, stderr).
fn run(args: &[&std::ffi::OsStr]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_iaco-qdwa"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn convert(input: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "convert".as_ref(),
        input.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ];
    args.extend(extra.iter().map(|s| std::ffi::OsStr::new(*s)));
    run(&args)
}

/// The names in a directory, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn cli_convert_writes_movingai_maps() {
    let dir = scratch("cli_convert_ok");
    let out = dir.join("arena.map");
    let (code, stdout, stderr) = convert(&data("arena.map"), &out, &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("49 x 49 cells"), "{stdout}");
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, write_map(&read_map(&data("arena.map")).unwrap()));
    // ROS map, unknown blocked by default, free with the switch; the file is replaced.
    let (code, _, stderr) = convert(&data("ros/tiny.yaml"), &out, &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("no resolution or origin"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "type octile\nheight 3\nwidth 4\nmap\n@.@.\n.@@@\n..@@\n"
    );
    let (code, _, stderr) = convert(&data("ros/tiny.yaml"), &out, &["--unknown-free"]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(
        read_map(&out).unwrap().to_rows(),
        vec!["@...", ".@..", "..@."]
    );
    // No temporary file is left behind.
    assert_eq!(listing(&dir), vec!["arena.map"]);
}

#[test]
fn cli_convert_bad_input_exits_2() {
    let dir = scratch("cli_convert_bad");
    let out = dir.join("out.map");
    let missing = dir.join("missing.map");
    let (code, _, stderr) = convert(&missing, &out, &[]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains(&format!("{}: cannot read file", missing.display())),
        "{stderr}"
    );
    let bad = put(
        &dir,
        "bad.map",
        "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n",
    );
    let (code, _, stderr) = convert(&bad, &out, &[]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains(&format!("{}:6: map row 2, column 2", bad.display())),
        "{stderr}"
    );
    let yaml = put(&dir, "m.yaml", yaml_with("free_thresh", "free_thresh: 2"));
    let (code, _, stderr) = convert(&yaml, &out, &[]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains(&format!(
            "{}:6: free_thresh: `2` is out of range",
            yaml.display()
        )),
        "{stderr}"
    );
    let (code, _, stderr) = convert(&data("arena.map"), &dir.join("out.pgm"), &[]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("--out: ") && stderr.contains("expected an output path ending in .map"),
        "{stderr}"
    );
    let (code, _, stderr) = run(&["convert".as_ref(), data("arena.map").as_os_str()]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--out"), "{stderr}");
    // A failed conversion writes nothing.
    assert_eq!(listing(&dir), vec!["bad.map", "m.yaml"]);
    // Stderr holds one message and no backtrace.
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn cli_convert_output_path_through_a_file_exits_2() {
    let dir = scratch("cli_convert_unwritable");
    // A missing directory is created; a file where a directory must be is
    // bad input, and nothing is written.
    std::fs::write(dir.join("file"), "keep").unwrap();
    let out = dir.join("file/sub/out.map");
    let (code, _, stderr) = convert(&data("arena.map"), &out, &[]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("a file stands where the path needs a directory"),
        "{stderr}"
    );
    assert_eq!(listing(&dir), vec!["file"]);
    let (code, _, stderr) = convert(&data("arena.map"), &dir.join("new/dir/out.map"), &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(dir.join("new/dir/out.map").is_file());
}

mod never_panic {
    use super::*;
    use proptest::prelude::*;

    /// Text built from the pieces the parsers look for, so that random input
    /// gets past the first checks.
    fn pieces() -> impl Strategy<Value = String> {
        let piece = prop::sample::select(vec![
            "type octile\n",
            "height ",
            "width ",
            "map\n",
            "3",
            "0",
            "-1",
            "99999999999",
            "\n",
            "\r\n",
            ".",
            "@",
            "x",
            "\t",
            " ",
            "version 1\n",
            "m.map",
            "1.5",
            "image: a.pgm\n",
            "resolution: ",
            "origin: [",
            "]",
            ", ",
            "negate: ",
            "occupied_thresh: ",
            "free_thresh: ",
            "mode: raw\n",
            "- ",
            "  ",
            "#",
            "'",
            "\"",
            ":",
            "\u{e9}",
        ]);
        prop::collection::vec(piece, 0..40).prop_map(|v| v.concat())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn text_parsers(text in pieces(), h in 1usize..5, w in 1usize..5) {
            // The fuzz targets' checks: an accepted map round-trips through
            // write_map, accepted .scen entries lie on their line's size, an
            // accepted YAML has valid fields, every error is bad input naming
            // its file.
            let map = format!("type octile\nheight {h}\nwidth {w}\nmap\n{text}");
            let scen = format!("version 1\n0\tm.map\t{w}\t{h}\t{text}");
            for input in [&text, &map] {
                checks::movingai_map(input.as_bytes());
            }
            for input in [&text, &scen] {
                checks::movingai_scen(input.as_bytes());
            }
            checks::ros_yaml(text.as_bytes());
            // The header followed by h rows of w cells drawn from the text's
            // '.' and '@' is a valid map with those cells.
            let cells: Vec<bool> = text.chars().filter(|c| *c == '.' || *c == '@').map(|c| c == '@').collect();
            if cells.len() >= w * h {
                let rows: Vec<String> = cells[..w * h]
                    .chunks(w)
                    .map(|r| r.iter().map(|&b| if b { '@' } else { '.' }).collect())
                    .collect();
                let text = format!("type octile\nheight {h}\nwidth {w}\nmap\n{}\n", rows.join("\n"));
                let g = parse_map(&text, Path::new("f")).expect("a well-formed map");
                prop_assert_eq!((g.width(), g.height()), (w, h));
                prop_assert_eq!(g.count_blocked(), cells[..w * h].iter().filter(|&&b| b).count());
            }
        }

        #[test]
        fn pgm_parser(
            bytes in prop::collection::vec(any::<u8>(), 0..64),
            text in pieces(),
            w in 0u32..5,
            h in 0u32..5,
            maxval in prop::sample::select(vec![0u32, 1, 9, 255, 256, 65535, 65536]),
        ) {
            // The fuzz target's checks: an accepted image fills width x height
            // with samples within maxval and makes a grid in every mode; every
            // error is bad input naming its file.
            let mut p5 = format!("P5\n{w} {h}\n{maxval}\n").into_bytes();
            p5.extend_from_slice(&bytes);
            let p2 = format!("P2 {w} {h} {maxval}\n{text}");
            for input in [&bytes[..], &p5, p2.as_bytes()] {
                checks::pgm(input);
            }
            // An 8-bit P5 with exactly w x h samples within maxval reads back
            // those samples; one sample short is refused.
            let (w, h) = (w as usize, h as usize);
            if w * h > 0 && bytes.len() >= w * h && (1..=255).contains(&maxval) {
                let samples: Vec<u8> = bytes[..w * h].iter().map(|&b| (u32::from(b) % (maxval + 1)) as u8).collect();
                let mut p5 = format!("P5\n{w} {h}\n{maxval}\n").into_bytes();
                p5.extend_from_slice(&samples);
                let pgm = parse_pgm(&p5, Path::new("f")).expect("a well-formed P5");
                prop_assert_eq!((pgm.width, pgm.height, u32::from(pgm.maxval)), (w, h, maxval));
                let read: Vec<u16> = samples.iter().map(|&b| u16::from(b)).collect();
                prop_assert_eq!(&pgm.samples, &read);
                let e = parse_pgm(&p5[..p5.len() - 1], Path::new("f")).expect_err("one sample short");
                prop_assert_eq!(e.kind(), ErrorKind::BadInput);
            }
        }

        #[test]
        fn random_grids_round_trip(w in 1usize..24, h in 1usize..24, cells in prop::collection::vec(any::<bool>(), 24 * 24)) {
            let mut g = Grid::new(w, h).unwrap();
            for y in 0..h {
                for x in 0..w {
                    g.set_blocked(Cell::new(x as i32, y as i32), cells[y * 24 + x]);
                }
            }
            let back = parse_map(&write_map(&g), Path::new("g.map")).unwrap();
            prop_assert_eq!(back, g);
        }

        /// The same samples as P5 and P2 read alike, and each pixel follows
        /// the map_server rule p = (maxval - v) / maxval.
        #[test]
        fn p5_p2_agree_and_classify(
            w in 1usize..6,
            h in 1usize..6,
            maxval in prop::sample::select(vec![1u16, 7, 255, 256, 1000, 65535]),
            raw in prop::collection::vec(any::<u16>(), 36),
        ) {
            let samples: Vec<u16> = raw[..w * h]
                .iter()
                .map(|&v| (u32::from(v) % (u32::from(maxval) + 1)) as u16)
                .collect();
            let mut p5 = format!("P5\n{w} {h}\n{maxval}\n").into_bytes();
            for &v in &samples {
                if maxval < 256 { p5.push(v as u8) } else { p5.extend_from_slice(&v.to_be_bytes()) }
            }
            let words: Vec<String> = samples.iter().map(u16::to_string).collect();
            let p2 = format!("P2\n# c\n{w} {h}\n{maxval}\n{}\n", words.join(" "));
            let a = parse_pgm(&p5, Path::new("a.pgm")).unwrap();
            let b = parse_pgm(p2.as_bytes(), Path::new("b.pgm")).unwrap();
            prop_assert_eq!(&a, &b);
            prop_assert_eq!(&a.samples, &samples);
            let meta = parse_yaml(&yaml_with("", ""), Path::new("m.yaml")).unwrap();
            let g = iaco_qdwa::io::rosmap::to_grid(&a, &meta, &MapLoadOptions::default()).unwrap();
            for (i, &v) in samples.iter().enumerate() {
                let p = f64::from(maxval - v) / f64::from(maxval);
                let free = p < meta.free_thresh && p <= meta.occupied_thresh;
                prop_assert_eq!(g.is_free(Cell::new((i % w) as i32, (i / w) as i32)), free);
            }
        }
    }
}
