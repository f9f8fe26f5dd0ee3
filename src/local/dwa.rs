//! The dynamic window approach (Fox, Burgard and Thrun 1997), Section 3.1 of
//! the paper: Eq. 9-11 (the unicycle rollout), Eq. 12 (`V_s`), Eq. 13 (`V_d`),
//! Eq. 14 (`V_a`), Eq. 15 (`V_r = V_s ∩ V_d ∩ V_a`) and Eq. 16 (the score J).
//!
//! One control cycle ([`Dwa::evaluate`]):
//!
//! 1. The window `V_s ∩ V_d` ([`DynamicWindow::of`]) is sampled on a grid of
//!    `v_resolution` x `yaw_rate_resolution`, both edges included.
//! 2. Each sample `(v, omega)` is rolled out with Eq. 9-11 over `predict_time`
//!    at step `rollout_dt` (default the control period) against the known
//!    map's distance field and the sensed obstacles (static, or moving with
//!    their current velocity: [`ObstaclePrediction`]).
//! 3. `V_a` (Eq. 14) decides [`Sample::admissible`]:
//!    `|v| <= sqrt(2 dist a_max)` and `|omega| <= sqrt(2 dist b_max)`, with
//!    `dist` read as [`AdmissibleDistance`].
//! 4. Over the admissible samples the terms heading, clearance and velocity
//!    are normalised ([`Normalisation`]) and `J = mu heading + eta clearance +
//!    lambda velocity` (Eq. 16) is maximised.
//!
//! The raw terms of a sample: `heading = pi - |angle from the end pose's heading
//! to the bearing of the local goal from the end position|` (radians, pi when
//! the rollout passes within `goal_reach_radius` of the local goal);
//! `clearance` = the smallest distance from the robot disc (inflated by
//! `safety_margin`) to an obstacle along the rollout, capped at
//! `clearance_cap` and 0 once it meets one; `velocity = v - robot.min_speed`
//! (a constant shift that keeps the term non-negative).

use crate::grid::Point;
use crate::grid::distance::DistanceField;
use crate::local::dwa_params::{
    AdmissibleDistance, BrakingCheck, Normalisation, ObstaclePrediction,
};
use crate::local::tracker::stop_need;
use crate::local::{DwaParams, LocalContext, LocalPlanner, RobotState, wrap_angle};
pub use crate::model::DynamicWindow;
use crate::model::RobotSpec;

/// Most samples evaluated in one cycle; a finer resolution is coarsened to fit.
pub const MAX_SAMPLES: usize = 250_000;

/// One sampled command and its rollout's terms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Linear speed, m/s.
    pub v: f64,
    /// Yaw rate, rad/s.
    pub omega: f64,
    /// Raw heading term, radians in `[0, pi]` (pi = facing the local goal).
    pub heading: f64,
    /// Raw clearance term, metres in `[0, clearance_cap]`.
    pub clearance: f64,
    /// Raw velocity term, `v - robot.min_speed`, m/s.
    pub velocity: f64,
    /// The smallest clearance along the rollout, unclamped: negative (the
    /// depth at the first contact) when it meets an obstacle.
    pub margin: f64,
    /// `dist(v, omega)` of Eq. 14 as read by [`AdmissibleDistance`], metres (may be infinite).
    pub dist: f64,
    /// J of Eq. 16 over the normalised terms; `-inf` when not admissible.
    pub score: f64,
    /// In `V_a` (Eq. 14).
    pub admissible: bool,
}

/// The result of one DWA cycle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evaluation {
    /// The window `V_s ∩ V_d` that was sampled.
    pub window: DynamicWindow,
    /// Every sample, `v` ascending then `omega` ascending.
    pub samples: Vec<Sample>,
    /// Index of the admissible sample with the highest J (ties: the first).
    pub best: Option<usize>,
}

/// Reusable buffers for [`Dwa::evaluate_with`]: sensed obstacles laid out by
/// coordinate, so the rollout's inner loop is branch-free.
#[derive(Debug, Clone, Default)]
pub struct DwaScratch {
    ox: Vec<f64>,
    oy: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    reach: Vec<f64>,
    uniform: bool,
    vs: Vec<f64>,
    ws: Vec<f64>,
}

/// The dynamic window approach as a local planner.
#[derive(Debug, Clone, Default)]
pub struct Dwa {
    /// Sampling and scoring parameters.
    pub params: DwaParams,
    scratch: DwaScratch,
    eval: Evaluation,
    stopped_cycles: usize,
    turn_sign: f64,
    /// Robot positions at the last calls of consecutive cycles (stuck rule).
    history: std::collections::VecDeque<crate::grid::Point>,
    last_t: f64,
    escape_left: usize,
}

/// Values along an axis of the window: `lo, lo + res, ...` up to `hi`, and `hi`
/// itself when `include_max` and the resolution does not reach it exactly.
fn axis(lo: f64, hi: f64, res: f64, include_max: bool, cap: usize, out: &mut Vec<f64>) {
    out.clear();
    let width = hi - lo;
    if width.is_nan() || width <= 0.0 {
        out.push(lo);
        return;
    }
    let mut res = res;
    if width / res > cap as f64 {
        res = width / cap as f64;
    }
    let eps = 1e-9 * res;
    let mut k = 0usize;
    loop {
        let value = lo + k as f64 * res;
        // `include_max`: every grid value up to `hi`, then `hi` itself;
        // otherwise the values strictly below `hi` (numpy.arange).
        if (include_max && value > hi + eps) || (!include_max && value >= hi - eps) {
            break;
        }
        out.push(value.min(hi));
        k += 1;
    }
    let last = out.last().copied().unwrap_or(lo);
    if include_max && hi - last > eps {
        out.push(hi);
    }
}

impl Dwa {
    /// A DWA with the given parameters.
    pub fn new(params: DwaParams) -> Self {
        Dwa {
            params,
            ..Dwa::default()
        }
    }

