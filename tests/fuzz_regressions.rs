//! Regression tests of the fuzz targets: every input kept under
//! `tests/data/fuzz/<target>/` (crashes, timeouts and out-of-memory inputs the
//! fuzzers found, and hand-made inputs of the same kinds) is run through the
//! same checks as the fuzz target (`fuzz/fuzz_targets/checks.rs`), which
//! panic on a crash or a broken invariant. See docs/robustness.md.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::checks;

/// The kept inputs of one target, sorted by name. A missing or empty folder
/// is a failure: a replay test that replays nothing guards nothing.
fn inputs(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/fuzz")
        .join(target);
    let rd = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("the kept inputs of {target}, {}: {e}", dir.display()));
    let mut files: Vec<PathBuf> = rd
        .map(|e| e.expect("read a directory entry").path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} holds no input", dir.display());
    files
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).expect("read a kept input");
            (p, bytes)
        })
        .collect()
}

/// How many kept inputs a replay ran, by kind of name: `ok-*` inputs the
/// parser must accept, `bad-*` inputs it must refuse (with the bad-input
/// error the check asserts), and the rest (inputs the fuzzers found, which
/// only have to pass the check).
#[derive(Debug, PartialEq, Eq)]
struct Replayed {
    ok: usize,
    bad: usize,
    other: usize,
}

/// Runs every kept input of `target` through `check`, each well within the
/// fuzzers' 5 s timeout, and checks that `accepts` takes the `ok-*` inputs
/// and refuses the `bad-*` ones; returns how many of each ran.
fn replay(target: &str, check: fn(&[u8]), accepts: fn(&[u8]) -> bool) -> Replayed {
    let mut n = Replayed {
        ok: 0,
        bad: 0,
        other: 0,
    };
    for (path, bytes) in &inputs(target) {
        let t0 = Instant::now();
        let run = std::panic::catch_unwind(|| check(bytes));
        assert!(run.is_ok(), "{} panicked", path.display());
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "{} took {:?}",
            path.display(),
            t0.elapsed()
        );
        let name = path.file_name().and_then(|f| f.to_str()).unwrap_or("");
        if name.starts_with("ok-") {
            assert!(accepts(bytes), "{} is refused", path.display());
            n.ok += 1;
        } else if name.starts_with("bad-") {
            assert!(!accepts(bytes), "{} is accepted", path.display());
            n.bad += 1;
        } else {
            n.other += 1;
        }
    }
    n
}

/// No expectation on acceptance (targets whose kept inputs are all found
/// by the fuzzers).
fn any(_: &[u8]) -> bool {
    true
}

#[test]
fn movingai_map_inputs() {
    let accepts = |b: &[u8]| {
        iaco_qdwa::io::movingai::parse_map(&String::from_utf8_lossy(b), Path::new("k.map")).is_ok()
    };
    let n = replay("movingai_map", checks::movingai_map, accepts);
    assert_eq!(
        n,
        Replayed {
            ok: 3,
            bad: 5,
            other: 0
        }
    );
}

#[test]
fn movingai_scen_inputs() {
    let accepts = |b: &[u8]| {
        use iaco_qdwa::io::movingai::{check_scen, parse_scen};
        let file = Path::new("k.scen");
        parse_scen(&String::from_utf8_lossy(b), file)
            .and_then(|entries| check_scen(&entries, checks::scen_grid(), file))
            .is_ok()
    };
    let n = replay("movingai_scen", checks::movingai_scen, accepts);
    assert_eq!(
        n,
        Replayed {
            ok: 2,
            bad: 6,
            other: 0
        }
    );
}

#[test]
fn pgm_inputs() {
    let accepts = |b: &[u8]| iaco_qdwa::io::rosmap::parse_pgm(b, Path::new("k.pgm")).is_ok();
    let n = replay("pgm", checks::pgm, accepts);
    assert_eq!(
        n,
        Replayed {
            ok: 3,
            bad: 6,
            other: 0
        }
    );
}

#[test]
fn ros_yaml_inputs() {
    let accepts = |b: &[u8]| {
        iaco_qdwa::io::rosmap::parse_yaml(&String::from_utf8_lossy(b), Path::new("k.yaml")).is_ok()
    };
    let n = replay("ros_yaml", checks::ros_yaml, accepts);
    assert_eq!(
        n,
        Replayed {
            ok: 3,
            bad: 6,
            other: 0
        }
    );
}

