//! `--set SECTION.KEY=VALUE` through the binary: an override changes the run
//! and is recorded (run.json, results.json, report.md); every error class
//! exits 2 naming the option and writes nothing; `--jobs` does not change
//! the results of an overridden experiment.

use crate::support;

use std::path::PathBuf;

use serde_json::Value;
use support::bin;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-set-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn navigate_json(set: &[&str]) -> Value {
    let mut cmd = bin();
    cmd.args(["navigate", "dynamic-state2", "--json"]);
    for s in set {
        cmd.args(["--set", s]);
    }
    let o = cmd.output().expect("run the binary");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("navigate --json is JSON")
}

#[test]
fn navigate_set_changes_the_run_and_records_it() {
    let plain = navigate_json(&[]);
    assert_eq!(plain["overrides"], serde_json::json!([]));
    // A 1 m sensing range sees the movers too late on this map.
    let short = navigate_json(&["sensing.range=1", "dwa.braking_check=moving"]);
    assert_eq!(
        short["overrides"],
        serde_json::json!(["sensing.range=1", "dwa.braking_check=moving"])
    );
    assert_ne!(
        plain["trace"]["x"], short["trace"]["x"],
        "the override changes the drive"
    );
    // The same override twice gives the same run.
    let again = navigate_json(&["sensing.range=1", "dwa.braking_check=moving"]);
    assert_eq!(short["trace"], again["trace"]);
    assert_eq!(short["outcome"], again["outcome"]);
}

