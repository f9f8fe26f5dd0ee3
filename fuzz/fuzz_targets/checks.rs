//! The body of every fuzz target: run one parser on one input and check its
//! invariants, panicking on any violation. Shared by the fuzz targets
//! (`fuzz/fuzz_targets/*.rs`) and by the regression tests
//! (`tests/fuzz_regressions.rs`), so a kept crash input is re-run through
//! exactly the code that found it.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use iaco_qdwa::grid::Grid;
use iaco_qdwa::io::MapLoadOptions;
use iaco_qdwa::io::movingai::{check_scen, parse_map, parse_scen, write_map};
use iaco_qdwa::io::rosmap::{
    MapMode, Occupancy, RosMapYaml, classify, parse_pgm, parse_yaml, to_grid,
};
use iaco_qdwa::local::qtable::QTable;
use iaco_qdwa::local::state::{Axis, StateSpace};
use iaco_qdwa::render::{RenderInput, parse_input};
use iaco_qdwa::scenario::parse_scenario;
use iaco_qdwa::{Error, ErrorKind};

/// Every parser error is bad input (exit status 2), names the file it came
/// from and says something.
pub fn check_error(e: &Error, file: &str) {
    assert_eq!(e.kind(), ErrorKind::BadInput, "not a bad-input error: {e}");
    assert_eq!(
        e.file().and_then(|f| f.to_str()),
        Some(file),
        "error does not name the file: {e}"
    );
    assert!(!e.message().trim().is_empty(), "empty message: {e:?}");
}

/// MovingAI `.map`: a parsed map round-trips exactly through `write_map`.
pub fn movingai_map(data: &[u8]) {
    // The file reader refuses non-UTF-8 before parsing; lossy text still
    // lets every input reach the parser.
    let text = String::from_utf8_lossy(data);
    match parse_map(&text, Path::new("fuzz.map")) {
        Ok(grid) => {
            let out = write_map(&grid);
            let again = parse_map(&out, Path::new("again.map")).expect("a written map parses");
            assert_eq!(again.width(), grid.width());
            assert_eq!(again.height(), grid.height());
            assert_eq!(again.blocked_cells(), grid.blocked_cells());
            assert_eq!(write_map(&again), out, "write_map is not a fixed point");
        }
        Err(e) => check_error(&e, "fuzz.map"),
    }
}

/// The small fixed map (5 x 3) `.scen` entries are checked against.
pub fn scen_grid() -> &'static Grid {
    static GRID: OnceLock<Grid> = OnceLock::new();
    GRID.get_or_init(|| Grid::from_rows(&[".....", ".@@..", "....."]).expect("valid rows"))
}

/// MovingAI `.scen`: every entry lies inside the size of its own line, lines
/// increase; entries that pass `check_scen` lie on the map; a failed check
/// names a line.
pub fn movingai_scen(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let file = Path::new("fuzz.scen");
    let entries = match parse_scen(&text, file) {
        Ok(entries) => entries,
        Err(e) => return check_error(&e, "fuzz.scen"),
    };
    let mut last_line = 0;
    for e in &entries {
        assert!(e.line > last_line, "lines not increasing");
        last_line = e.line;
        for c in [e.start, e.goal] {
            assert!(
                c.x >= 0 && (c.x as usize) < e.width,
                "x outside its line's width"
            );
            assert!(
                c.y >= 0 && (c.y as usize) < e.height,
                "y outside its line's height"
            );
        }
        assert!(e.optimal.is_finite() && e.optimal >= 0.0);
    }
    let grid = scen_grid();
    match check_scen(&entries, grid, file) {
        Ok(()) => {
            for e in &entries {
                assert!(grid.contains(e.start) && grid.contains(e.goal));
            }
        }
        Err(e) => {
            check_error(&e, "fuzz.scen");
            assert!(e.line().is_some(), "check error without a line: {e}");
        }
    }
}

/// PGM: the samples fill the image within maxval; in every mode the grid has
/// the image's size and its first cell agrees with `classify`.
pub fn pgm(data: &[u8]) {
    let pgm = match parse_pgm(data, Path::new("fuzz.pgm")) {
        Ok(p) => p,
        Err(e) => return check_error(&e, "fuzz.pgm"),
    };
    assert_eq!(pgm.samples.len(), pgm.width * pgm.height);
    assert!(pgm.maxval >= 1);
    assert!(pgm.samples.iter().all(|&s| s <= pgm.maxval));
    for mode in [MapMode::Trinary, MapMode::Scale, MapMode::Raw] {
        for negate in [false, true] {
            let meta = RosMapYaml {
                image: PathBuf::from("fuzz.pgm"),
                image_line: 1,
                resolution: 0.05,
                origin: [-1.0, 2.0, 0.0],
                negate,
                occupied_thresh: 0.65,
                free_thresh: 0.196,
                mode,
            };
            for unknown_is_free in [false, true] {
                let grid = to_grid(&pgm, &meta, &MapLoadOptions { unknown_is_free })
                    .expect("a parsed image always makes a grid");
                assert_eq!((grid.width(), grid.height()), (pgm.width, pgm.height));
                let blocked = match classify(pgm.samples[0], pgm.maxval, &meta) {
                    Occupancy::Free => false,
                    Occupancy::Occupied | Occupancy::Intermediate => true,
                    Occupancy::Unknown => !unknown_is_free,
                };
                assert_eq!(grid.blocked_cells()[0], blocked);
            }
        }
    }
}