    /// One DWA cycle (allocating): the window, every sample and the best one.
    pub fn evaluate(&self, ctx: &LocalContext) -> Evaluation {
        let mut scratch = DwaScratch::default();
        let mut out = Evaluation::default();
        self.evaluate_with(ctx, &mut scratch, &mut out);
        out
    }

    /// One DWA cycle into reusable buffers (no allocation once they have grown).
    pub fn evaluate_with(
        &self,
        ctx: &LocalContext,
        scratch: &mut DwaScratch,
        out: &mut Evaluation,
    ) {
        let p = &self.params;
        let robot = ctx.robot;
        let s = ctx.state;
        let window = DynamicWindow::of(robot, s.v, s.omega, ctx.dt);
        out.window = window;
        out.samples.clear();
        out.best = None;

        let per_axis = (MAX_SAMPLES as f64).sqrt() as usize;
        axis(
            window.v_min,
            window.v_max,
            p.v_resolution,
            p.include_window_max,
            per_axis,
            &mut scratch.vs,
        );
        axis(
            window.omega_min,
            window.omega_max,
            p.yaw_rate_resolution,
            p.include_window_max,
            per_axis,
            &mut scratch.ws,
        );

        let h = p.rollout_dt.unwrap_or(ctx.dt).max(1e-6);
        let steps = ((p.predict_time / h).round() as usize).clamp(1, 100_000);
        let horizon = steps as f64 * h;
        let inflate = robot.radius + p.safety_margin;
        let max_speed = robot.max_speed.abs().max(robot.min_speed.abs());
        let reach_len = max_speed * horizon;

        // Obstacles that can come within clearance_cap of any rollout.
        scratch.ox.clear();
        scratch.oy.clear();
        scratch.vx.clear();
        scratch.vy.clear();
        scratch.reach.clear();
        let moving = p.prediction == ObstaclePrediction::ConstantVelocity;
        let origin = s.position();
        for o in ctx.sensed {
            let (vx, vy) = if moving {
                (o.velocity.x, o.velocity.y)
            } else {
                (0.0, 0.0)
            };
            let drift = vx.hypot(vy) * horizon;
            let r = o.radius + inflate;
            let gap = o.position.distance(origin) - r - reach_len - drift;
            if gap.is_nan() || gap <= p.clearance_cap {
                scratch.ox.push(o.position.x);
                scratch.oy.push(o.position.y);
                scratch.vx.push(vx);
                scratch.vy.push(vy);
                scratch.reach.push(r);
            }
        }
        scratch.uniform = scratch
            .reach
            .first()
            .is_some_and(|&r0| scratch.reach.iter().all(|&r| r == r0));
        let cap = p.clearance_cap;
        // The known map: skipped when every rollout stays farther than the cap
        // from it (the true distance is 1-Lipschitz; the bilinear start value
        // may exceed it by 0.354 cells).
        let field: &DistanceField = ctx.field;
        let map = MapProbe::new(field, ctx.grid);
        let spare = field.clearance(origin) - 0.36 * ctx.grid.resolution() - reach_len - inflate;
        let use_map = spare.is_nan() || spare <= p.clearance_cap;
        let probe = use_map.then_some(&map);

        // A robot already inside the margin may still move away: a point only
        // "meets" an obstacle when it is worse than where the robot starts.
        let start_clear = clearance_at(probe, scratch, origin.x, origin.y, 0.0, inflate, cap);
        let threshold = start_clear.min(0.0) - 1e-9;

        // The braking check of `BrakingCheck::Moving`, when a sensed
        // obstacle moves: one control period at the sample, then braking.
        let check_braking = p.braking_check == BrakingCheck::Moving
            && scratch
                .vx
                .iter()
                .zip(&scratch.vy)
                .any(|(&vx, &vy)| vx != 0.0 || vy != 0.0);
        let first_steps = ((ctx.dt / h).round() as usize).max(1);
        let braking = Braking {
            h,
            first_steps,
            accel: robot.max_accel,
        };

        let goal = ctx.local_goal;
        let reach2 = p.goal_reach_radius * p.goal_reach_radius;
        let (c0, s0) = (s.theta.cos(), s.theta.sin());
        for &v in &scratch.vs {
            for &w in &scratch.ws {
                let (cr, sr) = ((w * h).cos(), (w * h).sin());
                let (mut x, mut y, mut c, mut sn) = (s.x, s.y, c0, s0);
                let mut min_clear = f64::INFINITY;
                let mut arc = 0.0;
                let mut hit_arc = f64::INFINITY;
                let mut reached = false;
                let mut end_clear = f64::INFINITY;
                let mut margin = f64::INFINITY;
                let step_len = v.abs() * h;
                for k in 1..=steps {
                    // Eq. 9-11: position with the old heading, then the heading.
                    x += v * c * h;
                    y += v * sn * h;
                    let nc = c * cr - sn * sr;
                    sn = sn * cr + c * sr;
                    c = nc;
                    let cl = clearance_at(probe, scratch, x, y, k as f64 * h, inflate, cap);
                    if cl < threshold {
                        hit_arc = arc;
                        margin = cl;
                        min_clear = 0.0;
                        break;
                    }
                    arc += step_len;
                    end_clear = cl;
                    if cl < min_clear {
                        min_clear = cl;
                    }
                    let (gx, gy) = (goal.x - x, goal.y - y);
                    if gx * gx + gy * gy <= reach2 {
                        reached = true;
                    }
                }
                let heading = if reached {
                    std::f64::consts::PI
                } else {
                    let end_theta = s.theta + w * horizon;
                    let bearing = (goal.y - y).atan2(goal.x - x);
                    std::f64::consts::PI - wrap_angle(bearing - end_theta).abs()
                };
                let clearance = min_clear.clamp(0.0, p.clearance_cap);
                let dist = match p.admissible_distance {
                    // No contact within the horizon: the arc plus the
                    // clearance left at its end is free whichever way the
                    // robot continues.
                    AdmissibleDistance::ArcToCollision if hit_arc.is_infinite() => {
                        arc + end_clear.clamp(0.0, p.clearance_cap)
                    }
                    AdmissibleDistance::ArcToCollision => hit_arc,
                    AdmissibleDistance::MinClearance => clearance,
                };
                // Eq. 14: the robot can stop before dist.
                // A disc turning in place does not move: the yaw half of
                // Eq. 14 (stop turning before `dist`) does not apply to it,
                // only that nothing comes to meet it.
                let in_place = v == 0.0 && hit_arc.is_infinite();
                let mut admissible = v.abs() <= (2.0 * dist * robot.max_accel).sqrt()
                    && (in_place || w.abs() <= (2.0 * dist * robot.max_yaw_accel).sqrt());
                if admissible && check_braking {
                    admissible =
                        !braking.meets_mover(scratch, (s.x, s.y, c0, s0), (v, w), threshold);
                }
                out.samples.push(Sample {
                    v,
                    omega: w,
                    heading,
                    clearance,
                    velocity: v - robot.min_speed,
                    margin: margin.min(min_clear),
                    dist,
                    score: f64::NEG_INFINITY,
                    admissible,
                });
            }
        }
        score(p, out);
    }
}

