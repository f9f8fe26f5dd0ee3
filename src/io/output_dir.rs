//! Output directories: the rule every command that writes a directory keeps
//! (`experiment --out`, `navigate --out`, the demo's `out/`).
//!
//! Each command writes a manifest, [`MANIFEST`], into its output directory:
//! the command, its time-independent arguments and the list of files it
//! wrote. Writing into a directory is allowed when
//!
//! * it does not exist (it is created, and removed again when the run ends
//!   without writing into it),
//! * it is empty, or holds nothing but other output directories of this tool
//!   (subdirectories with a manifest, such as `out/static` beside the demo's
//!   files in `out/`),
//! * it holds a manifest: a previous output of this tool. Its listed files
//!   are replaced, [`Prepared::notice`] says so in one line, and files listed
//!   in the old manifest but not written again are removed. Nothing else in
//!   the directory is touched (a file the user added beside our output stays).
//!
//! Any other non-empty directory is refused with a bad-input error (exit
//! status 2) naming it and saying to pass `--force` or choose another
//! `--out`; nothing is written. With `force` such a directory is written into
//! as if it were ours: its other files stay untouched.
//!
//! Symbolic links below the directory are never followed. When a path the
//! tool would remove, replace or write (a file the old manifest lists, a file
//! of this run, the manifest itself) has a symbolic link as a component below
//! the directory, the file itself included, the run is refused with a
//! bad-input error naming the link, `--force` or not, and nothing is written
//! or removed. The manifest and the files it lists are checked when the
//! directory is prepared (before the work), all of them again with the files
//! of this run just before the first write. The directory itself may be a
//! link.
//!
//! Every file, the manifest included, is written to a temporary name and
//! renamed ([`crate::io::write_file_atomic`]). Before the first file is
//! written the manifest is rewritten to list the old files and the new ones,
//! so an interrupted run leaves a directory this tool still recognises; the
//! final manifest lists exactly the files of this run.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::io::write_file_atomic;

/// The manifest's file name inside an output directory.
pub const MANIFEST: &str = ".iaco-qdwa-output.json";

/// The contents of [`MANIFEST`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always `iaco-qdwa`.
    pub tool: String,
    /// The command, with its subcommand and positional name: `experiment static`.
    pub command: String,
    /// The time-independent arguments, as given (`--runs`, `--seed`, ...).
    pub args: Vec<String>,
    /// The files written, relative to the directory, `/`-separated, sorted.
    pub files: Vec<String>,
}

impl Manifest {
    /// Reads a directory's manifest: `Ok(None)` when there is none, an error
    /// when it exists but is not one of ours (malformed, or listing a path
    /// outside the directory).
    pub fn read(dir: &Path) -> Result<Option<Manifest>> {
        Manifest::read_for(dir, REMEDY)
    }

    /// [`Manifest::read`], its errors ending in `remedy` (what to do instead).
    fn read_for(dir: &Path, remedy: &str) -> Result<Option<Manifest>> {
        let path = dir.join(MANIFEST);
        if !path.is_file() {
            return Ok(None);
        }
        let text = crate::io::read_text(&path)?;
        let m: Manifest = serde_json::from_str(&text).map_err(|e| {
            Error::bad_input(format!("not an iaco-qdwa output manifest ({e}); {remedy}"))
                .with_file(&path)
        })?;
        if m.tool != TOOL {
            return Err(Error::bad_input(format!(
                "written by {:?}, not iaco-qdwa; {remedy}",
                m.tool
            ))
            .with_file(&path));
        }
        if let Some(bad) = m.files.iter().find(|f| !is_relative_name(f)) {
            return Err(Error::bad_input(format!(
                "lists {bad:?}, which is not a plain relative path inside the directory; \
                 {remedy}"
            ))
            .with_file(&path));
        }
        Ok(Some(m))
    }
}

const TOOL: &str = "iaco-qdwa";

/// What to do about a directory that is not ours, for a command with `--out`.
const REMEDY: &str = "pass --force to write into it anyway, or choose another --out";

