//! From scan returns to tracks: clustering, circle fits, association and
//! constant-velocity Kalman filters.
//!
//! * **Clustering** ([`cluster`]): the returns not explained by the robot's
//!   known map, in beam order, split where two neighbours are farther apart
//!   than `gap` and three deviations of their ranges' noise (and, for a full
//!   circle, the last joined to the first).
//! * **Circle fit** ([`fit_circle`], clusters of at least `min_points`): the radius from the cluster's angular
//!   extent and nearest range (exact beam angles, so robust to range noise),
//!   then the centre by geometric least squares with that radius
//!   (Gauss-Newton on `sum (|p_i - c| - r)^2`). A cluster wider than
//!   `2 max_radius` is structure (a wall of unknown cells), not an object.
//! * **Measurement** ([`measure`]): with the track's radius (the weighted
//!   mean of its clusters' radii), a cluster seen whole gives the centre's
//!   bearing from its span and its range from the returns, with an
//!   along/across covariance; a partly hidden one (or one much narrower
//!   than its track) the fitted centre with a wide covariance.
//! * **Association**: gated global nearest neighbour: every (track,
//!   measurement) pair whose Mahalanobis distance under the innovation
//!   covariance is within the gate, taken in increasing order, each track and
//!   measurement once; then the confirmed tracks gated again as if they
//!   had turned since their last update.
//! * **Kalman filter**: state `(x, y, vx, vy)`, constant velocity with white
//!   acceleration noise (`accel_std`), position measurements with their
//!   covariance.
//! * **Track life**: a measurement no track takes starts a tentative track
//!   (velocity 0, its standard deviation `birth_speed_std`); a track is
//!   confirmed once `confirm_m` of its last `confirm_n` scans updated it,
//!   and deleted when tentative and it can no longer be confirmed, or
//!   confirmed and not updated for `coast_s` seconds.
//! * **Reversal hypothesis**: a track whose velocity along its principal
//!   axis has been seen with both signs (each faster than
//!   `reversal_speed`) carries the extent it was seen to cover: it may turn
//!   back at either end.

use serde::{Deserialize, Serialize};

use super::lidar::Return;
use crate::grid::Point;

/// The tracker's parameters (docs/perception.md gives the reasons).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerParams {
    /// Two neighbouring returns farther apart than this start a new cluster, metres.
    pub gap: f64,
    /// The largest object radius, metres; a wider cluster is structure.
    pub max_radius: f64,
    /// The smallest radius a fit returns, metres.
    pub min_radius: f64,
    /// The fewest returns a cluster needs to be measured.
    pub min_points: usize,
    /// White acceleration noise of the constant-velocity model, m/s^2.
    pub accel_std: f64,
    /// The velocity standard deviation of a new track, m/s.
    pub birth_speed_std: f64,
    /// An innovation beyond this squared Mahalanobis distance is a
    /// manoeuvre (a patrol turning): the velocity's variance grows by
    /// `birth_speed_std^2` before the update.
    pub manoeuvre: f64,
    /// The association gate: squared Mahalanobis distance (chi-square, 2
    /// degrees of freedom, 99.9 %).
    pub gate: f64,
    /// Confirmation: `confirm_m` updates within the last `confirm_n` scans.
    pub confirm_m: u32,
    /// See `confirm_m`.
    pub confirm_n: u32,
    /// A confirmed track not updated for this long is deleted, seconds.
    pub coast_s: f64,
    /// A speed below `still_sigmas` of its standard deviation and below
    /// `still_speed` is reported as 0 (a static obstacle stays static).
    pub still_sigmas: f64,
    /// See `still_sigmas`, m/s.
    pub still_speed: f64,
    /// Along-axis speeds of both signs above this make a reversal, m/s.
    pub reversal_speed: f64,
    /// The lidar's range noise, `(constant, per metre)` standard deviations
    /// adding in quadrature ([`super::LidarParams::sigma`]): the returns'
    /// weights and the measurements' covariances.
    pub range_noise: (f64, f64),
}

impl TrackerParams {
    /// The range noise's standard deviation at range `r`.
    pub fn range_sigma(&self, r: f64) -> f64 {
        self.range_noise.0.hypot(self.range_noise.1 * r)
    }
}

impl Default for TrackerParams {
    fn default() -> Self {
        TrackerParams {
            gap: 0.35,
            max_radius: 1.0,
            min_radius: 0.05,
            min_points: 3,
            accel_std: 0.2,
            birth_speed_std: 1.0,
            gate: 13.8,
            manoeuvre: 6.0,
            confirm_m: 3,
            confirm_n: 4,
            coast_s: 0.6,
            still_sigmas: 2.0,
            still_speed: 0.1,
            reversal_speed: 0.15,
            range_noise: (0.010, 0.035),
        }
    }
}

/// A cluster of returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// Its returns, in beam order.
    pub returns: Vec<Return>,
    /// A neighbouring beam beyond one of its ends returned nearer: the
    /// object may be partly hidden, and its extent says little of its radius.
    pub occluded: bool,
}

