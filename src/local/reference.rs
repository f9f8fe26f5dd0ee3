//! The tracked reference: the global path's waypoint polyline with each
//! corner rounded by a circular arc, sampled densely, with a speed profile.
//!
//! The path tracker ([`crate::local::Tracker`]) follows it by pure pursuit.
//! Built once per episode from the pruned waypoints and the robot's known
//! map:
//!
//! * **Arcs.** At waypoint `P[i]` (turn angle `phi` between the segments
//!   `P[i-1] P[i]` and `P[i] P[i+1]`) the corner is replaced by the arc of
//!   radius `R` tangent to both segments, `R tan(phi / 2)` from `P[i]` on
//!   each. `R` starts at the radius at which the cruise speed is possible at
//!   80 % of the maximum yaw rate, `R_cruise = v_cruise / (0.8 omega_max)`,
//!   capped so the tangent points stay on the segments (half of a segment
//!   shared by two corners, the whole of the first and last), and shrinks by
//!   15 % steps until every point of the arc keeps the robot radius plus
//!   `arc_margin` from the known blocked squares (the exact clearance of
//!   [`DistanceField::clearance_exact`], sampled every 5 cm). Below 5 cm no
//!   arc is kept: the robot stops at `P[i]` and turns in place (a *pivot*).
//! * **Speed profile.** Each sample's speed limit is the cruise speed, on an
//!   arc `0.8 omega_max R`, 0 at a pivot and `goal_speed` at the goal; a
//!   backward pass makes it reachable by braking at 80 % of `a_max`:
//!   `v[k] = min(v_lim[k], sqrt(v[k+1]^2 + 2 * 0.8 a_max * (s[k+1] - s[k])))`.
//! * **Waypoint stations.** `station(i)` is the arc length of the reference
//!   point nearest waypoint `i` (the arc's midpoint at a corner), so the
//!   navigator's local goal index and the reference progress agree.

use crate::grid::Point;
use crate::grid::distance::DistanceField;
use crate::model::RobotSpec;

/// Spacing of the reference samples, metres (see [`MAX_SAMPLES`]).
pub const SAMPLE_STEP: f64 = 0.05;
/// The most samples a reference is built with: a route longer than
/// `MAX_SAMPLES x SAMPLE_STEP` (50 km) is sampled every `length /
/// MAX_SAMPLES` instead, so that memory stays bounded (about 40 MB).
pub const MAX_SAMPLES: usize = 1_000_000;
/// Smallest corner radius kept; below it the corner is a pivot, metres.
pub const MIN_ARC_RADIUS: f64 = 0.05;
/// How far before the station of `P[i-1]` the progress search starts, metres.
pub const PROGRESS_BACK: f64 = 0.25;

/// A densely sampled reference with curvature and a speed profile.
#[derive(Debug, Clone, Default)]
pub struct Reference {
    pts: Vec<Point>,
    s: Vec<f64>,
    kappa: Vec<f64>,
    speed: Vec<f64>,
    stations: Vec<f64>,
    radii: Vec<f64>,
    /// Spacing of the samples on lines and arcs, metres.
    step: f64,
}

/// How a reference is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSpec {
    /// Cruise speed, m/s.
    pub cruise: f64,
    /// Clearance beyond the robot radius every arc keeps, metres.
    pub arc_margin: f64,
    /// Speed limit at the final goal, m/s.
    pub goal_speed: f64,
}