#[test]
fn navigate_out_writes_overrides_into_run_json() {
    let dir = temp("nav-out");
    let o = bin()
        .args(["navigate", "dynamic-state2", "--set", "dwa.predict_time=3"])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let run: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["overrides"], serde_json::json!(["dwa.predict_time=3"]));
    let manifest = std::fs::read_to_string(dir.join(".iaco-qdwa-output.json")).unwrap();
    assert!(manifest.contains("dwa.predict_time=3"), "{manifest}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `args` and expects exit 2 with every `want` in the one-line message
/// and nothing created at `--out`.
fn refused(args: &[&str], want: &[&str]) {
    let dir = temp("refused");
    let o = bin().args(args).arg("--out").arg(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "one message: {err}");
    assert!(err.starts_with("iaco-qdwa: error: "), "{err}");
    for w in want {
        assert!(err.contains(w), "{args:?}: `{w}` missing from: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(!dir.exists(), "{args:?}: nothing is written to --out");
}

#[test]
fn every_error_class_exits_2_naming_the_option() {
    for cmd in [
        &["navigate", "dynamic-state2"][..],
        &["experiment", "dynamic", "--runs", "1"][..],
    ] {
        let with = |set: &'static str| -> Vec<&'static str> {
            let mut v = cmd.to_vec();
            v.extend(["--set", set]);
            v
        };
        refused(
            &with("map.rows=1"),
            &[
                "--set map.rows=1",
                "unknown section `map`",
                "dwa, qdwa, aco, pso, sensing, sim, robot",
            ],
        );
        refused(
            &with("dwa.predict_time"),
            &["--set dwa.predict_time", "no `=`"],
        );
        refused(
            &with("dwa.colour=1"),
            &["dwa.colour", "--set dwa.colour=1", "docs/parameters.md"],
        );
        refused(
            &with("dwa.braking_check=sometimes"),
            &[
                "dwa.braking_check",
                "unknown variant `sometimes`",
                "`moving`",
            ],
        );
        refused(
            &with("dwa.predict_time=-1"),
            &[
                "dwa.predict_time: -1 is out of range, expected",
                "--set dwa.predict_time=-1",
            ],
        );
        refused(
            &with("sensing.range=inf"),
            &["sensing.range: inf is out of range", "[0, inf)"],
        );
        refused(
            &with("aco.ants=-1"),
            &["aco.ants", "expected a non-negative integer"],
        );
    }
}

#[test]
fn train_takes_set_too() {
    let dir = temp("train");
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("q.json");
    let o = bin()
        .args(["train", "dynamic-state2", "--episodes", "1"])
        .args(["--set", "qdwa.learning_rate=1.5", "--out"])
        .arg(&table)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("qdwa.learning_rate: 1.5 is out of range"),
        "{err}"
    );
    assert!(!table.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

fn dynamic_with_set(jobs: usize) -> (Value, String) {
    let dir = temp(&format!("exp-j{jobs}"));
    let o = bin()
        .args(["experiment", "dynamic", "--runs", "2", "--seed", "1000"])
        .args(["--jobs", &jobs.to_string()])
        .args(["--set", "dwa.predict_time=3", "--set", "sensing.range=2.5"])
        // Training cut short: the overrides' record is checked, not QDWA.
        .args(support::short_training_args())
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(
            "parameters changed from the scenarios' values: dwa.predict_time=3, sensing.range=2.5, \
             qdwa.average_window=1, qdwa.settle_tolerance=100"
        ),
        "{stdout}"
    );
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    // Every scenario the experiment ran was overridden: each trajectory file says so.
    let mut runs = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("fig9-") && name.ends_with(".json") {
            let run: Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            assert_eq!(run["overrides"], results["overrides"], "{name}");
            runs += 1;
        }
    }
    assert!(runs >= 4, "a trajectory per state");
    let _ = std::fs::remove_dir_all(&dir);
    (results, report)
}

#[test]
fn experiment_records_overrides_and_jobs_do_not_change_results() {
    let (one, report) = dynamic_with_set(1);
    assert_eq!(
        one["overrides"],
        serde_json::json!([
            "dwa.predict_time=3",
            "sensing.range=2.5",
            "qdwa.average_window=1",
            "qdwa.settle_tolerance=100"
        ])
    );
    // The notice comes right after the title, before any table.
    let notice = report
        .find(
            "Parameters changed from the scenarios' values:** `dwa.predict_time=3`, \
             `sensing.range=2.5`, `qdwa.average_window=1`, `qdwa.settle_tolerance=100`",
        )
        .unwrap_or_else(|| panic!("no notice in:\n{report}"));
    let first_table = report.find("###").expect("a table");
    assert!(notice < first_table, "{report}");
    assert!(report.starts_with("# "), "the title stays first");
    let (two, _) = dynamic_with_set(2);
    assert_eq!(support::without_timings(one), support::without_timings(two));
}

/// `[nav]` keys are set with `--set nav.KEY=VALUE` (a sub-table's with
/// dots); `--avoid` and `--replan` are shorthands for `nav.avoid` and
/// `nav.replan` that beat `--set` and are not recorded as overrides. On
/// Algorithm 1 (`--preset paper`, whose `avoid` is `local`); the default
/// preset's choices are set before `--set`, which changes them again.
#[test]
fn nav_keys_are_set_and_the_policy_flags_beat_them() {
    let default = bin()
        .args([
            "navigate",
            "dynamic-state1",
            "--json",
            "--set",
            "nav.avoid=local",
        ])
        .args(support::short_training_args())
        .output()
        .expect("run the binary");
    let v: Value = serde_json::from_slice(&default.stdout).expect("JSON");
    assert_eq!(v["avoid"], "local", "--set beats the default preset");
    // QDWA's training cut short (the settings compared are the navigator's).
    let run = |args: &[&str]| -> Value {
        let o = bin()
            .args(["navigate", "dynamic-state1", "--preset", "paper", "--json"])
            .args(support::short_training_args())
            .args(args)
            .output()
            .expect("run the binary");
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        serde_json::from_slice(&o.stdout).expect("navigate --json is JSON")
    };
    let plain = run(&[]);
    assert_eq!(plain["avoid"], "local");
    let set = run(&["--set", "nav.avoid=yield"]);
    assert_eq!(set["avoid"], "yield");
    let short: Vec<&str> = support::SHORT_TRAINING.to_vec();
    let with = |more: &[&str]| serde_json::json!([short.clone(), more.to_vec()].concat());
    assert_eq!(set["overrides"], with(&["nav.avoid=yield"]));
    let flag = run(&["--avoid", "yield"]);
    assert_eq!(flag["avoid"], "yield");
    assert_eq!(flag["overrides"], with(&[]));
    assert_eq!(flag["trace"], set["trace"], "the flag is the same setting");
    let beaten = run(&["--set", "nav.avoid=yield", "--avoid", "local"]);
    assert_eq!(beaten["avoid"], "local");
    assert_eq!(beaten["trace"], plain["trace"]);
    // Without refinement the route is the pruned plan, another route here.
    let raw = run(&["--set", "nav.refine.enabled=false"]);
    assert_ne!(raw["global_path"], plain["global_path"]);
    refused(
        &["navigate", "dynamic-state1", "--set", "nav.refine.step=0"],
        &["nav.refine.step", "out of range", "[0.01, 10]"],
    );
}
