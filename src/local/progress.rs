//! Progress along the route: which waypoint of the global path is the local
//! goal, as the robot moves (the navigator's [`crate::nav`] cycle and the
//! tracker's tests advance it the same way).

use crate::grid::Point;
use crate::local::Reference;

/// Advances the local goal index `target` (never backwards) while the robot at
/// `pos` is within `radius` of `path[target]` or beyond the line through it
/// perpendicular to the segment that ends there; stops at the last waypoint.
pub fn advance_target(path: &[Point], mut target: usize, pos: Point, radius: f64) -> usize {
    let last = path.len().saturating_sub(1);
    target = target.clamp(1.min(last), last);
    while target < last {
        let (a, b) = (path[target - 1], path[target]);
        let beyond = (pos.x - b.x) * (b.x - a.x) + (pos.y - b.y) * (b.y - a.y) > 0.0;
        if pos.distance(b) <= radius || beyond {
            target += 1;
        } else {
            break;
        }
    }
    target
}

/// Advances the local goal index `target` (never backwards, at most to the
/// last of `n` waypoints) while the robot's progress on the smooth
/// `reference` ([`Reference::progress`])
/// has reached the station of `path[target]`: at a rounded corner the robot
/// passes inside `P[i]` and never comes near it, so the polyline rule of
/// [`advance_target`] alone could wait forever. Returns the new target and
/// the progress sample for it (0 for an empty reference).
pub fn advance_on_reference(
    reference: &Reference,
    n: usize,
    mut target: usize,
    pos: Point,
) -> (usize, usize) {
    if reference.is_empty() {
        return (target, 0);
    }
    let last = n.saturating_sub(1);
    loop {
        let k = reference.progress(pos, target);
        if target < last && reference.s_at(k) >= reference.station(target) {
            target += 1;
        } else {
            return (target, k);
        }
    }
}
