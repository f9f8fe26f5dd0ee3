//! Global planners: one planner per file behind one trait, [`GlobalPlanner`].
//!
//! A planner takes a grid, a start and a goal cell and a seed, and returns a
//! [`Plan`]: its waypoints (cell centres), length, turning points, and for the
//! iterative planners the iteration count, the iteration where the best length
//! was last improved and the per-iteration best / mean lengths; plus the cells
//! the search explored (for figures).

pub mod any_angle;
pub mod astar;
pub(crate) mod colony;
pub mod registry;
pub mod theta_star;

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};
use crate::grid::{Cell, Grid};

pub mod aco;
pub mod aco_elitist;
pub mod aco_field;
pub mod aco_params;
pub mod iaco;
pub mod pheromone;
pub mod prune;
pub mod pso;
pub mod pso_params;

pub use aco::Aco;
pub use aco_elitist::AcoElitist;
pub use aco_params::{AcoParams, ColonyGraph};
pub use iaco::Iaco;
pub use pso::Pso;
pub use pso_params::PsoParams;

/// The result of one global planning query.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// True when a path from start to goal was found.
    pub found: bool,
    /// Waypoints from start to goal (cell centres); empty when not found.
    pub path: Vec<Cell>,
    /// Length of `path` in cells (sum of Euclidean segment lengths).
    pub length: f64,
    /// Interior vertices of `path` where the direction changes.
    pub turns: usize,
    /// Iterations run, for iterative planners.
    pub iterations: Option<usize>,
    /// The 1-based iteration in which the best length was last improved.
    pub converged_at: Option<usize>,
    /// Best length found in each iteration (`f64::INFINITY` when no ant/particle succeeded).
    pub best_per_iteration: Vec<f64>,
    /// Mean length of the successful solutions in each iteration.
    pub mean_per_iteration: Vec<f64>,
    /// Cells the search explored (visited by any ant, expanded by A*, ...).
    pub explored: Vec<Cell>,
}

impl Plan {
    /// A plan for a path, with its length and turns computed.
    pub fn from_path(path: Vec<Cell>) -> Self {
        Plan {
            found: !path.is_empty(),
            length: crate::grid::path_length(&path),
            turns: crate::grid::turning_points(&path),
            path,
            ..Plan::default()
        }
    }

    /// The "no path" plan.
    pub fn not_found() -> Self {
        Plan::default()
    }
}

/// A global path planner.
pub trait GlobalPlanner {
    /// The planner's command-line name (`astar`, `iaco`, ...).
    fn name(&self) -> &'static str;

    /// Plans from `start` to `goal` on `grid`. Deterministic in `seed`.
    ///
    /// A start or goal off the map or on a blocked cell is a bad-input error;
    /// an unreachable goal is `Ok` with [`Plan::found`] false.
    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, seed: u64) -> Result<Plan>;
}

/// The cells reachable from `start` by 8-connected moves without corner
/// cutting ([`Grid::neighbours`]), as a row-major mask (breadth-first search).
pub(crate) fn component(grid: &Grid, start: Cell) -> Vec<bool> {
    let mut seen = vec![false; grid.width() * grid.height()];
    let mut queue = std::collections::VecDeque::new();
    seen[grid.index(start)] = true;
    queue.push_back(start);
    while let Some(c) = queue.pop_front() {
        for (n, _) in grid.neighbours(c) {
            let i = grid.index(n);
            if !seen[i] {
                seen[i] = true;
                queue.push_back(n);
            }
        }
    }
    seen
}

/// Checks that start and goal are on the map and free.
pub fn check_endpoints(grid: &Grid, start: Cell, goal: Cell) -> Result<()> {
    for (what, c) in [("start", start), ("goal", goal)] {
        if !grid.contains(c) {
            return Err(Error::bad_input(format!(
                "{what} {c} is outside the {} x {} map",
                grid.width(),
                grid.height()
            ))
            .with_field(what));
        }
        if grid.is_blocked(c) {
            return Err(
                Error::bad_input(format!("{what} {c} is on a blocked cell")).with_field(what)
            );
        }
    }
    Ok(())
}

/// The planners of the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum PlannerKind {
    /// Classic ant colony optimisation (Eq. 1-4).
    Aco,
    /// The improved ACO of the paper (Eq. 5-8 and greedy pruning).
    Iaco,
    /// An elitist improved ACO, the stand-in for the paper's ACO-\[26\].
    AcoElitist,
    /// Particle swarm optimisation over waypoints.
    Pso,
    /// A* with the octile heuristic, no corner cutting.
    Astar,
    /// Theta*: any-angle A* with line-of-sight parents.
    ThetaStar,
    /// The exact any-angle shortest path between cell centres.
    AnyAngle,
}

impl PlannerKind {
    /// Every planner, in a fixed order.
    pub const ALL: [PlannerKind; 7] = [
        PlannerKind::Aco,
        PlannerKind::Iaco,
        PlannerKind::AcoElitist,
        PlannerKind::Pso,
        PlannerKind::Astar,
        PlannerKind::ThetaStar,
        PlannerKind::AnyAngle,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Aco => "aco",
            PlannerKind::Iaco => "iaco",
            PlannerKind::AcoElitist => "aco-elitist",
            PlannerKind::Pso => "pso",
            PlannerKind::Astar => "astar",
            PlannerKind::ThetaStar => "theta-star",
            PlannerKind::AnyAngle => "any-angle",
        }
    }
}

impl fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PlannerKind {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        PlannerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).collect();
                Error::bad_input(format!(
                    "unknown planner {s:?}, expected one of {}",
                    names.join(", ")
                ))
                .with_field("planner")
            })
    }
}
