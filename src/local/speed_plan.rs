//! The fastest drive along a reference past moving obstacles whose future is
//! known: a yardstick for the dynamic experiments, not a planner the robot
//! runs (the robot never knows where a mover will be).
//!
//! The robot is a disc that keeps to the [`Reference`] (the smooth route the
//! tracker follows) and chooses only its speed: path-velocity decomposition
//! (Kant and Zucker 1986). Each control period `dt` the speed changes by
//! `-a`, `0` or `+a` times `dt` (`a = max_accel`), never above the
//! reference's speed profile (cruise speed, corner arcs, pivots) at the new
//! position, never below zero. The movers follow their true motion
//! ([`Obstacle::position_at`]); a state is allowed when the disc keeps
//! `margin` from each of them. The search propagates every reachable
//! `(position, speed)` state period by period (a pivot of the reference,
//! speed 0, is passed at one speed step, `a dt`), merging states whose
//! positions fall in the same `cell`-metre bin and whose speeds are equal
//! (keeping the one farthest along), until one is within `goal_tolerance`
//! of the reference's end.
//!
//! Every state kept is reached by exact kinematics from the start, so a
//! time found is achievable by such a point-on-the-route robot; merging can
//! only lose plans, so "none found" is not a proof that none exists. Heading
//! dynamics are ignored (the robot is taken to be aligned with the route,
//! also at the start), so the time is optimistic for the real robot by the
//! turn in place at the start. A pivot (a corner without an arc, where the
//! tracker stops and turns in place) is crept through at one speed step,
//! about 3 s for its one bin of zero speed limit: of the
//! order of a turn in place (2 s for 90 degrees at pi/4 rad/s), so on a
//! route with pivots the time is an estimate, not a bound. The dense
//! dynamic maps' routes have none.

use crate::error::{Error, Result};
use crate::grid::Point;
use crate::local::Reference;
use crate::model::collision::point_segment_distance;
use crate::model::obstacle::{Motion, Obstacle};

/// The search's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedPlanSpec {
    /// Control period, seconds.
    pub dt: f64,
    /// Largest speed change per second, m/s^2.
    pub accel: f64,
    /// The robot's radius, metres.
    pub radius: f64,
    /// Clearance kept from every mover beyond the two radii, metres.
    pub margin: f64,
    /// Success within this distance of the reference's end, metres.
    pub goal_tolerance: f64,
    /// Give up at this time, seconds.
    pub time_limit: f64,
    /// Width of the position bins that merge states, metres.
    pub cell: f64,
}

/// Most position bins x speed levels a search keeps (memory: four arrays of
/// that many values).
pub const MAX_STATES: f64 = 4e6;

/// Most state updates a search may take: position bins x speed levels x
/// periods (the dense map's 45 s takes about 7 million).
pub const MAX_WORK: f64 = 5e8;

/// The earliest time, in seconds from the start at standstill, at which the
/// disc reaches the end of `reference` without touching `obstacles`;
/// `Ok(None)` when no state reaches it by `spec.time_limit`. An error (bad
/// input, naming `yardstick`) when the settings are unusable (non-positive
/// `dt`, `accel` or `cell`) or the search would take more than
/// [`MAX_WORK`] state updates or keep more than [`MAX_STATES`] states (a
/// long route, a fine bin or a long time limit); an empty reference gives
/// `Ok(None)`.
pub fn fastest_time(
    reference: &Reference,
    obstacles: &[Obstacle],
    spec: &SpeedPlanSpec,
) -> Result<Option<f64>> {
    if !(spec.dt > 0.0 && spec.accel > 0.0 && spec.cell > 0.0 && spec.time_limit.is_finite()) {
        return Err(Error::bad_input(format!(
            "the search needs positive dt, accel and cell and a finite time limit, got dt {}, accel {}, cell {}, time limit {}",
            spec.dt, spec.accel, spec.cell, spec.time_limit
        ))
        .with_field("yardstick"));
    }
    let n = reference.len();
    if n == 0 {
        return Ok(None);
    }
    let length = reference.length();
    let goal_s = (length - spec.goal_tolerance).max(0.0);
    if goal_s <= 0.0 {
        return Ok(Some(0.0));
    }
    let dv = spec.accel * spec.dt;
    let top = (0..n).map(|k| reference.speed_at(k)).fold(0.0, f64::max);
    let levels = (top / dv).floor() + 1.0;
    let bins = (length / spec.cell).ceil() + 1.0;
    let steps = (spec.time_limit / spec.dt + 1e-9).floor().max(0.0);
    check_size(bins, levels, steps)?;
    let (levels, bins, steps) = (levels as usize, bins as usize, steps as usize);
    let lattice = Lattice {
        reference,
        obstacles,
        spec,
        bins,
        levels,
        dv,
        length,
        bin_limit: bin_limits(reference, spec, bins),
        near: near_obstacles(reference, obstacles, spec, bins),
    };
    if !lattice.clear(0.0, &mut Movers::at(obstacles, 0.0)) {
        return Ok(None);
    }
    Ok(lattice.propagate(steps, goal_s))
}

