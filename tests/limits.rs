//! Resource limits at the command line: a map header claiming a huge map, a
//! PGM header claiming a huge image and a scenario claiming a huge number of
//! steps or ants fail fast with exit status 2 and a message naming the file,
//! the parameter, its value and the limit, instead of allocating what they
//! claim. The commands run under a 256 MB address-space limit (`ulimit -v`),
//! so reserving the claimed map would abort them. See docs/robustness.md.

use std::path::{Path, PathBuf};
use std::process::Command;

use iaco_qdwa::ErrorKind;
use iaco_qdwa::grid::MAX_CELLS;
use iaco_qdwa::scenario::parse_scenario;

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-limits-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a scratch directory");
    dir
}

/// Runs the binary with `args` under `ulimit -v` (256 MB of address space);
/// returns the exit status and standard error.
fn run_limited(args: &[&str]) -> (i32, String) {
    let mut script = String::from("ulimit -v 262144 && exec \"$0\"");
    for i in 1..=args.len() {
        script.push_str(&format!(" \"${i}\""));
    }
    let out = Command::new("sh")
        .arg("-c")
        .arg(&script)
        .arg(env!("CARGO_BIN_EXE_iaco-qdwa"))
        .args(args)
        .output()
        .expect("run iaco-qdwa under sh");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temporary path")
}

/// Checks exit status 2 and that stderr holds every needle.
fn assert_bad(status: i32, stderr: &str, needles: &[&str]) {
    assert_eq!(status, 2, "expected exit status 2, stderr: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line of message: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "stderr lacks {n:?}: {stderr}");
    }
}

#[test]
fn convert_refuses_a_billion_row_header() {
    let dir = scratch("billion");
    let map = dir.join("huge.map");
    std::fs::write(&map, "type octile\nheight 1000000000\nwidth 1\nmap\n.\n").unwrap();
    let out = dir.join("out.map");
    let (status, stderr) = run_limited(&["convert", path_str(&map), "--out", path_str(&out)]);
    assert_bad(
        status,
        &stderr,
        &[
            &format!("{}:2: height:", map.display()),
            "1 x 1000000000",
            &format!("the limit of {MAX_CELLS}"),
        ],
    );
    assert!(!out.exists(), "no output on bad input");
}

#[test]
fn plan_refuses_a_huge_map_header() {
    let dir = scratch("plan");
    let map = dir.join("huge.map");
    // 2^20 x 2^20 cells: each side fits, the product does not.
    std::fs::write(&map, "type octile\nheight 1048576\nwidth 1048576\nmap\n").unwrap();
    let (status, stderr) = run_limited(&[
        "plan",
        "--map",
        path_str(&map),
        "--planner",
        "astar",
        "--start",
        "0,0",
        "--goal",
        "1,1",
    ]);
    assert_bad(
        status,
        &stderr,
        &["huge.map:2: height:", "1099511627776 cells", "268435456"],
    );
}

#[test]
fn a_header_at_the_limit_does_not_reserve_the_map() {
    // Exactly MAX_CELLS cells is allowed, but the file holds one row: the
    // parser must not reserve 2^28 cells (256 MB) before reading the rows.
    let dir = scratch("at-limit");
    let map = dir.join("claims.map");
    std::fs::write(
        &map,
        format!("type octile\nheight {MAX_CELLS}\nwidth 1\nmap\n.\n"),
    )
    .unwrap();
    let out = dir.join("out.map");
    let (status, stderr) = run_limited(&["convert", path_str(&map), "--out", path_str(&out)]);
    assert_bad(
        status,
        &stderr,
        &[
            "claims.map:2: height:",
            "the map has 1 rows, expected 268435456",
        ],
    );
}

