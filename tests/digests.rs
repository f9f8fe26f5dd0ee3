//! Regression digests: a small run of every experiment and a few `navigate
//! --json` episodes, through the binary, each pinned by a digest of its
//! canonical JSON (keys sorted, every `*_ms` timing and every `notes` field
//! removed). A change that moves any number, or any byte of a run record,
//! changes a digest: it must then do so on purpose, and the digest here is
//! updated in the same commit with the reason.
//!
//! The runs are cut short to keep the test cheap (`--runs 1`, the QDWA
//! training's settling test passed after four episodes, short time limits
//! where a protocol runs many episodes); they still go through every
//! protocol's code: planners, training, the navigator, the tables.

mod support;

use std::path::PathBuf;

use serde_json::Value;
use support::bin;

/// The settings that make QDWA's training settle after four episodes and
/// its episodes short.
const QUICK_TRAINING: &[&str] = &[
    "--set",
    "qdwa.average_window=2",
    "--set",
    "qdwa.settle_tolerance=1e9",
    "--set",
    "qdwa.max_steps=150",
];

/// A short episode time limit, for the protocols that run many episodes.
const SHORT_EPISODES: &[&str] = &["--set", "sim.time_limit=12"];

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-digest-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `v` without its `*_ms` fields and `notes` fields, at any depth.
fn strip(v: &Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.iter()
                .filter(|(k, _)| !k.ends_with("_ms") && k.as_str() != "notes")
                .map(|(k, v)| (k.clone(), strip(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(strip).collect()),
        other => other.clone(),
    }
}

/// The canonical text of a results or run document: [`strip`]ped, keys
/// sorted (serde_json's map is ordered by key), floats in their shortest
/// round-trip form, so equal text means bit-identical numbers.
fn canonical(text: &str) -> String {
    let v: Value = serde_json::from_str(text).expect("the output is JSON");
    let mut sorted = strip(&v);
    sort_keys(&mut sorted);
    serde_json::to_string(&sorted).unwrap()
}

/// Orders every object's keys (a no-op unless serde_json preserves order).
fn sort_keys(v: &mut Value) {
    match v {
        Value::Object(m) => {
            let mut entries: Vec<(String, Value)> = std::mem::take(m).into_iter().collect();
            entries.sort_by(|a, b| a.0.cmp(&b.0));
            for (k, mut val) in entries {
                sort_keys(&mut val);
                m.insert(k, val);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(sort_keys),
        _ => {}
    }
}

/// 64-bit FNV-1a of `s`, as 16 hex digits.
fn fnv1a(s: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Runs `experiment NAME --runs 1 --seed 7 --jobs 2 ARGS` and returns the
/// digest of its results.json.
fn experiment_digest(name: &str, args: &[&str]) -> String {
    let out = temp(name);
    let o = bin()
        .args([
            "experiment",
            name,
            "--runs",
            "1",
            "--seed",
            "7",
            "--jobs",
            "2",
        ])
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run the binary");
    assert!(
        o.status.success(),
        "experiment {name} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(out.join("results.json")).expect("results.json");
    let _ = std::fs::remove_dir_all(&out);
    fnv1a(&canonical(&text))
}

/// Runs `navigate ARGS --json` and returns the digest of its run record
/// (the `run.json` document).
fn navigate_digest(args: &[&str]) -> String {
    let o = bin()
        .arg("navigate")
        .args(args)
        .arg("--json")
        .output()
        .expect("run the binary");
    // Exit 1 is a failed episode, still a run record to pin.
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "navigate {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    fnv1a(&canonical(&String::from_utf8_lossy(&o.stdout)))
}

fn with(a: &[&[&'static str]]) -> Vec<&'static str> {
    a.concat()
}

#[test]
fn static_digest() {
    assert_eq!(experiment_digest("static", &[]), "9f0cecee8bb8c0b1");
}

#[test]
fn local_digest() {
    assert_eq!(
        experiment_digest("local", QUICK_TRAINING),
        "89387200aa248403"
    );
}

#[test]
fn dynamic_digest() {
    assert_eq!(
        experiment_digest("dynamic", QUICK_TRAINING),
        "8a0a55b1d1561fd4"
    );
}

#[test]
fn ablation_digest() {
    assert_eq!(
        experiment_digest("ablation", &with(&[QUICK_TRAINING, SHORT_EPISODES])),
        "54a3793a57c894c0"
    );
}

#[test]
fn dynamic_phases_digest() {
    assert_eq!(
        experiment_digest("dynamic-phases", &with(&[QUICK_TRAINING, SHORT_EPISODES])),
        "67970c778af268fc"
    );
}

#[test]
fn sensing_digest() {
    assert_eq!(
        experiment_digest("sensing", &with(&[QUICK_TRAINING, SHORT_EPISODES])),
        "7a8afaf43f519be9"
    );
}

#[test]
fn compare_digest() {
    let algorithms = ["--algorithms", "astar-dwa,iaco-qdwa"];
    let scenarios = [
        "--scenario",
        "dynamic-unknown-static",
        "--scenario",
        "local-20x20",
    ];
    let plain = with(&[&algorithms, &scenarios, QUICK_TRAINING]);
    assert_eq!(experiment_digest("compare", &plain), "b79e38cb4327d72c");
    let variants = with(&[
        &algorithms,
        &scenarios,
        QUICK_TRAINING,
        &[
            "--avoid",
            "yield",
            "--replan",
            "blocked",
            "--phases",
            "random",
            "--unknown-blocks",
            "2",
        ],
    ]);
    assert_eq!(experiment_digest("compare", &variants), "ac0d9d0a30652ab0");
}

#[test]
fn navigate_digests() {
    // Algorithm 1 (`--preset paper`) with the planners each case names.
    let cases: &[&[&str]] = &[
        &[
            "dynamic-state1",
            "--global",
            "iaco",
            "--local",
            "dwa",
            "--seed",
            "3",
        ],
        &[
            "dynamic-unknown-static",
            "--global",
            "astar",
            "--local",
            "dwa",
            "--replan",
            "blocked",
        ],
        &[
            "dynamic-state2",
            "--global",
            "astar",
            "--local",
            "dwa",
            "--avoid",
            "yield",
            "--seed",
            "11",
        ],
        &[
            "local-20x20",
            "--local",
            "qdwa",
            "--global",
            "straight",
            "--train-episodes",
            "4",
        ],
        &[
            "pythonrobotics-dwa",
            "--global",
            "theta-star",
            "--local",
            "dwa",
        ],
    ];
    let cases: Vec<Vec<&str>> = cases
        .iter()
        .map(|c| [&["--preset", "paper"], *c].concat())
        .collect();
    let got: Vec<String> = cases.iter().map(|c| navigate_digest(c)).collect();
    assert_eq!(
        got,
        [
            "01f1a69b0e8d8529",
            "ce44d3ac57148214",
            "914b16a490596021",
            "b42d7b2ff6240794",
            "a4337b03d41f2945"
        ]
    );
}
