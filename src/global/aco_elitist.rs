//! An elitist improved ACO: the project's **stand-in** for the paper's
//! "ACO-\[26\]", an earlier improved ACO whose reference and formulas are lost.
//! It is not a reproduction of \[26\]; it combines the three changes equations.md
//! attributes to it, in their textbook forms:
//!
//! * non-uniform initial pheromone: a corridor around the straight line from
//!   start a to goal b, `tau_ij(0) = tau0 * d_ab / (d_ab + dist(j, [a, b]))`
//!   ([`corridor_value`]);
//! * a goal-distance heuristic `1 / d_jb` (Eq. 2's common reading) with a turn
//!   penalty: a move that turns by k * 45 degrees from the ant's last move has
//!   its weight multiplied by `1 / (1 + w k)` (fewer turning points);
//! * elitist deposit (Dorigo, Maniezzo and Colorni's elitist ant system): on
//!   top of Eq. 3-4, the best-so-far path gets `e * Q / L_best` every
//!   iteration.
//!
//! alpha and beta stay fixed, and there is no pruning: those are IACO's own
//! changes. Parameters come from the shared [`AcoParams`]
//! (`elite_weight` = e, `turn_penalty` = w).

use crate::error::Result;
use crate::global::aco::{ArcsView, DepositRule, InitialPheromone, Variant, run_colony};
use crate::global::aco_params::AcoParams;
use crate::global::pheromone::PheromoneMatrix;
use crate::global::{GlobalPlanner, Plan};
use crate::grid::{Cell, Grid};

/// The elitist improved ACO (`aco-elitist`), stand-in for the paper's ACO-\[26\].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AcoElitist {
    params: AcoParams,
}

impl AcoElitist {
    /// An elitist ACO planner; the parameters are validated.
    pub fn new(params: AcoParams) -> Result<Self> {
        params.validate()?;
        Ok(AcoElitist { params })
    }

    /// The parameters.
    pub fn params(&self) -> &AcoParams {
        &self.params
    }
}

const ELITIST: Variant = Variant {
    initial: InitialPheromone::Corridor,
    adaptive_factors: false,
    deposit: DepositRule::AntCycle,
    bounded: false,
    elitist: true,
    turn_penalty: true,
    prune: false,
};

impl GlobalPlanner for AcoElitist {
    fn name(&self) -> &'static str {
        "aco-elitist"
    }

    fn plan(&self, grid: &Grid, start: Cell, goal: Cell, seed: u64) -> Result<Plan> {
        run_colony(grid, start, goal, seed, &self.params, &ELITIST)
    }
}

/// Distance from the centre of `j` to the segment between the centres of `a` and `b`.
fn distance_to_segment(a: Cell, b: Cell, j: Cell) -> f64 {
    let (ax, ay) = (f64::from(a.x), f64::from(a.y));
    let (bx, by) = (f64::from(b.x), f64::from(b.y));
    let (px, py) = (f64::from(j.x), f64::from(j.y));
    let (dx, dy) = (bx - ax, by - ay);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        (((px - ax) * dx + (py - ay) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (px - ax - s * dx).hypot(py - ay - s * dy)
}

/// The corridor initial pheromone of an edge into `j`: `d_ab / (d_ab + dist(j, [a, b]))`.
pub fn corridor_value(a: Cell, b: Cell, j: Cell) -> f64 {
    let d_ab = a.distance(b);
    let d = distance_to_segment(a, b, j);
    if d_ab + d > 0.0 {
        d_ab / (d_ab + d)
    } else {
        1.0
    }
}

/// The corridor on every allowed edge, scaled by `tau0`.
pub(crate) fn corridor_pheromone(
    grid: &Grid,
    arcs: &ArcsView<'_>,
    start: Cell,
    goal: Cell,
    tau0: f64,
) -> PheromoneMatrix {
    let mut m = PheromoneMatrix::uniform(arcs.cells(), 0.0);
    for i in 0..arcs.cells() {
        for (j, e) in arcs.out_of(i) {
            m.set(e, tau0 * corridor_value(start, goal, grid.cell_of(j)));
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corridor_is_one_on_the_segment() {
        let a = Cell::new(0, 0);
        let b = Cell::new(8, 4);
        assert!((corridor_value(a, b, Cell::new(4, 2)) - 1.0).abs() < 1e-12);
        assert!(corridor_value(a, b, Cell::new(0, 6)) < 0.7);
        assert!(corridor_value(a, b, Cell::new(-3, 0)) < 1.0);
    }
}