#[test]
fn convert_refuses_a_huge_pgm_header() {
    let dir = scratch("pgm");
    let yaml = dir.join("huge.yaml");
    std::fs::write(
        &yaml,
        "image: huge.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    let out = dir.join("out.map");
    // Above the limit: refused on the header.
    std::fs::write(dir.join("huge.pgm"), b"P5\n100000 100000\n255\n\x00").unwrap();
    let (status, stderr) = run_limited(&["convert", path_str(&yaml), "--out", path_str(&out)]);
    assert_bad(
        status,
        &stderr,
        &["huge.pgm:", "100000 x 100000", "the limit of 268435456"],
    );
    // Within the limit but without its pixels: refused before allocating.
    std::fs::write(dir.join("huge.pgm"), b"P5\n16384 16384\n255\n\x00").unwrap();
    let (status, stderr) = run_limited(&["convert", path_str(&yaml), "--out", path_str(&out)]);
    assert_bad(
        status,
        &stderr,
        &["huge.pgm", "truncated image", "1 bytes of pixel data"],
    );
    // The same in plain (P2) form.
    std::fs::write(dir.join("huge.pgm"), b"P2\n16384 16384\n255\n0 0 0\n").unwrap();
    let (status, stderr) = run_limited(&["convert", path_str(&yaml), "--out", path_str(&out)]);
    assert_bad(
        status,
        &stderr,
        &["huge.pgm", "truncated image", "3 of 268435456 pixel values"],
    );
    assert!(!out.exists());
}

/// A small valid scenario with `extra` appended (new sections).
fn scenario_with(extra: &str) -> String {
    format!(
        "[map]\nrows = [\"....\", \"....\"]\n[robot]\nstart = [0.5, 0.5]\n[goal]\nposition = [3.5, 1.5]\n{extra}"
    )
}

fn scenario_err(text: &str) -> iaco_qdwa::Error {
    parse_scenario(text, Path::new("s.toml"), Path::new("."), "s").expect_err("bad scenario")
}

#[test]
fn scenario_step_count_is_bounded() {
    // 10^7 steps is the limit; 10^6 s at dt 0.01 is 10^8 steps.
    let e = scenario_err(&scenario_with("[sim]\ndt = 0.01\ntime_limit = 1e6\n"));
    assert_eq!(e.kind(), ErrorKind::BadInput);
    assert_eq!(e.field(), Some("sim.time_limit"));
    assert_eq!(e.line(), Some(9), "{e}");
    assert!(e.to_string().contains("100000000 steps"), "{e}");
    assert!(e.to_string().contains("10,000,000"), "{e}");
    // A tiny dt alone reaches the limit too; inf and NaN are out of range.
    let e = scenario_err(&scenario_with("[sim]\ndt = 1e-300\n"));
    assert_eq!(e.field(), Some("sim.time_limit"), "{e}");
    for bad in ["inf", "nan", "-1.0", "0.0"] {
        let e = scenario_err(&scenario_with(&format!("[sim]\ndt = {bad}\n")));
        assert_eq!(e.field(), Some("sim.dt"), "{bad}: {e}");
        assert!(e.to_string().contains("(0, inf)"), "{e}");
    }
    // Exactly at the limit is accepted.
    let ok = scenario_with("[sim]\ndt = 0.1\ntime_limit = 1e6\n");
    parse_scenario(&ok, Path::new("s.toml"), Path::new("."), "s").expect("10^7 steps");
}

#[test]
fn scenario_ant_and_iteration_counts_are_bounded() {
    for (key, value, range) in [
        ("ants", "100001", "[1, 100000]"),
        ("ants", "0", "[1, 100000]"),
        ("iterations", "1000001", "[1, 1000000]"),
        ("ants", "18446744073709551615", "[1, 100000]"),
    ] {
        let e = scenario_err(&scenario_with(&format!("[aco]\n{key} = {value}\n")));
        assert_eq!(e.kind(), ErrorKind::BadInput);
        let msg = e.to_string();
        if value.len() < 19 {
            assert_eq!(e.field(), Some(format!("aco.{key}").as_str()), "{msg}");
            assert!(msg.contains(value) && msg.contains(range), "{msg}");
        } else {
            // Beyond i64: TOML itself refuses the integer, on its line.
            assert_eq!(e.line(), Some(8), "{msg}");
        }
    }
    let e = scenario_err(&scenario_with("[pso]\nparticles = 100001\n"));
    assert_eq!(e.field(), Some("pso.particles"));
}

#[test]
fn scenario_rows_are_checked_before_the_grid_is_allocated() {
    // A first row of 2^15 cells and 2^13 - 1 empty rows claims 2^28 cells
    // from 57 KB of text; the short second row is refused before any grid
    // of that size is allocated (see tests/data/fuzz/scenario_toml/).
    let w = 1usize << 15;
    let mut rows = vec![format!("\"{}\"", ".".repeat(w))];
    rows.extend(std::iter::repeat_n("\"\"".to_string(), (1 << 13) - 1));
    let text = format!(
        "[map]\nrows = [{}]\n[robot]\nstart = [0.5, 0.5]\n[goal]\nposition = [1.5, 0.5]\n",
        rows.join(",")
    );
    let e = scenario_err(&text);
    assert_eq!(e.field(), Some("map.rows[1]"));
    assert!(
        e.to_string()
            .contains("row 2 (from the top) is empty, expected 32768"),
        "{e}"
    );
}

#[test]
fn special_and_oversized_files_are_refused_before_reading() {
    let dir = scratch("special");
    let out = dir.join("out.map");
    // An image that never ends: refused, not read until memory runs out.
    let yaml = dir.join("zero.yaml");
    std::fs::write(
        &yaml,
        "image: /dev/zero\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    let (status, stderr) = run_limited(&["convert", path_str(&yaml), "--out", path_str(&out)]);
    assert_bad(
        status,
        &stderr,
        &[
            "zero.yaml:1: image: the image /dev/zero is not a regular file",
            "expected a file",
        ],
    );
    // A FIFO with no writer would block a reader forever.
    let fifo = dir.join("pipe.map");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("run mkfifo");
    assert!(made.success());
    let (status, stderr) = run_limited(&["convert", path_str(&fifo), "--out", path_str(&out)]);
    assert_bad(status, &stderr, &["pipe.map: is not a regular file"]);
    // A (sparse) file one byte over 1 GiB: refused on its size.
    let big = dir.join("big.map");
    std::fs::File::create(&big)
        .and_then(|f| f.set_len((1 << 30) + 1))
        .expect("create a sparse file");
    let (status, stderr) = run_limited(&["convert", path_str(&big), "--out", path_str(&out)]);
    assert_bad(
        status,
        &stderr,
        &["big.map: is 1073741825 bytes, more than the limit of 1073741824 bytes"],
    );
    let _ = std::fs::remove_file(&big);
    assert!(!out.exists());
}

#[test]
fn scenarios_check_reports_limits_with_exit_2() {
    let dir = scratch("check");
    let cases: [(&str, String, &[&str]); 4] = [
        (
            "steps.toml",
            scenario_with("[sim]\ndt = 0.01\ntime_limit = 1e6\n"),
            &[
                "steps.toml:9: sim.time_limit:",
                "100000000 steps",
                "10,000,000",
            ],
        ),
        (
            "ants.toml",
            scenario_with("[aco]\nants = 100001\n"),
            &[
                "ants.toml:8: aco.ants:",
                "100001 is out of range",
                "[1, 100000]",
            ],
        ),
        (
            "iterations.toml",
            scenario_with("[aco]\niterations = 1000001\n"),
            &["iterations.toml:8: aco.iterations:", "[1, 1000000]"],
        ),
        (
            "dt.toml",
            scenario_with("[sim]\ndt = nan\n"),
            &["dt.toml:8: sim.dt:", "NaN is out of range", "(0, inf)"],
        ),
    ];
    for (name, text, needles) in cases {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let (status, stderr) = run_limited(&["scenarios", "--check", path_str(&file)]);
        assert_bad(status, &stderr, needles);
    }
    // The rows that used to reserve 2^28 cells.
    let rows = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fuzz/scenario_toml/rows-long-first-row-many-empty.toml");
    let (status, stderr) = run_limited(&["scenarios", "--check", path_str(&rows)]);
    assert_bad(
        status,
        &stderr,
        &[
            "map.rows[1]:",
            "row 2 (from the top) is empty, expected 32768",
        ],
    );
    // A device is refused, not read.
    let (status, stderr) = run_limited(&["scenarios", "--check", "/dev/zero"]);
    assert_bad(status, &stderr, &["/dev/zero: is not a regular file"]);
}

#[test]
fn render_refuses_a_device_as_input() {
    let dir = scratch("render");
    let out = dir.join("out.svg");
    let (status, stderr) = run_limited(&["render", "/dev/zero", "--out", path_str(&out)]);
    assert_bad(status, &stderr, &["/dev/zero: is not a regular file"]);
    assert!(!out.exists());
}

#[test]
fn experiment_refuses_huge_run_and_job_counts() {
    let dir = scratch("experiment");
    let out = dir.join("out");
    for (flag, value, needles) in [
        (
            "--runs",
            "100001",
            &["--runs: 100001 is out of range", "[1, 100000]"][..],
        ),
        (
            "--runs",
            "0",
            &["--runs: 0 is out of range", "[1, 100000]"][..],
        ),
        (
            "--runs",
            "18446744073709551615",
            &["--runs:", "is out of range", "[1, 100000]"][..],
        ),
        (
            "--jobs",
            "0",
            &["--jobs: 0 is out of range", "[1, 1024]"][..],
        ),
        (
            "--jobs",
            "1000000",
            &["--jobs: 1000000 is out of range", "[1, 1024]"][..],
        ),
    ] {
        let (status, stderr) =
            run_limited(&["experiment", "static", flag, value, "--out", path_str(&out)]);
        assert_bad(status, &stderr, needles);
    }
    assert!(!out.exists(), "nothing written on bad input");
}
