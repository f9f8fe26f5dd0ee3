//! The output-directory rule (docs/cli.md, "Output directories"): a command
//! writes into a new, empty or previously-ours directory, replaces its listed
//! files, removes the stale ones, keeps foreign files, and refuses any other
//! non-empty directory (exit status 2, nothing written) unless `--force`.

mod support;

use std::path::{Path, PathBuf};
use std::process::Output;

use iaco_qdwa::io::output_dir::{MANIFEST, Manifest};
use support::bin;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("iaco-qdwa-outdir-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn crossing() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sim/crossing.toml")
}

/// `navigate crossing.toml --global straight --local dwa --out DIR [extra]`.
fn navigate(out: &Path, extra: &[&str]) -> Output {
    bin()
        .arg("navigate")
        .arg(crossing())
        .args([
            "--global", "straight", "--local", "dwa", "--seed", "4", "--out",
        ])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

const NAV_FILES: [&str; 5] = ["map.png", "map.svg", "replay.html", "run.json", "speed.svg"];

#[test]
fn a_new_directory_is_created_with_a_manifest() {
    let root = temp("fresh");
    let dir = root.join("a/b");
    let o = navigate(&dir, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("replacing"), "{}", stderr(&o));
    let m = Manifest::read(&dir).unwrap().expect("a manifest");
    assert_eq!(m.tool, "iaco-qdwa");
    assert_eq!(m.command, "navigate");
    assert_eq!(m.files, NAV_FILES);
    // Time-independent: the arguments, no clock.
    assert!(m.args.contains(&"--seed".to_string()) && m.args.contains(&"4".to_string()));
    let mut expected: Vec<String> = NAV_FILES.iter().map(|s| s.to_string()).collect();
    expected.push(MANIFEST.to_string());
    expected.sort();
    assert_eq!(names(&dir), expected);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn an_empty_directory_is_written() {
    let dir = temp("empty");
    let o = navigate(&dir, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(dir.join("run.json").is_file() && dir.join(MANIFEST).is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_previous_output_is_replaced_stale_files_removed_foreign_files_kept() {
    let dir = temp("previous");
    assert_eq!(navigate(&dir, &[]).status.code(), Some(0));
    // An older version listed one more file; the user added notes beside it.
    let mut m = Manifest::read(&dir).unwrap().unwrap();
    m.files.push("old/figure.svg".to_string());
    std::fs::write(dir.join(MANIFEST), serde_json::to_string(&m).unwrap()).unwrap();
    std::fs::create_dir_all(dir.join("old")).unwrap();
    std::fs::write(dir.join("old/figure.svg"), "stale").unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    std::fs::write(dir.join("run.json"), "garbage").unwrap();

    let o = navigate(&dir, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let notice = format!(
        "replacing the previous output in {} (iaco-qdwa navigate, 6 files)",
        dir.display()
    );
    assert!(
        stderr(&o).lines().any(|l| l == notice),
        "{} lacks {notice}",
        stderr(&o)
    );
    assert!(
        !dir.join("old").exists(),
        "the stale file and its directory are removed"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
    let run = std::fs::read_to_string(dir.join("run.json")).unwrap();
    assert!(run.starts_with('{'), "run.json replaced: {run}");
    assert_eq!(Manifest::read(&dir).unwrap().unwrap().files, NAV_FILES);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_foreign_directory_is_refused_and_nothing_is_written_unless_forced() {
    let dir = temp("foreign");
    std::fs::write(dir.join("thesis.tex"), "precious").unwrap();
    let o = navigate(&dir, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains(&dir.display().to_string()), "{e}");
    assert!(e.contains("--force") && e.contains("--out"), "{e}");
    assert!(e.contains("not empty"), "{e}");
    assert_eq!(names(&dir), ["thesis.tex"], "nothing written");
    // The experiment refuses before its run (no results, no manifest).
    let o = bin()
        .args(["experiment", "static", "--runs", "1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(names(&dir), ["thesis.tex"]);
    // --force writes our files and leaves the user's alone.
    let o = navigate(&dir, &["--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("thesis.tex")).unwrap(),
        "precious"
    );
    assert_eq!(Manifest::read(&dir).unwrap().unwrap().files, NAV_FILES);
    // Now it holds a manifest: the next run needs no --force.
    assert_eq!(navigate(&dir, &[]).status.code(), Some(0));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_file_or_a_malformed_manifest_is_refused() {
    let root = temp("odd");
    let file = root.join("plain");
    std::fs::write(&file, "x").unwrap();
    let o = navigate(&file, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a directory"), "{}", stderr(&o));
    let dir = root.join("bad");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join(MANIFEST),
        r#"{"tool":"iaco-qdwa","command":"navigate","args":[],"files":["/etc/passwd"]}"#,
    )
    .unwrap();
    let o = navigate(&dir, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("/etc/passwd"), "{}", stderr(&o));
    assert_eq!(names(&dir), [MANIFEST]);
    // --force without --out is a usage error.
    let o = bin()
        .arg("navigate")
        .arg(crossing())
        .args(["--global", "straight", "--force"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn the_demo_runs_twice_in_a_row_beside_other_outputs() {
    let cwd = temp("demo");
    let demo = || bin().current_dir(&cwd).output().unwrap();
    let o = demo();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let m = Manifest::read(&cwd.join("out")).unwrap().unwrap();
    assert_eq!(m.command, "demo");
    assert_eq!(
        m.files,
        ["demo-speed.svg", "demo.html", "demo.svg", "run.json"]
    );
    // An output directory of another command inside out/ is not foreign.
    let o = navigate(&cwd.join("out/nav"), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = demo();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("replacing the previous output in out (iaco-qdwa demo, 4 files)"),
        "{}",
        stderr(&o)
    );
    assert!(
        cwd.join("out/nav/run.json").is_file(),
        "the other output is kept"
    );
    // A fresh out/ holding only another command's output directory is accepted.
    std::fs::remove_dir_all(cwd.join("out")).unwrap();
    assert_eq!(navigate(&cwd.join("out/nav"), &[]).status.code(), Some(0));
    assert_eq!(demo().status.code(), Some(0));
    // A foreign out/ is refused; `iaco-qdwa --force` writes into it.
    std::fs::remove_dir_all(cwd.join("out")).unwrap();
    std::fs::create_dir_all(cwd.join("out")).unwrap();
    std::fs::write(cwd.join("out/mine.txt"), "x").unwrap();
    let o = demo();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    let o = bin().arg("--force").current_dir(&cwd).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(cwd.join("out/mine.txt").is_file());
    let _ = std::fs::remove_dir_all(&cwd);
}

#[test]
fn an_experiment_replaces_its_previous_output() {
    let dir = temp("experiment");
    let run = || {
        bin()
            .args(["experiment", "local", "--runs", "1", "--jobs", "1", "--out"])
            .arg(&dir)
            .output()
            .unwrap()
    };
    let o = run();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let m = Manifest::read(&dir).unwrap().unwrap();
    assert_eq!(m.command, "experiment local");
    assert_eq!(m.args, ["--runs", "1", "--seed", "2026"]);
    assert!(m.files.contains(&"results.json".to_string()));
    assert!(m.files.contains(&"report.md".to_string()));
    for f in &m.files {
        assert!(dir.join(f).is_file(), "{f} listed and written");
    }
    let o = run();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let notice = format!(
        "replacing the previous output in {} (iaco-qdwa experiment local, {} files)",
        dir.display(),
        m.files.len()
    );
    assert!(stderr(&o).contains(&notice), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