impl Reference {
    /// The reference of waypoints `path` on the known map's distance field.
    /// An empty reference for fewer than two waypoints.
    pub fn new(
        path: &[Point],
        field: &DistanceField,
        robot: &RobotSpec,
        spec: ReferenceSpec,
    ) -> Self {
        let mut r = Reference::default();
        let n = path.len();
        if n < 2 {
            return r;
        }
        let yaw = 0.8 * robot.max_yaw_rate;
        let r_cruise = if yaw > 0.0 { spec.cruise / yaw } else { 0.0 };
        let need = robot.radius + spec.arc_margin;
        let len: Vec<f64> = path.windows(2).map(|w| w[0].distance(w[1])).collect();
        // Rounding corners only shortens the polyline.
        r.step = SAMPLE_STEP.max(len.iter().sum::<f64>() / MAX_SAMPLES as f64);
        // Corner arcs: (tangent in, tangent out, centre, radius, signed turn), per interior waypoint.
        let mut corners: Vec<Option<Corner>> = vec![None; n];
        // Whether the path goes straight on at each waypoint (no turn to make).
        let mut straight = vec![false; n];
        for i in 1..n - 1 {
            let (a, b, c) = (path[i - 1], path[i], path[i + 1]);
            let d1 = unit(a, b);
            let d2 = unit(b, c);
            let cross = d1.0 * d2.1 - d1.1 * d2.0;
            let dot = (d1.0 * d2.0 + d1.1 * d2.1).clamp(-1.0, 1.0);
            let phi = cross.atan2(dot);
            straight[i] = phi.abs() < 1e-6;
            if straight[i] || len[i - 1] < 1e-9 || len[i] < 1e-9 {
                continue;
            }
            let half_tan = (phi.abs() / 2.0).tan();
            let share = |k: usize| if k == 0 || k == n - 2 { 1.0 } else { 0.5 };
            let t_max = (len[i - 1] * share(i - 1)).min(len[i] * share(i));
            let mut radius = r_cruise.min(t_max / half_tan);
            let mut kept = None;
            while radius >= MIN_ARC_RADIUS {
                let corner = Corner::new(b, d1, d2, phi, radius);
                if corner
                    .samples()
                    .iter()
                    .all(|&p| field.clearance_exact(p) >= need)
                {
                    kept = Some(corner);
                    break;
                }
                radius *= 0.85;
            }
            corners[i] = kept;
        }
        // Sample: line to each corner's tangent-in point, the arc, ... the goal.
        let mut cursor = path[0];
        r.push(cursor, 0.0, spec.cruise);
        r.stations.push(0.0);
        for i in 1..n {
            let last = i == n - 1;
            match (last, corners[i]) {
                (false, Some(corner)) => {
                    r.line_to(cursor, corner.t_in, spec.cruise);
                    let mid = corner.sample_into(&mut r, yaw);
                    r.stations.push(mid);
                    r.radii.push(corner.radius);
                    cursor = corner.t_out;
                }
                (false, None) => {
                    r.line_to(cursor, path[i], spec.cruise);
                    // A pivot (a turn with no arc) or a straight pass.
                    if !straight[i]
                        && let Some(v) = r.speed.last_mut()
                    {
                        *v = 0.0;
                    }
                    r.stations.push(*r.s.last().unwrap_or(&0.0));
                    r.radii.push(0.0);
                    cursor = path[i];
                }
                (true, _) => {
                    r.line_to(cursor, path[i], spec.cruise);
                    if let Some(v) = r.speed.last_mut() {
                        *v = v.min(spec.goal_speed);
                    }
                    r.stations.push(*r.s.last().unwrap_or(&0.0));
                }
            }
        }
        // Backward pass: braking at 80 % of a_max.
        let decel = 0.8 * robot.max_accel;
        for k in (0..r.speed.len().saturating_sub(1)).rev() {
            let ds = r.s[k + 1] - r.s[k];
            let reach = (r.speed[k + 1] * r.speed[k + 1] + 2.0 * decel * ds).sqrt();
            r.speed[k] = r.speed[k].min(reach);
        }
        r
    }

    fn push(&mut self, p: Point, kappa: f64, v: f64) {
        let s = match (self.pts.last(), self.s.last()) {
            (Some(&q), Some(&s)) => s + q.distance(p),
            _ => 0.0,
        };
        self.pts.push(p);
        self.s.push(s);
        self.kappa.push(kappa);
        self.speed.push(v);
    }

