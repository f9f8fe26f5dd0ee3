//! The `plan` command end to end: the binary run on the shared MovingAI
//! scenarios and on small maps written here, its JSON lines, exit statuses
//! and messages.

use crate::support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::read_scen;
use iaco_qdwa::io::{MapLoadOptions, load_map};
use serde_json::Value;
use support::{data, segment_free};

fn plan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_iaco-qdwa"))
        .arg("plan")
        .args(args)
        .output()
        .expect("run iaco-qdwa")
}

fn json_lines(out: &Output) -> Vec<Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}")))
        .collect()
}

fn cell(v: &Value) -> Cell {
    Cell::new(v[0].as_i64().unwrap() as i32, v[1].as_i64().unwrap() as i32)
}

/// Checks a JSON record's path: from start to goal, free segments, its length.
fn check_record(grid: &Grid, r: &Value) -> f64 {
    assert_eq!(r["found"], true, "{r}");
    let path: Vec<Cell> = r["path"].as_array().unwrap().iter().map(cell).collect();
    assert_eq!(path.first().copied(), Some(cell(&r["start"])));
    assert_eq!(path.last().copied(), Some(cell(&r["goal"])));
    for w in path.windows(2) {
        assert!(
            segment_free(grid, w[0], w[1]),
            "{} -> {} not free in {r}",
            w[0],
            w[1]
        );
    }
    let length = r["length"].as_f64().unwrap();
    assert!((length - iaco_qdwa::grid::path_length(&path)).abs() < 1e-9);
    assert!(r["iterations"].is_null() && r["converged_at"].is_null());
    assert!(r["time_ms"].as_f64().unwrap() >= 0.0);
    length
}