/// How a robot brakes from a sample in the braking checks: `first_steps`
/// steps of `h` seconds at the sample, then braking at `accel` with the
/// sample's curvature kept (so it stays on the sample's arc), until it is at
/// rest (at most 10,000 steps).
#[derive(Debug, Clone, Copy)]
struct Braking {
    h: f64,
    first_steps: usize,
    accel: f64,
}

impl Braking {
    /// One control period `dt` at the sample, then the hardest braking of
    /// `robot`, in steps of `dt`.
    fn after_one_period(robot: &RobotSpec, dt: f64) -> Self {
        Braking {
            h: dt,
            first_steps: 1,
            accel: robot.max_accel,
        }
    }

    /// Follows the robot braking from the sample `(v, w)`, starting at
    /// `start` (x, y, cos and sin of the heading): calls `meets(x, y, tau)`
    /// at each step's end (`tau` seconds from now) and returns true at the
    /// first call that does.
    fn path_any(
        &self,
        start: (f64, f64, f64, f64),
        sample: (f64, f64),
        mut meets: impl FnMut(f64, f64, f64) -> bool,
    ) -> bool {
        let (mut x, mut y, mut c, mut sn) = start;
        let (v0, w0) = sample;
        if v0 == 0.0 {
            // Turning in place: the disc does not move.
            return false;
        }
        let (h, kappa) = (self.h, w0 / v0);
        let (mut v, mut w) = (v0, w0);
        let stop = (v0.abs() / (self.accel * h)).ceil();
        let steps = (self.first_steps as f64 + stop + 1.0).min(10_000.0) as usize;
        for k in 1..=steps {
            if k > self.first_steps {
                v = (v.abs() - self.accel * h).max(0.0) * v0.signum();
                w = kappa * v;
                if v == 0.0 {
                    return false;
                }
            }
            // Eq. 9-11: position with the old heading, then the heading.
            x += v * c * h;
            y += v * sn * h;
            let (cr, sr) = ((w * h).cos(), (w * h).sin());
            let nc = c * cr - sn * sr;
            sn = sn * cr + c * sr;
            c = nc;
            if meets(x, y, k as f64 * h) {
                return true;
            }
        }
        false
    }

    /// [`BrakingCheck::Moving`]: whether the robot braking from the sample
    /// comes closer than `threshold` to a sensed obstacle of `o` (each at
    /// its predicted position) before it is at rest; whatever comes after is
    /// not its doing. The known map is left to Eq. 14: the braking keeps to
    /// the sample's arc, which the rollout has checked up to `dist`.
    fn meets_mover(
        &self,
        o: &DwaScratch,
        start: (f64, f64, f64, f64),
        sample: (f64, f64),
        threshold: f64,
    ) -> bool {
        self.path_any(start, sample, |x, y, tau| {
            clearance_at(None, o, x, y, tau, 0.0, 1.0) < threshold
        })
    }

    /// Whether the robot braking from `sample` at `state` comes closer to
    /// the known map than `need` (centre to wall) before it is at rest.
    fn meets_map(
        &self,
        state: &RobotState,
        sample: (f64, f64),
        field: &DistanceField,
        need: f64,
    ) -> bool {
        let start = (state.x, state.y, state.theta.cos(), state.theta.sin());
        self.path_any(start, sample, |x, y, _| {
            field.clearance_exact(Point::new(x, y)) < need
        })
    }
}

/// Known-map clearance for rollouts. The field's bilinear value can exceed
/// the true distance (by up to 0.354 cells near corners), which would let a
/// rollout graze a wall, so rollouts use a lower bound instead: the distance
/// is 1-Lipschitz, so `max_k (D(q_k) - |p - q_k|)` over the four lattice
/// points `q_k` around `p` (exact distances `D`) never exceeds it. Where that
/// bound says the disc may touch, the exact clearance decides.
struct MapProbe<'a> {
    field: &'a DistanceField,
    ox: f64,
    oy: f64,
    res: f64,
    /// `2 / res`: lattice units per metre.
    inv_half: f64,
    height: f64,
    lw: usize,
    lh: usize,
}

impl<'a> MapProbe<'a> {
    fn new(field: &'a DistanceField, grid: &crate::grid::Grid) -> Self {
        MapProbe {
            field,
            ox: grid.origin().x,
            oy: grid.origin().y,
            res: grid.resolution(),
            inv_half: 2.0 / grid.resolution(),
            height: grid.height() as f64,
            lw: 2 * grid.width() + 1,
            lh: 2 * grid.height() + 1,
        }
    }

