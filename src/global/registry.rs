//! The planner registry: a [`GlobalPlanner`] for each [`PlannerKind`].
//!
//! All seven planners of the command line are built here: the exact ones (A*,
//! Theta*, the any-angle optimum) and the iterative ones (classic ACO, IACO,
//! the elitist ACO, PSO) with the parameters of a scenario's `[aco]` and
//! `[pso]` sections ([`PlannerParams`]).

use crate::error::{Error, Result};
use crate::global::any_angle::AnyAngle;
use crate::global::astar::Astar;
use crate::global::theta_star::ThetaStar;
use crate::global::{Aco, AcoElitist, AcoParams, GlobalPlanner, Iaco, PlannerKind, Pso, PsoParams};

/// The parameters of the iterative planners: a scenario's `[aco]` section
/// (shared by `aco`, `iaco` and `aco-elitist`) and its `[pso]` section.
/// The exact planners have none.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlannerParams {
    /// The ant colony planners' parameters.
    pub aco: AcoParams,
    /// The particle swarm planner's parameters.
    pub pso: PsoParams,
}

/// The planner of `kind` with `params` (validated; an invalid parameter is an
/// [`Error::out_of_range`] naming the section and the parameter). The command
/// line, the navigator combinations and the experiments go through this
/// function.
pub fn planner(
    kind: PlannerKind,
    params: &PlannerParams,
) -> Result<Box<dyn GlobalPlanner + Send + Sync>> {
    let aco = || params.aco.clone();
    let in_aco = |e: Error| e.in_section("aco");
    Ok(match kind {
        PlannerKind::Astar => Box::new(Astar),
        PlannerKind::ThetaStar => Box::new(ThetaStar),
        PlannerKind::AnyAngle => Box::new(AnyAngle),
        PlannerKind::Aco => Box::new(Aco::new(aco()).map_err(in_aco)?),
        PlannerKind::Iaco => Box::new(Iaco::new(aco()).map_err(in_aco)?),
        PlannerKind::AcoElitist => Box::new(AcoElitist::new(aco()).map_err(in_aco)?),
        PlannerKind::Pso => {
            Box::new(Pso::new(params.pso.clone()).map_err(|e| e.in_section("pso"))?)
        }
    })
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

    #[test]
    fn every_kind_is_registered_under_its_name() {
        let params = PlannerParams::default();
        for kind in PlannerKind::ALL {
            let p = planner(kind, &params).expect("registered planner");
            assert_eq!(p.name(), kind.name());
        }
    }

    #[test]
    fn invalid_parameters_name_their_section() {
        let mut params = PlannerParams::default();
        params.aco.ants = 0;
        let e = planner(PlannerKind::Iaco, &params)
            .err()
            .expect("ants = 0 is refused");
        assert_eq!(e.field(), Some("aco.ants"), "{e}");
        assert!(planner(PlannerKind::Pso, &params).is_ok());
        let mut params = PlannerParams::default();
        params.pso.w_max = f64::NAN;
        assert!(planner(PlannerKind::Pso, &params).is_err());
    }
}
