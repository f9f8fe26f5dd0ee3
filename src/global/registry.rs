//! The planner registry: a [`GlobalPlanner`] for each [`PlannerKind`].
//!
//! This file holds the exact planners (A*, Theta*, the any-angle optimum); the
//! iterative planners (ACO, IACO, the elitist ACO, PSO) are added beside them.

use crate::global::any_angle::AnyAngle;
use crate::global::astar::Astar;
use crate::global::theta_star::ThetaStar;
use crate::global::{GlobalPlanner, PlannerKind};

/// The planner of `kind` with its default parameters, or `None` when it is
/// not built in. The command line goes through this function.
pub fn planner(kind: PlannerKind) -> Option<Box<dyn GlobalPlanner + Send + Sync>> {
    exact_planner(kind)
}

/// The exact planner of `kind`, or `None` for the iterative kinds.
pub fn exact_planner(kind: PlannerKind) -> Option<Box<dyn GlobalPlanner + Send + Sync>> {
    match kind {
        PlannerKind::Astar => Some(Box::new(Astar)),
        PlannerKind::ThetaStar => Some(Box::new(ThetaStar)),
        PlannerKind::AnyAngle => Some(Box::new(AnyAngle)),
        PlannerKind::Aco | PlannerKind::Iaco | PlannerKind::AcoElitist | PlannerKind::Pso => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_kinds_have_their_names() {
        for kind in [
            PlannerKind::Astar,
            PlannerKind::ThetaStar,
            PlannerKind::AnyAngle,
        ] {
            let p = exact_planner(kind).expect("exact planner");
            assert_eq!(p.name(), kind.name());
        }
        assert!(exact_planner(PlannerKind::Iaco).is_none());
    }
}
