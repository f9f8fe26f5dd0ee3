//! The Q-table of QDWA: the Eq. 23 update, the biased initial table (Section
//! 3.2.5), greedy and epsilon-greedy choice (Section 3.2.4) and its file format.
//!
//! Values are `f64`, one row of [`ACTION_COUNT`] per state (24,000 x 9 by
//! default, 1.7 MB): `f64` so a saved table reloads bit for bit and gives the
//! same decisions.
//!
//! # File format (version 1)
//!
//! All integers little-endian.
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `IQDWA-QT` |
//! | 4 | format version, `u32` (1) |
//! | 4 | header length `h`, `u32` |
//! | h | header, UTF-8 JSON: [`TableHeader`] (state space, actions, value type, provenance) |
//! | 8 x states x actions | the values, `f64`, state major |
//! | 8 | FNV-1a 64 checksum of every byte before it, `u64` |
//!
//! Loading checks each of these and reports a bad-input error naming the file
//! and what is wrong: wrong magic, another version, a header that does not
//! parse or has another action set, a body of the wrong size, a bad checksum,
//! a non-finite value.

use std::path::Path;

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::local::state::{ACTION_COUNT, ACTIONS, StateSpace};
use crate::rng::ProjectRng;

/// The first eight bytes of a Q-table file.
pub const MAGIC: &[u8; 8] = b"IQDWA-QT";
/// The format version this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const VALUE_TYPE: &str = "f64-le";

/// Where a table came from (free text and numbers, for people).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Provenance {
    /// The scenario it was trained on.
    pub scenario: String,
    /// Training episodes run.
    pub episodes: usize,
    /// The training seed.
    pub seed: u64,
}

/// The JSON header of a table file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableHeader {
    /// The quantisation of the state.
    pub state_space: StateSpace,
    /// Number of states (the product of the bins).
    pub states: usize,
    /// The actions as `[dv, domega]` pairs, in column order.
    pub actions: Vec<[f64; 2]>,
    /// The value encoding: `"f64-le"`.
    pub value_type: String,
    /// Where the table came from.
    #[serde(default)]
    pub provenance: Provenance,
}

/// A tabular action-value function over a [`StateSpace`] and the nine actions.
#[derive(Debug, Clone, PartialEq)]
pub struct QTable {
    space: StateSpace,
    values: Vec<f64>,
    /// Where the table came from.
    pub provenance: Provenance,
}

impl QTable {
    /// A table of zeros.
    pub fn zeros(space: StateSpace) -> Self {
        QTable {
            space,
            values: vec![0.0; space.len() * ACTION_COUNT],
            provenance: Provenance::default(),
        }
    }

    /// The initial table of Section 3.2.5: zero except a small positive `bias`
    /// on the actions aligned with the guidance toward the local goal. With
    /// `h` the centre of the state's heading-error bin, `d` the centre of its
    /// clearance bin and `v` the centre of its speed bin:
    ///
    /// - the `domega` that turns toward the goal (`sign(h)`, 0 in the bin that
    ///   holds 0) gets `bias`;
    /// - the `dv` that suits the situation gets `bias / 2`: `+0.2` when the goal
    ///   is ahead (`|h| <= pi/2`) and the speed is below the stopping speed of
    ///   the clearance, `v < sqrt(2 a_max d)` (any speed in the last clearance
    ///   bin: nothing near), else `-0.2`.
    ///
    /// The action with both is the unique greedy choice of a fresh table: an
    /// untrained QDWA heads for its local goal at a speed it can stop from.
    pub fn biased(space: StateSpace, bias: f64, max_accel: f64) -> Self {
        let mut t = QTable::zeros(space);
        let ax = space.heading_error;
        let half_width = (ax.max - ax.min) / (2.0 * ax.bins as f64);
        for s in 0..space.len() {
            let bins = space.bins_of_index(s);
            let h = ax.centre(bins[1]);
            let d = space.clearance.centre(bins[2]);
            let v = space.v.centre(bins[3]);
            let open = bins[2] + 1 == space.clearance.bins;
            let turn = if h.abs() < half_width { 0.0 } else { sign(h) };
            let ahead = h.abs() <= std::f64::consts::FRAC_PI_2;
            let can_stop = open || v < (2.0 * max_accel.max(0.0) * d.max(0.0)).sqrt();
            let speed = if ahead && can_stop { 1.0 } else { -1.0 };
            for (a, action) in ACTIONS.iter().enumerate() {
                let mut q = 0.0;
                if sign(action.domega) == turn {
                    q += bias;
                }
                if sign(action.dv) == speed {
                    q += 0.5 * bias;
                }
                t.values[s * ACTION_COUNT + a] = q;
            }
        }
        t
    }

