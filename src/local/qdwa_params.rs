//! Parameters of QDWA, the Q-learning DWA (the `[qdwa]` section of a scenario).
//!
//! Every weight of the reward (Eq. 17-22), the Q-learning update (Eq. 23), the
//! adaptive exploration rate (Section 3.2.4), the state quantisation (Section
//! 3.2.1, Table 1) and the training loop (Section 3.2.5) lives here, with its
//! documented default. The paper's Tables 1 and 5 are lost; the defaults are
//! ours and `docs/algorithms.md` (Section 3.2) says why.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// How the Q-learning action meets the DWA dynamic window (Algorithm 3, lines 6-10).
///
/// The executed command is always one of DWA's samples of the window `V_r`
/// and is admissible whenever an admissible sample exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// The action's target `(v + dv, omega + domega)` is projected onto the
    /// admissible sample nearest to it (distances scaled by the window's size);
    /// when no sample is admissible, onto the nearest sample (the policy
    /// steers where DWA would brake straight).
    Projected,
    /// The sample nearest to the action's target is used when it is admissible,
    /// otherwise DWA's best sample.
    Gated,
    /// The window is split in 3 x 3 regions, one per action (lower, middle,
    /// upper third of each axis); every admissible sample scores
    /// `J + q_weight Q(S, a)` with `a` its region, and the best is executed.
    /// Exploring, a random action is drawn and the best-J admissible sample of
    /// its region (else the nearest admissible sample) is executed. The Q-table
    /// steers DWA instead of replacing it. The default: the only reading that
    /// reached the goal in training on `local-20x20` (see docs/algorithms.md).
    #[default]
    Scored,
}

impl Coupling {
    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Coupling::Projected => "projected",
            Coupling::Gated => "gated",
            Coupling::Scored => "scored",
        }
    }
}

/// What `Q_new` and `Q_old` of Eq. 19 (R3) are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TrajectoryValue {
    /// The DWA score J (Eq. 16), read as a cost `Q = -J` so that R3 rewards
    /// a command DWA scores higher than holding the previous command:
    /// `Q_old = -J(v_old, omega_old)`, `Q_new = -J(executed)`, both from the
    /// window evaluated in the same control cycle.
    #[default]
    DwaScore,
    /// The trajectory deviation: the absolute heading error to the local
    /// goal, `Q = |theta_e|`, before and after the step.
    HeadingError,
}

impl TrajectoryValue {
    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TrajectoryValue::DwaScore => "dwa-score",
            TrajectoryValue::HeadingError => "heading-error",
        }
    }
}

/// Q-learning parameters (Eq. 17-23, Sections 3.2.1-3.2.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QdwaParams {
    /// Learning rate of Eq. 23, in (0, 1) (default 0.1).
    pub learning_rate: f64,
    /// Discount factor gamma of Eq. 23, in [0, 1) (default 0.9).
    pub discount: f64,
    /// k1 of Eq. 17, target approach per metre (default 10).
    pub k1: f64,
    /// k2 of Eq. 18, linear motion stability (default 0.5).
    pub k2: f64,
    /// k3 of Eq. 19, trajectory optimisation (default 0.5).
    pub k3: f64,
    /// k4 of Eq. 20, time penalty per second (default 1).
    pub k4: f64,
    /// k5 of Eq. 21, obstacle penalty (default 1).
    pub k5: f64,
    /// kt of Eq. 18-20, the weight of the angular terms (default 0.2).
    pub kt: f64,
    /// sigma of Eq. 19, the sensitivity to the trajectory value (default 1).
    pub sigma: f64,
    /// d_safe of Eq. 21, metres of clearance (default 0.5).
    pub d_safe: f64,
    /// What `Q_new`/`Q_old` of Eq. 19 are (default `dwa-score`).
    pub trajectory_value: TrajectoryValue,
    /// How an action meets the dynamic window (default `scored`).
    pub coupling: Coupling,
    /// Weight of the Q-value beside J in the `scored` coupling (default 0.003:
    /// Q is in reward units, tens, while J under DWA's `sum` normalisation is
    /// about 0.01-0.05, so the table tips DWA's choice rather than overrules it).
    pub q_weight: f64,
    /// Exploration rate epsilon at the start of an episode (default 0.1).
    pub epsilon: f64,
    /// Lower clamp of the adaptive epsilon (default 0.01).
    pub epsilon_min: f64,
    /// Upper clamp of the adaptive epsilon (default 0.3).
    pub epsilon_max: f64,
    /// Increase of epsilon per cycle with an obstacle sensed (default 0.05, Section 3.2.4).
    pub epsilon_increase: f64,
    /// Decrease of epsilon per cycle with no obstacle sensed (default 0.02, Section 3.2.4).
    pub epsilon_decrease: f64,
    /// Initial Q-value bias on actions aligned with the guidance (default 0.1, Section 3.2.5).
    pub initial_bias: f64,
    /// Upper end of the goal-distance range of the state, metres (default 8).
    pub goal_distance_max: f64,
    /// Upper end of the obstacle-clearance range of the state, metres (default 4).
    pub obstacle_distance_max: f64,
    /// Bins of (d_g, theta_e, d_o, v, omega) (default [8, 15, 8, 5, 5]: 24,000 states).
    pub bins: [usize; 5],
    /// Episode window of the moving-average reward used by training (default 10).
    pub average_window: usize,
    /// Training stops when the moving average moves by at most this fraction
    /// of its magnitude over one window (default 0.05).
    pub settle_tolerance: f64,
    /// Control-step budget of a training episode; 0 means the scenario's time limit / dt (default 0).
    pub max_steps: usize,
}

