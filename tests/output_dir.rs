//! The output-directory rule (docs/cli.md, "Output directories"): a command
//! writes into a new, empty or previously-ours directory, replaces its listed
//! files, removes the stale ones, keeps foreign files, and refuses any other
//! non-empty directory (exit status 2, nothing written) unless `--force`;
//! it never removes or writes through a symbolic link below the directory.

use crate::support;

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

const NAV_FILES: [&str; 6] = [
    "map.png",
    "map.svg",
    "replay.html",
    "run.json",
    "speed.svg",
    "trace.csv",
];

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
        "replacing the previous output in {} (iaco-qdwa navigate, 7 files)",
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

/// Every file below `dir` (links not followed), relative, with its contents
/// (`-> TARGET` for a link): the state a refused run must leave unchanged.
#[cfg(unix)]
fn snapshot(dir: &Path) -> Vec<(String, String)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, String)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let path = e.unwrap().path();
            let rel = path.strip_prefix(root).unwrap().display().to_string();
            let meta = std::fs::symlink_metadata(&path).unwrap();
            if meta.file_type().is_symlink() {
                let target = std::fs::read_link(&path).unwrap();
                out.push((rel, format!("-> {}", target.display())));
            } else if meta.is_dir() {
                walk(root, &path, out);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                out.push((rel, String::from_utf8_lossy(&bytes).into_owned()));
            }
        }
    }
    let mut v = Vec::new();
    walk(dir, dir, &mut v);
    v.sort();
    v
}

#[cfg(unix)]
fn assert_refused_for_link(o: &Output, link: &Path) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    let e = stderr(o);
    assert!(
        e.contains(&format!("{}: is a symbolic link", link.display())),
        "{e}"
    );
    assert!(e.contains("does not follow links"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
}

#[cfg(unix)]
#[test]
fn a_listed_path_through_a_link_to_the_parent_is_refused_and_nothing_outside_is_lost() {
    use std::os::unix::fs::symlink;
    let root = temp("link-up");
    let out = root.join("out");
    assert_eq!(navigate(&out, &[]).status.code(), Some(0));
    std::fs::write(root.join("precious.txt"), "keep me").unwrap();
    symlink("..", out.join("up")).unwrap();
    let mut m = Manifest::read(&out).unwrap().unwrap();
    m.files.push("up/precious.txt".to_string());
    m.files.sort();
    std::fs::write(out.join(MANIFEST), serde_json::to_string(&m).unwrap()).unwrap();
    let before = snapshot(&out);

    let o = navigate(&out, &[]);
    assert_refused_for_link(&o, &out.join("up"));
    assert!(stderr(&o).contains("\"up/precious.txt\""), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(root.join("precious.txt")).unwrap(),
        "keep me"
    );
    assert_eq!(snapshot(&out), before, "nothing written or removed");
    // --force does not make the tool follow the link either.
    let o = navigate(&out, &["--force"]);
    assert_refused_for_link(&o, &out.join("up"));
    assert_eq!(
        std::fs::read_to_string(root.join("precious.txt")).unwrap(),
        "keep me"
    );
    assert_eq!(snapshot(&out), before);
    let _ = std::fs::remove_dir_all(&root);
}

#[cfg(unix)]
#[test]
fn a_subdirectory_replaced_by_a_link_to_another_directory_is_neither_emptied_nor_written() {
    use std::os::unix::fs::symlink;
    let root = temp("link-bars");
    let out = root.join("out");
    let experiment = |dir: &Path| {
        bin()
            .args([
                "experiment",
                "static",
                "--runs",
                "1",
                "--jobs",
                "1",
                "--out",
            ])
            .arg(dir)
            .output()
            .unwrap()
    };
    let o = experiment(&out);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        Manifest::read(&out)
            .unwrap()
            .unwrap()
            .files
            .iter()
            .any(|f| f.starts_with("bars/")),
        "the experiment writes bars/"
    );
    // The user moves the charts elsewhere, adds notes, and links them back.
    let elsewhere = root.join("elsewhere");
    std::fs::rename(out.join("bars"), &elsewhere).unwrap();
    std::fs::write(elsewhere.join("notes.txt"), "user notes").unwrap();
    symlink("../elsewhere", out.join("bars")).unwrap();
    let kept = snapshot(&elsewhere);
    assert!(kept.len() > 1, "{kept:?}");
    let before = snapshot(&out);

    // A navigate over it would remove the listed bars/*.svg: refused.
    let o = navigate(&out, &[]);
    assert_refused_for_link(&o, &out.join("bars"));
    assert_eq!(snapshot(&elsewhere), kept, "the other directory is intact");
    assert_eq!(snapshot(&out), before, "nothing written");
    // The experiment again would write through the link: refused before its run.
    let o = experiment(&out);
    assert_refused_for_link(&o, &out.join("bars"));
    assert_eq!(snapshot(&elsewhere), kept);
    assert_eq!(snapshot(&out), before);

    // A previous output that does not list bars/ (a navigate run), with the
    // link beside it: the experiment is refused when it would write through
    // it, before its first file.
    let nav = root.join("nav");
    assert_eq!(navigate(&nav, &[]).status.code(), Some(0));
    symlink("../elsewhere", nav.join("bars")).unwrap();
    let before = snapshot(&nav);
    let o = experiment(&nav);
    assert_refused_for_link(&o, &nav.join("bars"));
    assert!(stderr(&o).contains("would write \"bars/"), "{}", stderr(&o));
    assert_eq!(snapshot(&elsewhere), kept);
    assert_eq!(snapshot(&nav), before, "nothing written");
    assert_eq!(Manifest::read(&nav).unwrap().unwrap().command, "navigate");
    let _ = std::fs::remove_dir_all(&root);
}