    /// Clearance in metres minus `inflate`, never above the truth (or `cap`
    /// when it is surely beyond); exact when close to (or below) zero.
    #[inline]
    fn clearance(&self, x: f64, y: f64, inflate: f64, cap: f64) -> f64 {
        let u = 2.0 * (x - self.ox) / self.res;
        let v = 2.0 * (self.height - (y - self.oy) / self.res);
        if !(u > 0.0 && v > 0.0 && u < (self.lw - 1) as f64 && v < (self.lh - 1) as f64) {
            return -inflate;
        }
        // u, v > 0 here: truncation is the floor (and needs no libm call).
        let (i0, j0) = (u as usize, v as usize);
        let (fu, fv) = (u - i0 as f64, v - j0 as f64);
        let sq = [
            self.field.lattice_squared(i0, j0).unwrap_or(0),
            self.field.lattice_squared(i0 + 1, j0).unwrap_or(0),
            self.field.lattice_squared(i0, j0 + 1).unwrap_or(0),
            self.field.lattice_squared(i0 + 1, j0 + 1).unwrap_or(0),
        ];
        // Lattice units are half cells. Every corner is within sqrt 2 lattice
        // units of `p`, so the smallest corner distance less sqrt 2 bounds the
        // truth from below: a quick exit far from the walls.
        let half = 0.5 * self.res;
        let least = sq[0].min(sq[1]).min(sq[2]).min(sq[3]);
        // The same exit without a square root first: `least` at or above
        // the square of the distance it needs (with a margin far above
        // rounding) implies the test below, which alone decides otherwise.
        let need = (cap + inflate) * self.inv_half + std::f64::consts::SQRT_2;
        if need <= 0.0 || f64::from(least) >= need * need * (1.0 + 1e-9) + 1e-9 {
            return cap;
        }
        if (root(least) - std::f64::consts::SQRT_2) * half - inflate >= cap {
            return cap;
        }
        let mut lower = f64::NEG_INFINITY;
        for (k, (di, dj)) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
            .into_iter()
            .enumerate()
        {
            let (du, dv) = (fu - di, fv - dj);
            let b = root(sq[k]) - (du * du + dv * dv).sqrt();
            if b > lower {
                lower = b;
            }
        }
        let c = lower * half - inflate;
        if c < 0.1 * self.res {
            self.field.clearance_exact(Point::new(x, y)) - inflate
        } else {
            c
        }
    }
}

/// Squared lattice distances below this have their square roots in
/// [`ROOTS`].
const ROOT_TABLE: u32 = 4096;

/// `sqrt(i)` for `i < ROOT_TABLE`, computed once.
static ROOTS: std::sync::LazyLock<Vec<f64>> =
    std::sync::LazyLock::new(|| (0..ROOT_TABLE).map(|i| f64::from(i).sqrt()).collect());

/// `sqrt(sq)`, the same value as `f64::from(sq).sqrt()`, from [`ROOTS`] when
/// it is there.
#[inline]
fn root(sq: u32) -> f64 {
    if sq < ROOT_TABLE {
        ROOTS[sq as usize]
    } else {
        f64::from(sq).sqrt()
    }
}

/// Clearance of the inflated robot disc at `(x, y)` at rollout time `tau`:
/// the smaller of the map's and the nearest sensed obstacle's, or `cap` when
/// both are farther (values above the cap are never used). `map` is `None`
/// where the map is known to be farther than the cap.
#[inline]
fn clearance_at(
    map: Option<&MapProbe>,
    o: &DwaScratch,
    x: f64,
    y: f64,
    tau: f64,
    inflate: f64,
    cap: f64,
) -> f64 {
    let mut best = cap;
    if let Some(map) = map {
        best = best.min(map.clearance(x, y, inflate, cap));
    }
    let n = o.ox.len();
    if n == 0 {
        return best;
    }
    if o.uniform {
        // Equal radii: the nearest centre decides; four independent lanes
        // over exact chunks (no bounds checks, so the loop vectorises).
        let mut m = [f64::INFINITY; 4];
        let ox = o.ox.chunks_exact(4);
        let oy = o.oy.chunks_exact(4);
        let vx = o.vx.chunks_exact(4);
        let vy = o.vy.chunks_exact(4);
        let tail = (
            ox.remainder(),
            oy.remainder(),
            vx.remainder(),
            vy.remainder(),
        );
        for (((ox, oy), vx), vy) in ox.zip(oy).zip(vx).zip(vy) {
            let (Ok(ox), Ok(oy), Ok(vx), Ok(vy)) = (
                <&[f64; 4]>::try_from(ox),
                <&[f64; 4]>::try_from(oy),
                <&[f64; 4]>::try_from(vx),
                <&[f64; 4]>::try_from(vy),
            ) else {
                continue;
            };
            for l in 0..4 {
                let dx = x - (ox[l] + vx[l] * tau);
                let dy = y - (oy[l] + vy[l] * tau);
                let d2 = dx * dx + dy * dy;
                m[l] = if d2 < m[l] { d2 } else { m[l] };
            }
        }
        for i in 0..tail.0.len() {
            let dx = x - (tail.0[i] + tail.2[i] * tau);
            let dy = y - (tail.1[i] + tail.3[i] * tau);
            let d2 = dx * dx + dy * dy;
            m[0] = if d2 < m[0] { d2 } else { m[0] };
        }
        let d2 = m[0].min(m[1]).min(m[2].min(m[3]));
        let d = d2.sqrt() - o.reach[0];
        return best.min(d);
    }
    for i in 0..n {
        // d - reach < best  <=>  d^2 < (best + reach)^2, when best + reach > 0.
        let t = best + o.reach[i];
        if t <= 0.0 {
            continue;
        }
        let dx = x - (o.ox[i] + o.vx[i] * tau);
        let dy = y - (o.oy[i] + o.vy[i] * tau);
        let d2 = dx * dx + dy * dy;
        if d2 < t * t {
            best = d2.sqrt() - o.reach[i];
        }
    }
    best
}

