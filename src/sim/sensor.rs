//! Sensing behind a trait: what the robot perceives of the world each
//! control cycle. [`ExactSensor`] is the simulator's exact sensing
//! ([`Simulator::sense`]: every unknown circle and cell within R_s, exact
//! positions and velocities, no noise, no delay); another sensor (a lidar, a
//! noisy or delayed one) is another implementation the navigator's cycle
//! calls the same way.

use super::{Perception, Simulator};

/// A sensor: the perception of `world` at its present time and state.
pub trait Sensor {
    /// Its name, for records and messages.
    fn name(&self) -> &'static str;

    /// What the robot senses now.
    fn sense(&self, world: &Simulator) -> Perception;
}

/// The exact sensor of the paper's setting ([`Simulator::sense`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct ExactSensor;

impl Sensor for ExactSensor {
    fn name(&self) -> &'static str {
        "exact"
    }

    fn sense(&self, world: &Simulator) -> Perception {
        world.sense()
    }
}
