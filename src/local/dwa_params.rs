//! Parameters of the dynamic window approach (the `[dwa]` section of a scenario).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// DWA sampling and scoring parameters (Eq. 12-16).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaParams {
    /// m/s between linear-velocity samples.
    pub v_resolution: f64,
    /// rad/s between yaw-rate samples.
    pub yaw_rate_resolution: f64,
    /// The rollout horizon, seconds.
    pub predict_time: f64,
    /// mu of Eq. 16 (heading term).
    pub heading_weight: f64,
    /// eta of Eq. 16 (clearance term).
    pub clearance_weight: f64,
    /// lambda of Eq. 16 (velocity term).
    pub velocity_weight: f64,
}

impl Default for DwaParams {
    fn default() -> Self {
        DwaParams {
            v_resolution: 0.05,
            yaw_rate_resolution: 0.05,
            predict_time: 2.0,
            heading_weight: 0.2,
            clearance_weight: 0.2,
            velocity_weight: 0.1,
        }
    }
}

impl DwaParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("v_resolution", self.v_resolution),
            ("yaw_rate_resolution", self.yaw_rate_resolution),
            ("predict_time", self.predict_time),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::out_of_range(name, v, "(0, inf)"));
            }
        }
        for (name, v) in [
            ("heading_weight", self.heading_weight),
            ("clearance_weight", self.clearance_weight),
            ("velocity_weight", self.velocity_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::out_of_range(name, v, "[0, inf)"));
            }
        }
        Ok(())
    }
}