/// Eq. 16 over the admissible samples, with the chosen normalisation.
fn score(p: &DwaParams, out: &mut Evaluation) {
    let adm = || out.samples.iter().filter(|s| s.admissible);
    if adm().next().is_none() {
        return;
    }
    let terms = |s: &Sample| [s.heading, s.clearance, s.velocity];
    let mut sum = [0.0; 3];
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for s in adm() {
        for (k, t) in terms(s).into_iter().enumerate() {
            sum[k] += t;
            lo[k] = lo[k].min(t);
            hi[k] = hi[k].max(t);
        }
    }
    let weights = [p.heading_weight, p.clearance_weight, p.velocity_weight];
    let mut best: Option<(usize, f64)> = None;
    for (i, s) in out.samples.iter_mut().enumerate() {
        if !s.admissible {
            continue;
        }
        let t = terms(s);
        let mut j = 0.0;
        for k in 0..3 {
            let n = match p.normalisation {
                Normalisation::Sum => {
                    if sum[k] > 0.0 {
                        t[k] / sum[k]
                    } else {
                        0.0
                    }
                }
                Normalisation::MinMax => {
                    if hi[k] > lo[k] {
                        (t[k] - lo[k]) / (hi[k] - lo[k])
                    } else {
                        0.0
                    }
                }
                Normalisation::Raw => t[k],
            };
            j += weights[k] * n;
        }
        s.score = j;
        if best.is_none_or(|(_, b)| j > b) {
            best = Some((i, j));
        }
    }
    out.best = best.map(|(i, _)| i);
}

/// The command when no sample is admissible: brake at maximum deceleration
/// (the speed of the window closest to 0) and, among the yaw rates sampled
/// at that speed, first those from which braking on (at `max_accel`, the
/// curvature kept) stops the robot clear of the known map by the tracker's
/// stop margin (the walls and the sensed cells are certain, a mover's
/// predicted path is not), then steer along the
/// rollout that meets an obstacle latest (largest `dist`), then the one that
/// meets it most shallowly (or keeps the most clearance), then the best
/// heading.
pub fn brake_command(eval: &Evaluation, ctx: &LocalContext) -> (f64, f64) {
    let (v_brake, w_brake) = eval.window.brake();
    let need = stop_need(&ctx.state, ctx.robot, ctx.field);
    let braking = Braking::after_one_period(ctx.robot, ctx.dt);
    let key = |s: &Sample| {
        let hits_map = braking.meets_map(&ctx.state, (s.v, s.omega), ctx.field, need);
        (!hits_map, s.dist.min(1e300), s.margin.min(1e300), s.heading)
    };
    let best = eval
        .samples
        .iter()
        .filter(|s| (s.v - v_brake).abs() <= 1e-12)
        .map(|s| (key(s), s))
        .fold(None, |acc, (k, s)| match acc {
            Some((bk, b)) if bk >= k => Some((bk, b)),
            _ => Some((k, s)),
        });
    match best {
        Some((_, s)) => (s.v, s.omega),
        None => (v_brake, w_brake),
    }
}

impl LocalPlanner for Dwa {
    fn name(&self) -> &'static str {
        "dwa"
    }

    /// The best admissible sample; with none, brake at maximum deceleration;
    /// when stuck (see [`Dwa::stuck_command`]), rotate in place toward the goal side.
    fn control(&mut self, ctx: &LocalContext) -> (f64, f64) {
        // The escape rule: a robot that has made almost no headway for
        // `stuck_window` consecutive cycles scores without the heading term
        // for `escape_cycles` cycles (clearance and speed only), which takes it
        // away from an obstacle lying straight between it and its goal.
        if ctx.t - self.last_t > 1.5 * ctx.dt || ctx.t < self.last_t {
            self.history.clear();
        }
        self.last_t = ctx.t;
        self.history.push_back(ctx.state.position());
        let window_len = self.params.stuck_window;
        while self.history.len() > window_len + 1 {
            self.history.pop_front();
        }
        if self.escape_left == 0
            && window_len > 0
            && self.history.len() == window_len + 1
            && self.history[0].distance(ctx.state.position()) < self.params.stuck_distance
            && ctx.state.position().distance(ctx.local_goal) > self.params.goal_reach_radius
        {
            self.escape_left = self.params.escape_cycles;
            self.history.clear();
        }
        let heading_weight = self.params.heading_weight;
        let escaping = self.escape_left > 0;
        if escaping {
            self.params.heading_weight = 0.0;
            self.escape_left -= 1;
        }
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut eval = std::mem::take(&mut self.eval);
        self.evaluate_with(ctx, &mut scratch, &mut eval);
        self.params.heading_weight = heading_weight;
        let window = eval.window;
        let chosen = eval
            .best
            .map(|i| (eval.samples[i].v, eval.samples[i].omega));
        self.scratch = scratch;
        self.eval = eval;
        let cmd = chosen.unwrap_or_else(|| brake_command(&self.eval, ctx));
        let stopped = ctx.state.v.abs() < self.params.stuck_speed;
        let speeding_up = cmd.0.abs() > ctx.state.v.abs() + 1e-9;
        if stopped && !speeding_up {
            self.stopped_cycles += 1;
        } else {
            self.stopped_cycles = 0;
        }
        if !escaping && self.stopped_cycles >= self.params.stuck_cycles {
            return self.stuck_command(ctx, &window);
        }
        cmd
    }

    fn begin_episode(&mut self, _seed: u64) {
        self.stopped_cycles = 0;
        self.turn_sign = 0.0;
        self.history.clear();
        self.last_t = 0.0;
        self.escape_left = 0;
    }
}