    /// The state space.
    pub fn space(&self) -> &StateSpace {
        &self.space
    }

    /// The number of states.
    pub fn states(&self) -> usize {
        self.space.len()
    }

    /// The values of state `s` (one per action); an out-of-range state is clamped to the last.
    pub fn row(&self, s: usize) -> &[f64] {
        let s = s.min(self.states() - 1);
        &self.values[s * ACTION_COUNT..(s + 1) * ACTION_COUNT]
    }

    /// `Q(s, a)`.
    pub fn get(&self, s: usize, a: usize) -> f64 {
        self.row(s)[a.min(ACTION_COUNT - 1)]
    }

    /// Sets `Q(s, a)`.
    pub fn set(&mut self, s: usize, a: usize, q: f64) {
        let s = s.min(self.states() - 1);
        self.values[s * ACTION_COUNT + a.min(ACTION_COUNT - 1)] = q;
    }

    /// The greedy action of `s` (ties go to the lowest index).
    pub fn greedy(&self, s: usize) -> usize {
        let row = self.row(s);
        let mut best = 0;
        for a in 1..ACTION_COUNT {
            if row[a] > row[best] {
                best = a;
            }
        }
        best
    }

    /// `max_a Q(s, a)`.
    pub fn max(&self, s: usize) -> f64 {
        self.row(s)[self.greedy(s)]
    }

    /// Epsilon-greedy choice (Section 3.2.4): one draw `r`; if `r < epsilon`
    /// a uniformly random action (a second draw), else the greedy one.
    pub fn choose(&self, s: usize, epsilon: f64, rng: &mut ProjectRng) -> usize {
        let r: f64 = rng.random();
        if r < epsilon {
            rng.random_range(0..ACTION_COUNT)
        } else {
            self.greedy(s)
        }
    }

    /// Eq. 23: `Q(S,A) <- Q(S,A) + lr (R + gamma max_A' Q(S',A') - Q(S,A))`;
    /// with `next = None` (a terminal step) the bootstrap term is 0. Returns
    /// the new value. A non-finite reward leaves the table unchanged.
    pub fn update(
        &mut self,
        s: usize,
        a: usize,
        reward: f64,
        next: Option<usize>,
        learning_rate: f64,
        discount: f64,
    ) -> f64 {
        let old = self.get(s, a);
        let bootstrap = next.map_or(0.0, |n| discount * self.max(n));
        let new = old + learning_rate * (reward + bootstrap - old);
        if new.is_finite() {
            self.set(s, a, new);
            new
        } else {
            old
        }
    }

    /// The header this table is saved with.
    pub fn header(&self) -> TableHeader {
        TableHeader {
            state_space: self.space,
            states: self.states(),
            actions: ACTIONS.iter().map(|a| [a.dv, a.domega]).collect(),
            value_type: VALUE_TYPE.to_string(),
            provenance: self.provenance.clone(),
        }
    }