impl OutputSpec {
    /// What the user can do about a directory this command may not write:
    /// one not ours, and one with a link inside. The demo has no `--out`:
    /// its way out is to move the directory.
    fn remedies(&self) -> (&'static str, &'static str) {
        if self.command == "demo" {
            (
                "run `iaco-qdwa --force` to write into it anyway, or move it away",
                "remove the link or move the directory away",
            )
        } else {
            (REMEDY, "remove the link or choose another --out")
        }
    }
}

/// `a/b.svg`: relative, no `..`, no root, not the manifest itself.
fn is_relative_name(name: &str) -> bool {
    let p = Path::new(name);
    // `Path::components` forgets a trailing `/` and inner `.`: the text is
    // checked segment by segment as well.
    !name.is_empty()
        && name != MANIFEST
        && !name.contains('\0')
        && name
            .split('/')
            .all(|seg| !seg.is_empty() && seg != "." && seg != "..")
        && p.components().all(|c| matches!(c, Component::Normal(_)))
}

/// What a command is about to write, and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputSpec {
    /// The command: `experiment static`, `navigate`, `demo`.
    pub command: String,
    /// Its time-independent arguments.
    pub args: Vec<String>,
    /// Write into a non-empty directory that holds no manifest.
    pub force: bool,
}

/// A directory checked against the rule and ready to be written.
#[derive(Debug)]
pub struct Prepared {
    dir: PathBuf,
    spec: OutputSpec,
    previous: Option<Manifest>,
    /// The directory, opened and locked (`flock`) for as long as this run
    /// may write into it: a second run given the same directory is refused.
    /// The lock goes with the process, however it ends. Best effort: where
    /// the file system has no such locks (some NFS mounts) it is why not,
    /// which [`Prepared::notice`] says.
    lock: std::result::Result<std::fs::File, String>,
    /// Whether [`Prepared::new`] created the directory: a run that ends
    /// without writing into it (refused or failed after the check) removes
    /// it again, when it is still empty.
    created: bool,
}

