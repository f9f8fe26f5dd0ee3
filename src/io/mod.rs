//! File formats: MovingAI `.map` / `.scen` ([`movingai`]) and ROS map_server
//! YAML + PGM ([`rosmap`]). [`load_map`] picks the reader from the extension.
//!
//! Every reader returns [`Error::bad_input`](crate::Error::bad_input) naming
//! the file, the line (where the format has lines) and the key or field, with
//! what was found and what was expected. The rules are in `docs/formats.md`.

pub mod movingai;
pub mod output_dir;
pub mod rosmap;

use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::{Cell, Grid};

/// How maps are loaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MapLoadOptions {
    /// Treat cells of unknown occupancy (ROS maps: between `free_thresh` and
    /// `occupied_thresh` in trinary mode) as free. Default `false`: unknown
    /// cells are blocked.
    pub unknown_is_free: bool,
}

/// Loads a map, choosing the format from the extension: `.map` is MovingAI,
/// `.yaml` / `.yml` is a ROS map_server description (with its PGM image).
pub fn load_map(path: &Path, opts: &MapLoadOptions) -> Result<Grid> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("map") => movingai::read_map(path),
        Some("yaml" | "yml") => rosmap::read_ros_map(path, opts),
        other => {
            let found = match other {
                Some(e) => format!("extension `.{e}`"),
                None => "no extension".to_string(),
            };
            Err(Error::bad_input(format!(
                "unsupported map file ({found}), expected .map (MovingAI) or .yaml/.yml (ROS map_server)"
            ))
            .with_file(path))
        }
    }
}

/// Reads a whole text file, without a leading UTF-8 byte-order mark; a
/// missing file, one that is not UTF-8, a directory, device, FIFO or socket,
/// or a file over [`MAX_FILE_BYTES`] is bad input.
pub fn read_text(path: &Path) -> Result<String> {
    let mut bytes = read_bytes(path)?;
    // A byte-order mark (some Windows editors write one) is not content;
    // offsets below still count it.
    let skipped = if bytes.starts_with(b"\xEF\xBB\xBF") {
        bytes.drain(..3);
        3
    } else {
        0
    };
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..valid]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        Error::bad_input(format!(
            "not UTF-8 text (invalid byte at offset {}), expected a text file",
            valid + skipped
        ))
        .with_file(path)
        .with_line(line)
    })
}

/// Largest file a reader loads: 1 GiB, four bytes per cell of the largest
/// map ([`MAX_CELLS`](crate::grid::MAX_CELLS)). Larger files are refused before they are read.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Why a file could not be loaded.
pub(crate) enum ReadFailure {
    /// Opening or reading it failed (missing, no permission, ...).
    Io(std::io::Error),
    /// It is not something to read whole: the reason, starting with a verb
    /// (`is a directory, expected a file`).
    Refused(String),
}