/// map_server YAML: an accepted file has a finite positive resolution, a
/// finite origin with yaw 0, thresholds in [0, 1] with free <= occupied, an
/// image name, and classifies every 8-bit sample.
pub fn ros_yaml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let meta = match parse_yaml(&text, Path::new("fuzz.yaml")) {
        Ok(m) => m,
        Err(e) => return check_error(&e, "fuzz.yaml"),
    };
    assert!(meta.resolution.is_finite() && meta.resolution > 0.0);
    assert!(meta.origin.iter().all(|v| v.is_finite()));
    assert_eq!(meta.origin[2], 0.0);
    assert!((0.0..=1.0).contains(&meta.free_thresh));
    assert!((0.0..=1.0).contains(&meta.occupied_thresh));
    assert!(meta.free_thresh <= meta.occupied_thresh);
    assert!(!meta.image.as_os_str().is_empty());
    for v in 0..=255u16 {
        let _ = classify(v, 255, &meta);
    }
}

/// An empty directory to resolve a scenario's `map.file` against, so the key
/// fails to read instead of loading a real file.
fn scenario_base() -> &'static Path {
    static BASE: OnceLock<PathBuf> = OnceLock::new();
    BASE.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("iaco-qdwa-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create the temporary directory");
        dir
    })
}

/// Scenario TOML: an accepted scenario has equal-sized truth and known maps,
/// its unknown cells blocked only in the truth, start and goal on free cells,
/// a bounded step count and parameters that validate.
pub fn scenario_toml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let sc = match parse_scenario(&text, Path::new("fuzz.toml"), scenario_base(), "fuzz") {
        Ok(sc) => sc,
        // An error inside a map file names that file, under the base directory.
        Err(e) if e.file().is_some_and(|f| f.starts_with(scenario_base())) => {
            assert_eq!(e.kind(), ErrorKind::BadInput, "not a bad-input error: {e}");
            return;
        }
        Err(e) => return check_error(&e, "fuzz.toml"),
    };
    assert_eq!(
        (sc.truth.width(), sc.truth.height()),
        (sc.known.width(), sc.known.height())
    );
    for &c in &sc.unknown_cells {
        assert!(sc.truth.is_blocked(c) && sc.known.is_free(c));
    }
    for p in [sc.start(), sc.goal()] {
        let c = sc
            .truth
            .world_to_cell(p)
            .expect("start and goal on the map");
        assert!(sc.truth.is_free(c));
    }
    assert!(sc.spec.sim.dt > 0.0 && sc.spec.sim.time_limit / sc.spec.sim.dt <= 1e7);
    sc.spec.aco.validate().expect("validated aco");
    sc.spec.dwa.validate().expect("validated dwa");
    sc.spec.qdwa.validate().expect("validated qdwa");
    sc.spec.pso.validate().expect("validated pso");
}

/// FNV-1a 64, the Q-table file checksum (as in `local::qtable`).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A small valid Q-table file (2 x 2 x 1 x 2 x 1 = 8 states, 9 actions), the
/// seed of the `qtable` target (`fuzz/seeds/qtable/small.qt`).
pub fn qtable_seed() -> Vec<u8> {
    let axis = |min: f64, max: f64, bins: usize| Axis { min, max, bins };
    let space = StateSpace {
        goal_distance: axis(0.0, 10.0, 2),
        heading_error: axis(-3.0, 3.0, 2),
        clearance: axis(0.0, 3.0, 1),
        v: axis(0.0, 2.0, 2),
        omega: axis(-0.8, 0.8, 1),
    };
    let mut t = QTable::zeros(space);
    for s in 0..t.states() {
        t.set(s, s % 9, s as f64 * 0.5 - 1.0);
    }
    t.to_bytes()
}

/// Saved Q-table: a loaded table saves and reloads to an equal table with
/// finite values; every error is bad input. Each input is tried as given and
/// again with its checksum recomputed, so mutations reach the header and the
/// values instead of stopping at the checksum.
pub fn qtable(data: &[u8]) {
    let mut fixed = data.to_vec();
    if fixed.len() >= 24 {
        let n = fixed.len() - 8;
        let sum = fnv1a(&fixed[..n]);
        fixed[n..].copy_from_slice(&sum.to_le_bytes());
    }
    for bytes in [data, &fixed[..]] {
        match QTable::from_bytes(bytes) {
            Ok(t) => {
                assert!(t.states() >= 1);
                for s in 0..t.states() {
                    assert!(t.row(s).iter().all(|v| v.is_finite()));
                }
                let again = QTable::from_bytes(&t.to_bytes()).expect("a saved table loads");
                assert_eq!(again, t, "save and load changed the table");
            }
            Err(e) => {
                assert_eq!(e.kind(), ErrorKind::BadInput, "not a bad-input error: {e}");
                assert!(!e.message().trim().is_empty(), "empty message: {e:?}");
            }
        }
    }
}

/// Run JSON for `render` (`navigate --json` runs, `plan --json` lines,
/// `results.json`, convergence files): an accepted run or plan list
/// serialises and reads back equal; every error is bad input naming the file.
pub fn run_json(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let file = Path::new("fuzz.json");
    let input = match parse_input(&text, file) {
        Ok(i) => i,
        Err(e) => return check_error(&e, "fuzz.json"),
    };
    assert!(!input.kind().is_empty());
    let again = match &input {
        RenderInput::Run(run) => {
            let json = serde_json::to_string(run).expect("a run serialises");
            parse_input(&json, file).expect("a serialised run reads back")
        }
        RenderInput::Plans(plans) => {
            assert!(!plans.is_empty());
            let lines: Vec<String> = plans
                .iter()
                .map(|p| serde_json::to_string(p).expect("a plan serialises"))
                .collect();
            parse_input(&lines.join("\n"), file).expect("serialised plans read back")
        }
        RenderInput::Results(_) | RenderInput::Convergence(_) => return,
    };
    assert_eq!(again, input, "serialise and read back changed the input");
}