    fn line_to(&mut self, from: Point, to: Point, v: f64) {
        let d = from.distance(to);
        let steps = (d / self.step).ceil().max(1.0) as usize;
        if d < 1e-12 {
            return;
        }
        for k in 1..=steps {
            let u = k as f64 / steps as f64;
            self.push(
                Point::new(from.x + (to.x - from.x) * u, from.y + (to.y - from.y) * u),
                0.0,
                v,
            );
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.pts.len()
    }

    /// Whether there is nothing to follow.
    pub fn is_empty(&self) -> bool {
        self.pts.len() < 2
    }

    /// Total arc length, metres.
    pub fn length(&self) -> f64 {
        self.s.last().copied().unwrap_or(0.0)
    }

    /// The samples.
    pub fn points(&self) -> &[Point] {
        &self.pts
    }

    /// The corner radius at each interior waypoint (0 for a pivot or a straight pass).
    pub fn corner_radii(&self) -> &[f64] {
        &self.radii
    }

    /// Arc length of the reference point of waypoint `i` (clamped to the last).
    pub fn station(&self, i: usize) -> f64 {
        self.stations
            .get(i)
            .or(self.stations.last())
            .copied()
            .unwrap_or(0.0)
    }

    /// Index of the sample nearest `p` among those with arc length in `[lo, hi]`
    /// (the nearest overall if none is).
    pub fn nearest(&self, p: Point, lo: f64, hi: f64) -> usize {
        let start = self.s.partition_point(|&s| s < lo);
        let end = self.s.partition_point(|&s| s <= hi);
        let range = if start < end {
            start..end
        } else {
            0..self.pts.len()
        };
        let mut best = (range.start, f64::INFINITY);
        for k in range {
            // A sample surely not nearer than the best takes no square root.
            if let Some(d) = self.pts[k].distance_unless_at_least(p, best.1)
                && d < best.1
            {
                best = (k, d);
            }
        }
        best.0
    }

    /// The robot's progress with local goal `P[target]`: the sample nearest
    /// `pos` between the stations of waypoints `target - 1` (less
    /// [`PROGRESS_BACK`]) and `target + 1`.
    pub fn progress(&self, pos: Point, target: usize) -> usize {
        let lo = self.station(target.saturating_sub(1)) - PROGRESS_BACK;
        self.nearest(pos, lo, self.station(target + 1))
    }

    /// Arc length of sample `k`.
    pub fn s_at(&self, k: usize) -> f64 {
        self.s.get(k).copied().unwrap_or(0.0)
    }

    /// The first sample whose arc length is not below `s` (the number of
    /// samples when there is none).
    pub fn first_at_or_after(&self, s: f64) -> usize {
        self.s.partition_point(|&x| x < s)
    }

    /// The point at arc length `s` (clamped to the ends), interpolated.
    pub fn point_at(&self, s: f64) -> Point {
        self.point_at_sample(s, self.first_at_or_after(s))
    }

    /// [`Reference::point_at`], the search for `s` among the samples
    /// `lo..hi` first: the same point whatever the range (the whole
    /// samples are searched when `s` is not within it).
    pub fn point_at_within(&self, s: f64, lo: usize, hi: usize) -> Point {
        let n = self.s.len();
        let (lo, hi) = (lo.min(n), hi.min(n).max(lo.min(n)));
        let k = lo + self.s[lo..hi].partition_point(|&x| x < s);
        // The first sample not below `s` is the one whose predecessor is
        // below it (the samples are sorted).
        let found = (k == 0 || self.s[k - 1] < s) && (k == n || self.s[k] >= s);
        let k = if found { k } else { self.first_at_or_after(s) };
        self.point_at_sample(s, k)
    }

    /// The point at arc length `s`, `k` being [`Reference::first_at_or_after`]`(s)`.
    fn point_at_sample(&self, s: f64, k: usize) -> Point {
        let n = self.pts.len();
        if n == 0 {
            return Point::new(0.0, 0.0);
        }
        if k == 0 {
            return self.pts[0];
        }
        if k >= n {
            return self.pts[n - 1];
        }
        let (s0, s1) = (self.s[k - 1], self.s[k]);
        let u = if s1 > s0 { (s - s0) / (s1 - s0) } else { 1.0 };
        let (a, b) = (self.pts[k - 1], self.pts[k]);
        Point::new(a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u)
    }

    /// The profile's speed limit at sample `k`, m/s.
    pub fn speed_at(&self, k: usize) -> f64 {
        self.speed.get(k).copied().unwrap_or(0.0)
    }

    /// Heading of the reference's direction at sample `k` (from sample `k`
    /// to the next; at the last sample from the one before), radians; 0 for
    /// an empty reference.
    pub fn direction_at(&self, k: usize) -> f64 {
        let n = self.pts.len();
        if n < 2 {
            return 0.0;
        }
        let k = k.min(n - 2);
        let (a, b) = (self.pts[k], self.pts[k + 1]);
        (b.y - a.y).atan2(b.x - a.x)
    }

    /// Signed curvature at sample `k`, 1/m.
    pub fn curvature_at(&self, k: usize) -> f64 {
        self.kappa.get(k).copied().unwrap_or(0.0)
    }
}

fn unit(a: Point, b: Point) -> (f64, f64) {
    let d = a.distance(b);
    if d < 1e-12 {
        (1.0, 0.0)
    } else {
        ((b.x - a.x) / d, (b.y - a.y) / d)
    }
}

/// A rounded corner.
#[derive(Debug, Clone, Copy)]
struct Corner {
    t_in: Point,
    t_out: Point,
    centre: Point,
    radius: f64,
    /// Signed turn angle (positive = left).
    phi: f64,
    /// Angle of `t_in` seen from the centre.
    start_angle: f64,
}

impl Corner {
    fn new(b: Point, d1: (f64, f64), d2: (f64, f64), phi: f64, radius: f64) -> Self {
        let t = radius * (phi.abs() / 2.0).tan();
        let t_in = Point::new(b.x - d1.0 * t, b.y - d1.1 * t);
        let t_out = Point::new(b.x + d2.0 * t, b.y + d2.1 * t);
        let sign = phi.signum();
        // Left turn: the centre is to the left of d1.
        let normal = (-d1.1 * sign, d1.0 * sign);
        let centre = Point::new(t_in.x + normal.0 * radius, t_in.y + normal.1 * radius);
        let start_angle = (t_in.y - centre.y).atan2(t_in.x - centre.x);
        Corner {
            t_in,
            t_out,
            centre,
            radius,
            phi,
            start_angle,
        }
    }

