//! Standard output that cannot be written: a closed pipe (`| head -1`) is
//! not an error of the run (quiet, the status the run would have had, its
//! files written); a full device is a run failure (exit 1, one line on
//! stderr); never a panic. Standard error that cannot be written does not
//! change the status either.

use crate::support;

use std::path::PathBuf;
use std::process::{Command, Stdio};

use support::bin;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-stdout-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The files the commands of [`commands`] write, relative to their directory.
const WRITTEN: [&str; 6] = [
    "out/run.json",
    "exp/results.json",
    "q.bin",
    "c.map",
    "r.svg",
    "out/demo.html",
];

/// Every command that prints, with a working directory of its own, and that
/// directory.
fn commands(name: &str) -> (PathBuf, Vec<(String, Command)>) {
    let d = dir(name);
    let run = d.join("run.json");
    let map = d.join("small.map");
    std::fs::write(
        &map,
        "type octile\nheight 3\nwidth 5\nmap\n.....\n.....\n.....\n",
    )
    .unwrap();
    let mut list: Vec<(&str, Vec<String>)> = vec![
        ("the demo", vec![]),
        ("scenarios", vec!["scenarios".into()]),
        (
            "scenarios --show",
            vec!["scenarios".into(), "--show".into(), "dynamic-state1".into()],
        ),
        (
            "scenarios --check",
            vec!["scenarios".into(), "--check".into(), "local-20x20".into()],
        ),
        (
            "plan",
            vec![
                "plan".into(),
                "--map".into(),
                map.display().to_string(),
                "--planner".into(),
                "astar".into(),
                "--start".into(),
                "1,1".into(),
                "--goal".into(),
                "3,1".into(),
            ],
        ),
        (
            "navigate",
            vec!["navigate".into(), "local-20x20".into(), "--json".into()],
        ),
        (
            "experiment",
            vec![
                "experiment".into(),
                "static".into(),
                "--runs".into(),
                "1".into(),
                "--jobs".into(),
                "1".into(),
                "--out".into(),
                d.join("exp").display().to_string(),
            ],
        ),
        (
            "train",
            vec![
                "train".into(),
                "local-20x20".into(),
                "--episodes".into(),
                "1".into(),
                "--out".into(),
                d.join("q.bin").display().to_string(),
            ],
        ),
        (
            "convert",
            vec![
                "convert".into(),
                map.display().to_string(),
                "--out".into(),
                d.join("c.map").display().to_string(),
            ],
        ),
    ];
    // `render` needs a run file first.
    let out = bin()
        .args(["navigate", "local-20x20", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    std::fs::write(&run, &out.stdout).unwrap();
    list.push((
        "render",
        vec![
            "render".into(),
            run.display().to_string(),
            "--out".into(),
            d.join("r.svg").display().to_string(),
        ],
    ));
    let list = list
        .into_iter()
        .map(|(what, args)| {
            let mut c = bin();
            c.args(args).current_dir(&d);
            (what.to_string(), c)
        })
        .collect();
    (d, list)
}

#[test]
fn a_closed_pipe_is_quiet_and_keeps_the_status() {
    let (dir, list) = commands("pipe");
    for (what, mut c) in list {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = c.stdout(writer).stderr(Stdio::piped()).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
    // The runs went on to write their files.
    for f in WRITTEN {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_full_stdout_is_a_run_failure_with_one_line() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // not Linux
    };
    let (dir, list) = commands("full");
    for (what, mut c) in list {
        let out = c
            .stdout(full.try_clone().unwrap())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{what}: {err}");
        assert!(
            err.contains("iaco-qdwa: error: cannot write to standard output"),
            "{what}: {err}"
        );
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
    // `--help` and `--version` too.
    for args in [&["--help"][..], &["--version"], &["plan", "--help"]] {
        let out = bin()
            .args(args)
            .stdout(full.try_clone().unwrap())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("cannot write to standard output"), "{err}");
    }
}

#[test]
fn a_full_stderr_does_not_change_the_status() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return;
    };
    let out = bin()
        .args(["convert", "no-such.map", "--out", "never.map"])
        .current_dir(std::env::temp_dir())
        .stderr(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