/// Splits `returns` (in beam order) into clusters; `all` is the whole scan
/// in beam order (for the occlusion test), `full_circle` joins the last
/// cluster to the first. Two neighbours are apart when farther than `gap`
/// and three deviations of the difference of their noisy ranges (`sigma`
/// the range noise's deviation at a range) added in quadrature: noise
/// alone must not cut a disc's arc in two.
pub fn cluster(
    returns: &[Return],
    all: &[Return],
    full_circle: bool,
    gap: f64,
    sigma: impl Fn(f64) -> f64,
    range_max: f64,
) -> Vec<Cluster> {
    let near = |a: &Return, b: &Return| {
        let noise = 3.0 * sigma(a.range).hypot(sigma(b.range));
        a.point.distance(b.point) <= gap.hypot(noise)
    };
    let mut out: Vec<Vec<Return>> = Vec::new();
    for r in returns {
        match out.last_mut() {
            Some(c) if c.last().is_some_and(|l| near(l, r)) => c.push(*r),
            _ => out.push(vec![*r]),
        }
    }
    if full_circle && out.len() > 1 {
        let first = out[0][0];
        let last = out[out.len() - 1].last().copied();
        if last.is_some_and(|l| near(&l, &first)) {
            let mut tail = out.pop().unwrap_or_default();
            tail.append(&mut out[0]);
            out[0] = tail;
        }
    }
    out.into_iter()
        .map(|returns| {
            let occluded = occluded(&returns, all, range_max);
            Cluster { returns, occluded }
        })
        .collect()
}

/// Whether the beam just outside either end of `c` returned nearer than
/// it, or returned nothing while that end is near the maximum range (the
/// object may reach beyond it).
fn occluded(c: &[Return], all: &[Return], range_max: f64) -> bool {
    let (Some(first), Some(last)) = (c.first(), c.last()) else {
        return false;
    };
    let near = c.iter().map(|r| r.range).fold(f64::INFINITY, f64::min);
    let beside = |end: &Return, step: isize| {
        let want = end.beam as isize + step;
        match all.iter().find(|r| r.beam as isize == want) {
            Some(r) => r.range < near - 0.1,
            None => end.range > range_max - 0.3,
        }
    };
    beside(first, -1) || beside(last, 1)
}

/// A circle fitted to a cluster seen from `origin` with beam spacing
/// `spacing` (radians): its centre and radius, or `None` when the cluster
/// is wider than `2 max_radius` (structure). With `radius`, that radius is
/// used instead of the cluster's extent.
pub fn fit_circle(
    c: &[Return],
    origin: Point,
    spacing: f64,
    radius: Option<f64>,
    p: &TrackerParams,
) -> Option<(Point, f64)> {
    let first = c.first()?;
    let last = c.last()?;
    if first.point.distance(last.point) > 2.0 * p.max_radius {
        return None;
    }
    // The bearing span, each end widened by half a beam (the edge lies
    // between the last beam that hits and the first that misses).
    let span = angle_diff(last.angle, first.angle).abs() + spacing;
    let half = (span / 2.0).min(1.4);
    let mid = first.angle + angle_diff(last.angle, first.angle) / 2.0;
    let u = Point::new(mid.cos(), mid.sin());
    // The nearest range: the mean of the returns within the middle third
    // of the span (at least one).
    let middle: Vec<f64> = c
        .iter()
        .filter(|r| angle_diff(r.angle, mid).abs() <= span / 6.0)
        .map(|r| r.range)
        .collect();
    let near = if middle.is_empty() {
        c.iter().map(|r| r.range).sum::<f64>() / c.len() as f64
    } else {
        middle.iter().sum::<f64>() / middle.len() as f64
    };
    let r = radius.unwrap_or_else(|| {
        let s = half.sin();
        (near * s / (1.0 - s).max(1e-6)).clamp(p.min_radius, p.max_radius)
    });
    let mut centre = Point::new(origin.x + (near + r) * u.x, origin.y + (near + r) * u.y);
    if c.len() >= 3 {
        centre = refine_centre(c, centre, r);
    }
    Some((centre, r))
}

/// Gauss-Newton on `sum (|p_i - c| - r)^2` over the centre, from `c0`.
fn refine_centre(c: &[Return], c0: Point, r: f64) -> Point {
    let mut cx = c0.x;
    let mut cy = c0.y;
    for _ in 0..8 {
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for q in c {
            let dx = q.point.x - cx;
            let dy = q.point.y - cy;
            let d = dx.hypot(dy).max(1e-9);
            let e = d - r;
            // d e / d c = -(p - c) / |p - c|
            let jx = -dx / d;
            let jy = -dy / d;
            a11 += jx * jx;
            a12 += jx * jy;
            a22 += jy * jy;
            b1 += jx * e;
            b2 += jy * e;
        }
        let det = a11 * a22 - a12 * a12;
        if det.abs() < 1e-12 {
            break;
        }
        let sx = -(a22 * b1 - a12 * b2) / det;
        let sy = -(-a12 * b1 + a11 * b2) / det;
        cx += sx;
        cy += sy;
        if sx.hypot(sy) < 1e-6 {
            break;
        }
    }
    let out = Point::new(cx, cy);
    // A fit that ran away (a nearly straight cluster) keeps the start.
    if out.distance(c0) > r.max(0.25) {
        c0
    } else {
        out
    }
}

