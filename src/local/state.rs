//! The state and action spaces of QDWA (Section 3.2.1).
//!
//! The state is `S = (d_g, theta_e, d_o, v, omega)`: the distance to the local
//! goal, the heading error to it, the clearance to the nearest obstacle, and
//! the current linear and angular speeds, each quantised uniformly over a
//! range, values outside it clamped to the end bins. The paper's Table 1 (the
//! bins) is lost; it gives 24,000 states in all. The default is
//! `8 x 15 x 8 x 5 x 5 = 24,000`:
//!
//! | variable | range | bins | bin width |
//! |---|---|---|---|
//! | d_g | [0, 8] m | 8 | 1 m |
//! | theta_e | [-pi, pi] | 15 | 24 deg (the middle bin is +-12 deg, "aligned") |
//! | d_o | [0, 4] m | 8 | 0.5 m (nothing sensed within 4 m: the last bin) |
//! | v | [v_min, v_max] | 5 | 0.4 m/s for [0, 2] |
//! | omega | [-omega_max, omega_max] | 5 | pi/10 rad/s for pi/4 (the middle bin holds 0) |
//!
//! The actions are the nine increments `dv x domega` with
//! `dv, domega in {-0.2, 0, +0.2}` (m/s, rad/s).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::local::{QdwaParams, wrap_angle};

/// One quantised variable: `bins` equal intervals over `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Lower end of the range; smaller values fall in bin 0.
    pub min: f64,
    /// Upper end of the range; larger values fall in the last bin.
    pub max: f64,
    /// Number of bins, at least 1.
    pub bins: usize,
}

impl Axis {
    /// An axis, checked: finite ends with `min < max`, at least one bin.
    pub fn new(name: &str, min: f64, max: f64, bins: usize) -> Result<Self> {
        if !(min.is_finite() && max.is_finite() && min < max) {
            return Err(Error::bad_input(format!(
                "range [{min}, {max}] is not a finite interval with min < max"
            ))
            .with_field(name));
        }
        if bins == 0 {
            return Err(Error::out_of_range(name, 0.0, "at least 1 bin"));
        }
        Ok(Axis { min, max, bins })
    }

    /// The bin of `value`: uniform over `[min, max]`, clamped to the end bins
    /// (NaN falls in bin 0).
    pub fn bin(&self, value: f64) -> usize {
        let t = (value - self.min) / (self.max - self.min) * self.bins as f64;
        // `as usize` saturates: negatives and NaN give 0.
        (t.floor().max(0.0) as usize).min(self.bins - 1)
    }

    /// The centre value of bin `i`.
    pub fn centre(&self, i: usize) -> f64 {
        self.min + (i as f64 + 0.5) * (self.max - self.min) / self.bins as f64
    }
}

/// The continuous state before quantisation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Features {
    /// d_g: distance from the robot to the local goal, metres.
    pub goal_distance: f64,
    /// theta_e: heading error to the local goal, radians in (-pi, pi]
    /// (positive: the goal lies to the left, turn with positive omega).
    pub heading_error: f64,
    /// d_o: clearance between the robot's disc and the nearest obstacle, metres.
    pub clearance: f64,
    /// v: current linear speed, m/s.
    pub v: f64,
    /// omega: current angular speed, rad/s.
    pub omega: f64,
}

/// The quantisation of the five state variables (Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpace {
    /// d_g, metres.
    pub goal_distance: Axis,
    /// theta_e, radians.
    pub heading_error: Axis,
    /// d_o, metres.
    pub clearance: Axis,
    /// v, m/s.
    pub v: Axis,
    /// omega, rad/s.
    pub omega: Axis,
}

impl StateSpace {
    /// The state space of `params` for a robot with speeds in
    /// `[min_speed, max_speed]` and yaw rates in `[-max_yaw_rate, max_yaw_rate]`.
    pub fn new(
        params: &QdwaParams,
        min_speed: f64,
        max_speed: f64,
        max_yaw_rate: f64,
    ) -> Result<Self> {
        let [bg, bh, bo, bv, bw] = params.bins;
        let pi = std::f64::consts::PI;
        Ok(StateSpace {
            goal_distance: Axis::new("goal_distance_max", 0.0, params.goal_distance_max, bg)?,
            heading_error: Axis::new("bins", -pi, pi, bh)?,
            clearance: Axis::new(
                "obstacle_distance_max",
                0.0,
                params.obstacle_distance_max,
                bo,
            )?,
            v: Axis::new("robot.max_speed", min_speed, max_speed, bv)?,
            omega: Axis::new("robot.max_yaw_rate", -max_yaw_rate, max_yaw_rate, bw)?,
        })
    }

    /// The five axes in state order.
    pub fn axes(&self) -> [Axis; 5] {
        [
            self.goal_distance,
            self.heading_error,
            self.clearance,
            self.v,
            self.omega,
        ]
    }

