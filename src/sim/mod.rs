//! The simulator: robot kinematics, obstacles and their motion, sensing,
//! collision and the episode loop.

pub mod obstacle;

pub use obstacle::{Motion, Obstacle};