/// `a - b` wrapped to (-pi, pi].
fn angle_diff(a: f64, b: f64) -> f64 {
    let mut d = (a - b) % std::f64::consts::TAU;
    if d > std::f64::consts::PI {
        d -= std::f64::consts::TAU;
    } else if d <= -std::f64::consts::PI {
        d += std::f64::consts::TAU;
    }
    d
}

/// A measurement: a circle's centre with its covariance, and the radius
/// the cluster's extent gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// The centre, world metres.
    pub centre: Point,
    /// The centre's covariance `[xx, xy, yy]`, m^2.
    pub cov: [f64; 3],
    /// The radius of the cluster's extent, metres.
    pub radius: f64,
    /// The variance of `radius`, m^2.
    pub radius_var: f64,
    /// The radius says little (the object is partly hidden).
    pub occluded: bool,
    /// The index of its cluster.
    pub cluster: usize,
}

/// A cluster whose radius is below this share of its track's is a part.
const PART: f64 = 0.7;

/// The centre's deviation across the ray that no beam geometry removes
/// (the disc's edges between beams, returns lost at the edges), metres.
const ACROSS_FLOOR: f64 = 0.01;
/// The along-ray deviation of a partly hidden cluster's centre beyond the
/// range noise, metres (what a fit of part of an arc adds).
const HIDDEN_ALONG: f64 = 0.05;

/// The centre of the circle of radius `r` (its variance `r_var`) seen as
/// cluster `c` from `origin` with beam spacing `spacing`, and the centre's
/// covariance `[xx, xy, yy]`.
///
/// A cluster seen whole (`occluded` false) is measured the way the lidar's
/// errors fall: the centre's bearing is the middle of the cluster's bearing
/// span (the beam angles are exact, so its error is the quantisation of the
/// two edges, `d spacing / sqrt(24)` across the ray), and its range the
/// inverse-variance weighted mean, over the returns on the middle of the
/// disc (lateral offset below 0.8 r), of `rho cos(phi) + sqrt(r^2 - rho^2
/// sin^2(phi))`, the centre's range that return `rho` at bearing offset
/// `phi` gives; its variance is the range noise's over the returns plus the
/// radius's. A partly hidden cluster's span is not centred on the disc: its
/// centre is fitted with radius `r` (Gauss-Newton on the points), half the
/// radius across the ray.
pub fn measure(
    c: &[Return],
    origin: Point,
    spacing: f64,
    r: f64,
    r_var: f64,
    occluded: bool,
    p: &TrackerParams,
) -> Option<(Point, [f64; 3])> {
    let first = c.first()?;
    let last = c.last()?;
    let beta = first.angle + angle_diff(last.angle, first.angle) / 2.0;
    let u = Point::new(beta.cos(), beta.sin());
    let (mut sw, mut swd, mut sw_all) = (0.0, 0.0, 0.0);
    for q in c {
        let w = 1.0 / p.range_sigma(q.range).max(1e-3).powi(2);
        sw_all += w;
        let (sp, cp) = angle_diff(q.angle, beta).sin_cos();
        let lat = q.range * sp;
        if lat.abs() >= 0.8 * r {
            continue;
        }
        sw += w;
        swd += w * (q.range * cp + (r * r - lat * lat).sqrt());
    }
    let (centre, along, across) = if !occluded && sw > 0.0 {
        let d = swd / sw;
        let centre = Point::new(origin.x + d * u.x, origin.y + d * u.y);
        let across = (d * spacing).powi(2) / 24.0 + ACROSS_FLOOR.powi(2);
        (centre, 1.0 / sw + r_var, across)
    } else {
        let (centre, _) = fit_circle(c, origin, spacing, Some(r), p)?;
        let along = 1.0 / sw_all + r_var + HIDDEN_ALONG.powi(2);
        (centre, along, (0.5 * r).powi(2))
    };
    let (cb, sb) = (u.x, u.y);
    let cov = [
        along * cb * cb + across * sb * sb,
        (along - across) * cb * sb,
        along * sb * sb + across * cb * cb,
    ];
    Some((centre, cov))
}

/// A track's estimate at some time: what the navigator and the records see.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackEstimate {
    /// The track's number (unique within an episode).
    pub id: u64,
    /// Centre, world metres.
    pub position: [f64; 2],
    /// Velocity, m/s (0 when the speed is below `still_sigmas` of its
    /// standard deviation and below `still_speed`).
    pub velocity: [f64; 2],
    /// The fitted radius, metres.
    pub radius: f64,
    /// The position covariance `[xx, xy, yy]`, m^2.
    pub cov: [f64; 3],
    /// The velocity covariance `[xx, xy, yy]`, (m/s)^2.
    pub vel_cov: [f64; 3],
    /// The reversal hypothesis: the two ends of the extent the track was
    /// seen to cover moving both ways along it (it may turn back at either).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_back: Option<[[f64; 2]; 2]>,
}