/// The search's size within [`MAX_WORK`] and [`MAX_STATES`].
fn check_size(bins: f64, levels: f64, steps: f64) -> Result<()> {
    let work = bins * levels * steps;
    if work.is_nan() || work > MAX_WORK {
        return Err(Error::out_of_range(
            "yardstick",
            work,
            &format!("[0, {MAX_WORK:e}] state updates (position bins x speed levels x periods)"),
        ));
    }
    if (bins * levels).is_nan() || bins * levels > MAX_STATES {
        return Err(Error::out_of_range(
            "yardstick",
            bins * levels,
            &format!("[0, {MAX_STATES:e}] states (position bins x speed levels)"),
        ));
    }
    Ok(())
}

/// The speed limit of each bin: the least of the profile over the samples
/// within one sample spacing of it (so no sample's limit is exceeded
/// between samples); infinite where no sample falls. [`Lattice::bin_speed`]
/// keeps it at least one speed step, so a pivot (limit 0, where the tracker
/// stops and turns in place) is crept through rather than a wall (turning is
/// ignored, as everywhere here); a pivot's zero limits only its own bin.
fn bin_limits(reference: &Reference, spec: &SpeedPlanSpec, bins: usize) -> Vec<f64> {
    let n = reference.len();
    let mut bin_limit = vec![f64::INFINITY; bins];
    for k in 0..n {
        let (sk, vk) = (reference.s_at(k), reference.speed_at(k));
        let gap = |j: usize| (reference.s_at(j) - sk).abs();
        let spread = if vk > 0.0 {
            gap(k.saturating_sub(1)).max(gap((k + 1).min(n - 1)))
        } else {
            0.0
        };
        // `x as usize` is `x.floor() as usize` for every f64 (the cast
        // truncates and takes negatives to 0) without a libm call.
        let lo = ((sk - spread) / spec.cell) as usize;
        let hi = (((sk + spread) / spec.cell) as usize).min(bins - 1);
        for limit in &mut bin_limit[lo.min(bins - 1)..=hi] {
            *limit = limit.min(vk);
        }
    }
    bin_limit
}

/// The obstacles that can ever come within reach of each bin (every
/// position of a bin is within `cell` of its start point).
fn near_obstacles(
    reference: &Reference,
    obstacles: &[Obstacle],
    spec: &SpeedPlanSpec,
    bins: usize,
) -> Vec<Vec<usize>> {
    (0..bins)
        .map(|b| {
            let p = reference.point_at(b as f64 * spec.cell);
            (0..obstacles.len())
                .filter(|&i| {
                    let o = &obstacles[i];
                    track_distance(o, p) < spec.radius + o.radius + spec.margin + spec.cell
                })
                .collect()
        })
        .collect()
}

/// The movers' positions at one time, each computed when first asked for
/// (the same value as [`Obstacle::position_at`] at that time).
struct Movers<'a> {
    obstacles: &'a [Obstacle],
    t: f64,
    at: Vec<Option<Point>>,
}

impl<'a> Movers<'a> {
    fn at(obstacles: &'a [Obstacle], t: f64) -> Self {
        Movers {
            obstacles,
            t,
            at: vec![None; obstacles.len()],
        }
    }

    /// The time `t` from now on: every position is computed afresh.
    fn set_time(&mut self, t: f64) {
        self.t = t;
        self.at.fill(None);
    }

    fn position(&mut self, i: usize) -> Point {
        let (obstacles, t) = (self.obstacles, self.t);
        *self.at[i].get_or_insert_with(|| obstacles[i].position_at(t))
    }
}

