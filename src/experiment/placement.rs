//! The mover placement rule of `docs/scenarios.md` ("The mover placement
//! rule"), beyond the paper: where on its lane each patrolling mover of a
//! scenario goes so that, whatever its phase, it costs a robot that knows
//! the future at most a share of the time limit's slack.
//!
//! The rule uses only the known-future yardstick
//! ([`crate::pipeline::known_future_time`]) along the A* route that
//! `scenarios --check` plans, never a planner's success, so a layout it
//! gives was not tuned to any planner. `examples/place_movers.rs` applies
//! it to the centred dense-map layouts and prints the embedded layouts'
//! patrols.

use crate::error::{Error, Result};
use crate::experiment::phases::at_phase;
use crate::grid::Point;
use crate::grid::clearance::segment_clearance;
use crate::nav::Navigator;
use crate::pipeline::{astar_route, known_future_time};
use crate::scenario::Scenario;
use crate::sim::{Motion, Obstacle};

/// The rule's settings (the defaults are the documented rule).
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementRule {
    /// Evenly spaced phases each candidate is tried at (24).
    pub phases: usize,
    /// Step between candidate patrols along the lane, metres (0.25).
    pub step: f64,
    /// Each mover's share of the slack `time_limit - T_empty` (1/3).
    pub share: f64,
}

impl Default for PlacementRule {
    fn default() -> Self {
        PlacementRule {
            phases: 24,
            step: 0.25,
            share: 1.0 / 3.0,
        }
    }
}

/// One mover's result.
#[derive(Debug, Clone, PartialEq)]
pub struct MoverPlacement {
    /// The mover's index in the scenario's obstacle list.
    pub index: usize,
    /// The patrol as given: (start, far end).
    pub given: (Point, Point),
    /// The chosen patrol: (start, far end), the given one shifted along its lane.
    pub chosen: (Point, Point),
    /// Whether the chosen patrol is admissible (else it is the candidate
    /// with the smallest worst-phase time, rule step 5).
    pub admissible: bool,
    /// The chosen patrol's worst yardstick time over the phases, seconds
    /// (`None`: no drive within the limit at some phase).
    pub worst_time: Option<f64>,
    /// Every candidate tried, nearest first: its shift along the lane
    /// (metres, toward the far end positive) and its worst time, `None`
    /// when it exceeded the budget at some phase (its phases after that
    /// one are not tried).
    pub tried: Vec<(f64, Option<f64>)>,
}

/// The rule's result for one scenario.
#[derive(Debug, Clone)]
pub struct Placement {
    /// The yardstick's time along the route with every mover removed, seconds.
    pub empty_time: f64,
    /// The largest yardstick time an admissible mover may cause, seconds.
    pub budget: f64,
    /// One entry per patrolling mover, in obstacle order.
    pub movers: Vec<MoverPlacement>,
    /// The scenario with every mover on its chosen patrol.
    pub scenario: Scenario,
    /// The route the rule measured along (the A* route of `scenarios --check`).
    pub route: Vec<Point>,
}

/// Distance between the segments `a b` and `c d`.
fn segment_distance(a: Point, b: Point, c: Point, d: Point) -> f64 {
    use crate::sim::point_segment_distance as ps;
    let cross =
        |o: Point, p: Point, q: Point| (p.x - o.x) * (q.y - o.y) - (p.y - o.y) * (q.x - o.x);
    let (d1, d2) = (cross(a, b, c), cross(a, b, d));
    let (d3, d4) = (cross(c, d, a), cross(c, d, b));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    ps(a, c, d)
        .min(ps(b, c, d))
        .min(ps(c, a, b))
        .min(ps(d, a, b))
}

/// Applies the rule to every patrolling mover of `scenario`.
///
/// Errors: no A* route on the robot's map, no drive within the limit along
/// it even with every mover removed, or bad rule settings.
pub fn place_movers(scenario: &Scenario, rule: &PlacementRule) -> Result<Placement> {
    check_rule(rule)?;
    let nav = Navigator::default();
    let Some(route) = astar_route(scenario, &nav)? else {
        return Err(Error::bad_input(format!(
            "scenario {}: no A* route on the robot's map",
            scenario.name
        )));
    };
    let mut empty = scenario.clone();
    empty.obstacles.clear();
    let Some(empty_time) = known_future_time(&empty, &route, &nav)? else {
        return Err(Error::bad_input(format!(
            "scenario {}: no drive along the A* route within the time limit even without movers",
            scenario.name
        )));
    };
    let budget = empty_time + rule.share * (scenario.spec.sim.time_limit - empty_time);
    let (w, h) = (
        scenario.truth.width() as f64 * scenario.truth.resolution(),
        scenario.truth.height() as f64 * scenario.truth.resolution(),
    );
    let setup = Setup {
        scenario,
        rule,
        nav,
        route,
        empty,
        budget,
        reach: (w * w + h * h).sqrt(),
    };

    let mut out = scenario.clone();
    let mut movers = Vec::new();
    for (index, o) in scenario.obstacles.iter().enumerate() {
        let Motion::Patrol { a, b, speed } = o.motion else {
            continue;
        };
        let Some(m) = setup.place_one(index, o, (a, b))? else {
            continue;
        };
        let (p, q) = m.chosen;
        out.obstacles[index].position = p;
        out.obstacles[index].motion = Motion::Patrol { a: p, b: q, speed };
        movers.push(m);
    }
    Ok(Placement {
        empty_time,
        budget,
        movers,
        scenario: out,
        route: setup.route,
    })
}

