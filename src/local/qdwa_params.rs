//! Parameters of QDWA, the Q-learning DWA (the `[qdwa]` section of a scenario).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Q-learning parameters (Eq. 17-23, Section 3.2.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QdwaParams {
    /// Learning rate of Eq. 23, in (0, 1).
    pub learning_rate: f64,
    /// Discount factor gamma of Eq. 23, in [0, 1).
    pub discount: f64,
}

impl Default for QdwaParams {
    fn default() -> Self {
        QdwaParams {
            learning_rate: 0.1,
            discount: 0.9,
        }
    }
}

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
        Ok(())
    }
}
