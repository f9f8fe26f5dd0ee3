//! `experiment benchmark` on a few worlds of suite v1: the shards merged
//! give the unsharded result, and bad input is refused before anything is
//! written (docs/worlds.md).

use crate::support;

use std::path::{Path, PathBuf};
use std::process::Output;

use support::{bin, without_timings};

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-bench-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn benchmark(out: &Path, extra: &[&str]) -> Output {
    bin()
        .args([
            "experiment",
            "benchmark",
            "--suite",
            "v1",
            "--family",
            "movingai",
            "--limit",
            "3",
            "--algorithms",
            "aco-dwa",
            "--seed",
            "5",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn results(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn refused(o: &Output, want: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(want), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn shards_merged_give_the_unsharded_result() {
    let whole = temp("whole");
    ok(&benchmark(&whole, &["--jobs", "2"]));
    let shards: Vec<PathBuf> = (1..=2).map(|k| temp(&format!("shard{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        ok(&benchmark(
            dir,
            &["--shard", &format!("{}/2", k + 1), "--jobs", "1"],
        ));
    }
    // Shard 1 holds worlds 0 and 2, shard 2 world 1.
    let worlds = |d: &Path| {
        results(d)["series"]["benchmark/worlds"]
            .as_array()
            .unwrap()
            .len()
    };
    assert_eq!((worlds(&shards[0]), worlds(&shards[1])), (2, 1));
    let merged = temp("merged");
    let o = bin()
        .args(["experiment", "merge"])
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    ok(&o);
    let (a, b) = (
        without_timings(results(&whole)),
        without_timings(results(&merged)),
    );
    assert_eq!(a, b);
    // Something was measured: three worlds, labelled and run.
    let eps = a["series"]["benchmark/episodes"].as_array().unwrap();
    assert_eq!(eps.len(), 3);
    assert!(
        a["series"]["benchmark/worlds"][0]["labels"]["oracle_s"]
            .as_f64()
            .unwrap()
            > 1.0
    );
    for f in [
        "report.md",
        "results.csv",
        "scatter-time-vs-oracle.svg",
        "bars/benchmark-movingai-success_pct.svg",
    ] {
        assert!(merged.join(f).is_file(), "{f}");
    }

    // A shard of another seed, a shard twice, a missing shard: refused.
    let other = temp("other-seed");
    std::fs::create_dir_all(&other).unwrap();
    let mut r = results(&shards[1]);
    r["series"]["benchmark/spec"]["seed"] = serde_json::json!(6);
    std::fs::write(
        other.join("results.json"),
        serde_json::to_string(&r).unwrap(),
    )
    .unwrap();
    for (dirs, want) in [
        (vec![&shards[0], &other], "seed 5 against 6"),
        (vec![&shards[0], &shards[0]], "given twice"),
        (vec![&shards[0]], "missing"),
        (vec![&whole], "not the output of a shard"),
    ] {
        let out = temp("refused-merge");
        let o = bin()
            .args(["experiment", "merge"])
            .args(dirs)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        refused(&o, want);
        assert!(!out.exists());
    }
    for d in shards.iter().chain([&whole, &merged, &other]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn bad_options_are_refused_before_anything_is_written() {
    for (extra, want) in [
        (vec!["--shard", "0/4"], "shard"),
        (vec!["--shard", "5/4"], "shard"),
        (vec!["--shard", "two"], "K/N"),
        (vec!["--family", "forest"], "unknown family"),
        (vec!["--suite", "v9"], "unknown suite"),
        (vec!["--limit", "0"], "--limit"),
        (vec!["--algorithms", "aco-dwa,aco-dwa"], "twice"),
        (vec!["--runs", "3"], "--runs"),
    ] {
        let out = temp("refused");
        let mut args = vec!["experiment", "benchmark", "--out", out.to_str().unwrap()];
        args.extend(extra.iter().copied());
        let o = bin().args(&args).output().unwrap();
        refused(&o, want);
        assert!(!out.exists(), "{extra:?}");
    }
    // The benchmark's options belong to it.
    let o = bin()
        .args(["experiment", "static", "--shard", "1/2"])
        .output()
        .unwrap();
    refused(&o, "--shard");
}

#[test]
fn the_barn_score_is_clipped_between_two_and_eight_optimal_times() {
    use iaco_qdwa::experiment::benchmark::barn_score;
    assert_eq!(barn_score(true, Some(10.0), 10.0), 0.5);
    assert_eq!(barn_score(true, Some(30.0), 10.0), 1.0 / 3.0);
    assert_eq!(barn_score(true, Some(100.0), 10.0), 0.125);
    assert_eq!(barn_score(false, None, 10.0), 0.0);
}
