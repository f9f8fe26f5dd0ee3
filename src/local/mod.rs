//! Local planners: the dynamic window approach (DWA, Eq. 12-16), its Q-learning
//! form (QDWA, Section 3.2) and the path tracker.

pub mod dwa_params;
pub mod qdwa_params;
pub mod qtable;
pub mod reward;
pub mod state;

pub use dwa_params::DwaParams;
pub use qdwa_params::QdwaParams;