impl Drop for Prepared {
    fn drop(&mut self) {
        if self.created {
            // Only an empty directory is removed; after a write it is not.
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

impl Prepared {
    /// Checks `dir` against the rule (see the module documentation) and
    /// creates it when missing. Nothing is written yet.
    pub fn new(dir: &Path, spec: OutputSpec) -> Result<Prepared> {
        let mut created = false;
        match std::fs::metadata(dir) {
            // Created, then checked as any other: another run may have
            // created and written it meanwhile.
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::create_dir_all(dir).map_err(|e| {
                    Error::failed(format!("cannot create the output directory: {e}")).with_file(dir)
                })?;
                created = true;
            }
            Err(e) => {
                return Err(
                    Error::failed(format!("cannot read the output directory: {e}")).with_file(dir),
                );
            }
            Ok(m) if !m.is_dir() => {
                return Err(Error::bad_input(
                    "exists and is not a directory, expected a directory (or a new name) for the output",
                )
                .with_file(dir));
            }
            Ok(_) => {}
        }
        // Held from here: the checks below hold until this run has written.
        let lock = lock(dir)?;
        // A link in place of the manifest would be read through and replaced.
        refuse_links(dir, [MANIFEST], Role::Manifest, &spec)?;
        let remedy = spec.remedies().0;
        let previous = match Manifest::read_for(dir, remedy) {
            Ok(m) => m,
            Err(_) if spec.force => None,
            Err(e) => return Err(e),
        };
        if let Some(m) = &previous {
            refuse_links(dir, m.files.iter().map(String::as_str), Role::Listed, &spec)?;
            // Under the lock no other run writes here: temporaries left
            // beside the listed files are an interrupted run's.
            for name in m.files.iter().map(String::as_str).chain([MANIFEST]) {
                remove_stale_temporaries(&dir.join(name));
            }
        }
        if previous.is_none() && !spec.force && !is_empty_for_output(dir)? {
            return Err(Error::bad_input(format!(
                "output directory is not empty and holds no {MANIFEST} (it was not \
                 written by iaco-qdwa); {remedy}"
            ))
            .with_file(dir));
        }
        // Writable at all? Found out now rather than after the work (and
        // after the checks, which decide what a refusal says).
        // (Named as a temporary, so that one a killed run leaves is removed.)
        let probe = dir.join(format!("..iaco-qdwa-probe.tmp-{}-0", std::process::id()));
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&probe)
            .and_then(|_| std::fs::remove_file(&probe))
            .map_err(|e| {
                Error::failed(format!("cannot write into the output directory: {e}")).with_file(dir)
            })?;
        Ok(Prepared {
            dir: dir.to_path_buf(),
            spec,
            previous,
            lock,
            created,
        })
    }

    /// The notice for stderr, one line each: when a previous output is
    /// replaced, `replacing the previous output in DIR (iaco-qdwa experiment
    /// static, 12 files)`; when the directory could not be locked, why.
    pub fn notice(&self) -> Option<String> {
        let replacing = self.previous.as_ref().map(|m| {
            format!(
                "replacing the previous output in {} (iaco-qdwa {}, {} file{})",
                self.dir.display(),
                m.command,
                m.files.len(),
                if m.files.len() == 1 { "" } else { "s" }
            )
        });
        let unlocked = self.lock.as_ref().err().map(|why| {
            format!(
                "note: {}: {why}; writing without a lock (two runs into it at once would mix \
                 their files)",
                self.dir.display()
            )
        });
        match (replacing, unlocked) {
            (Some(a), Some(b)) => Some(format!("{a}\n{b}")),
            (a, b) => a.or(b),
        }
    }

    /// Writes `files` (name relative to the directory, contents) in order,
    /// each atomically, then the final manifest. Returns the manifest
    /// written.
    ///
    /// The last file marks a complete output (`results.json`, `run.json`).
    /// Before the first file is written, its previous copy and every file
    /// the previous manifest listed that this run does not write are
    /// removed, so an interrupted run never leaves an old marker (its own or
    /// another command's) beside new files.
    pub fn write<'a>(
        self,
        files: impl IntoIterator<Item = (&'a str, &'a [u8])>,
    ) -> Result<Manifest> {
        let files: Vec<(&str, &[u8])> = files.into_iter().collect();
        let mut names = BTreeSet::new();
        for (name, _) in &files {
            if !is_relative_name(name) {
                return Err(Error::failed(format!(
                    "output file name {name:?} is not a plain relative path"
                ))
                .with_file(&self.dir));
            }
            names.insert(name.to_string());
        }
        let old: BTreeSet<String> = self
            .previous
            .as_ref()
            .map(|m| m.files.iter().cloned().collect())
            .unwrap_or_default();
        // Checked again, and this run's files too, before anything is written:
        // a link may have appeared while the command worked.
        refuse_links(&self.dir, [MANIFEST], Role::Manifest, &self.spec)?;
        refuse_links(
            &self.dir,
            old.iter().map(String::as_str),
            Role::Listed,
            &self.spec,
        )?;
        refuse_links(
            &self.dir,
            names.iter().map(String::as_str),
            Role::Written,
            &self.spec,
        )?;
        // Nothing of anyone else's is replaced or removed: a file this run
        // writes that the previous output did not list (a user's `report.md`
        // beside it) is refused unless `--force`, and so is a file inside
        // another output (a subdirectory with its own manifest); a listed
        // path that is not a file (a directory) makes the manifest not ours.
        for name in &names {
            let path = self.dir.join(name);
            if let Some(inner) = nested_output(&self.dir, &path) {
                return Err(Error::bad_input(format!(
                    "{name}: is inside another output directory ({} holds its own {MANIFEST}), \
                     expected this run's files outside it; choose another --out",
                    inner.display()
                ))
                .with_file(&self.dir));
            }
            if !self.spec.force && !old.contains(name) && std::fs::symlink_metadata(&path).is_ok() {
                return Err(Error::bad_input(format!(
                    "{name}: exists and is not a file of a previous iaco-qdwa output here (the \
                     manifest does not list it), expected it moved away first; {}",
                    self.spec.remedies().0
                ))
                .with_file(&self.dir));
            }
            remove_stale_temporaries(&path);
        }
        for name in &old {
            let path = self.dir.join(name);
            if std::fs::symlink_metadata(&path).is_ok_and(|m| !m.is_file()) {
                return Err(Error::bad_input(format!(
                    "{name}: the previous output's manifest lists it but it is not a file, \
                     expected the manifest of an iaco-qdwa output; {}",
                    self.spec.remedies().0
                ))
                .with_file(&self.dir));
            }
        }
        // While writing, the manifest lists every file that may be present.
        let during: Vec<String> = old.union(&names).cloned().collect();
        self.write_manifest(during)?;
        // Before the first new file: the previous copy of this run's marker
        // and the previous files this run does not write (a `results.json`
        // of another command among them), so that an interrupted run never
        // leaves an old marker beside new files. The manifest just written
        // still lists them all.
        let marker = files.last().map(|(name, _)| name.to_string());
        for name in old
            .iter()
            .filter(|n| !names.contains(*n) || Some(*n) == marker.as_ref())
        {
            let path = self.dir.join(name);
            match std::fs::remove_file(&path) {
                Ok(()) => remove_empty_parents(&self.dir, &path),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => {
                    return Err(Error::failed(format!(
                        "cannot remove a file of the previous output: {e}"
                    ))
                    .with_file(&path));
                }
            }
        }
        for (name, contents) in &files {
            let path = self.dir.join(name);
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent).map_err(|e| {
                    Error::failed(format!("cannot create directory: {e}")).with_file(parent)
                })?;
            }
            write_file_atomic(&path, contents)?;
        }
        self.write_manifest(names.into_iter().collect())
    }

    fn write_manifest(&self, files: Vec<String>) -> Result<Manifest> {
        let m = Manifest {
            tool: TOOL.to_string(),
            command: self.spec.command.clone(),
            args: self.spec.args.clone(),
            files,
        };
        let json = serde_json::to_string_pretty(&m)
            .map_err(|e| Error::failed(format!("cannot encode the manifest: {e}")))?;
        write_file_atomic(&self.dir.join(MANIFEST), format!("{json}\n").as_bytes())?;
        Ok(m)
    }
}