    /// The table in the file format of version 1.
    pub fn to_bytes(&self) -> Vec<u8> {
        // Serialising plain numbers and strings cannot fail.
        let header = serde_json::to_vec(&self.header()).unwrap_or_default();
        let mut out = Vec::with_capacity(24 + header.len() + 8 * self.values.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
        out.extend_from_slice(&header);
        for v in &self.values {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let sum = fnv1a(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Parses a table file's bytes; every defect is a bad-input error.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let bad = |m: String| Error::bad_input(m);
        if bytes.len() < 8 || &bytes[..8] != MAGIC {
            return Err(bad(format!(
                "not a Q-table file: expected the magic bytes {:?} at the start",
                String::from_utf8_lossy(MAGIC)
            )));
        }
        if bytes.len() < 24 {
            return Err(bad(format!(
                "truncated Q-table file: {} bytes, expected at least 24",
                bytes.len()
            )));
        }
        let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
        if version != FORMAT_VERSION {
            return Err(bad(format!(
                "Q-table format version {version}, expected {FORMAT_VERSION}"
            ))
            .with_field("version"));
        }
        let hlen = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        let body_start = 16usize.saturating_add(hlen);
        if body_start > bytes.len() - 8 {
            return Err(bad(format!(
                "truncated Q-table file: header of {hlen} bytes does not fit in {} bytes",
                bytes.len()
            ))
            .with_field("header"));
        }
        let (content, sum) = bytes.split_at(bytes.len() - 8);
        let stored = u64::from_le_bytes(sum.try_into().unwrap_or([0; 8]));
        let header: TableHeader = serde_json::from_slice(&bytes[16..body_start])
            .map_err(|e| bad(format!("unreadable Q-table header: {e}")).with_field("header"))?;
        let expected_actions: Vec<[f64; 2]> = ACTIONS.iter().map(|a| [a.dv, a.domega]).collect();
        if header.actions != expected_actions {
            return Err(bad(format!(
                "the table has {} actions {:?}, expected the {ACTION_COUNT} actions {:?}",
                header.actions.len(),
                header.actions,
                expected_actions
            ))
            .with_field("actions"));
        }
        if header.value_type != VALUE_TYPE {
            return Err(bad(format!(
                "value type {:?}, expected {VALUE_TYPE:?}",
                header.value_type
            ))
            .with_field("value_type"));
        }
        let space = header.state_space;
        for (name, axis) in ["goal_distance", "heading_error", "clearance", "v", "omega"]
            .iter()
            .zip(space.axes())
        {
            crate::local::state::Axis::new(name, axis.min, axis.max, axis.bins)
                .map_err(|e| e.in_section("state_space"))?;
        }
        let states = space
            .axes()
            .iter()
            .try_fold(1usize, |acc, a| acc.checked_mul(a.bins))
            .filter(|&n| n <= crate::local::qdwa_params::MAX_STATES);
        if states != Some(header.states) {
            return Err(bad(format!(
                "the header says {} states but its bins give {}",
                header.states,
                states.map_or("too many".to_string(), |n| n.to_string())
            ))
            .with_field("states"));
        }
        let expected_body = header.states * ACTION_COUNT * 8;
        let body = &content[body_start..];
        if body.len() != expected_body {
            return Err(bad(format!(
                "Q-table body has {} bytes, expected {expected_body} ({} states x {ACTION_COUNT} actions x 8); the file is truncated or of another shape",
                body.len(),
                header.states
            )));
        }
        if fnv1a(content) != stored {
            return Err(bad(
                "Q-table checksum mismatch: the file is corrupt".to_string()
            ));
        }
        let mut values = Vec::with_capacity(header.states * ACTION_COUNT);
        for (i, chunk) in body.chunks_exact(8).enumerate() {
            let v = f64::from_le_bytes(chunk.try_into().unwrap_or([0; 8]));
            if !v.is_finite() {
                return Err(bad(format!(
                    "Q-value {i} (state {}, action {}) is {v}, expected a finite number",
                    i / ACTION_COUNT,
                    i % ACTION_COUNT
                )));
            }
            values.push(v);
        }
        Ok(QTable {
            space,
            values,
            provenance: header.provenance,
        })
    }

    /// Reads a table file.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = crate::io::read_bytes(path)?;
        QTable::from_bytes(&bytes).map_err(|e| e.with_file(path))
    }

    /// Writes the table to `path` ([`crate::io::write_output_file`]: a
    /// regular file or a new name, written atomically).
    pub fn save(&self, path: &Path) -> Result<()> {
        crate::io::write_output_file(path, &self.to_bytes())
    }
}

/// -1, 0 or 1 (unlike `f64::signum`, 0 for 0).
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// FNV-1a, 64 bit.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::local::QdwaParams;
    use crate::local::state::Features;
    use crate::rng::rng_from_seed;

    fn space() -> StateSpace {
        StateSpace::new(
            &QdwaParams::default(),
            0.0,
            2.0,
            std::f64::consts::FRAC_PI_4,
        )
        .unwrap()
    }

    #[test]
    fn eq_23_update() {
        let mut t = QTable::zeros(space());
        t.set(7, 3, 2.0);
        // Q(0,1) = 0 + 0.5 (1 + 0.9 * 2 - 0) = 1.4
        let q = t.update(0, 1, 1.0, Some(7), 0.5, 0.9);
        assert!((q - 1.4).abs() < 1e-12);
        assert!((t.get(0, 1) - 1.4).abs() < 1e-12);
        // terminal: no bootstrap
        let q = t.update(0, 1, 1.0, None, 0.5, 0.9);
        assert!((q - 1.2).abs() < 1e-12);
        assert_eq!(t.update(0, 1, f64::NAN, None, 0.5, 0.9), 1.2);
    }

    #[test]
    fn biased_table_prefers_turning_toward_the_goal() {
        let s = space();
        let t = QTable::biased(s, 0.1, 0.3);
        let st = |h| {
            s.index(&Features {
                goal_distance: 3.0,
                heading_error: h,
                clearance: 4.0,
                v: 1.0,
                omega: 0.0,
            })
        };
        // Near an obstacle and too fast to stop: slow down.
        let close = s.index(&Features {
            goal_distance: 3.0,
            heading_error: 0.0,
            clearance: 0.6,
            v: 1.5,
            omega: 0.0,
        });
        assert!(ACTIONS[t.greedy(close)].dv < 0.0);
        let left = ACTIONS[t.greedy(st(1.0))];
        assert!(left.domega > 0.0 && left.dv > 0.0);
        let right = ACTIONS[t.greedy(st(-1.0))];
        assert!(right.domega < 0.0 && right.dv > 0.0);
        let ahead = ACTIONS[t.greedy(st(0.0))];
        assert!(ahead.domega == 0.0 && ahead.dv > 0.0);
        let behind = ACTIONS[t.greedy(st(3.0))];
        assert!(behind.domega > 0.0 && behind.dv < 0.0);
    }

    /// A saved table loads back value for value.
    #[test]
    fn a_saved_table_loads_back() {
        let mut t = QTable::biased(space(), 0.1, 0.3);
        t.set(11, 4, -2.5);
        let dir = crate::io::scratch_dir("qtable");
        let path = dir.join("q.qtable");
        t.save(&path).unwrap();
        let back = QTable::load(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(back.values, t.values);
        assert_eq!(back.states(), t.states());
    }

    /// Ties go to the lowest action index: the first of equal values.
    #[test]
    fn greedy_ties_go_to_the_lowest_action() {
        let mut t = QTable::zeros(space());
        assert_eq!(t.greedy(7), 0);
        t.set(7, 3, 0.5);
        t.set(7, 5, 0.5);
        assert_eq!(t.greedy(7), 3);
    }

    /// In the last clearance bin (nothing near) a fresh table speeds up
    /// toward a goal ahead at any speed, even above the stopping speed of
    /// that bin's centre (here with a weak brake, 0.01 m/s^2).
    #[test]
    fn with_nothing_near_a_fresh_table_speeds_up_at_any_speed() {
        let s = space();
        let a = 0.01;
        let t = QTable::biased(s, 0.1, a);
        let mut checked = 0;
        for state in 0..s.len() {
            let bins = s.bins_of_index(state);
            let (h, d, v) = (
                s.heading_error.centre(bins[1]),
                s.clearance.centre(bins[2]),
                s.v.centre(bins[3]),
            );
            let open = bins[2] + 1 == s.clearance.bins;
            if open && h.abs() <= std::f64::consts::FRAC_PI_2 && v >= (2.0 * a * d).sqrt() {
                assert!(ACTIONS[t.greedy(state)].dv > 0.0, "state {state}: {bins:?}");
                checked += 1;
            }
        }
        assert!(checked > 0);
    }

    #[test]
    fn epsilon_greedy_explores_at_the_rate() {
        let t = QTable::biased(space(), 0.1, 0.3);
        let g = t.greedy(100);
        let mut rng = rng_from_seed(3);
        assert!((0..200).all(|_| t.choose(100, 0.0, &mut rng) == g));
        let off = (0..4000)
            .filter(|_| t.choose(100, 1.0, &mut rng) != g)
            .count();
        // uniform over 9: 8/9 of draws differ from the greedy action
        assert!((3300..3800).contains(&off), "{off}");
        // A draw equal to epsilon exploits (`r < epsilon` explores): with
        // epsilon set to each stream's first draw, the greedy action.
        for seed in 0..20 {
            let mut rng = rng_from_seed(seed);
            let r: f64 = rng.clone().random();
            assert_eq!(t.choose(100, r, &mut rng), g, "seed {seed}");
        }
    }

    #[test]
    fn round_trip_is_exact_and_defects_are_bad_input() {
        let mut t = QTable::biased(space(), 0.1, 0.3);
        t.set(123, 4, -3.25e-7);
        t.provenance.scenario = "x".into();
        let bytes = t.to_bytes();
        let back = QTable::from_bytes(&bytes).unwrap();
        assert_eq!(back, t);
        let bad = |b: &[u8]| {
            let e = QTable::from_bytes(b).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::BadInput);
            e.message().to_string()
        };
        assert!(bad(&bytes[..bytes.len() - 100]).contains("truncated"));
        assert!(bad(&bytes[..20]).contains("truncated"));
        assert!(bad(b"hello").contains("magic"));
        // The magic bytes alone are a Q-table file cut short.
        assert!(bad(&bytes[..8]).contains("truncated Q-table file: 8 bytes"));
        let mut v2 = bytes.clone();
        v2[8] = 2;
        assert!(bad(&v2).contains("version 2"));
        let mut flip = bytes.clone();
        let n = flip.len() - 20;
        flip[n] ^= 1;
        assert!(bad(&flip).contains("checksum"));
        // another shape: a table over 6 x 15 x 8 x 5 x 5 states
        let p = QdwaParams {
            bins: [6, 15, 8, 5, 5],
            ..QdwaParams::default()
        };
        let other = QTable::zeros(StateSpace::new(&p, 0.0, 2.0, 1.0).unwrap()).to_bytes();
        assert!(QTable::from_bytes(&other).is_ok());
        let mut chopped = other.clone();
        chopped.truncate(other.len() - 8 - 72);
        let sum = fnv1a(&chopped);
        chopped.extend_from_slice(&sum.to_le_bytes());
        assert!(bad(&chopped).contains("another shape"));
    }

    #[test]
    fn out_of_range_indices_clamp_to_the_last_state_and_action() {
        let mut t = QTable::zeros(space());
        let last = t.states() - 1;
        t.set(last, ACTION_COUNT - 1, 4.5);
        t.set(last, 0, -1.5);
        assert_eq!(t.row(last + 7), t.row(last));
        assert_eq!(t.row(usize::MAX)[0], -1.5);
        assert_eq!(t.get(last, ACTION_COUNT + 3), 4.5);
        assert_eq!(t.get(last + 1, usize::MAX), 4.5);
        assert_eq!(t.get(0, ACTION_COUNT + 3), 0.0);
    }

    #[test]
    fn a_file_cut_after_its_header_is_a_short_body() {
        let bytes = QTable::zeros(space()).to_bytes();
        let hlen = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        // the header and a checksum, no values: the header fits, the body is empty
        let mut cut = bytes[..16 + hlen].to_vec();
        cut.extend_from_slice(&[0; 8]);
        let e = QTable::from_bytes(&cut).unwrap_err();
        assert!(e.message().contains("body has 0 bytes"), "{}", e.message());
        // one byte less and the header itself no longer fits
        let e = QTable::from_bytes(&cut[..cut.len() - 1]).unwrap_err();
        assert!(e.message().contains("header of"), "{}", e.message());
    }

    /// Setting an out-of-range state sets the last one, as reading does.
    #[test]
    fn setting_an_out_of_range_state_sets_the_last() {
        let mut t = QTable::zeros(space());
        let last = t.states() - 1;
        t.set(last + 5, 2, 7.0);
        t.set(usize::MAX, 0, -2.0);
        assert_eq!(t.get(last, 2), 7.0);
        assert_eq!(t.get(last, 0), -2.0);
        assert_eq!(t.get(last - 1, 2), 0.0);
    }

    /// Near an obstacle a fresh table speeds up toward a goal ahead when
    /// the speed is below the stopping speed of the clearance, and slows
    /// down above it: clearance 0.6 m (its bin's centre 0.75 m, a stopping
    /// speed of sqrt(2 0.3 0.75) = 0.67 m/s at 0.3 m/s^2) at 0.1 m/s (its
    /// bin's centre 0.2 m/s) and at 1.5 m/s (1.4 m/s).
    #[test]
    fn near_an_obstacle_a_fresh_table_speeds_up_below_the_stopping_speed() {
        let s = space();
        let t = QTable::biased(s, 0.1, 0.3);
        let at = |v| {
            s.index(&Features {
                goal_distance: 3.0,
                heading_error: 0.0,
                clearance: 0.6,
                v,
                omega: 0.0,
            })
        };
        let slow = ACTIONS[t.greedy(at(0.1))];
        assert!(slow.dv > 0.0 && slow.domega == 0.0, "{slow:?}");
        let fast = ACTIONS[t.greedy(at(1.5))];
        assert!(fast.dv < 0.0 && fast.domega == 0.0, "{fast:?}");
    }

    /// A file of 24 bytes, the least that is not cut short (the magic
    /// bytes, the version, an empty header and a checksum), is read as far
    /// as its header, which is refused as unreadable.
    #[test]
    fn a_file_of_24_bytes_is_read_up_to_its_header() {
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&0u32.to_le_bytes());
        let sum = fnv1a(&bytes);
        bytes.extend_from_slice(&sum.to_le_bytes());
        assert_eq!(bytes.len(), 24);
        let e = QTable::from_bytes(&bytes).unwrap_err();
        assert!(
            e.message().contains("unreadable Q-table header"),
            "{}",
            e.message()
        );
        assert_eq!(e.field(), Some("header"));
        let e = QTable::from_bytes(&bytes[..23]).unwrap_err();
        assert!(
            e.message().contains("truncated Q-table file: 23 bytes"),
            "{}",
            e.message()
        );
    }

    /// With an even number of heading-error bins no bin's centre is 0:
    /// the two middle bins of 2, centred at -pi/2 and pi/2 (a half width
    /// from 0), turn toward their side; with 3 bins the middle one holds 0
    /// and keeps the heading.
    #[test]
    fn with_two_heading_bins_a_fresh_table_turns_toward_either_side() {
        for (bins, h, turn) in [
            (2, -0.5, -1.0),
            (2, 0.5, 1.0),
            (3, 0.5, 0.0),
            (3, -0.5, 0.0),
        ] {
            let mut s = space();
            s.heading_error.bins = bins;
            let t = QTable::biased(s, 0.1, 0.3);
            let state = s.index(&Features {
                goal_distance: 3.0,
                heading_error: h,
                clearance: 4.0,
                v: 1.0,
                omega: 0.0,
            });
            let a = ACTIONS[t.greedy(state)];
            assert_eq!(sign(a.domega), turn, "{bins} bins, {h}: {a:?}");
            assert!(a.dv > 0.0, "{bins} bins, {h}: {a:?}");
        }
    }
}
