//! The `experiment` command for the hybrid protocols (`dynamic`, `ablation`,
//! `sensing`, `paper`) and the default demo, through the binary: results.json follows
//! docs/design.md and `iaco-qdwa` with no arguments writes its files under `out/`.
//! (That `--jobs` does not change the results is checked, byte for byte, by
//! `tests/determinism.rs`.)

use crate::support;

use std::path::{Path, PathBuf};

use serde_json::Value;
use support::bin;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-exp-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn experiment(name: &str, runs: usize, jobs: usize, out: &Path) -> Value {
    experiment_with(name, runs, jobs, out, &[])
}

/// [`experiment`] with more arguments.
fn experiment_with(name: &str, runs: usize, jobs: usize, out: &Path, args: &[&str]) -> Value {
    let o = bin()
        .args(["experiment", name, "--runs", &runs.to_string(), "--jobs"])
        .arg(jobs.to_string())
        .args(args)
        .arg("--seed")
        .arg("1000")
        .arg("--out")
        .arg(out)
        .output()
        .expect("run the binary");
    assert!(
        o.status.success(),
        "experiment {name} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(out.join("results.json")).expect("results.json");
    serde_json::from_str(&text).expect("results.json is JSON")
}

/// Each row of table `id` of `v`: its success rate and its summaries of
/// `metrics` (null where undefined).
fn rows_of(v: &Value, id: &str, metrics: &[&str]) -> Vec<Vec<Value>> {
    let t = v["tables"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == id)
        .unwrap_or_else(|| panic!("{id}"));
    t["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            std::iter::once(r["success_rate"].clone())
                .chain(metrics.iter().map(|m| r["metrics"][*m].clone()))
                .collect()
        })
        .collect()
}