/// Why a path below the output directory is about to be touched.
#[derive(Debug, Clone, Copy)]
enum Role {
    /// The manifest itself (read, then replaced).
    Manifest,
    /// Listed in the previous manifest (replaced or removed).
    Listed,
    /// A file of this run (written).
    Written,
}

/// Refuses (bad input) when one of `names` (relative to `dir`) has a symbolic
/// link as a component below `dir`: writing or removing through a link in
/// the middle would reach outside the directory. A link as the last
/// component is refused as well, deliberately strictly (replacing or
/// removing it would touch only the link, but a link there is not a file
/// this tool wrote). `dir` itself is not looked at (it may be a link).
fn refuse_links<'a>(
    dir: &Path,
    names: impl IntoIterator<Item = &'a str>,
    role: Role,
    spec: &OutputSpec,
) -> Result<()> {
    for name in names {
        let Some(link) = first_link(dir, name)? else {
            continue;
        };
        let whole = link == dir.join(name);
        let what = match (role, whole) {
            (Role::Manifest, _) => "it is the output manifest".to_string(),
            (Role::Listed, true) => {
                format!("the previous output lists it as {name:?}")
            }
            (Role::Listed, false) => {
                format!("the previous output lists {name:?} below it")
            }
            (Role::Written, true) => format!("this run would replace it ({name:?})"),
            (Role::Written, false) => format!("this run would write {name:?} through it"),
        };
        let remedy = spec.remedies().1;
        return Err(Error::bad_input(format!(
            "is a symbolic link inside the output directory and {what}; iaco-qdwa does \
             not follow links inside its output directory, nothing was written or \
             removed; {remedy}"
        ))
        .with_file(link));
    }
    Ok(())
}

/// The first path from `dir/c1`, `dir/c1/c2`, ... to `dir/name` that is a
/// symbolic link (by [`std::fs::symlink_metadata`], which does not follow
/// it). `None` when there is none, or when the walk meets a component that
/// does not exist or is not a directory (nothing below it exists).
fn first_link(dir: &Path, name: &str) -> Result<Option<PathBuf>> {
    let components: Vec<Component> = Path::new(name).components().collect();
    let mut path = dir.to_path_buf();
    for (i, c) in components.iter().enumerate() {
        path.push(c);
        let meta = match std::fs::symlink_metadata(&path) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => {
                return Err(Error::failed(format!(
                    "cannot inspect a path in the output directory: {e}"
                ))
                .with_file(&path));
            }
        };
        if meta.file_type().is_symlink() {
            return Ok(Some(path));
        }
        if !meta.is_dir() && i + 1 < components.len() {
            return Ok(None);
        }
    }
    Ok(None)
}

