//! Route making in runs of a combination: the one route maker
//! ([`waypoints`], in [`crate::nav::route`]) turns a global plan into the
//! route the robot tracks (refined in the corridor of the plan,
//! [`RefineParams`], then pruned), for the first plan of a run and for every
//! replan ([`replanner_of`]).

use crate::error::Result;
use crate::global::{GlobalPlanner, PlannerKind};
use crate::grid::Point;
use crate::nav::Navigator;
use crate::scenario::Scenario;

use super::registry::*;

pub use crate::nav::route::{MAX_LATTICE_POINTS, corridor_route, waypoints};
pub use crate::scenario::nav::{MAX_FINER, RefineParams};

/// The replanner of a combination's runs ([`crate::nav::Replan::Blocked`]):
/// `global` plans on the robot's present map from its position, and the
/// route is made as the first one is ([`waypoints`]).
pub fn replanner_of<'a>(
    global: &'a dyn GlobalPlanner,
    navigator: &'a Navigator,
    refine: &'a RefineParams,
) -> impl Fn(&Scenario, u64) -> Result<(Vec<Point>, f64)> + 'a {
    move |sc: &Scenario, s: u64| {
        let (plan, ms) = navigator.plan_cells(sc, global, s)?;
        Ok((waypoints(sc, &plan, navigator, refine), ms))
    }
}

/// The A* route `navigate --global astar` would track on `scenario` with
/// `navigator` (planned with seed 0, refined with the default
/// [`RefineParams`], pruned): the route `scenarios --check` and the mover
/// placement rule measure. `None` when the robot's map has no path.
pub fn astar_route(scenario: &Scenario, navigator: &Navigator) -> Result<Option<Vec<Point>>> {
    let astar = global_planner(PlannerKind::Astar, scenario)?;
    let (plan, _) = navigator.plan_cells(scenario, astar.as_ref(), 0)?;
    if !plan.found {
        return Ok(None);
    }
    Ok(Some(waypoints(
        scenario,
        &plan,
        navigator,
        &scenario.spec.nav.refine,
    )))
}