/// Runs the binary with `args` and `--out dir`: it must exit with status 2,
/// write nothing at `dir`, and return its message for the caller's checks.
fn refused(args: &[&std::ffi::OsStr], dir: &Path) -> String {
    let o = bin().args(args).arg("--out").arg(dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{args:?}");
    assert!(!dir.exists(), "{args:?}: {} is left behind", dir.display());
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `refused` with plain string arguments.
fn refused_str(args: &[&str], dir: &Path) -> String {
    let args: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
    refused(&args, dir)
}

/// The docs/design.md shape of results.json.
fn check_schema(v: &Value, name: &str, runs: usize) {
    check_schema_with(v, name, runs, &[]);
}

/// [`check_schema`] of a run given the `--set` overrides `overrides`.
fn check_schema_with(v: &Value, name: &str, runs: usize, overrides: &[&str]) {
    assert_eq!(v["experiment"], name);
    assert_eq!(v["seed"], 1000);
    assert_eq!(v["runs"], runs);
    // Extension: the `--set` overrides, always present.
    assert_eq!(
        v["overrides"],
        serde_json::json!(overrides),
        "the --set overrides in order"
    );
    let tables = v["tables"].as_array().expect("tables");
    assert!(!tables.is_empty());
    for t in tables {
        for key in ["id", "title", "scenario"] {
            assert!(t[key].is_string(), "table {key}: {t}");
        }
        let rows = t["rows"].as_array().expect("rows");
        assert!(!rows.is_empty());
        for r in rows {
            assert!(r["algorithm"].is_string());
            assert!(r["n"].as_u64().is_some());
            let sr = r["success_rate"].as_f64().expect("success_rate");
            assert!((0.0..=1.0).contains(&sr));
            assert!(r["paper"].is_object());
            for (m, s) in r["metrics"].as_object().expect("metrics") {
                let mean = s["mean"].as_f64().unwrap_or_else(|| panic!("{m} mean"));
                assert!(s["std"].as_f64().is_some(), "{m} std");
                let ci = s["ci95"].as_array().expect("ci95");
                assert_eq!(ci.len(), 2);
                let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
                assert!(
                    lo <= mean + 1e-9 && mean <= hi + 1e-9,
                    "{m}: {lo} {mean} {hi}"
                );
            }
        }
    }
}

#[test]
fn dynamic_follows_the_design() {
    let a = temp("dyn");
    let one = experiment("dynamic", 2, 2, &a);
    check_schema(&one, "dynamic", 2);
    let ids: Vec<&str> = one["tables"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["id"].as_str().unwrap())
        .collect();
    assert_eq!(
        ids,
        [
            "table7-state1",
            "table7-state2",
            "table7-state1-centred",
            "table7-state2-centred",
            "table7-yield-state1",
            "table7-yield-state2",
            "fig8a",
            "fig8a-replan",
        ]
    );
    for t in one["tables"].as_array().unwrap() {
        let algs: Vec<&str> = t["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["algorithm"].as_str().unwrap())
            .collect();
        if t["id"].as_str().unwrap().starts_with("fig8a") {
            assert_eq!(algs, ["iaco-qdwa"]);
            assert_eq!(t["scenario"], "dynamic-unknown-static");
            assert!(
                t["notes"][0]
                    .as_str()
                    .unwrap()
                    .starts_with("Paper (Section 5.3, Figure 8a)")
            );
        } else {
            assert_eq!(algs, ["aco-dwa", "pso-dwa", "iaco-qdwa"]);
        }
        assert!(t["notes"].as_array().is_some_and(|n| !n.is_empty()));
    }
    // Figure 8a: planning once the robot never passes the unknown blocks;
    // replanning it does.
    let rate = |id: &str| {
        one["tables"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["id"] == id)
            .unwrap()["rows"][0]["success_rate"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(rate("fig8a"), 0.0);
    assert_eq!(rate("fig8a-replan"), 1.0);
    assert!(
        one["series"]["fig8a/failures"]
            .as_array()
            .is_some_and(|f| f.len() == 2)
    );
    assert!(
        a.join("fig8a-replan-unknown-static-iaco-qdwa.svg")
            .is_file()
    );
    // Every failure is listed with its cause and position: those of the
    // yielding navigator's tables in `yield/failures`.
    for (series, yielding) in [("failures", false), ("yield/failures", true)] {
        let fails = one["series"][series].as_array().expect(series);
        let failed: u64 = one["tables"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| !t["id"].as_str().unwrap().starts_with("fig8a"))
            .filter(|t| t["id"].as_str().unwrap().contains("yield") == yielding)
            .flat_map(|t| t["rows"].as_array().unwrap())
            .map(|r| r["failures"].as_u64().unwrap())
            .sum();
        assert_eq!(fails.len() as u64, failed, "{series}");
        for f in fails {
            assert!(f["cause"].is_string() && f["position"].is_array() && f["time_s"].is_number());
        }
    }
    let report = std::fs::read_to_string(a.join("report.md")).unwrap();
    assert!(report.contains("Table 7") && report.contains("## Failures"));
    assert!(a.join("fig9-state1-iaco-qdwa.svg").is_file());
    assert!(a.join("fig9-yield-state1-iaco-qdwa.svg").is_file());
    let _ = std::fs::remove_dir_all(&a);
}

#[test]
fn ablation_runs_and_carries_the_papers_numbers() {
    let d = temp("abl");
    let v = experiment("ablation", 1, 2, &d);
    check_schema(&v, "ablation", 1);
    let t = &v["tables"][0];
    assert_eq!(t["id"], "table8");
    assert_eq!(t["scenario"], "dynamic-state1");
    let rows = t["rows"].as_array().unwrap();
    let algs: Vec<&str> = rows
        .iter()
        .map(|r| r["algorithm"].as_str().unwrap())
        .collect();
    assert_eq!(algs, ["aco-dwa", "iaco-dwa", "aco-qdwa", "iaco-qdwa"]);
    assert_eq!(rows[0]["paper"]["path_length_m"], 48.597);
    assert_eq!(rows[3]["paper"]["time_to_goal_s"], 25.235);
    assert_eq!(rows[3]["paper"]["success_rate"], 0.967);
    // The QDWA rows carry their training time, the DWA rows none.
    assert!(rows[3]["metrics"]["train_ms"].is_object());
    assert!(rows[0]["metrics"].get("train_ms").is_none());
    let _ = std::fs::remove_dir_all(&d);
}

/// `experiment sensing` (beyond the paper): a table per sensing range,
/// navigator and state, the summary first in the report, and a `--set` of
/// the range it sets itself refused before anything is written.
#[test]
fn sensing_sweeps_the_range_with_both_navigators() {
    let d = temp("sensing");
    // Training cut short here and in the `experiment dynamic` it is compared
    // with below: the sweep's tables, not QDWA's training, are checked.
    let short = support::short_training_args();
    let v = experiment_with("sensing", 1, 2, &d.join("out"), &short);
    check_schema_with(&v, "sensing", 1, &support::SHORT_TRAINING);
    let tables = v["tables"].as_array().unwrap();
    let ids: Vec<&str> = tables.iter().map(|t| t["id"].as_str().unwrap()).collect();
    assert_eq!(ids.len(), 32, "{ids:?}");
    for r in ["3m", "4m", "5m", "6m"] {
        for variant in ["", "-yield", "-fixed", "-fixed-yield"] {
            for state in ["state1", "state2"] {
                let id = format!("sensing-{r}{variant}-{state}");
                assert!(ids.contains(&id.as_str()), "{id} in {ids:?}");
            }
        }
    }
    for t in tables {
        let algorithms: Vec<&str> = t["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["algorithm"].as_str().unwrap())
            .collect();
        assert_eq!(
            algorithms,
            ["aco-dwa", "pso-dwa", "iaco-qdwa"],
            "{}",
            t["id"]
        );
    }
    let md = std::fs::read_to_string(d.join("out/report.md")).unwrap();
    let svg = std::fs::read_to_string(d.join("out/sensing-success.svg")).unwrap();
    assert!(svg.contains("sensing range R_s, m") && svg.contains("yielding navigator, State 2"));
    assert!(md.contains("`sensing-success.svg`"));
    let summary = md.find("## Successes by sensing range").expect("summary");
    let first_table = md
        .find("## R_s = 3 m, with random mover phases, Algorithm 1")
        .expect("sections");
    assert!(summary < first_table);
    // The cruise speed under the sensing speed limit, per range.
    for line in [
        "| 3 m | 0.98 m/s | random | Algorithm 1 |",
        "| 5 m | 1.39 m/s | as written | yielding |",
    ] {
        assert!(md.contains(line), "{line} in {md}");
    }
    let err = refused_str(
        &[
            "experiment",
            "sensing",
            "--runs",
            "1",
            "--set",
            "sensing.range=5",
        ],
        &d.join("refused"),
    );
    assert!(
        err.contains("sensing.range") && err.contains("3, 4, 5 and 6 m"),
        "{err}"
    );
    // At the scenarios' own range with the movers as written it is Table 7:
    // the same successes and lengths as `experiment dynamic`.
    let table7 = experiment_with("dynamic", 1, 2, &d.join("dynamic"), &short);
    let table = |v: &Value, id: &str| rows_of(v, id, &["path_length_m"]);
    for (ours, theirs) in [
        ("sensing-4m-fixed-state1", "table7-state1"),
        ("sensing-4m-fixed-state2", "table7-state2"),
        ("sensing-4m-fixed-yield-state1", "table7-yield-state1"),
        ("sensing-4m-fixed-yield-state2", "table7-yield-state2"),
    ] {
        assert_eq!(table(&v, ours), table(&table7, theirs), "{ours}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_unknown_experiment_is_bad_input() {
    let o = bin().args(["experiment", "nope"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    for name in [
        "static",
        "local",
        "dynamic",
        "ablation",
        "dynamic-phases",
        "sensing",
        "compare",
        "paper",
    ] {
        assert!(err.contains(name), "{err}");
    }
    let o = bin()
        .args(["experiment", "dynamic", "--runs", "0"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_demo_runs_with_no_arguments() {
    let d = temp("demo");
    let o = bin().current_dir(&d).output().expect("run the demo");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("iaco-qdwa") && out.contains("dynamic-state1"),
        "{out}"
    );
    let run: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/run.json")).unwrap()).unwrap();
    assert_eq!(run["scenario"], "dynamic-state1");
    assert_eq!(run["global"], "iaco");
    assert_eq!(run["local"], "qdwa");
    assert!(run["trace"]["t"].as_array().is_some_and(|t| t.len() > 1));
    for f in ["demo.svg", "demo-speed.svg", "demo.html"] {
        assert!(d.join("out").join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `experiment compare` on an embedded scenario and a user's file: the
/// docs/design.md results, a table per scenario, rows equal to the dynamic
/// protocol's for the same settings (it is that protocol on any scenario),
/// the paired comparison adding up, and its options refused elsewhere.
#[test]
fn compare_runs_the_hybrid_protocol_on_any_scenario() {
    let d = temp("compare");
    let user = d.join("room.toml");
    std::fs::write(
        &user,
        r#"name = "my room"
[map]
rows = [
  "..........",
  "..........",
  "....##....",
  "....##....",
  "..........",
  "..........",
]
[robot]
start = [0.5, 0.5]
[goal]
position = [9.5, 5.5]
[sensing]
range = 3.0
[sim]
time_limit = 40.0
[[obstacles]]
position = [7.0, 0.5]
radius = 0.3
patrol = [7.0, 5.5]
"#,
    )
    .unwrap();
    let out = d.join("out");
    let o = bin()
        .args([
            "experiment",
            "compare",
            "--scenario",
            "dynamic-state1",
            "--scenario",
        ])
        .arg(&user)
        .args([
            "--algorithms",
            "aco-dwa,pso-dwa,iaco-qdwa",
            "--avoid",
            "yield",
            "--phases",
            "random",
            "--runs",
            "2",
            "--jobs",
            "2",
            "--seed",
            "1000",
        ])
        // Training cut short: the protocol's tables and pairs are checked.
        .args(support::short_training_args())
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    check_schema_with(&v, "compare", 2, &support::SHORT_TRAINING);
    let tables = v["tables"].as_array().unwrap();
    let ids: Vec<&str> = tables.iter().map(|t| t["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["compare-dynamic-state1", "compare-my_room"]);
    assert_eq!(tables[1]["scenario"], "my room");
    for t in tables {
        let algorithms: Vec<&str> = t["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["algorithm"].as_str().unwrap())
            .collect();
        assert_eq!(algorithms, ["aco-dwa", "pso-dwa", "iaco-qdwa"]);
    }
    for f in [
        "compare-my_room-iaco-qdwa.svg",
        "compare-my_room-iaco-qdwa.json",
        "compare-dynamic-state1-aco-dwa.svg",
        "report.md",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // Three pairs per scenario, each adding up to the runs.
    let paired = v["series"]["compare/paired"].as_array().unwrap();
    assert_eq!(paired.len(), 6);
    for p in paired {
        let n: u64 = ["both", "only_a", "only_b", "neither"]
            .iter()
            .map(|k| p[*k].as_u64().unwrap())
            .sum();
        assert_eq!(n, 2, "{p}");
        let pv = p["mcnemar_p"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&pv));
    }
    assert_eq!(v["series"]["compare/spec"]["phases"], "random");
    // The same settings as `experiment dynamic-phases`' yielding table give
    // its rows.
    let phases = experiment("dynamic-phases", 2, 2, &d.join("phases"));
    let rows = |v: &Value, id: &str| rows_of(v, id, &["path_length_m", "time_to_goal_s"]);
    assert_eq!(
        rows(&v, "compare-dynamic-state1"),
        rows(&phases, "table7-phases-yield-state1")
    );
    // Random unknown blocks with replanning: every run's blocks recorded,
    // the rows count the replans.
    let blocks = d.join("blocks");
    let o = bin()
        .args([
            "experiment",
            "compare",
            "--scenario",
            "dynamic-unknown-static",
            "--algorithms",
            "astar-dwa",
            "--unknown-blocks",
            "2",
            "--replan",
            "blocked",
            "--runs",
            "2",
            "--out",
        ])
        .arg(&blocks)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let b: Value =
        serde_json::from_str(&std::fs::read_to_string(blocks.join("results.json")).unwrap())
            .unwrap();
    let per_run = b["series"]["compare/unknown_blocks"]["dynamic-unknown-static"]
        .as_array()
        .unwrap();
    assert_eq!(per_run.len(), 2);
    assert!(per_run.iter().all(|r| r.as_array().unwrap().len() == 2));
    assert!(
        b["tables"][0]["rows"][0]["metrics"]["replans"]["mean"]
            .as_f64()
            .unwrap()
            >= 3.0
    );
    // A scenario whose goal the robot's map walls off cannot take random
    // blocks: refused once the run starts, and the output directory it had
    // created is removed again.
    let walled = d.join("walled.toml");
    std::fs::write(
        &walled,
        "[map]\nrows = [\n  \"......####\",\n  \"......#...\",\n  \"......#...\",\n  \"......####\",\n]\n\
         [robot]\nstart = [0.5, 0.5]\n[goal]\nposition = [8.5, 2.5]\n",
    )
    .unwrap();
    let err = refused(
        &[
            "experiment".as_ref(),
            "compare".as_ref(),
            "--scenario".as_ref(),
            walled.as_os_str(),
            "--unknown-blocks".as_ref(),
            "1".as_ref(),
            "--runs".as_ref(),
            "1".as_ref(),
        ],
        &d.join("walled-out"),
    );
    assert!(
        err.contains("--unknown-blocks") && err.contains("no route"),
        "{err}"
    );
    // Its options belong to `compare`, which needs a scenario; refused
    // before anything is written.
    // Each case names the option it refuses.
    for (args, needles) in [
        (
            vec!["experiment", "dynamic", "--scenario", "dynamic-state1"],
            vec!["unexpected argument '--scenario'"],
        ),
        (
            vec!["experiment", "compare"],
            vec!["error: --scenario: ", "needs at least one scenario"],
        ),
        (
            vec![
                "experiment",
                "compare",
                "--scenario",
                "dynamic-state1",
                "--algorithms",
                "iaco-foo",
            ],
            vec!["error: --algorithms: ", "unknown algorithm \"iaco-foo\""],
        ),
        (
            vec![
                "experiment",
                "compare",
                "--scenario",
                "dynamic-state1",
                "--phases",
                "sometimes",
            ],
            vec![
                "invalid value 'sometimes' for '--phases",
                "possible values: fixed, random",
            ],
        ),
        (
            vec![
                "experiment",
                "compare",
                "--scenario",
                "dynamic-state1",
                "--unknown-blocks",
                "65",
            ],
            vec!["error: --unknown-blocks: ", "65 is out of range"],
        ),
        (
            vec!["experiment", "static", "--unknown-blocks", "1"],
            vec!["unexpected argument '--unknown-blocks'"],
        ),
        (
            vec!["experiment", "static", "--replan", "blocked"],
            vec!["unexpected argument '--replan'"],
        ),
    ] {
        let err = refused_str(&args, &d.join("refused"));
        for want in needles {
            assert!(err.contains(want), "{args:?}: expected {want:?} in {err}");
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}