impl Dwa {
    /// The stuck rule: the robot has been stopped for `stuck_cycles` cycles and
    /// the best sample does not speed it up (typically it faces an obstacle
    /// with the goal behind it). It then turns in place toward a target
    /// heading (the sign of the heading error; when it already faces the
    /// target, the side it last turned to, else left) at the fastest yaw rate
    /// of the window, with the speed of the window closest to 0. The target
    /// is the local goal's bearing when a short step that way does not bring
    /// the robot closer to what it is near, else the heading nearest that
    /// bearing which does (`open_heading`): a robot inside the safety
    /// margin of an obstacle lying toward its goal would otherwise turn back
    /// to face it, where no forward sample is admissible. Turning in place
    /// does not change the space a disc robot occupies.
    pub fn stuck_command(&mut self, ctx: &LocalContext, window: &DynamicWindow) -> (f64, f64) {
        let s = ctx.state;
        let bearing = (ctx.local_goal.y - s.y).atan2(ctx.local_goal.x - s.x);
        // Toward the goal's bearing when it leads away from what the robot
        // is close to, else toward the nearest heading that does.
        let target = self.open_heading(ctx, bearing).unwrap_or(bearing);
        let err = wrap_angle(target - s.theta);
        let sign = if err.abs() > 0.1 {
            err.signum()
        } else if self.turn_sign != 0.0 {
            self.turn_sign
        } else {
            1.0
        };
        self.turn_sign = sign;
        let omega = if sign > 0.0 {
            window.omega_max
        } else {
            window.omega_min
        };
        window.clamp(0.0, omega)
    }

    /// The heading nearest `bearing` (5-degree steps, nearest first) along
    /// which a short step (0.05 m) does not bring the robot closer to the
    /// known map or to a sensed obstacle than it is now: the way out for a
    /// robot inside the safety margin whose goal lies behind what it is
    /// close to. `None` when nothing is within the clearance cap, or when no
    /// heading opens.
    fn open_heading(&self, ctx: &LocalContext, bearing: f64) -> Option<f64> {
        const STEP: f64 = 0.05;
        let inflate = ctx.robot.radius + self.params.safety_margin;
        let cap = self.params.clearance_cap;
        let map = MapProbe::new(ctx.field, ctx.grid);
        // Clearance of the inflated disc at (x, y) now: the known map and
        // every sensed obstacle where it is.
        let clearance = |x: f64, y: f64| {
            ctx.sensed
                .iter()
                .map(|o| o.position.distance(Point::new(x, y)) - o.radius - inflate)
                .fold(map.clearance(x, y, inflate, cap), f64::min)
                .min(cap)
        };
        let (x, y) = (ctx.state.x, ctx.state.y);
        let here = clearance(x, y);
        if here >= cap {
            return None;
        }
        let unit = 5.0_f64.to_radians();
        (0..=36)
            .flat_map(|k| [k as f64 * unit, -(k as f64) * unit])
            .map(|d| bearing + d)
            .find(|th| clearance(x + STEP * th.cos(), y + STEP * th.sin()) >= here)
    }