/// The rule's settings usable: positive phases, step and share.
fn check_rule(rule: &PlacementRule) -> Result<()> {
    if rule.phases == 0 || !(rule.step.is_finite() && rule.step > 0.0) {
        return Err(Error::bad_input(format!(
            "placement rule: phases {} and step {} must be positive",
            rule.phases, rule.step
        )));
    }
    if !(rule.share.is_finite() && rule.share > 0.0) {
        return Err(Error::bad_input(format!(
            "placement rule: share {} must be positive",
            rule.share
        )));
    }
    Ok(())
}

/// What placing each mover needs: the A* route, the world without movers,
/// the time budget and the map's diagonal (the farthest shift).
struct Setup<'a> {
    scenario: &'a Scenario,
    rule: &'a PlacementRule,
    nav: Navigator,
    route: Vec<Point>,
    empty: Scenario,
    budget: f64,
    reach: f64,
}

impl Setup<'_> {
    /// The placement of mover `index`, patrolling `(a, b)`, by the rule;
    /// `None` for a patrol of zero length.
    fn place_one(
        &self,
        index: usize,
        o: &Obstacle,
        (a, b): (Point, Point),
    ) -> Result<Option<MoverPlacement>> {
        let (scenario, rule, nav, route, empty) = (
            self.scenario,
            self.rule,
            &self.nav,
            &self.route,
            &self.empty,
        );
        let (budget, reach) = (self.budget, self.reach);
        let robot = scenario.spec.robot.radius;
        let Motion::Patrol { speed, .. } = o.motion else {
            return Ok(None);
        };
        let len = a.distance(b);
        if len <= 0.0 {
            return Ok(None);
        }
        let dir = Point::new((b.x - a.x) / len, (b.y - a.y) / len);
        let shifted = |s: f64| {
            (
                Point::new(a.x + dir.x * s, a.y + dir.y * s),
                Point::new(b.x + dir.x * s, b.y + dir.y * s),
            )
        };
        // Rule step 3: on the map, off the blocks, reaching the route.
        let valid = |(p, q): (Point, Point)| {
            segment_clearance(&scenario.truth, p, q, o.radius) >= o.radius
                && route
                    .windows(2)
                    .any(|s| segment_distance(p, q, s[0], s[1]) < o.radius + robot)
        };
        let kmax = (reach / rule.step).ceil() as i64;
        let mut shifts: Vec<f64> = (-kmax..=kmax)
            .map(|k| k as f64 * rule.step)
            .filter(|&s| valid(shifted(s)))
            .collect();
        // Rule step 5's order: nearest the given middle, then the lower one.
        shifts.sort_by(|x, y| {
            x.abs()
                .total_cmp(&y.abs())
                .then((dir.y * x).total_cmp(&(dir.y * y)))
                .then((dir.x * x).total_cmp(&(dir.x * y)))
        });
        let worst = |s: f64, stop_over_budget: bool| -> Result<Option<f64>> {
            let (p, q) = shifted(s);
            let mover = Obstacle {
                position: p,
                radius: o.radius,
                motion: Motion::Patrol { a: p, b: q, speed },
            };
            let mut world = empty.clone();
            let mut worst: f64 = 0.0;
            for j in 0..rule.phases {
                let u = j as f64 * 2.0 * len / rule.phases as f64;
                world.obstacles = vec![at_phase(&mover, u)];
                match known_future_time(&world, route, nav)? {
                    Some(t) if t <= budget || !stop_over_budget => worst = worst.max(t),
                    _ => return Ok(None),
                }
            }
            Ok(Some(worst))
        };
        let mut tried = Vec::new();
        let mut chosen = None;
        for &s in &shifts {
            let t = worst(s, true)?;
            tried.push((s, t));
            if let Some(t) = t {
                chosen = Some((s, true, Some(t)));
                break;
            }
        }
        let (s, admissible, worst_time) = match chosen {
            Some(c) => c,
            None => {
                let mut best: Option<(f64, Option<f64>)> = None;
                for &s in &shifts {
                    let t = worst(s, false)?;
                    let better = match (best, t) {
                        (None, _) => true,
                        (Some((_, None)), Some(_)) => true,
                        (Some((_, Some(b))), Some(t)) => t < b,
                        _ => false,
                    };
                    if better {
                        best = Some((s, t));
                    }
                }
                match best {
                    Some((s, t)) => (s, false, t),
                    None => (0.0, false, None),
                }
            }
        };
        let (p, q) = shifted(s);
        Ok(Some(MoverPlacement {
            index,
            given: (a, b),
            chosen: (p, q),
            admissible,
            worst_time,
            tried,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_is_zero_when_crossing_and_the_gap_otherwise() {
        let p = |x, y| Point::new(x, y);
        assert_eq!(
            segment_distance(p(0., -1.), p(0., 1.), p(-1., 0.), p(1., 0.)),
            0.0
        );
        assert!(
            (segment_distance(p(0., 1.), p(0., 3.), p(-1., 0.), p(1., 0.)) - 1.0).abs() < 1e-12
        );
        assert!(
            (segment_distance(p(2., -1.), p(2., 1.), p(-1., 0.), p(1., 0.)) - 1.0).abs() < 1e-12
        );
    }
}