    /// The number of states: the product of the bins.
    pub fn len(&self) -> usize {
        self.axes().iter().map(|a| a.bins).product()
    }

    /// Always false: every axis has at least one bin.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bins of each variable of `f`.
    pub fn bins_of(&self, f: &Features) -> [usize; 5] {
        [
            self.goal_distance.bin(f.goal_distance),
            self.heading_error.bin(wrap_angle(f.heading_error)),
            self.clearance.bin(f.clearance),
            self.v.bin(f.v),
            self.omega.bin(f.omega),
        ]
    }

    /// The state index of `f`: mixed radix over the bins, d_g most significant.
    pub fn index(&self, f: &Features) -> usize {
        self.index_of_bins(self.bins_of(f))
    }

    /// The state index of a bin tuple (each bin clamped to its axis).
    pub fn index_of_bins(&self, bins: [usize; 5]) -> usize {
        self.axes()
            .iter()
            .zip(bins)
            .fold(0, |acc, (axis, b)| acc * axis.bins + b.min(axis.bins - 1))
    }

    /// The bin tuple of a state index (inverse of [`StateSpace::index_of_bins`]).
    pub fn bins_of_index(&self, mut index: usize) -> [usize; 5] {
        let axes = self.axes();
        let mut out = [0; 5];
        for k in (0..5).rev() {
            out[k] = index % axes[k].bins;
            index /= axes[k].bins;
        }
        out
    }
}

/// One action: a velocity increment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Action {
    /// Increment of the linear speed, m/s.
    pub dv: f64,
    /// Increment of the angular speed, rad/s.
    pub domega: f64,
}

/// The size of the increments, m/s and rad/s (Section 3.2.1).
pub const INCREMENT: f64 = 0.2;

/// The nine actions: `dv` major, `domega` minor, each in `{-0.2, 0, +0.2}`;
/// index 4 is "hold".
pub const ACTIONS: [Action; 9] = {
    let steps = [-INCREMENT, 0.0, INCREMENT];
    let mut out = [Action {
        dv: 0.0,
        domega: 0.0,
    }; 9];
    let mut i = 0;
    while i < 9 {
        out[i] = Action {
            dv: steps[i / 3],
            domega: steps[i % 3],
        };
        i += 1;
    }
    out
};

/// The number of actions.
pub const ACTION_COUNT: usize = ACTIONS.len();

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn space() -> StateSpace {
        StateSpace::new(&QdwaParams::default(), 0.0, 2.0, PI / 4.0).unwrap()
    }

    #[test]
    fn default_space_has_24000_states_and_indices_round_trip() {
        let s = space();
        assert_eq!(s.len(), 24_000);
        for i in [0, 1, 4_999, 23_999] {
            assert_eq!(s.index_of_bins(s.bins_of_index(i)), i);
        }
    }

    #[test]
    fn values_outside_a_range_clamp_to_the_end_bins() {
        let s = space();
        assert_eq!(s.goal_distance.bin(-1.0), 0);
        assert_eq!(s.goal_distance.bin(100.0), 7);
        assert_eq!(s.goal_distance.bin(f64::NAN), 0);
        assert_eq!(s.clearance.bin(f64::INFINITY), 7);
        assert_eq!(s.v.bin(2.0), 4);
        assert_eq!(s.v.bin(0.39), 0);
        assert_eq!(s.v.bin(0.41), 1);
        assert_eq!(s.goal_distance.bin(2.5), 2);
    }

    #[test]
    fn heading_error_middle_bin_is_aligned_and_angles_wrap() {
        let s = space();
        assert_eq!(s.heading_error.bin(0.0), 7);
        assert_eq!(s.heading_error.bin(0.2), 7);
        assert_eq!(s.heading_error.bin(0.22), 8);
        assert_eq!(s.omega.bin(0.0), 2);
        let f = |h| Features {
            heading_error: h,
            ..Features::default()
        };
        assert_eq!(s.index(&f(0.1)), s.index(&f(0.1 + 2.0 * PI)));
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    }

    #[test]
    fn actions_are_the_nine_increments() {
        assert_eq!(ACTION_COUNT, 9);
        assert_eq!(
            ACTIONS[4],
            Action {
                dv: 0.0,
                domega: 0.0
            }
        );
        assert_eq!(
            ACTIONS[0],
            Action {
                dv: -0.2,
                domega: -0.2
            }
        );
        assert_eq!(
            ACTIONS[8],
            Action {
                dv: 0.2,
                domega: 0.2
            }
        );
    }

    #[test]
    fn bad_ranges_are_bad_input() {
        let p = QdwaParams {
            goal_distance_max: 0.0,
            ..QdwaParams::default()
        };
        assert!(StateSpace::new(&p, 0.0, 2.0, 1.0).is_err());
        assert!(StateSpace::new(&QdwaParams::default(), 2.0, 2.0, 1.0).is_err());
    }
}