/// Reads a whole regular file of at most [`MAX_FILE_BYTES`]. Directories,
/// devices, FIFOs and sockets are refused before reading, so `/dev/zero`
/// cannot exhaust memory and a FIFO cannot hang the reader.
pub(crate) fn read_limited(path: &Path) -> std::result::Result<Vec<u8>, ReadFailure> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(ReadFailure::Io)?;
    if meta.is_dir() {
        return Err(ReadFailure::Refused(
            "is a directory, expected a file".into(),
        ));
    }
    if !meta.is_file() {
        return Err(ReadFailure::Refused(
            "is not a regular file (a device, FIFO or socket), expected a file".into(),
        ));
    }
    let too_large = |n: u64| {
        ReadFailure::Refused(format!(
            "is {n} bytes, more than the limit of {MAX_FILE_BYTES} bytes (1 GiB)"
        ))
    };
    if meta.len() > MAX_FILE_BYTES {
        return Err(too_large(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(ReadFailure::Io)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // The file may grow while it is read: never read past the limit.
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(ReadFailure::Io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Reads a whole file; a missing, unreadable, special or too large file is bad input.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    read_limited(path).map_err(|f| match f {
        ReadFailure::Io(e) => Error::unreadable(path, &e),
        ReadFailure::Refused(why) => Error::bad_input(why).with_file(path),
    })
}

/// A grid from row-major blocked flags (top row first).
pub(crate) fn grid_from_cells(width: usize, height: usize, blocked: &[bool]) -> Result<Grid> {
    let mut grid = Grid::new(width, height)?;
    for (i, &b) in blocked.iter().enumerate().filter(|(_, b)| **b) {
        grid.set_blocked(Cell::new((i % width) as i32, (i / width) as i32), b);
    }
    Ok(grid)
}

/// Checks a path a command is about to write one file to (`--out FILE`):
/// a new name, or a regular file that will be replaced. Anything else that
/// exists there (a directory, a symbolic link, a device such as `/dev/null`,
/// a FIFO or a socket) is refused as bad input, before any work is done,
/// since replacing it by rename would put a regular file in its place (a
/// link would not be written through; a device would be destroyed).
pub fn check_output_file(path: &Path) -> Result<()> {
    // `Path::file_name` forgets a trailing slash, which names a directory.
    let slash = path.as_os_str().as_encoded_bytes().last() == Some(&b'/');
    if path.file_name().is_none() || slash {
        return Err(
            Error::bad_input("is not a file name, expected a file to write").with_file(path),
        );
    }
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotADirectory => {
            return Err(Error::bad_input(
                "a file stands where the path needs a directory, expected directories (or new \
                 names) up to the file name",
            )
            .with_file(path));
        }
        Err(e) => {
            return Err(
                Error::failed(format!("cannot inspect the output path: {e}")).with_file(path),
            );
        }
    };
    let ft = meta.file_type();
    let what = if ft.is_file() {
        return Ok(());
    } else if ft.is_dir() {
        "a directory"
    } else if ft.is_symlink() {
        "a symbolic link"
    } else {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_char_device() || ft.is_block_device() {
            "a device"
        } else if ft.is_fifo() {
            "a FIFO"
        } else if ft.is_socket() {
            "a socket"
        } else {
            "not a regular file"
        }
    };
    Err(Error::bad_input(format!(
        "exists and is {what}, expected a regular file (replaced) or a new name to write"
    ))
    .with_file(path))
}

/// An empty scratch directory for a unit test, `iaco-qdwa-NAME-PID` in the
/// system's temporary directory (emptied first if a run left it).
#[cfg(test)]
pub(crate) fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes one output file of a command: [`check_output_file`], then its
/// directory created when missing, then [`write_file_atomic`].
pub fn write_output_file(path: &Path, contents: &[u8]) -> Result<()> {
    check_output_file(path)?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| {
        Error::failed(format!("cannot create the output file's directory: {e}")).with_file(dir)
    })?;
    write_file_atomic(path, contents)
}

/// Writes a file so that it is never left half-written: the contents go to a
/// temporary file in the same directory, which is then renamed over `path`.
/// A failure to write is [`ErrorKind::Failed`](crate::ErrorKind::Failed).
pub fn write_file_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    use std::io::Write;
    let fail = |what: &str, e: std::io::Error| {
        Error::failed(format!("cannot {what}: {e}")).with_file(path)
    };
    let name = path.file_name().ok_or_else(|| {
        Error::bad_input("is not a file name, expected a file to write").with_file(path)
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let mut attempt = 0u32;
    let (tmp, mut f) = loop {
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".tmp-{}-{attempt}", std::process::id()));
        let tmp = dir.join(tmp_name);
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => break (tmp, f),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 100 => {
                attempt += 1
            }
            Err(e) => return Err(fail("create a temporary file beside it", e)),
        }
    };
    let written = f.write_all(contents).and_then(|()| f.sync_all());
    drop(f);
    if let Err(e) = written.and_then(|()| std::fs::rename(&tmp, path)) {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail("write the file", e));
    }
    Ok(())
}