#[test]
fn scenario_toml_inputs() {
    let n = replay("scenario_toml", checks::scenario_toml, any);
    assert_eq!(
        n,
        Replayed {
            ok: 0,
            bad: 0,
            other: 2
        }
    );
}

#[test]
fn run_json_inputs() {
    let n = replay("run_json", checks::run_json, any);
    assert_eq!(
        n,
        Replayed {
            ok: 0,
            bad: 0,
            other: 1
        }
    );
}

/// Found by `run_json`: a number with more digits than an `f64` holds read
/// back one ulp off after being written (serde_json's fast float parser is
/// not correctly rounded); with `float_roundtrip` every written number reads
/// back exactly.
#[test]
fn run_json_numbers_read_back_exactly() {
    let (_, bytes) = inputs("run_json")
        .into_iter()
        .find(|(p, _)| p.ends_with("float-roundtrip.json"))
        .expect("the kept input");
    checks::run_json(&bytes);
    for text in [
        "1.6666666666666663",
        "0.30000000000000004",
        "2.2250738585072014e-308",
    ] {
        let v: f64 = serde_json::from_str(text).expect("a number");
        assert_eq!(serde_json::to_string(&v).expect("a number"), text);
    }
}

/// The hand-written seeds of `run_json` are read as the four kinds of input.
#[test]
fn run_json_seeds_parse() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/run_json");
    for (name, kind) in [
        ("plan.jsonl", "plan results"),
        ("run.json", "a navigation run"),
        ("results.json", "experiment results"),
        ("convergence.json", "convergence curves"),
    ] {
        let path = dir.join(name);
        let text = std::fs::read_to_string(&path).expect("a seed");
        let input =
            iaco_qdwa::render::parse_input(&text, &path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(input.kind(), kind, "{name}");
        checks::run_json(text.as_bytes());
    }
}

#[test]
fn qtable_inputs() {
    let accepts = |b: &[u8]| iaco_qdwa::local::qtable::QTable::from_bytes(b).is_ok();
    let n = replay("qtable", checks::qtable, accepts);
    assert_eq!(
        n,
        Replayed {
            ok: 1,
            bad: 4,
            other: 0
        }
    );
}

/// The committed seed of the `qtable` target is the table `checks::qtable_seed`
/// builds, and it loads. Regenerate it with
/// `cargo test --test library fuzz_regressions::write_qtable_seed -- --ignored`.
#[test]
fn qtable_seed_is_current() {
    let seed = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/qtable/small.qt");
    let bytes = std::fs::read(&seed).expect("the committed seed");
    assert_eq!(bytes, checks::qtable_seed(), "stale seed: regenerate it");
    let t = iaco_qdwa::local::qtable::QTable::from_bytes(&bytes).expect("the seed loads");
    assert_eq!(t.states(), 8);
    checks::qtable(&bytes);
}

#[test]
#[ignore = "writes fuzz/seeds/qtable/small.qt"]
fn write_qtable_seed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/qtable");
    std::fs::create_dir_all(&dir).expect("create the seed directory");
    std::fs::write(dir.join("small.qt"), checks::qtable_seed()).expect("write the seed");
}

/// Replays every kept input again in a child process limited to 256 MB of
/// address space (`ulimit -v`): an input that makes a parser reserve far
/// more memory than it holds (a long first row and many empty ones used to
/// reserve 2^28 cells from 57 KB of TOML) aborts the child.
#[test]
fn kept_inputs_fit_in_256_mb() {
    if std::env::var_os("IACO_QDWA_FUZZ_CHILD").is_some() {
        return;
    }
    let exe = std::env::current_exe().expect("the test binary");
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 262144 && exec \"$0\" _inputs --skip kept_inputs --test-threads=1")
        .arg(exe)
        .env("IACO_QDWA_FUZZ_CHILD", "1")
        .output()
        .expect("run the test binary under sh");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "replay under 256 MB failed: {}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    // The child ran every target's replay with no failure (each replay
    // asserts its own count of inputs). Test names carry this module's path
    // inside its test crate (`fuzz_regressions::`).
    let module = module_path!()
        .split_once("::")
        .map_or(String::new(), |(_, m)| format!("{m}::"));
    for target in [
        "movingai_map",
        "movingai_scen",
        "pgm",
        "ros_yaml",
        "scenario_toml",
        "run_json",
        "qtable",
    ] {
        assert!(
            stdout.contains(&format!("test {module}{target}_inputs ... ok")),
            "{target}: {stdout}"
        );
    }
    // The seven replays and the hand-made inputs, nothing else.
    assert!(
        stdout.contains(&format!(
            "test {module}deep_long_and_repeated_inputs ... ok"
        )),
        "{stdout}"
    );
    assert!(
        stdout.contains("test result: ok. 8 passed; 0 failed"),
        "{stdout}"
    );
}