    /// Pieces of at most `step` metres along the arc.
    fn steps(&self, step: f64) -> usize {
        ((self.radius * self.phi.abs()) / step).ceil().max(1.0) as usize
    }

    fn at(&self, u: f64) -> Point {
        let a = self.start_angle + self.phi * u;
        Point::new(
            self.centre.x + self.radius * a.cos(),
            self.centre.y + self.radius * a.sin(),
        )
    }

    /// Points every [`SAMPLE_STEP`] at most, for the clearance check.
    fn samples(&self) -> Vec<Point> {
        let n = self.steps(SAMPLE_STEP);
        (0..=n).map(|k| self.at(k as f64 / n as f64)).collect()
    }

    /// Appends the arc's samples (after `t_in`) and returns the arc length of its midpoint.
    fn sample_into(&self, r: &mut Reference, yaw: f64) -> f64 {
        let n = self.steps(r.step);
        let kappa = self.phi.signum() / self.radius;
        let v = (yaw * self.radius).min(r.speed.last().copied().unwrap_or(f64::INFINITY));
        // The tangent-in sample itself takes the arc's limit.
        if let Some(last) = r.speed.last_mut() {
            *last = last.min(v);
        }
        let s0 = r.s.last().copied().unwrap_or(0.0);
        for k in 1..=n {
            r.push(self.at(k as f64 / n as f64), kappa, v);
        }
        s0 + 0.5 * self.radius * self.phi.abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;

    fn spec() -> ReferenceSpec {
        ReferenceSpec {
            cruise: 2.0,
            arc_margin: 0.1,
            goal_speed: 0.3,
        }
    }

    #[test]
    fn a_very_long_route_is_sampled_more_coarsely_within_the_sample_cap() {
        // A 3 x 3 map at 100 km per cell: a 200 km route with one corner.
        let g = Grid::from_rows(&["...", "...", "..."])
            .unwrap()
            .with_resolution(1e5)
            .unwrap();
        let field = DistanceField::new(&g);
        let robot = RobotSpec::paper([5e4, 5e4]);
        let path = [
            Point::new(5e4, 5e4),
            Point::new(2.5e5, 5e4),
            Point::new(2.5e5, 2.5e5),
        ];
        let r = Reference::new(&path, &field, &robot, spec());
        assert!(r.len() <= MAX_SAMPLES + 10, "{} samples", r.len());
        assert!(r.len() > MAX_SAMPLES / 2, "{} samples", r.len());
        assert!((r.length() - 4e5).abs() < 5.0, "{}", r.length());
        // A short route keeps the 5 cm spacing.
        let short = Reference::new(
            &path.map(|p| Point::new(p.x / 1e4, p.y / 1e4)),
            &field,
            &robot,
            spec(),
        );
        let first = short.s_at(1);
        assert!(
            first <= SAMPLE_STEP + 1e-12 && first > 0.9 * SAMPLE_STEP,
            "{first}"
        );
    }

    #[test]
    fn corners_are_rounded_within_clearance_and_profile_brakes() {
        let g = Grid::from_rows(&vec![".".repeat(20); 20]).unwrap();
        let field = DistanceField::new(&g);
        let robot = RobotSpec::paper([2.0, 2.0]);
        let path = [
            Point::new(2.0, 2.0),
            Point::new(12.0, 2.0),
            Point::new(12.0, 12.0),
        ];
        let r = Reference::new(&path, &field, &robot, spec());
        assert!(r.len() > 100);
        // The 90-degree corner: an arc, not a pivot, cutting the corner.
        let radius = r.corner_radii()[0];
        assert!(radius > 0.5, "{radius}");
        let k = r.nearest(Point::new(12.0, 2.0), 0.0, f64::INFINITY);
        assert!(r.points()[k].distance(Point::new(12.0, 2.0)) > 0.05);
        // Every sample keeps the clearance.
        for &p in r.points() {
            assert!(field.clearance_exact(p) >= robot.radius + 0.1 - 1e-9 || p == path[0]);
        }
        // The speed never exceeds what braking allows and ends at goal speed.
        for k in 0..r.len() - 1 {
            let (v0, v1) = (r.speed_at(k), r.speed_at(k + 1));
            let ds = r.s_at(k + 1) - r.s_at(k);
            assert!(v0 * v0 <= v1 * v1 + 2.0 * 0.8 * robot.max_accel * ds + 1e-9);
            let kappa = r.curvature_at(k + 1).abs();
            if kappa > 0.0 {
                assert!(v1 * kappa <= 0.8 * robot.max_yaw_rate + 1e-9);
            }
        }
        assert!((r.speed_at(r.len() - 1) - 0.3).abs() < 1e-12);
        // Stations increase and the last is the length.
        assert!(r.station(0) < r.station(1) && r.station(1) < r.station(2));
        assert!((r.station(2) - r.length()).abs() < 1e-12);
        // The direction: east on the first leg, north on the second, turning
        // through the arc, and defined at the last sample.
        let pi = std::f64::consts::PI;
        assert!(r.direction_at(0).abs() < 1e-9);
        assert!((r.direction_at(r.len() - 1) - pi / 2.0).abs() < 1e-9);
        let mid = r.direction_at(k);
        assert!(mid > 0.2 && mid < pi / 2.0 - 0.2, "{mid}");
        assert_eq!(
            Reference::new(&path[..1], &field, &robot, spec()).direction_at(0),
            0.0
        );
    }

    #[test]
    fn a_corner_next_to_a_wall_gets_a_smaller_arc_that_keeps_clearance() {
        // Wall cell (5, 8): x in [5, 6], y in [3, 4]; the path turns at
        // (6.65, 2.35), 0.65 m from both of its sides.
        let mut rows = vec![".".repeat(12); 12];
        rows[8].replace_range(5..6, "#");
        let g = Grid::from_rows(&rows).unwrap();
        let field = DistanceField::new(&g);
        let robot = RobotSpec::paper([1.0, 2.35]);
        let path = [
            Point::new(1.0, 2.35),
            Point::new(6.65, 2.35),
            Point::new(6.65, 9.0),
        ];
        let r = Reference::new(&path, &field, &robot, spec());
        let radius = r.corner_radii()[0];
        let free = Reference::new(
            &path,
            &DistanceField::new(&Grid::from_rows(&vec![".".repeat(12); 12]).unwrap()),
            &robot,
            spec(),
        );
        assert!(radius > 0.0 && radius < free.corner_radii()[0], "{radius}");
        for &p in r.points() {
            assert!(field.clearance_exact(p) >= 0.6 - 1e-9, "{p:?}");
        }
    }
}
