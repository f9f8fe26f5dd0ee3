//! # iaco-qdwa
//!
//! Mobile-robot navigation on 2D occupancy grids: global planning with ant
//! colony optimisation (classic ACO and the improved IACO) and exact baselines
//! (A*, Theta*, an any-angle optimum), local planning with the dynamic window
//! approach (DWA) and its Q-learning form (QDWA), the IACO-QDWA hybrid, a
//! deterministic simulator with unknown static and moving obstacles, and a
//! seeded experiment runner.
//!
//! Modules follow the data flow: [`grid`] (the map model and its geometry),
//! [`io`] (file formats), [`global`] (global planners), and so on. The
//! coordinate conventions are documented on [`grid`].

pub mod api;
pub mod error;
pub mod experiment;
pub mod global;
pub mod grid;
pub mod io;
pub mod local;
pub mod model;
pub mod nav;
pub mod perception;
pub mod pipeline;
pub mod render;
pub mod results;
pub mod rng;
pub mod scenario;
pub mod sim;
pub mod worlds;

pub use error::{Error, ErrorKind, Result};
/// The former name of [`pipeline`].
pub use pipeline as combos;

/// The names most programs need.
pub mod prelude {
    pub use crate::error::{Error, ErrorKind, Result};
    pub use crate::global::{GlobalPlanner, Plan, PlannerKind};
    pub use crate::grid::{Cell, Grid, Point};
}