impl TrackEstimate {
    /// The largest position standard deviation (the covariance's largest
    /// eigenvalue's root), metres.
    pub fn sigma(&self) -> f64 {
        let [a, b, c] = self.cov;
        let m = (a + c) / 2.0;
        let d = ((a - c) / 2.0).hypot(b);
        (m + d).max(0.0).sqrt()
    }
}

type M4 = [[f64; 4]; 4];

#[derive(Debug, Clone)]
struct Track {
    id: u64,
    x: [f64; 4],
    p: M4,
    /// Time of the state.
    t: f64,
    radius: f64,
    /// The sum of the inverse variances of the radii averaged into
    /// `radius` (0 while no cluster seen whole measured it).
    radius_w: f64,
    /// Bit k: updated `k` scans ago.
    history: u32,
    scans: u32,
    confirmed: bool,
    last_update: f64,
    /// Updated positions (for the reversal hypothesis), the most recent last.
    seen: Vec<Point>,
    /// The principal axis of `seen`, oriented as when first found.
    axis: Option<Point>,
    signs: (bool, bool),
}

impl Track {
    /// A manoeuvre since the last update: the covariance grown as if the
    /// velocity had had a further deviation `speed_std` (each axis) since
    /// then, the position by that times the time since.
    fn manoeuvre(&mut self, t: f64, speed_std: f64) {
        let v2 = speed_std * speed_std;
        let dt = (t - self.last_update).max(0.0);
        for k in 0..2 {
            self.p[k][k] += v2 * dt * dt;
            self.p[k][k + 2] += v2 * dt;
            self.p[k + 2][k] += v2 * dt;
            self.p[k + 2][k + 2] += v2;
        }
    }

    fn predict(&mut self, t: f64, q: f64) {
        let dt = t - self.t;
        if dt <= 0.0 {
            return;
        }
        let x = &mut self.x;
        x[0] += dt * x[2];
        x[1] += dt * x[3];
        // P = F P F^T + Q, F = [[I, dt I], [0, I]].
        let p = self.p;
        let mut n = p;
        // (F P): rows 0 and 1 gain dt times rows 2 and 3.
        for i in 0..2 {
            for j in 0..4 {
                n[i][j] = p[i][j] + dt * p[i + 2][j];
            }
        }
        // (F P) F^T: columns 0 and 1 gain dt times columns 2 and 3.
        let fp = n;
        for row in n.iter_mut().zip(fp.iter()) {
            let (out, inp) = row;
            for j in 0..2 {
                out[j] = inp[j] + dt * inp[j + 2];
            }
        }
        let (d3, d2, d1) = (dt * dt * dt / 3.0, dt * dt / 2.0, dt);
        for k in 0..2 {
            n[k][k] += q * d3;
            n[k][k + 2] += q * d2;
            n[k + 2][k] += q * d2;
            n[k + 2][k + 2] += q * d1;
        }
        self.p = n;
        self.t = t;
    }

    /// The innovation of `z` and its covariance's inverse.
    fn innovation(&self, z: Point, r: [f64; 3]) -> ([f64; 2], [[f64; 2]; 2]) {
        let y = [z.x - self.x[0], z.y - self.x[1]];
        let s = [
            [self.p[0][0] + r[0], self.p[0][1] + r[1]],
            [self.p[1][0] + r[1], self.p[1][1] + r[2]],
        ];
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let inv = [
            [s[1][1] / det, -s[0][1] / det],
            [-s[1][0] / det, s[0][0] / det],
        ];
        (y, inv)
    }

    fn mahalanobis(&self, z: Point, r: [f64; 3]) -> f64 {
        let (y, si) = self.innovation(z, r);
        y[0] * (si[0][0] * y[0] + si[0][1] * y[1]) + y[1] * (si[1][0] * y[0] + si[1][1] * y[1])
    }

    fn update(&mut self, z: Point, r: [f64; 3]) {
        let (y, si) = self.innovation(z, r);
        // K = P H^T S^-1 (4 x 2).
        let mut k = [[0.0; 2]; 4];
        for (i, row) in k.iter_mut().enumerate() {
            for (j, kij) in row.iter_mut().enumerate() {
                *kij = self.p[i][0] * si[0][j] + self.p[i][1] * si[1][j];
            }
        }
        for (i, row) in k.iter().enumerate() {
            self.x[i] += row[0] * y[0] + row[1] * y[1];
        }
        // P = (I - K H) P.
        let p = self.p;
        for (out, (row, ki)) in self.p.iter_mut().zip(p.iter().zip(k.iter())) {
            for (j, v) in out.iter_mut().enumerate() {
                *v = row[j] - ki[0] * p[0][j] - ki[1] * p[1][j];
            }
        }
        for i in 0..4 {
            for j in 0..i {
                let m = (self.p[i][j] + self.p[j][i]) / 2.0;
                self.p[i][j] = m;
                self.p[j][i] = m;
            }
        }
    }