impl Default for QdwaParams {
    fn default() -> Self {
        QdwaParams {
            learning_rate: 0.1,
            discount: 0.9,
            k1: 10.0,
            k2: 0.5,
            k3: 0.5,
            k4: 1.0,
            k5: 1.0,
            kt: 0.2,
            sigma: 1.0,
            d_safe: 0.5,
            trajectory_value: TrajectoryValue::default(),
            coupling: Coupling::default(),
            q_weight: 0.003,
            epsilon: 0.1,
            epsilon_min: 0.01,
            epsilon_max: 0.3,
            epsilon_increase: 0.05,
            epsilon_decrease: 0.02,
            initial_bias: 0.1,
            goal_distance_max: 8.0,
            obstacle_distance_max: 4.0,
            bins: [8, 15, 8, 5, 5],
            average_window: 10,
            settle_tolerance: 0.05,
            max_steps: 0,
        }
    }
}

/// The largest state count a table may have (keeps a table file below ~1 GB).
pub const MAX_STATES: usize = 10_000_000;

/// The most training episodes a run accepts.
pub const MAX_EPISODES: usize = 100_000;

/// The largest `average_window`: the most training episodes ([`MAX_EPISODES`]).
pub const MAX_AVERAGE_WINDOW: usize = MAX_EPISODES;

/// The largest `max_steps` of a training episode: the step limit of a
/// scenario (`scenario::MAX_STEPS`).
pub const MAX_TRAIN_STEPS: usize = crate::model::MAX_STEPS as usize;

impl QdwaParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        if !(self.learning_rate > 0.0 && self.learning_rate < 1.0) {
            return Err(Error::out_of_range(
                "learning_rate",
                self.learning_rate,
                "(0, 1)",
            ));
        }
        if !(self.discount >= 0.0 && self.discount < 1.0) {
            return Err(Error::out_of_range("discount", self.discount, "[0, 1)"));
        }
        for (name, v) in [
            ("k1", self.k1),
            ("k2", self.k2),
            ("k3", self.k3),
            ("k4", self.k4),
            ("k5", self.k5),
            ("kt", self.kt),
            ("sigma", self.sigma),
            ("d_safe", self.d_safe),
            ("epsilon_increase", self.epsilon_increase),
            ("epsilon_decrease", self.epsilon_decrease),
            ("initial_bias", self.initial_bias),
            ("settle_tolerance", self.settle_tolerance),
            ("q_weight", self.q_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::out_of_range(name, v, "[0, inf)"));
            }
        }
        for (name, v) in [
            ("goal_distance_max", self.goal_distance_max),
            ("obstacle_distance_max", self.obstacle_distance_max),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::out_of_range(name, v, "(0, inf)"));
            }
        }
        if !(0.0..=1.0).contains(&self.epsilon_min) {
            return Err(Error::out_of_range(
                "epsilon_min",
                self.epsilon_min,
                "[0, 1]",
            ));
        }
        if !(self.epsilon_max >= self.epsilon_min && self.epsilon_max <= 1.0) {
            return Err(Error::out_of_range(
                "epsilon_max",
                self.epsilon_max,
                &format!("[epsilon_min = {}, 1]", self.epsilon_min),
            ));
        }
        if !(self.epsilon >= self.epsilon_min && self.epsilon <= self.epsilon_max) {
            return Err(Error::out_of_range(
                "epsilon",
                self.epsilon,
                &format!(
                    "[epsilon_min, epsilon_max] = [{}, {}]",
                    self.epsilon_min, self.epsilon_max
                ),
            ));
        }
        let mut states = 1usize;
        for (i, &b) in self.bins.iter().enumerate() {
            if b == 0 {
                return Err(Error::out_of_range(
                    &format!("bins[{i}]"),
                    0.0,
                    &format!(
                        "an integer in [1, inf), with a product of at most {MAX_STATES} states"
                    ),
                ));
            }
            states = states.saturating_mul(b);
        }
        if states > MAX_STATES {
            return Err(Error::out_of_range_count(
                "bins",
                states as u64,
                &format!("a product of at most {MAX_STATES} states"),
            ));
        }
        if !(1..=MAX_AVERAGE_WINDOW).contains(&self.average_window) {
            return Err(Error::out_of_range_count(
                "average_window",
                self.average_window as u64,
                &format!("an integer in [1, {MAX_AVERAGE_WINDOW}]"),
            ));
        }
        if self.max_steps > MAX_TRAIN_STEPS {
            return Err(Error::out_of_range_count(
                "max_steps",
                self.max_steps as u64,
                &format!("an integer in [0, {MAX_TRAIN_STEPS}] (0 = time_limit / dt)"),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_give_24000_states() {
        let p = QdwaParams::default();
        p.validate().unwrap();
        assert_eq!(p.bins.iter().product::<usize>(), 24_000);
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let mut p = QdwaParams {
            k5: f64::NAN,
            ..QdwaParams::default()
        };
        assert_eq!(p.validate().unwrap_err().field(), Some("k5"));
        p.k5 = 1.0;
        p.epsilon = 0.9;
        assert_eq!(p.validate().unwrap_err().field(), Some("epsilon"));
        p.epsilon = 0.1;
        p.bins = [8, 0, 8, 5, 5];
        assert_eq!(p.validate().unwrap_err().field(), Some("bins[1]"));
    }

    #[test]
    fn toml_section_rejects_unknown_keys_and_reads_choices() {
        let p: QdwaParams =
            toml::from_str("coupling = \"gated\"\ntrajectory_value = \"heading-error\"").unwrap();
        assert_eq!(p.coupling, Coupling::Gated);
        assert_eq!(p.trajectory_value, TrajectoryValue::HeadingError);
        assert!(toml::from_str::<QdwaParams>("k9 = 1.0").is_err());
    }
}