/// The states of the search: position bins along the reference x speed
/// levels `j dv`.
struct Lattice<'a> {
    reference: &'a Reference,
    obstacles: &'a [Obstacle],
    spec: &'a SpeedPlanSpec,
    bins: usize,
    levels: usize,
    dv: f64,
    length: f64,
    bin_limit: Vec<f64>,
    near: Vec<Vec<usize>>,
}

impl Lattice<'_> {
    /// The speed limit of bin `b`, at least one speed step.
    fn bin_speed(&self, b: usize) -> f64 {
        let v = self.bin_limit[b];
        if v.is_finite() {
            v.max(self.dv)
        } else {
            self.dv
        }
    }

    /// Whether the disc at `s` along the reference keeps its margin from
    /// every mover at the time of `movers`.
    fn clear(&self, s: f64, movers: &mut Movers) -> bool {
        let b = ((s / self.spec.cell) as usize).min(self.bins - 1);
        self.clear_in(b, s, movers, (0, self.reference.len()))
    }

    /// [`Lattice::clear`] at `s` in bin `b`, the reference's samples
    /// around `s` searched in `samples` first.
    fn clear_in(&self, b: usize, s: f64, movers: &mut Movers, samples: (usize, usize)) -> bool {
        let spec = self.spec;
        if self.near[b].is_empty() {
            return true;
        }
        let p = self.reference.point_at_within(s, samples.0, samples.1);
        self.near[b].iter().all(|&i| {
            let o = &self.obstacles[i];
            let reach = spec.radius + o.radius + spec.margin;
            match p.distance_unless_at_least(movers.position(i), reach) {
                None => true,
                Some(d) => d >= reach,
            }
        })
    }

    /// Every reachable state period by period from standstill at the start,
    /// until one is at `goal_s` (its time) or none is left or `steps`
    /// periods have passed (`None`).
    fn propagate(&self, steps: usize, goal_s: f64) -> Option<f64> {
        let (bins, levels, dv, length) = (self.bins, self.levels, self.dv, self.length);
        let spec = self.spec;
        // What a new speed is compared with in each bin.
        let ceiling: Vec<f64> = (0..bins).map(|b| self.bin_speed(b) + 1e-9).collect();
        // Speed level `j` is `j dv`.
        let speed: Vec<f64> = (0..levels).map(|j| j as f64 * dv).collect();
        // `first[b]`: the first sample at or after the start of bin `b - 1`;
        // a position of bin `b` is searched for among the samples
        // `first[b]..first[b + 3]` first ([`Reference::point_at_within`]).
        let first: Vec<usize> = (0..=bins + 2)
            .map(|b| {
                self.reference
                    .first_at_or_after(b.saturating_sub(1) as f64 * spec.cell)
            })
            .collect();
        // layer[bin * levels + j] = farthest position with speed j dv in that
        // bin; `active` lists the slots set, each with its speed level.
        let mut layer = vec![f64::NAN; bins * levels];
        let mut next = vec![f64::NAN; bins * levels];
        let mut active = vec![(0usize, 0usize)];
        let mut next_active = Vec::new();
        layer[0] = 0.0;
        // `(x / cell) as usize` (the cast truncates, negatives and NaN to 0),
        // by the reciprocal where its quotient is not within 1e-9 of an
        // integer: the two quotients differ by a few units in the last place
        // (below 1e-9 under 1e6 bins), so both truncate alike.
        let inv_cell = 1.0 / spec.cell;
        let bin_of = |x: f64| -> usize {
            let q = x * inv_cell;
            if q > 0.0 && q < 1e6 {
                // In this range the signed casts are exact and the usual ones.
                let k = q as i64;
                let f = q - k as f64;
                if f > 1e-9 && f < 1.0 - 1e-9 {
                    return k as usize;
                }
            }
            (x / spec.cell) as usize
        };
        let mut movers = Movers::at(self.obstacles, 0.0);
        for step in 1..=steps {
            let t = step as f64 * spec.dt;
            movers.set_time(t);
            for &(slot, _) in &next_active {
                next[slot] = f64::NAN;
            }
            next_active.clear();
            for &(idx, j) in &active {
                let s = layer[idx];
                let v = speed[j];
                let (lo, hi) = (j.saturating_sub(1), (j + 1).min(levels - 1));
                for (nj, &nv) in speed.iter().enumerate().take(hi + 1).skip(lo) {
                    let ns = s + 0.5 * (v + nv) * spec.dt;
                    let at = ns.min(length);
                    let b_at = bin_of(at).min(bins - 1);
                    if nv > ceiling[b_at] {
                        continue;
                    }
                    let b = if ns <= length {
                        b_at
                    } else {
                        bin_of(ns).min(bins - 1)
                    };
                    let slot = b * levels + nj;
                    let fresh = next[slot].is_nan();
                    if (fresh || ns > next[slot])
                        && self.clear_in(b_at, at, &mut movers, (first[b_at], first[b_at + 3]))
                    {
                        if ns >= goal_s {
                            return Some(t);
                        }
                        if fresh {
                            next_active.push((slot, nj));
                        }
                        next[slot] = ns;
                    }
                }
            }
            if next_active.is_empty() {
                return None;
            }
            for &(slot, _) in &active {
                layer[slot] = f64::NAN;
            }
            std::mem::swap(&mut layer, &mut next);
            std::mem::swap(&mut active, &mut next_active);
        }
        None
    }
}