    fn estimate(&self, t: f64, q: f64, params: &TrackerParams) -> TrackEstimate {
        let mut tr = self.clone();
        tr.predict(t, q);
        let (vx, vy) = (tr.x[2], tr.x[3]);
        let vel_cov = [tr.p[2][2], tr.p[2][3], tr.p[3][3]];
        let speed = vx.hypot(vy);
        let var_along = if speed > 0.0 {
            (vx * vx * vel_cov[0] + 2.0 * vx * vy * vel_cov[1] + vy * vy * vel_cov[2])
                / (speed * speed)
        } else {
            vel_cov[0].max(vel_cov[2])
        };
        let still = speed
            < params
                .still_speed
                .min(params.still_sigmas * var_along.max(0.0).sqrt());
        TrackEstimate {
            id: self.id,
            position: [tr.x[0], tr.x[1]],
            velocity: if still { [0.0, 0.0] } else { [vx, vy] },
            radius: self.radius,
            cov: [tr.p[0][0], tr.p[0][1], tr.p[1][1]],
            vel_cov,
            turn_back: self.turn_back(),
        }
    }

    /// The extent seen, along the principal axis of the updated positions,
    /// once the track was seen moving both ways along it.
    fn turn_back(&self) -> Option<[[f64; 2]; 2]> {
        if !(self.signs.0 && self.signs.1) {
            return None;
        }
        let (axis, mean) = principal_axis(&self.seen)?;
        let proj = |p: &Point| (p.x - mean.x) * axis.x + (p.y - mean.y) * axis.y;
        let lo = self.seen.iter().map(proj).fold(f64::INFINITY, f64::min);
        let hi = self.seen.iter().map(proj).fold(f64::NEG_INFINITY, f64::max);
        Some([
            [mean.x + lo * axis.x, mean.y + lo * axis.y],
            [mean.x + hi * axis.x, mean.y + hi * axis.y],
        ])
    }

    fn note_motion(&mut self, params: &TrackerParams) {
        self.seen.push(Point::new(self.x[0], self.x[1]));
        if self.seen.len() > MAX_SEEN {
            self.seen.remove(0);
        }
        let Some((mut axis, _)) = principal_axis(&self.seen) else {
            return;
        };
        // The axis's sign is arbitrary: keep it pointing as it first did.
        match self.axis {
            Some(a) if a.x * axis.x + a.y * axis.y < 0.0 => {
                axis = Point::new(-axis.x, -axis.y);
            }
            Some(_) => {}
            None => self.axis = Some(axis),
        }
        self.axis = Some(axis);
        let along = self.x[2] * axis.x + self.x[3] * axis.y;
        // Only a velocity known well enough counts.
        let var = self.p[2][2].max(self.p[3][3]);
        if along.abs() > params.reversal_speed && along.abs() > 2.0 * var.sqrt() {
            if along > 0.0 {
                self.signs.0 = true;
            } else {
                self.signs.1 = true;
            }
        }
    }
}

/// The updated positions a track keeps for its reversal hypothesis.
const MAX_SEEN: usize = 200;

/// The principal axis (unit) and mean of `pts`, when they spread over at
/// least 0.3 m along it.
fn principal_axis(pts: &[Point]) -> Option<(Point, Point)> {
    if pts.len() < 3 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.x).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.y).sum::<f64>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in pts {
        sxx += (p.x - mx) * (p.x - mx);
        sxy += (p.x - mx) * (p.y - my);
        syy += (p.y - my) * (p.y - my);
    }
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let axis = Point::new(theta.cos(), theta.sin());
    let spread = pts
        .iter()
        .map(|p| (p.x - mx) * axis.x + (p.y - my) * axis.y)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    (spread.1 - spread.0 >= 0.3).then_some((axis, Point::new(mx, my)))
}

/// The multi-target tracker.
#[derive(Debug, Clone, Default)]
pub struct MultiTracker {
    /// Its parameters.
    pub params: TrackerParams,
    tracks: Vec<Track>,
    next_id: u64,
}

impl MultiTracker {
    /// A tracker with `params` and no tracks.
    pub fn new(params: TrackerParams) -> Self {
        MultiTracker {
            params,
            tracks: Vec::new(),
            next_id: 1,
        }
    }

    /// The number of tracks, tentative ones included.
    pub fn len(&self) -> usize {
        self.tracks.len()
    }