/// A command writing one file (`--out FILE`) refuses a symbolic link, a
/// device or a directory there, before any work, and leaves it as it was;
/// a missing directory is created.
#[test]
fn single_file_outputs_refuse_what_is_not_a_regular_file() {
    use std::os::unix::fs::{FileTypeExt, symlink};
    let d = temp("single");
    let target = d.join("target.bin");
    std::fs::write(&target, "keep").unwrap();
    symlink(&target, d.join("link.svg")).unwrap();
    symlink(&target, d.join("link.map")).unwrap();
    symlink(&target, d.join("link.bin")).unwrap();
    std::fs::create_dir(d.join("dir.svg")).unwrap();
    let map = d.join("small.map");
    std::fs::write(&map, "type octile\nheight 2\nwidth 3\nmap\n...\n...\n").unwrap();
    let run = navigate(&d.join("run"), &[]);
    assert!(run.status.success(), "{}", stderr(&run));
    let run_json = d.join("run/run.json");
    let cases: Vec<(&str, Vec<String>)> = vec![
        (
            "link.svg",
            vec!["render".into(), run_json.display().to_string()],
        ),
        (
            "dir.svg",
            vec!["render".into(), run_json.display().to_string()],
        ),
        (
            "link.map",
            vec!["convert".into(), map.display().to_string()],
        ),
        (
            "link.bin",
            vec![
                "train".into(),
                crossing().display().to_string(),
                "--global".into(),
                "straight".into(),
                "--episodes".into(),
                "1".into(),
            ],
        ),
        (
            "link.svg",
            vec![
                "plan".into(),
                "--map".into(),
                map.display().to_string(),
                "--planner".into(),
                "astar".into(),
                "--start".into(),
                "0,0".into(),
                "--goal".into(),
                "2,1".into(),
            ],
        ),
    ];
    for (out, args) in cases {
        let o = bin()
            .args(&args)
            .arg("--out")
            .arg(d.join(out))
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?} --out {out}: {err}");
        assert!(
            err.contains("expected a regular file (replaced) or a new name to write"),
            "{err}"
        );
    }
    // A trailing slash names a directory, not a file to write.
    let o = bin()
        .args(["render", run_json.to_str().unwrap(), "--out"])
        .arg(format!("{}/", d.join("new.svg").display()))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is not a file name"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    assert!(
        std::fs::symlink_metadata(d.join("link.svg"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    // A FIFO (any user can make one): refused, not written into or replaced.
    let fifo = d.join("fifo.svg");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    if made {
        let o = bin()
            .args(["render", run_json.to_str().unwrap(), "--out"])
            .arg(&fifo)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("exists and is a FIFO"),
            "{}",
            stderr(&o)
        );
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
    }
    // A device: only where one can be made (as root); /dev/null is never touched.
    let dev = d.join("null.svg");
    let made = std::process::Command::new("mknod")
        .arg(&dev)
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success());
    if made {
        let o = bin()
            .args(["render", run_json.to_str().unwrap(), "--out"])
            .arg(&dev)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("exists and is a device"));
        let ft = std::fs::symlink_metadata(&dev).unwrap().file_type();
        assert!(ft.is_char_device());
    }
    // A missing directory is created, for every one-file command alike.
    let o = bin()
        .args(["convert", map.to_str().unwrap(), "--out"])
        .arg(d.join("new/dir/c.map"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("new/dir/c.map").is_file());
}