/// Found by `scenario_toml`: a `map.file` that does not exist was reported
/// against the map path alone, without naming the scenario key (main now
/// names the key `map.file`, with the missing path as the file).
#[test]
fn missing_map_file_names_the_scenario_key() {
    let (path, bytes) = inputs("scenario_toml")
        .into_iter()
        .find(|(p, _)| p.ends_with("map-file-missing.toml"))
        .expect("the kept input");
    let text = String::from_utf8(bytes).expect("UTF-8");
    let dir = std::env::temp_dir();
    let e = iaco_qdwa::scenario::parse_scenario(&text, &path, &dir, "x").expect_err("missing map");
    assert_eq!(e.kind(), iaco_qdwa::ErrorKind::BadInput);
    assert_eq!(e.file(), Some(dir.join("maps/missing.map").as_path()));
    assert_eq!(e.field(), Some("map.file"));
    assert!(e.message().contains("cannot read file"), "{e}");
}

/// Hand-made inputs of the kinds fuzzers rarely reach in a short run: deep
/// nesting (a recursive parser would overflow the 2 MB stack of a test
/// thread), very long lines and tokens, and many repeated items. Each goes
/// through the same checks as its fuzz target.
#[test]
fn deep_long_and_repeated_inputs() {
    let n = 100_000;
    let deep_array = format!("a = {}{}\n", "[".repeat(n), "]".repeat(n));
    let deep_rows = format!("[map]\nrows = {}{}\n", "[".repeat(n), "]".repeat(n));
    let deep_inline = format!("a = {}1{}\n", "{b=".repeat(n), "}".repeat(n));
    let deep_table = format!("[{}]\n", vec!["a"; n].join("."));
    let head = "[map]\nrows=['..']\n[robot]\nstart=[0.5,0.5]\n[goal]\nposition=[1.5,0.5]\n";
    let many_obstacles = format!(
        "{head}{}[[obstacles]]\nposition=[0.5,0.5]\nradius=-1\n",
        "[[obstacles]]\nposition=[0.5,0.5]\n".repeat(10_000)
    );
    for toml in [
        &deep_array,
        &deep_rows,
        &deep_inline,
        &deep_table,
        &many_obstacles,
    ] {
        checks::scenario_toml(toml.as_bytes());
    }
    checks::ros_yaml(format!("origin:\n{}", "- 1\n".repeat(n)).as_bytes());
    checks::ros_yaml(format!("image: {}\n", "x".repeat(1 << 20)).as_bytes());
    checks::movingai_scen(
        format!(
            "version 1\n{}",
            "0\tm.map\t5\t3\t0\t0\t1\t1\t1.0\n".repeat(n)
        )
        .as_bytes(),
    );
    checks::movingai_scen(
        format!("version 1\n0 m 5 3 0 0 1 1 {}\n", "9".repeat(1 << 20)).as_bytes(),
    );
    // Found with run_json: every plan line was located by scanning from the
    // start of the file, so 20,000 lines took 20 s (N^2); now linear.
    let plan = "{\"planner\":\"astar\",\"start\":[0,0],\"goal\":[3,2],\"found\":true,\"path\":[[0,0],[3,2]]}\n";
    checks::run_json(plan.repeat(20_000).as_bytes());
    checks::pgm(format!("P2\n{}1 1\n255\n0\n", "0".repeat(1 << 20)).as_bytes());
    checks::pgm(format!("P2\n1 1\n255\n{}\n", "0".repeat(1 << 20)).as_bytes());
    checks::movingai_map(
        format!(
            "type octile\nheight 1\nwidth 1\nmap\n{}\n",
            ".".repeat(1 << 20)
        )
        .as_bytes(),
    );
    checks::movingai_map(
        format!(
            "type octile\nheight {}\nwidth 1\nmap\n",
            "9".repeat(1 << 20)
        )
        .as_bytes(),
    );
}
