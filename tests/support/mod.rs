//! Helpers shared by the integration tests, included with `mod support;`.
//! Each test crate uses only part of this module, hence the `dead_code`
//! allowance. (`render_sample.rs` beside it is included on its own by the
//! render and browser tests.)

#![allow(dead_code)]

use std::cmp::Ordering;
use std::path::{Path, PathBuf};
use std::process::Command;

use iaco_qdwa::grid::{Cell, Grid, segment_meets_cell};
use iaco_qdwa::scenario::Scenario;

/// A file under `tests/data/`.
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// The project's binary, ready for arguments.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_iaco-qdwa"))
}

/// An embedded scenario by name, or a scenario file by path
/// (`iaco_qdwa::scenario::load`).
pub fn load(name: &str) -> Scenario {
    iaco_qdwa::scenario::load(name).expect("scenario loads")
}

/// Brute force, independent of `line_of_sight`: true when the segment between
/// the centres of `a` and `b` meets no blocked closed square. Every cell of the
/// segment's bounding box grown by one (so off-map cells, which are blocked,
/// count) is tested on its own with `segment_meets_cell`; no cell outside that
/// box can meet the segment.
pub fn segment_free(grid: &Grid, a: Cell, b: Cell) -> bool {
    let pa = (2 * i64::from(a.x) + 1, 2 * i64::from(a.y) + 1);
    let pb = (2 * i64::from(b.x) + 1, 2 * i64::from(b.y) + 1);
    for y in a.y.min(b.y) - 1..=a.y.max(b.y) + 1 {
        for x in a.x.min(b.x) - 1..=a.x.max(b.x) + 1 {
            let c = Cell::new(x, y);
            if grid.is_blocked(c) && segment_meets_cell(pa, pb, 2, c) {
                return false;
            }
        }
    }
    true
}

/// A Dijkstra queue entry (distance, node) for `std::collections::BinaryHeap`,
/// ordered so that the heap pops the smallest distance first (ties: the
/// smallest node).
#[derive(PartialEq)]
pub struct MinEntry(pub f64, pub usize);

impl Eq for MinEntry {}

impl Ord for MinEntry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for MinEntry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A results.json value with the wall-clock fields (keys ending in `_ms` or
/// naming `wall`) removed and the notes that quote them replaced by a
/// placeholder, so that which notes there are, and in which order, is still
/// compared.
pub fn without_timings(mut v: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    fn strip(v: &mut Value) {
        match v {
            Value::Object(map) => {
                map.retain(|k, _| !k.ends_with("_ms") && !k.contains("wall"));
                if let Some(Value::Array(notes)) = map.get_mut("notes") {
                    for n in notes.iter_mut() {
                        if n.as_str()
                            .is_some_and(|s| s.contains(" ms") || s.contains(" time:"))
                        {
                            *n = Value::from("(a note quoting wall-clock times)");
                        }
                    }
                }
                map.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    v
}

/// `--set` overrides that end QDWA's training after two episodes (a window
/// of one episode and a tolerance no average change exceeds). For tests of
/// an experiment's structure, its determinism or its notes, where training
/// is part of the run but its length is not what is checked; it is most of
/// an experiment's time.
pub const SHORT_TRAINING: [&str; 2] = ["qdwa.average_window=1", "qdwa.settle_tolerance=100"];

/// The `--set` arguments of [`SHORT_TRAINING`].
pub fn short_training_args() -> Vec<&'static str> {
    SHORT_TRAINING.iter().flat_map(|o| ["--set", o]).collect()
}