fn write_map(name: &str, rows: &[&str]) -> PathBuf {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let mut text = format!(
        "type octile\nheight {}\nwidth {}\nmap\n",
        rows.len(),
        rows[0].len()
    );
    for r in rows {
        text.push_str(r);
        text.push('\n');
    }
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn astar_reproduces_scenario_optima_from_the_command_line() {
    for (map, scen, limit) in [
        ("arena.map", "arena.map.scen", "130"),
        ("maze-128-128-10.map", "maze-128-128-10-even-1.scen", "60"),
        (
            "random-32-32-20.map",
            "random-32-32-20-random-1.scen",
            "150",
        ),
    ] {
        let (map, scen) = (data(map), data(scen));
        let grid = load_map(&map, &MapLoadOptions::default()).unwrap();
        let entries = read_scen(&scen).unwrap();
        let out = plan(&[
            "--map",
            map.to_str().unwrap(),
            "--planner",
            "astar",
            "--scen",
            scen.to_str().unwrap(),
            "--limit",
            limit,
            "--json",
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let records = json_lines(&out);
        let n: usize = limit.parse().unwrap();
        assert_eq!(records.len(), n.min(entries.len()));
        for (r, e) in records.iter().zip(&entries) {
            assert_eq!(r["planner"], "astar");
            assert_eq!(cell(&r["start"]), e.start);
            assert_eq!(cell(&r["goal"]), e.goal);
            let length = check_record(&grid, r);
            assert!(
                (length - e.optimal).abs() < 1e-6,
                "line {}: {length} vs {}",
                e.line,
                e.optimal
            );
            assert!((r["optimal"].as_f64().unwrap() - e.optimal).abs() < 1e-12);
        }
    }
}

#[test]
fn any_angle_planners_from_the_command_line() {
    let map = data("random-32-32-20.map");
    let scen = data("random-32-32-20-random-1.scen");
    let grid = load_map(&map, &MapLoadOptions::default()).unwrap();
    let mut lengths = Vec::new();
    for planner in ["astar", "theta-star", "any-angle"] {
        let args = [
            "--map",
            map.to_str().unwrap(),
            "--planner",
            planner,
            "--scen",
            scen.to_str().unwrap(),
            "--limit",
            "25",
            "--json",
            "--seed",
            "9",
        ];
        let out = plan(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let records = json_lines(&out);
        assert_eq!(records.len(), 25);
        lengths.push(
            records
                .iter()
                .map(|r| check_record(&grid, r))
                .collect::<Vec<_>>(),
        );
        // Same seed, same paths.
        let again = json_lines(&plan(&args));
        for (a, b) in records.iter().zip(&again) {
            assert_eq!(a["path"], b["path"]);
        }
    }
    for ((a, t), y) in lengths[0].iter().zip(&lengths[1]).zip(&lengths[2]) {
        assert!(t <= &(a + 1e-9), "theta {t} > astar {a}");
        assert!(y <= &(t + 1e-9), "any-angle {y} > theta {t}");
    }
}

#[test]
fn human_output_and_single_queries() {
    let map = data("arena.map");
    let scen = data("arena.map.scen");
    let out = plan(&[
        "--map",
        map.to_str().unwrap(),
        "--planner",
        "astar",
        "--scen",
        scen.to_str().unwrap(),
        "--limit",
        "4",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 5, "{text}");
    assert!(
        text.contains("astar (19, 26) -> (19, 29): length 3.000000 (optimal 3.000000)"),
        "{text}"
    );
    assert!(text.contains("4 queries, 4 found"), "{text}");

    let out = plan(&[
        "--map",
        map.to_str().unwrap(),
        "--planner",
        "any-angle",
        "--start",
        "19,26",
        "--goal",
        "44,30",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let records = json_lines(&out);
    assert_eq!(records.len(), 1);
    assert!(records[0]["optimal"].is_null());
    let grid = load_map(&map, &MapLoadOptions::default()).unwrap();
    check_record(&grid, &records[0]);
}

#[test]
fn unreachable_goal_prints_no_path_and_exits_1() {
    let map = write_map("plan-cli-walled.map", &["..@..", "..@..", "..@.."]);
    for planner in ["astar", "theta-star", "any-angle"] {
        let out = plan(&[
            "--map",
            map.to_str().unwrap(),
            "--planner",
            planner,
            "--start",
            "0,0",
            "--goal",
            "4,2",
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(1), "{planner}");
        let r = &json_lines(&out)[0];
        assert_eq!(r["found"], false);
        assert_eq!(r["path"].as_array().unwrap().len(), 0);
        assert!(r["length"].is_null());
        let out = plan(&[
            "--map",
            map.to_str().unwrap(),
            "--planner",
            planner,
            "--start",
            "0,0",
            "--goal",
            "4,2",
        ]);
        assert_eq!(out.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&out.stdout).contains("no path"));
    }
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let map = data("arena.map");
    let m = map.to_str().unwrap();
    let scen = data("random-32-32-20-random-1.scen");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "--map",
                m,
                "--planner",
                "astar",
                "--start",
                "19;26",
                "--goal",
                "19,29",
            ],
            "--start",
        ),
        (
            vec![
                "--map",
                m,
                "--planner",
                "astar",
                "--start",
                "19,x",
                "--goal",
                "19,29",
            ],
            "not an integer",
        ),
        (
            vec![
                "--map",
                m,
                "--planner",
                "astar",
                "--start",
                "0,0",
                "--goal",
                "19,29",
            ],
            "blocked",
        ),
        (
            vec![
                "--map",
                m,
                "--planner",
                "astar",
                "--start",
                "19,26",
                "--goal",
                "49,29",
            ],
            "outside",
        ),
        (
            vec![
                "--map",
                m,
                "--planner",
                "astar",
                "--start",
                "19,26",
                "--goal",
                "-1,29",
            ],
            "outside",
        ),
        (
            vec![
                "--map",
                m,
                "--planner",
                "dijkstra",
                "--start",
                "19,26",
                "--goal",
                "19,29",
            ],
            "aco, iaco, aco-elitist, pso, astar, theta-star, any-angle",
        ),
        (
            vec![
                "--map",
                "no/such.map",
                "--planner",
                "astar",
                "--start",
                "19,26",
                "--goal",
                "19,29",
            ],
            "no/such.map",
        ),
        (vec!["--map", m, "--planner", "astar"], "--start"),
        (
            vec!["--map", m, "--planner", "astar", "--start", "19,26"],
            "--goal",
        ),
        (
            vec![
                "--map",
                m,
                "--planner",
                "astar",
                "--scen",
                scen.to_str().unwrap(),
            ],
            "32 x 32",
        ),
        (
            vec!["--map", m, "--planner", "astar", "--scen", "no/such.scen"],
            "no/such.scen",
        ),
    ];
    for (args, needle) in cases {
        let out = plan(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // A blocked start on a .scen line names the file and line.
    let small = write_map("plan-cli-small.map", &["....", ".@..", "...."]);
    let scen = Path::new(env!("CARGO_TARGET_TMPDIR")).join("plan-cli-small.scen");
    std::fs::write(&scen, "version 1\n0\tplan-cli-small.map\t4\t3\t0\t0\t3\t2\t3.41421356\n0\tplan-cli-small.map\t4\t3\t1\t1\t3\t2\t2.4\n").unwrap();
    let out = plan(&[
        "--map",
        small.to_str().unwrap(),
        "--planner",
        "astar",
        "--scen",
        scen.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("plan-cli-small.scen:3") && err.contains("blocked"),
        "{err}"
    );
    assert!(
        out.stdout.is_empty(),
        "nothing runs before the input is checked"
    );
}

#[test]
fn start_equal_to_goal_has_length_positive_zero() {
    let map = write_map("plan-cli-same.map", &["....", ".@..", "...."]);
    for planner in [
        "aco",
        "iaco",
        "aco-elitist",
        "pso",
        "astar",
        "theta-star",
        "any-angle",
    ] {
        let out = plan(&[
            "--map",
            map.to_str().unwrap(),
            "--planner",
            planner,
            "--start",
            "2,2",
            "--goal",
            "2,2",
            "--json",
        ]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{planner}: {text}");
        assert!(text.contains("\"length\":0.0,"), "{planner}: {text}");
        assert!(!text.contains("-0.0"), "{planner}: {text}");
    }
}

#[test]
fn a_scen_without_queries_is_refused_like_an_empty_one() {
    let small = write_map("plan-cli-noq.map", &["....", ".@..", "...."]);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let out_svg = dir.join("plan-cli-noq.svg");
    let _ = std::fs::remove_file(&out_svg);
    for (name, text) in [
        ("plan-cli-onlyver.scen", "version 1\n"),
        ("plan-cli-empty.scen", ""),
    ] {
        let scen = dir.join(name);
        std::fs::write(&scen, text).unwrap();
        let out = plan(&[
            "--map",
            small.to_str().unwrap(),
            "--planner",
            "astar",
            "--scen",
            scen.to_str().unwrap(),
            "--out",
            out_svg.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&format!("{name}:1:")), "{err}");
        assert!(out.stdout.is_empty(), "{name}");
        assert!(!out_svg.exists(), "{name}: no figure is written");
    }
}