/// The least distance from `p` to any position `o` ever takes.
fn track_distance(o: &Obstacle, p: Point) -> f64 {
    match &o.motion {
        Motion::Static => p.distance(o.position),
        Motion::Patrol { a, b, .. } => point_segment_distance(p, *a, *b),
        Motion::Loop { points, .. } if points.is_empty() => p.distance(o.position),
        Motion::Loop { points, .. } => points
            .iter()
            .zip(points.iter().cycle().skip(1))
            .map(|(a, b)| point_segment_distance(p, *a, *b))
            .fold(f64::INFINITY, f64::min),
        Motion::Track { points, .. } => match points[..] {
            [] => p.distance(o.position),
            [q] => p.distance(q),
            _ => points
                .windows(2)
                .map(|w| point_segment_distance(p, w[0], w[1]))
                .fold(f64::INFINITY, f64::min),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::grid::distance::DistanceField;
    use crate::local::reference::ReferenceSpec;
    use crate::model::RobotSpec;

    fn straight(len: f64) -> Reference {
        let grid = Grid::new(40, 10).unwrap();
        let field = DistanceField::new(&grid);
        let robot = RobotSpec::paper([1.5, 5.0]);
        Reference::new(
            &[Point::new(1.5, 5.0), Point::new(1.5 + len, 5.0)],
            &field,
            &robot,
            ReferenceSpec {
                cruise: 1.0,
                arc_margin: 0.1,
                goal_speed: 1.0,
            },
        )
    }

    fn spec() -> SpeedPlanSpec {
        SpeedPlanSpec {
            dt: 0.1,
            accel: 0.5,
            radius: 0.5,
            margin: 0.0,
            goal_tolerance: 0.0,
            time_limit: 100.0,
            cell: 0.01,
        }
    }

    #[test]
    fn an_empty_route_takes_the_time_of_its_speed_profile() {
        // 10 m, 1 m/s cruise, 0.5 m/s^2: 2 s to reach cruise (1 m), then 9 m at 1 m/s.
        let r = straight(10.0);
        let t = fastest_time(&r, &[], &spec()).unwrap().unwrap();
        assert!((t - 11.0).abs() <= 0.2, "{t}");
    }

    #[test]
    fn a_mover_across_the_route_costs_waiting_and_a_parked_one_blocks_it() {
        let r = straight(10.0);
        let free = fastest_time(&r, &[], &spec()).unwrap().unwrap();
        // A mover crossing x = 6.5 downwards, reaching the route at about the
        // time the free drive would pass there.
        let crossing = Obstacle {
            position: Point::new(6.5, 9.0),
            radius: 0.5,
            motion: Motion::Patrol {
                a: Point::new(6.5, 9.0),
                b: Point::new(6.5, -20.0),
                speed: 0.5,
            },
        };
        let t = fastest_time(&r, std::slice::from_ref(&crossing), &spec())
            .unwrap()
            .unwrap();
        assert!(t > free + 0.5, "waiting costs time: {t} vs {free}");
        let parked = Obstacle::fixed(Point::new(6.5, 5.0), 0.5);
        // A search too large to run is refused, not run for hours.
        let long = SpeedPlanSpec {
            time_limit: 1e9,
            ..spec()
        };
        let err = fastest_time(&r, &[], &long).unwrap_err();
        assert!(err.to_string().contains("yardstick"), "{err}");
        let bad = SpeedPlanSpec { dt: 0.0, ..spec() };
        assert!(fastest_time(&r, &[], &bad).is_err());
        assert_eq!(fastest_time(&r, &[parked], &spec()).unwrap(), None);
    }
}