    /// The evaluation of the last [`LocalPlanner::control`] call.
    pub fn last_evaluation(&self) -> &Evaluation {
        &self.eval
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::local::{RobotState, SensedObstacle};

    fn robot() -> RobotSpec {
        RobotSpec::paper([0.0, 0.0])
    }

    /// An open 20 x 20 m map with the paper's robot at (5, 10), heading +x
    /// at 1 m/s, its local goal at (15, 10).
    struct OpenScene {
        grid: Grid,
        field: DistanceField,
        robot: RobotSpec,
    }

    impl OpenScene {
        fn new() -> Self {
            let rows: Vec<String> = (0..20).map(|_| ".".repeat(20)).collect();
            let grid = Grid::from_rows(&rows).unwrap();
            let field = DistanceField::new(&grid);
            OpenScene {
                grid,
                field,
                robot: robot(),
            }
        }

        fn context<'a>(&'a self, sensed: &'a [SensedObstacle]) -> LocalContext<'a> {
            LocalContext {
                state: RobotState {
                    x: 5.0,
                    y: 10.0,
                    theta: 0.0,
                    v: 1.0,
                    omega: 0.0,
                },
                local_goal: Point::new(15.0, 10.0),
                final_goal: Point::new(15.0, 10.0),
                grid: &self.grid,
                field: &self.field,
                sensed,
                robot: &self.robot,
                dt: 0.1,
                t: 0.0,
            }
        }
    }

    /// The robot stopped just inside the safety margin of an obstacle at
    /// (11, 10), 1.043 m from it (contact at 1 m), facing `theta`, its
    /// local goal beyond the obstacle.
    fn stopped_in_the_margin(theta: f64) -> (OpenScene, [SensedObstacle; 1], RobotState) {
        let mut scene = OpenScene::new();
        scene.robot.radius = 0.5;
        let sensed = [SensedObstacle {
            position: Point::new(10.139 + 0.861, 9.412 + 0.588),
            radius: 0.5,
            velocity: Point::default(),
        }];
        let state = RobotState {
            x: 10.139,
            y: 9.412,
            theta,
            v: 0.0,
            omega: 0.0,
        };
        (scene, sensed, state)
    }

    /// A disc turning in place does not move: Eq. 14's yaw check does not
    /// hold it still inside the safety margin, where `dist` is 0.
    #[test]
    fn an_in_place_turn_inside_the_margin_is_admissible() {
        let (scene, sensed, state) = stopped_in_the_margin(0.78);
        let ctx = LocalContext {
            state,
            local_goal: Point::new(25.5, 24.5),
            ..scene.context(&sensed)
        };
        let e = Dwa::default().evaluate(&ctx);
        let turns: Vec<&Sample> = e.samples.iter().filter(|s| s.v == 0.0).collect();
        assert!(turns.iter().any(|s| s.omega.abs() > 0.05));
        assert!(
            turns.iter().all(|s| s.admissible && s.dist == 0.0),
            "{turns:?}"
        );
        // Forward, toward the obstacle, stays refused.
        assert!(
            e.samples
                .iter()
                .filter(|s| s.v > 0.0)
                .all(|s| !s.admissible)
        );
    }

    /// Stuck with its goal behind the obstacle, the robot turns toward the
    /// nearest heading that leads away from it (left here, about 90 degrees
    /// from the obstacle's bearing of 0.6 rad), not toward the goal's bearing
    /// (0.78 rad, to its right), which would face it into the obstacle again.
    #[test]
    fn the_stuck_rule_turns_toward_the_side_that_opens() {
        let (scene, sensed, state) = stopped_in_the_margin(0.9);
        let ctx = LocalContext {
            state,
            local_goal: Point::new(25.5, 24.5),
            ..scene.context(&sensed)
        };
        let mut dwa = Dwa::default();
        let e = dwa.evaluate(&ctx);
        let (_, omega) = dwa.stuck_command(&ctx, &e.window);
        assert!(omega > 0.0, "{omega}");
        // With the goal's bearing open, the rule turns toward the goal's side.
        let ctx = LocalContext {
            local_goal: Point::new(0.5, 9.0),
            ..ctx
        };
        let (_, omega) = dwa.stuck_command(&ctx, &e.window);
        assert!(omega > 0.0);
        let ctx = LocalContext {
            state: RobotState {
                theta: 3.6,
                ..state
            },
            ..ctx
        };
        let (_, omega) = dwa.stuck_command(&ctx, &e.window);
        assert!(omega < 0.0);
    }

    #[test]
    fn window_is_the_intersection() {
        let r = robot();
        let w = DynamicWindow::of(&r, 0.0, 0.0, 0.1);
        assert_eq!(w.v_min, 0.0);
        assert!((w.v_max - 0.03).abs() < 1e-12);
        assert!((w.omega_max - std::f64::consts::FRAC_PI_4 * 0.1).abs() < 1e-12);
        let w = DynamicWindow::of(&r, 2.0, 0.0, 0.1);
        assert_eq!(w.v_max, 2.0);
        assert!((w.v_min - 1.97).abs() < 1e-12);
    }

    #[test]
    fn chooses_an_admissible_sample_that_avoids_an_obstacle() {
        let scene = OpenScene::new();
        let sensed = [SensedObstacle {
            position: Point::new(8.5, 10.0),
            radius: 0.5,
            velocity: Point::default(),
        }];
        let ctx = scene.context(&sensed);
        let dwa = Dwa::default();
        let e = dwa.evaluate(&ctx);
        let best = e.samples[e.best.unwrap()];
        assert!(e.window.contains(best.v, best.omega));
        assert!(best.admissible);
        // Scored on clearance alone, the chosen sample turns away.
        let dwa_c = Dwa::new(DwaParams {
            heading_weight: 0.0,
            velocity_weight: 0.0,
            clearance_weight: 1.0,
            ..DwaParams::default()
        });
        let e = dwa_c.evaluate(&ctx);
        let best = e.samples[e.best.unwrap()];
        let straight = e
            .samples
            .iter()
            .min_by(|a, b| a.omega.abs().total_cmp(&b.omega.abs()))
            .unwrap();
        assert!(straight.clearance < best.clearance);
        assert!(best.omega.abs() > 0.0);
        // Without the obstacle it keeps its speed or speeds up, heading straight.
        let ctx = LocalContext { sensed: &[], ..ctx };
        let e = dwa.evaluate(&ctx);
        let best = e.samples[e.best.unwrap()];
        assert!(best.v >= 1.0 && best.omega.abs() < 0.03, "{best:?}");
    }

    #[test]
    fn the_braking_check_refuses_to_brake_into_an_oncoming_mover() {
        let scene = OpenScene::new();
        // Head-on at 0.5 m/s: the straight rollout at 1 m/s ends 1.4 m from
        // it, but a robot braking from there meets it before it is at rest.
        let mover = SensedObstacle {
            position: Point::new(9.4, 10.0),
            radius: 0.5,
            velocity: Point::new(-0.5, 0.0),
        };
        let sensed = [mover];
        let ctx = scene.context(&sensed);
        let straight = |e: &Evaluation| {
            *e.samples
                .iter()
                .filter(|s| (s.v - 1.0).abs() < 1e-9)
                .min_by(|a, b| a.omega.abs().total_cmp(&b.omega.abs()))
                .unwrap()
        };
        let arc = Dwa::default().evaluate(&ctx);
        let moving = Dwa::new(DwaParams {
            braking_check: BrakingCheck::Moving,
            ..DwaParams::default()
        });
        let checked = moving.evaluate(&ctx);
        assert!(straight(&arc).admissible);
        assert!(!straight(&checked).admissible);
        // A mover that stands still changes nothing.
        let still = [SensedObstacle {
            velocity: Point::default(),
            ..mover
        }];
        let ctx = LocalContext {
            sensed: &still,
            ..ctx
        };
        let (a, b) = (Dwa::default().evaluate(&ctx), moving.evaluate(&ctx));
        assert_eq!(a.best, b.best);
        assert!(
            a.samples
                .iter()
                .zip(&b.samples)
                .all(|(a, b)| a.admissible == b.admissible)
        );
    }

    #[test]
    fn braking_with_no_admissible_sample_does_not_steer_into_a_wall() {
        // In the 3 m passage of `dynamic-state1` (x 21-24 m), heading for
        // the block corner at (24, 13) with a mover coming down the
        // passage's middle: no sample is admissible, and the braking turn
        // whose rollout meets something latest (the mover, found first)
        // would brake into the block.
        let sc = crate::scenario::load("dynamic-state1").unwrap();
        let field = DistanceField::new(&sc.known);
        let r = sc.spec.robot.clone();
        let state = RobotState {
            x: 22.98,
            y: 12.17,
            theta: 1.0,
            v: 0.78,
            omega: 0.05,
        };
        let sensed = [SensedObstacle {
            position: Point::new(22.5, 13.88),
            radius: 0.5,
            velocity: Point::new(0.0, -0.5),
        }];
        let ctx = LocalContext {
            state,
            local_goal: Point::new(23.25, 13.5),
            final_goal: Point::new(28.5, 18.5),
            grid: &sc.known,
            field: &field,
            sensed: &sensed,
            robot: &r,
            dt: 0.1,
            t: 0.0,
        };
        let e = Dwa::default().evaluate(&ctx);
        assert!(e.samples.iter().all(|s| !s.admissible));
        let (v_brake, _) = e.window.brake();
        let need = stop_need(&state, &r, &field);
        let braking = Braking::after_one_period(&r, 0.1);
        let stops_clear = |w: f64| !braking.meets_map(&state, (v_brake, w), &field, need);
        let latest = e
            .samples
            .iter()
            .filter(|s| (s.v - v_brake).abs() < 1e-12)
            .max_by(|a, b| a.dist.total_cmp(&b.dist))
            .unwrap();
        assert!(!stops_clear(latest.omega), "{latest:?}");
        let (v, w) = brake_command(&e, &ctx);
        assert_eq!(v, v_brake);
        assert!(stops_clear(w), "{w}");
    }

    #[test]
    fn sampling_follows_the_resolution() {
        let mut out = Vec::new();
        // numpy.arange(-0.02, 0.02, 0.01): 4 values.
        axis(-0.02, 0.02, 0.01, false, 1000, &mut out);
        assert_eq!(out.len(), 4);
        let deg = std::f64::consts::PI / 180.0;
        axis(-4.0 * deg, 4.0 * deg, 0.1 * deg, false, 1000, &mut out);
        assert_eq!(out.len(), 80);
        // Both edges with include_max.
        axis(0.0, 0.03, 0.01, true, 1000, &mut out);
        assert_eq!(out.len(), 4);
        assert!((out[3] - 0.03).abs() < 1e-12);
        axis(0.0, 0.035, 0.01, true, 1000, &mut out);
        assert_eq!(out.len(), 5);
        assert_eq!(out[4], 0.035);
        axis(0.5, 0.5, 0.01, true, 1000, &mut out);
        assert_eq!(out, vec![0.5]);
    }

    /// A 10 x 5 map with three small blocks, for the clearance probes.
    fn probe_grid() -> Grid {
        Grid::from_rows(&[
            "..........",
            "...##.....",
            "...#......",
            "......#...",
            "..........",
        ])
        .unwrap()
    }

    #[test]
    fn rollout_clearance_never_exceeds_the_truth() {
        let g = probe_grid();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        let mut o = DwaScratch::default();
        for (x, y, r) in [(7.0, 1.0, 0.5), (2.0, 4.5, 0.2)] {
            o.ox.push(x);
            o.oy.push(y);
            o.vx.push(0.0);
            o.vy.push(0.0);
            o.reach.push(r + 0.3);
        }
        for uniform in [false, true] {
            o.uniform = uniform;
            if uniform {
                o.reach = vec![0.8, 0.8];
            }
            for i in 0..100 {
                for j in 0..50 {
                    let (x, y) = (0.05 + i as f64 * 0.1, 0.05 + j as f64 * 0.1);
                    let got = clearance_at(Some(&map), &o, x, y, 0.0, 0.3, 3.0);
                    let exact_map = field.clearance_exact(Point::new(x, y)) - 0.3;
                    let exact_obs = (0..2)
                        .map(|k| (x - o.ox[k]).hypot(y - o.oy[k]) - o.reach[k])
                        .fold(f64::INFINITY, f64::min);
                    let truth = exact_map.min(exact_obs).min(3.0);
                    assert!(got <= truth + 1e-9, "({x}, {y}): {got} > {truth}");
                    // Exact near contact, and never far below.
                    if truth < 0.1 {
                        assert!((got - truth).abs() < 1e-9, "({x}, {y}): {got} vs {truth}");
                    }
                    assert!(got >= truth - 0.75, "({x}, {y}): {got} vs {truth}");
                }
            }
        }
    }

    /// The map probe's quick exits (the squared test, the table of square
    /// roots) give the value of the plain rule bit for bit: the bound from
    /// the nearest lattice corner, else the best corner bound, exact near
    /// contact.
    #[test]
    fn the_map_probe_shortcuts_change_no_value() {
        let g = probe_grid();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        let plain = |x: f64, y: f64, inflate: f64, cap: f64| -> f64 {
            let u = 2.0 * (x - map.ox) / map.res;
            let v = 2.0 * (map.height - (y - map.oy) / map.res);
            let (i0, j0) = (u.floor() as usize, v.floor() as usize);
            let (fu, fv) = (u - i0 as f64, v - j0 as f64);
            let corners = [(0, 0), (1, 0), (0, 1), (1, 1)];
            let sq: Vec<f64> = corners
                .iter()
                .map(|&(di, dj)| f64::from(field.lattice_squared(i0 + di, j0 + dj).unwrap()))
                .collect();
            let half = 0.5 * map.res;
            let least = sq.iter().copied().fold(f64::INFINITY, f64::min);
            if (least.sqrt() - std::f64::consts::SQRT_2) * half - inflate >= cap {
                return cap;
            }
            let lower = corners
                .iter()
                .zip(&sq)
                .map(|(&(di, dj), s)| {
                    let (du, dv) = (fu - di as f64, fv - dj as f64);
                    s.sqrt() - (du * du + dv * dv).sqrt()
                })
                .fold(f64::NEG_INFINITY, f64::max);
            let c = lower * half - inflate;
            if c < 0.1 * map.res {
                field.clearance_exact(Point::new(x, y)) - inflate
            } else {
                c
            }
        };
        for cap in [0.05, 0.5, 1.0, 3.0] {
            for inflate in [0.0, 0.3, 0.8] {
                for i in 1..770 {
                    for j in 1..385 {
                        let (x, y) = (i as f64 * 0.013, j as f64 * 0.013);
                        let (got, want) =
                            (map.clearance(x, y, inflate, cap), plain(x, y, inflate, cap));
                        assert_eq!(
                            got.to_bits(),
                            want.to_bits(),
                            "({x}, {y}, {inflate}, {cap})"
                        );
                    }
                }
            }
        }
        for i in 0..ROOT_TABLE + 10 {
            assert_eq!(root(i).to_bits(), f64::from(i).sqrt().to_bits());
        }
    }
}