    /// True without tracks.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// One scan's clusters at time `t` from `origin` (beam spacing
    /// `spacing`): predict, fit, associate, update, start, confirm and
    /// delete tracks.
    pub fn update(&mut self, t: f64, origin: Point, spacing: f64, clusters: &[Cluster]) {
        let p = self.params;
        let q = p.accel_std * p.accel_std;
        for tr in &mut self.tracks {
            tr.predict(t, q);
        }
        let measurements = measurements(clusters, origin, spacing, &p);
        let pairs = self.gated_pairs(t, &measurements);
        let meas_used = self.associate(t, origin, spacing, clusters, &measurements, &pairs);
        self.start_tracks(t, &measurements, &meas_used);
        self.confirm_and_delete(t);
    }

    /// The gated pairs (distance, track, measurement, turned), nearest
    /// first.
    fn gated_pairs(&self, t: f64, measurements: &[Measurement]) -> Vec<(f64, usize, usize, bool)> {
        let p = self.params;
        // Gated global nearest neighbour.
        // A confirmed track outside the gate may have turned since its last
        // update: it is gated again as if its velocity had been unknown
        // (`birth_speed_std`) since then, after every pair within the gate,
        // against the clusters seen whole (a part, at the edge of the range
        // or behind something, would make up a turn).
        let mut pairs: Vec<(f64, usize, usize, bool)> = Vec::new();
        for (i, tr) in self.tracks.iter().enumerate() {
            let mut turned = tr.clone();
            turned.manoeuvre(t, p.birth_speed_std);
            for (j, m) in measurements.iter().enumerate() {
                let d2 = tr.mahalanobis(m.centre, m.cov);
                if d2 <= p.gate {
                    pairs.push((d2, i, j, false));
                } else if tr.confirmed && !m.occluded {
                    let d2 = turned.mahalanobis(m.centre, m.cov);
                    if d2 <= p.gate {
                        pairs.push((p.gate + d2, i, j, true));
                    }
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        pairs
    }

    /// Global nearest neighbour over `pairs`: each track and measurement
    /// in one pair at most, the track updated with its measurement. The
    /// measurements used.
    fn associate(
        &mut self,
        t: f64,
        origin: Point,
        spacing: f64,
        clusters: &[Cluster],
        measurements: &[Measurement],
        pairs: &[(f64, usize, usize, bool)],
    ) -> Vec<bool> {
        let p = self.params;
        let mut track_used = vec![false; self.tracks.len()];
        let mut meas_used = vec![false; measurements.len()];
        for &(d2, i, j, turned) in pairs {
            if track_used[i] || meas_used[j] {
                continue;
            }
            track_used[i] = true;
            meas_used[j] = true;
            let m = measurements[j];
            let tr = &mut self.tracks[i];
            // A cluster much narrower than the track is part of it (an end
            // lost in noise or behind something the test did not see).
            let partial = m.occluded || (tr.radius_w > 0.0 && m.radius < PART * tr.radius);
            // The track's radius, averaged over the clusters seen whole,
            // is better than one cluster's extent.
            if !partial {
                let w = 1.0 / m.radius_var;
                tr.radius = (tr.radius * tr.radius_w + m.radius * w) / (tr.radius_w + w);
                tr.radius_w += w;
            }
            let (mut z, mut r) = (m.centre, m.cov);
            if tr.radius_w > 0.0
                && let Some(again) = measure(
                    &clusters[m.cluster].returns,
                    origin,
                    spacing,
                    tr.radius,
                    1.0 / tr.radius_w,
                    partial,
                    &p,
                )
            {
                (z, r) = again;
            }
            if turned || d2 > p.manoeuvre {
                tr.manoeuvre(t, p.birth_speed_std);
            }
            tr.update(z, r);
            tr.last_update = t;
            tr.history |= 1;
            tr.note_motion(&p);
        }
        meas_used
    }

    /// A tentative track for every measurement no track took.
    fn start_tracks(&mut self, t: f64, measurements: &[Measurement], meas_used: &[bool]) {
        let p = self.params;
        for (j, m) in measurements.iter().enumerate() {
            if meas_used[j] {
                continue;
            }
            let v2 = p.birth_speed_std * p.birth_speed_std;
            let mut pm = [[0.0; 4]; 4];
            pm[0][0] = m.cov[0];
            pm[0][1] = m.cov[1];
            pm[1][0] = m.cov[1];
            pm[1][1] = m.cov[2];
            pm[2][2] = v2;
            pm[3][3] = v2;
            self.tracks.push(Track {
                id: self.next_id,
                x: [m.centre.x, m.centre.y, 0.0, 0.0],
                p: pm,
                t,
                radius: m.radius,
                radius_w: if m.occluded { 0.0 } else { 1.0 / m.radius_var },
                history: 1,
                scans: 0,
                confirmed: false,
                last_update: t,
                seen: vec![m.centre],
                axis: None,
                signs: (false, false),
            });
            self.next_id += 1;
        }
    }

    /// Confirms the tracks with M hits of the last N scans and deletes
    /// those that coasted too long or can no longer be confirmed.
    fn confirm_and_delete(&mut self, t: f64) {
        let p = self.params;
        let window = (1u32 << p.confirm_n) - 1;
        self.tracks.retain_mut(|tr| {
            tr.scans += 1;
            let hits = (tr.history & window).count_ones();
            if !tr.confirmed && hits >= p.confirm_m {
                tr.confirmed = true;
            }
            let keep = if tr.confirmed {
                t - tr.last_update <= p.coast_s
            } else {
                // Can it still reach M of the last N?
                let seen = tr.scans.min(p.confirm_n);
                hits + (p.confirm_n - seen) >= p.confirm_m
            };
            tr.history <<= 1;
            keep
        });
    }

    /// The confirmed tracks that stand, each as its last updated position
    /// and its radius: slower than `spread` per second, their last `scans`
    /// updated positions within `spread` of their mean.
    pub fn standing(&self, scans: usize, spread: f64) -> Vec<(Point, f64)> {
        let scans = scans.max(1);
        self.tracks
            .iter()
            .filter(|tr| tr.confirmed && tr.seen.len() >= scans && tr.x[2].hypot(tr.x[3]) < spread)
            .filter_map(|tr| {
                let last = &tr.seen[tr.seen.len() - scans..];
                let k = last.len() as f64;
                let mean = Point::new(
                    last.iter().map(|q| q.x).sum::<f64>() / k,
                    last.iter().map(|q| q.y).sum::<f64>() / k,
                );
                let at = last[last.len() - 1];
                last.iter()
                    .all(|q| q.distance(mean) <= spread)
                    .then_some((at, tr.radius))
            })
            .collect()
    }

    /// The confirmed tracks predicted to time `t`.
    pub fn estimates(&self, t: f64) -> Vec<TrackEstimate> {
        let q = self.params.accel_std * self.params.accel_std;
        self.tracks
            .iter()
            .filter(|tr| tr.confirmed)
            .map(|tr| tr.estimate(t, q, &self.params))
            .collect()
    }
}

/// The circle fits of the clusters with at least `min_points` returns.
fn measurements(
    clusters: &[Cluster],
    origin: Point,
    spacing: f64,
    p: &TrackerParams,
) -> Vec<Measurement> {
    let p = *p;
    clusters
        .iter()
        .enumerate()
        .filter(|(_, c)| c.returns.len() >= p.min_points)
        .filter_map(|(k, c)| {
            let (free, radius) = fit_circle(&c.returns, origin, spacing, None, &p)?;
            // The extent's radius: its error grows with the range (the
            // edges' returns are the noisiest and the first lost).
            let near = free.distance(origin) - radius;
            let mut radius_var = p.range_sigma(near).powi(2) + (near * spacing / 2.0).powi(2);
            // A partly hidden cluster's extent is only a lower bound on the
            // radius (a mover coming out from behind a wall shows a growing
            // arc): the radius may be anything up to `max_radius`, and so
            // may the centre's range beyond the arc. A track seen whole
            // measures it with its own radius instead (`associate`).
            if c.occluded {
                radius_var += ((p.max_radius - radius).max(0.0) / 2.0).powi(2);
            }
            let (centre, cov) = measure(
                &c.returns, origin, spacing, radius, radius_var, c.occluded, &p,
            )?;
            Some(Measurement {
                centre,
                cov,
                radius,
                radius_var,
                occluded: c.occluded,
                cluster: k,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The returns of a disc seen from `origin` with 1-degree beams, exact.
    fn arc(origin: Point, centre: Point, r: f64) -> Vec<Return> {
        let disc = super::super::lidar::Disc { centre, radius: r };
        (0..360)
            .filter_map(|i| {
                let angle = -std::f64::consts::PI + (i as f64).to_radians();
                let dir = Point::new(angle.cos(), angle.sin());
                let t = super::super::lidar::cast_disc(origin, dir, &disc)?;
                Some(Return {
                    beam: i,
                    angle,
                    range: t,
                    point: Point::new(origin.x + t * dir.x, origin.y + t * dir.y),
                })
            })
            .collect()
    }

    #[test]
    fn a_disc_is_fitted_within_centimetres() {
        let o = Point::new(0.0, 0.0);
        for (c, r) in [
            (Point::new(2.0, 0.3), 0.5),
            (Point::new(-1.0, 2.5), 0.3),
            (Point::new(3.0, -1.0), 0.5),
        ] {
            let ret = arc(o, c, r);
            let cl = cluster(&ret, &ret, true, 0.35, |_| 0.0, 10.0);
            assert_eq!(cl.len(), 1);
            let (fc, fr) = fit_circle(
                &cl[0].returns,
                o,
                1f64.to_radians(),
                None,
                &TrackerParams::default(),
            )
            .unwrap();
            assert!(fc.distance(c) < 0.06, "{fc:?} vs {c:?}");
            assert!((fr - r).abs() < 0.06, "{fr} vs {r}");
        }
    }

    #[test]
    fn a_mover_is_confirmed_and_its_velocity_estimated() {
        let o = Point::new(0.0, 0.0);
        let mut mt = MultiTracker::new(TrackerParams::default());
        let v = Point::new(0.0, 0.5);
        for k in 0..25 {
            let t = k as f64 * 0.2;
            let c = Point::new(2.0, -1.0 + v.y * t);
            let ret = arc(o, c, 0.5);
            let cl = cluster(&ret, &ret, true, 0.35, |_| 0.0, 10.0);
            mt.update(t, o, 1f64.to_radians(), &cl);
            let est = mt.estimates(t);
            if k < 2 {
                assert!(est.is_empty(), "confirmed after {} scans", k + 1);
            }
            if k >= 15 {
                assert_eq!(est.len(), 1);
                let e = est[0];
                assert!(
                    Point::new(e.position[0], e.position[1]).distance(c) < 0.08,
                    "{e:?}"
                );
                assert!((e.velocity[1] - 0.5).abs() < 0.1, "{e:?}");
                assert!(e.velocity[0].abs() < 0.1, "{e:?}");
            }
        }
        // Gone from view: deleted after the coast time.
        for k in 25..40 {
            mt.update(k as f64 * 0.2, o, 1f64.to_radians(), &[]);
        }
        assert!(mt.estimates(8.0).is_empty());
        assert!(mt.is_empty());
    }

    #[test]
    fn a_patrol_gets_a_reversal_hypothesis() {
        let o = Point::new(0.0, 0.0);
        let mut mt = MultiTracker::new(TrackerParams::default());
        let mut last = None;
        for k in 0..80 {
            let t = k as f64 * 0.2;
            // Patrol y in [-1, 1] at 0.5 m/s: a turn every 4 s.
            let s = (0.5 * t) % 4.0;
            let y = if s <= 2.0 { -1.0 + s } else { 3.0 - s };
            let ret = arc(o, Point::new(2.5, y), 0.4);
            mt.update(
                t,
                o,
                1f64.to_radians(),
                &cluster(&ret, &ret, true, 0.35, |_| 0.0, 10.0),
            );
            last = mt.estimates(t).first().copied();
            if k == 15 {
                assert!(last.is_some_and(|e| e.turn_back.is_none()), "{last:?}");
            }
        }
        let ends = last
            .and_then(|e| e.turn_back)
            .expect("a reversal hypothesis");
        let ys = [ends[0][1].min(ends[1][1]), ends[0][1].max(ends[1][1])];
        assert!(
            (ys[0] + 1.0).abs() < 0.3 && (ys[1] - 1.0).abs() < 0.3,
            "{ends:?}"
        );
    }

    #[test]
    fn a_mover_coming_into_range_gets_its_velocity() {
        // The sensor drives at 0.8 m/s toward a 0.5 m mover that crosses
        // its path at 0.5 m/s, 3.9 m ahead, beyond a 3.5 m range: at first
        // only the middle of the mover's near face is within range, and
        // the arc grows as the sensor nears. Its extent is not the
        // mover's radius: taken as one, the centre seemed to recede as the
        // arc grew (RMSE 0.22 m/s, 0.51 at confirmation; 0.16 and 0.32
        // with the radius's deviation up to `max_radius`).
        let range_max = 3.5;
        let v = Point::new(0.0, 0.5);
        let mut mt = MultiTracker::new(TrackerParams::default());
        let (mut se, mut n, mut worst) = (0.0, 0, 0.0_f64);
        for k in 0..12 {
            let t = k as f64 * 0.2;
            let o = Point::new(0.8 * t, 0.0);
            let mover = Point::new(3.9, -0.3 + v.y * t);
            let ret: Vec<Return> = arc(o, mover, 0.5)
                .into_iter()
                .filter(|r| r.range <= range_max)
                .collect();
            let cl = cluster(&ret, &ret, true, 0.35, |_| 0.0, range_max);
            mt.update(t, o, 1f64.to_radians(), &cl);
            for e in mt.estimates(t) {
                let err = (e.velocity[0] - v.x).hypot(e.velocity[1] - v.y);
                se += err * err;
                n += 1;
                worst = worst.max(err);
            }
        }
        let rmse = (se / f64::from(n)).sqrt();
        assert!(rmse < 0.18, "velocity RMSE {rmse:.2} m/s, worst {worst:.2}");
    }

    #[test]
    fn a_wide_cluster_is_structure() {
        let pts: Vec<Return> = (0..30)
            .map(|i| {
                let y = -1.5 + 0.1 * i as f64;
                let p = Point::new(2.0, y);
                Return {
                    beam: i,
                    angle: y.atan2(2.0),
                    range: p.x.hypot(p.y),
                    point: p,
                }
            })
            .collect();
        let cl = cluster(&pts, &pts, false, 0.35, |_| 0.0, 10.0);
        assert_eq!(cl.len(), 1);
        let fit = fit_circle(
            &cl[0].returns,
            Point::new(0.0, 0.0),
            0.05,
            None,
            &TrackerParams::default(),
        );
        assert!(fit.is_none());
    }
}