/// Empty, or holding nothing but subdirectories that are output directories
/// of this tool themselves.
fn is_empty_for_output(dir: &Path) -> Result<bool> {
    let entries = std::fs::read_dir(dir).map_err(|e| {
        Error::failed(format!("cannot list the output directory: {e}")).with_file(dir)
    })?;
    for entry in entries {
        let entry = entry.map_err(|e| {
            Error::failed(format!("cannot list the output directory: {e}")).with_file(dir)
        })?;
        let path = entry.path();
        // A killed run's temporary (it may have died writing its first
        // manifest) is not content: removed, and the directory still empty.
        let name = entry.file_name();
        if name.to_str().is_some_and(is_stale_temporary)
            && entry.file_type().is_ok_and(|t| t.is_file())
        {
            let _ = std::fs::remove_file(&path);
            continue;
        }
        if !(path.is_dir() && path.join(MANIFEST).is_file()) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The subdirectory between `root` (exclusive) and `file` that holds a
/// manifest of its own (another output), if any.
fn nested_output(root: &Path, file: &Path) -> Option<PathBuf> {
    let mut dir = file.parent();
    while let Some(d) = dir {
        if d == root || !d.starts_with(root) {
            return None;
        }
        if d.join(MANIFEST).exists() {
            return Some(d.to_path_buf());
        }
        dir = d.parent();
    }
    None
}

/// Whether `name` is a temporary of [`write_file_atomic`]
/// (`.NAME.tmp-PID-N`) whose process is no longer running.
fn is_stale_temporary(name: &str) -> bool {
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let Some(rest) = name.strip_prefix('.').and_then(|n| n.rsplit_once(".tmp-")) else {
        return false;
    };
    let Some((pid, _)) = rest
        .1
        .split_once('-')
        .filter(|(p, n)| digits(p) && digits(n))
    else {
        return false;
    };
    let proc = Path::new("/proc");
    !rest.0.is_empty() && proc.is_dir() && !proc.join(pid).exists()
}

/// Removes the temporaries of [`write_file_atomic`] for `path`
/// (`.NAME.tmp-PID-N` beside it) that an interrupted run left behind.
fn remove_stale_temporaries(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name().and_then(|n| n.to_str())) else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.tmp-");
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let ours = file_name
            .to_str()
            .is_some_and(|n| n.starts_with(&prefix) && is_stale_temporary(n));
        if ours && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Opens `dir` and takes its exclusive lock without waiting; a directory
/// another run holds is refused (exit status 2, nothing written, as for a
/// directory that is not ours: the command as given cannot go on, and run
/// again later it will). Where the file system cannot lock a directory
/// (NFS emulates `flock` with byte-range locks, which a directory opened
/// read-only cannot take) the run goes on unlocked: `Err` of the inner
/// result says why, for a note.
fn lock(dir: &Path) -> Result<std::result::Result<std::fs::File, String>> {
    let f = match std::fs::File::open(dir) {
        Ok(f) => f,
        Err(e) => return Ok(Err(format!("cannot open the directory to lock it: {e}"))),
    };
    match f.try_lock() {
        Ok(()) => Ok(Ok(f)),
        Err(std::fs::TryLockError::WouldBlock) => Err(Error::bad_input(
            "another iaco-qdwa run is writing to this output directory, expected it to \
             finish first (or another --out)",
        )
        .with_file(dir)),
        Err(std::fs::TryLockError::Error(e)) => Ok(Err(format!("cannot lock it: {e}"))),
    }
}

/// Removes the now-empty directories between `file` and `root` (exclusive).
fn remove_empty_parents(root: &Path, file: &Path) {
    let mut dir = file.parent();
    while let Some(d) = dir {
        if d == root || !d.starts_with(root) {
            break;
        }
        // Fails (and stops) when the directory is not empty: that is the point.
        if std::fs::remove_dir(d).is_err() {
            break;
        }
        dir = d.parent();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("iaco-qdwa-outdir-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn spec(force: bool) -> OutputSpec {
        OutputSpec {
            command: "experiment static".into(),
            args: vec!["--runs".into(), "2".into()],
            force,
        }
    }

    #[test]
    fn an_interrupted_replacement_leaves_no_old_marker() {
        let d = temp("marker");
        let p = Prepared::new(&d, spec(false)).unwrap();
        p.write([("x.txt", &b"old"[..]), ("results.json", &b"old"[..])])
            .unwrap();
        // A file of the user's is in the way of the new run's first file.
        std::fs::write(d.join("blocker"), "user").unwrap();
        let p = Prepared::new(&d, spec(false)).unwrap();
        assert!(
            p.write([
                ("blocker/a.txt", &b"new"[..]),
                ("results.json", &b"new"[..])
            ])
            .is_err()
        );
        assert!(!d.join("results.json").exists(), "old marker removed first");
        assert!(
            !d.join("x.txt").exists(),
            "a file this run does not write, too"
        );
        assert_eq!(std::fs::read(d.join("blocker")).unwrap(), b"user");
        // The directory is still recognised as ours.
        assert!(Prepared::new(&d, spec(false)).unwrap().notice().is_some());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn an_interrupted_runs_temporaries_are_removed() {
        let d = temp("stale");
        Prepared::new(&d, spec(false))
            .unwrap()
            .write([("sub/a.svg", &b"1"[..])])
            .unwrap();
        // Process ids above Linux's largest (2^22) are no running process.
        let stale = [
            d.join("sub/.a.svg.tmp-4999999-0"),
            d.join("..iaco-qdwa-output.json.tmp-5000000-1"),
        ];
        let alive = d.join(format!("sub/.a.svg.tmp-{}-0", std::process::id()));
        let kept = [
            d.join("sub/.a.svg.tmp-x-0"),
            d.join("sub/.b.svg.tmp-4999999-0"),
            alive,
        ];
        for f in stale.iter().chain(&kept) {
            std::fs::write(f, "x").unwrap();
        }
        let p = Prepared::new(&d, spec(true)).unwrap();
        if Path::new("/proc").is_dir() {
            assert!(stale.iter().all(|f| !f.exists()));
        }
        assert!(
            kept.iter().all(|f| f.exists()),
            "not ours, or its writer alive: kept"
        );
        drop(p);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_directory_another_run_writes_is_refused() {
        let d = temp("lock");
        let first = Prepared::new(&d, spec(false)).unwrap();
        let err = Prepared::new(&d, spec(false)).unwrap_err();
        assert_eq!(err.kind(), crate::ErrorKind::BadInput);
        assert!(err.to_string().contains("another iaco-qdwa run"), "{err}");
        first.write([("a.txt", &b"1"[..])]).unwrap();
        // Released once the first run has written (or has ended).
        Prepared::new(&d, spec(false)).unwrap();
    }

    #[test]
    fn a_users_file_in_the_way_is_refused_unless_forced() {
        let d = temp("inway");
        Prepared::new(&d, spec(false))
            .unwrap()
            .write([("run.json", &b"1"[..])])
            .unwrap();
        std::fs::write(d.join("report.md"), "my notes").unwrap();
        let err = Prepared::new(&d, spec(false))
            .unwrap()
            .write([("report.md", &b"new"[..]), ("results.json", &b"new"[..])])
            .unwrap_err();
        assert_eq!(err.kind(), crate::ErrorKind::BadInput);
        assert!(
            err.to_string()
                .contains("report.md: exists and is not a file of a previous")
        );
        assert_eq!(std::fs::read(d.join("report.md")).unwrap(), b"my notes");
        assert_eq!(
            std::fs::read(d.join("run.json")).unwrap(),
            b"1",
            "nothing touched"
        );
        Prepared::new(&d, spec(true))
            .unwrap()
            .write([("report.md", &b"new"[..])])
            .unwrap();
        assert_eq!(std::fs::read(d.join("report.md")).unwrap(), b"new");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn another_output_inside_is_not_written_into() {
        let d = temp("nested");
        Prepared::new(&d.join("static"), spec(false))
            .unwrap()
            .write([("a.svg", &b"inner"[..])])
            .unwrap();
        // The outer directory holds only another output: empty for the rule,
        // but that output's files are not this run's.
        let err = Prepared::new(&d, spec(false))
            .unwrap()
            .write([("static/b.svg", &b"outer"[..])])
            .unwrap_err();
        assert!(
            err.to_string()
                .contains("is inside another output directory"),
            "{err}"
        );
        assert!(!d.join("static/b.svg").exists());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_dir_holding_only_a_dead_runs_temporary_is_empty() {
        let d = temp("deadtmp");
        std::fs::create_dir_all(&d).unwrap();
        let t = d.join("..iaco-qdwa-output.json.tmp-4999999-0");
        std::fs::write(&t, "{").unwrap();
        if Path::new("/proc").is_dir() {
            Prepared::new(&d, spec(false)).unwrap();
            assert!(!t.exists());
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn odd_names_make_a_manifest_not_ours_before_anything_is_removed() {
        for name in ["a.txt/", "a.txt//b", "bars/.", "x\0y"] {
            assert!(!is_relative_name(name), "{name:?}");
        }
        let d = temp("oddnames");
        Prepared::new(&d, spec(false))
            .unwrap()
            .write([("a.txt", &b"1"[..]), ("bars/x.svg", &b"2"[..])])
            .unwrap();
        // A listed name that is a directory on disk.
        let m = std::fs::read_to_string(d.join(MANIFEST)).unwrap();
        std::fs::write(d.join(MANIFEST), m.replace("bars/x.svg", "bars")).unwrap();
        let err = Prepared::new(&d, spec(false))
            .unwrap()
            .write([("b.txt", &b"3"[..])])
            .unwrap_err();
        assert!(
            err.to_string()
                .contains("bars: the previous output's manifest lists it but it is not a file"),
            "{err}"
        );
        assert!(d.join("a.txt").exists(), "nothing removed");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn fresh_then_replaced_then_stale_removed() {
        let d = temp("cycle");
        let p = Prepared::new(&d, spec(false)).unwrap();
        assert_eq!(p.notice(), None);
        p.write([("a.txt", &b"1"[..]), ("sub/b.txt", &b"2"[..])])
            .unwrap();
        std::fs::write(d.join("mine.txt"), "user").unwrap();
        let p = Prepared::new(&d, spec(false)).unwrap();
        let notice = p.notice().unwrap();
        assert!(
            notice.contains("(iaco-qdwa experiment static, 2 files)"),
            "{notice}"
        );
        let m = p.write([("a.txt", &b"3"[..])]).unwrap();
        assert_eq!(m.files, vec!["a.txt".to_string()]);
        assert_eq!(std::fs::read_to_string(d.join("a.txt")).unwrap(), "3");
        assert!(
            !d.join("sub").exists(),
            "stale file and its empty dir removed"
        );
        assert_eq!(std::fs::read_to_string(d.join("mine.txt")).unwrap(), "user");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn foreign_directory_is_refused_unless_forced() {
        let d = temp("foreign");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("thesis.tex"), "x").unwrap();
        let e = Prepared::new(&d, spec(false)).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::BadInput);
        assert!(e.to_string().contains("--force"), "{e}");
        assert!(!d.join(MANIFEST).exists());
        Prepared::new(&d, spec(true))
            .unwrap()
            .write([("a.txt", &b"1"[..])])
            .unwrap();
        assert!(d.join(MANIFEST).exists());
        assert_eq!(std::fs::read_to_string(d.join("thesis.tex")).unwrap(), "x");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn the_demo_is_told_what_it_can_do_about_a_manifest_not_ours() {
        let d = temp("demo-evil");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join(MANIFEST),
            r#"{"tool":"other","command":"x","args":[],"files":[]}"#,
        )
        .unwrap();
        let demo = OutputSpec {
            command: "demo".to_string(),
            ..spec(false)
        };
        let e = Prepared::new(&d, demo).unwrap_err().to_string();
        assert!(e.contains("not iaco-qdwa; run `iaco-qdwa --force`"), "{e}");
        assert!(!e.contains("--out"), "{e}");
        let e = Prepared::new(&d, spec(false)).unwrap_err().to_string();
        assert!(e.contains("or choose another --out"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn manifest_naming_outside_paths_is_not_ours() {
        let d = temp("evil");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join(MANIFEST),
            r#"{"tool":"iaco-qdwa","command":"x","args":[],"files":["../victim"]}"#,
        )
        .unwrap();
        let e = Prepared::new(&d, spec(false)).unwrap_err();
        assert!(e.to_string().contains("../victim"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn links_below_the_directory_are_refused_before_anything_is_touched() {
        use std::os::unix::fs::symlink;
        let root = temp("links");
        let d = root.join("out");
        let outside = root.join("outside");
        std::fs::create_dir_all(&outside).unwrap();
        std::fs::write(outside.join("keep.txt"), "precious").unwrap();
        Prepared::new(&d, spec(false))
            .unwrap()
            .write([("a.txt", &b"1"[..]), ("sub/keep.txt", &b"2"[..])])
            .unwrap();
        let before = std::fs::read_to_string(d.join(MANIFEST)).unwrap();
        let refused = |e: Error, link: &Path| {
            assert_eq!(e.kind(), crate::ErrorKind::BadInput, "{e}");
            let text = e.to_string();
            assert!(text.starts_with(&format!("{}: ", link.display())), "{text}");
            assert!(text.contains("does not follow links"), "{text}");
            assert_eq!(std::fs::read_to_string(d.join(MANIFEST)).unwrap(), before);
            assert_eq!(
                std::fs::read_to_string(outside.join("keep.txt")).unwrap(),
                "precious"
            );
        };
        // A listed directory replaced by a link: refused when prepared.
        std::fs::remove_dir_all(d.join("sub")).unwrap();
        symlink(&outside, d.join("sub")).unwrap();
        refused(Prepared::new(&d, spec(true)).unwrap_err(), &d.join("sub"));
        // A listed file that is itself a link.
        std::fs::remove_file(d.join("sub")).unwrap();
        std::fs::create_dir_all(d.join("sub")).unwrap();
        symlink(outside.join("keep.txt"), d.join("sub/keep.txt")).unwrap();
        let e = Prepared::new(&d, spec(false)).unwrap_err();
        assert!(
            e.to_string().contains("lists it as \"sub/keep.txt\""),
            "{e}"
        );
        refused(e, &d.join("sub/keep.txt"));
        std::fs::remove_file(d.join("sub/keep.txt")).unwrap();
        std::fs::write(d.join("sub/keep.txt"), "2").unwrap();
        // A file of this run through a link that is not listed: refused by
        // write, before the manifest is rewritten.
        symlink(&outside, d.join("new")).unwrap();
        let p = Prepared::new(&d, spec(false)).unwrap();
        let e = p
            .write([("a.txt", &b"3"[..]), ("new/keep.txt", &b"x"[..])])
            .unwrap_err();
        assert!(
            e.to_string().contains("would write \"new/keep.txt\""),
            "{e}"
        );
        refused(e, &d.join("new"));
        assert_eq!(std::fs::read_to_string(d.join("a.txt")).unwrap(), "1");
        std::fs::remove_file(d.join("new")).unwrap();
        // A link in place of the manifest.
        std::fs::rename(d.join(MANIFEST), outside.join("m.json")).unwrap();
        symlink(outside.join("m.json"), d.join(MANIFEST)).unwrap();
        let e = Prepared::new(&d, spec(true)).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::BadInput, "{e}");
        assert!(e.to_string().contains("output manifest"), "{e}");
        std::fs::remove_file(d.join(MANIFEST)).unwrap();
        std::fs::rename(outside.join("m.json"), d.join(MANIFEST)).unwrap();
        // The directory itself may be a link; below it, plain directories.
        let via = root.join("via");
        symlink(&d, &via).unwrap();
        Prepared::new(&via, spec(false))
            .unwrap()
            .write([("a.txt", &b"4"[..])])
            .unwrap();
        assert_eq!(std::fs::read_to_string(d.join("a.txt")).unwrap(), "4");
        assert!(
            !d.join("sub").exists(),
            "the stale file and its dir removed"
        );
        assert_eq!(
            std::fs::read_to_string(outside.join("keep.txt")).unwrap(),
            "precious"
        );
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn subdirectories_holding_outputs_count_as_empty() {
        let d = temp("nested");
        Prepared::new(&d.join("static"), spec(false))
            .unwrap()
            .write([("r.json", &b"{}"[..])])
            .unwrap();
        Prepared::new(&d, spec(false)).unwrap();
        let _ = std::fs::remove_dir_all(&d);
    }
}
