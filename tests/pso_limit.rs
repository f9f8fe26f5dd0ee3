//! The PSO planner's size limit (`global::pso::PSO_MAX_CELLS`): a larger
//! map is refused with a bad-input error naming its size and the limit, at
//! the library and at the command line (exit status 2, one line, nothing on
//! standard output); a map at the limit is planned on.

use crate::support;

use iaco_qdwa::ErrorKind;
use iaco_qdwa::global::pso::PSO_MAX_CELLS;
use iaco_qdwa::global::{GlobalPlanner, Pso};
use iaco_qdwa::grid::{Cell, Grid};

#[test]
fn pso_refuses_a_map_over_the_limit() {
    assert_eq!(PSO_MAX_CELLS, 1024 * 1024);
    let g = Grid::new(1025, 1024).expect("grid");
    let e = Pso::default()
        .plan(&g, Cell::new(0, 0), Cell::new(3, 3), 1)
        .expect_err("refused");
    assert_eq!(e.kind(), ErrorKind::BadInput);
    let msg = e.to_string();
    for needle in ["pso", "1025 x 1024", "1049600", "1048576"] {
        assert!(msg.contains(needle), "{msg:?} lacks {needle:?}");
    }
}

#[test]
fn pso_plans_on_a_map_at_the_limit() {
    let g = Grid::new(1024, 1024).expect("grid");
    let c = Cell::new(5, 5);
    let p = Pso::default().plan(&g, c, c, 1).expect("planned");
    assert!(p.found);
    assert_eq!(p.path, vec![c]);
}

#[test]
fn plan_command_refuses_pso_on_a_large_map() {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-pso-limit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    let map = dir.join("open-1100x1000.map");
    let mut text = String::from("type octile\nheight 1000\nwidth 1100\nmap\n");
    let row = ".".repeat(1100);
    for _ in 0..1000 {
        text.push_str(&row);
        text.push('\n');
    }
    std::fs::write(&map, text).expect("write the map");
    let out = support::bin()
        .args([
            "plan",
            "--planner",
            "pso",
            "--start",
            "1,1",
            "--goal",
            "900,900",
        ])
        .arg("--map")
        .arg(&map)
        .output()
        .expect("run");
    let _ = std::fs::remove_dir_all(&dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(
        out.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    for needle in ["1100 x 1000", "1048576"] {
        assert!(stderr.contains(needle), "{stderr:?} lacks {needle:?}");
    }
}
