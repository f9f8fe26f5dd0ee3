//! The trajectory generator of DWA: each sampled command `(v, omega)` rolled
//! out with Eq. 9-11 over the horizon against the known map and the sensed
//! obstacles, summarised as a [`Trajectory`] for the critics
//! ([`super::critics`]) and the admissibility test (Eq. 14).

use super::clearance::{MapProbe, clearance_at, uniform_clearance, with_map};
use crate::grid::Point;
use crate::grid::distance::DistanceField;
use crate::local::dwa_params::{BrakingCheck, ObstaclePrediction};
use crate::local::{DwaParams, LocalContext, RobotState};
use crate::model::RobotSpec;

/// Reusable buffers for [`super::Dwa::evaluate_with`]: sensed obstacles laid out by
/// coordinate, so the rollout's inner loop is branch-free.
#[derive(Debug, Clone, Default)]
pub struct DwaScratch {
    pub(crate) ox: Vec<f64>,
    pub(crate) oy: Vec<f64>,
    pub(crate) vx: Vec<f64>,
    pub(crate) vy: Vec<f64>,
    pub(crate) reach: Vec<f64>,
    pub(crate) uniform: bool,
    pub(crate) vs: Vec<f64>,
    pub(crate) ws: Vec<f64>,
    /// With obstacles of one radius: their predicted positions at every
    /// rollout step (`steps` values an obstacle, obstacle after obstacle).
    pub(crate) px: Vec<f64>,
    pub(crate) py: Vec<f64>,
    /// The box around each obstacle's predicted positions: x min, x max, y min, y max.
    pub(crate) pbox: Vec<[f64; 4]>,
    /// Whether each obstacle stands still (the same position at every step).
    pub(crate) pstill: Vec<bool>,
    /// One rollout's positions, step by step.
    pub(crate) xs: Vec<f64>,
    pub(crate) ys: Vec<f64>,
    /// One rollout's smallest squared distance to an obstacle centre, step by step.
    pub(crate) d2: Vec<f64>,
    /// The batched rollout's headings of one yaw rate: the cosine and sine
    /// each step's position is advanced with (they do not depend on `v`).
    pub(crate) heads: Vec<[f64; 2]>,
    /// The batched rollout's arc lengths of each linear speed of the cycle
    /// after `0..=steps` steps (`steps + 1` values a speed).
    pub(crate) arcs: Vec<f64>,
}

/// Most obstacle positions (obstacles times steps) a cycle precomputes for
/// the batched rollout; beyond it rollouts take the point-by-point path.
const BATCH_LIMIT: usize = 1 << 16;

/// One batched rollout and the cycle's obstacles of one radius, as
/// [`Rollouts`]' batched path reads them.
struct Batch<'s> {
    /// The obstacles' predicted positions, `steps` values an obstacle.
    px: &'s [f64],
    py: &'s [f64],
    /// Each obstacle's box of positions (x min, x max, y min, y max).
    pbox: &'s [[f64; 4]],
    /// Whether each obstacle stands still.
    pstill: &'s [bool],
    /// The rollout's positions, and its arc lengths after `0..=steps` steps.
    xs: &'s [f64],
    ys: &'s [f64],
    arcs: &'s [f64],
    steps: usize,
    /// The obstacles' reach (radius plus the robot's).
    reach: f64,
    /// The squared distance from which the clearance is the cap
    /// ([`Rollouts::far2`]).
    far2: f64,
    /// The rollout's box (x min, x max, y min, y max).
    bbox: [f64; 4],
}

impl Batch<'_> {
    /// Whether an obstacle whose positions lie in box `o` can come within
    /// the cap of the rollout: one whose box is at least `far2` (squared)
    /// from the rollout's box is so from every step (the squared distance's
    /// arithmetic is monotone in each coordinate difference), its clearance
    /// there at least the cap, so the clearance, `cap.min(..)`, is the same
    /// without it.
    fn near_enough(&self, o: &[f64; 4]) -> bool {
        let [bx0, bx1, by0, by1] = self.bbox;
        let gx = (o[0] - bx1).max(bx0 - o[1]).max(0.0);
        let gy = (o[2] - by1).max(by0 - o[3]).max(0.0);
        gx * gx + gy * gy < self.far2
    }

    /// The positions' rows of the obstacles that can come within the cap,
    /// with whether each stands still.
    fn rows(&self) -> impl Iterator<Item = (&[f64], &[f64], bool)> + '_ {
        self.px
            .chunks_exact(self.steps)
            .zip(self.py.chunks_exact(self.steps))
            .zip(self.pbox.iter().zip(self.pstill))
            .filter(|(_, (o, _))| self.near_enough(o))
            .map(|((pxi, pyi), (_, &still))| (pxi, pyi, still))
    }

    /// The squared distance at step `k` from the rollout to an obstacle.
    fn e_at(xs: &[f64], ys: &[f64], pxi: &[f64], pyi: &[f64], k: usize) -> f64 {
        let dx = xs[k] - pxi[k];
        let dy = ys[k] - pyi[k];
        dx * dx + dy * dy
    }

    /// The smallest squared distance at step `k` over the obstacles.
    fn least_at(&self, k: usize) -> f64 {
        self.rows().fold(f64::INFINITY, |m, (pxi, pyi, _)| {
            let e = Self::e_at(self.xs, self.ys, pxi, pyi, k);
            if e < m { e } else { m }
        })
    }

    /// The smallest squared distance to an obstacle at each step into `d2`
    /// (infinity on entry), obstacles outer and steps inner.
    fn least_per_step(&self, d2: &mut [f64]) {
        for (pxi, pyi, _) in self.rows() {
            for (((m, &xk), &yk), (&ox, &oy)) in d2
                .iter_mut()
                .zip(self.xs.iter())
                .zip(self.ys.iter())
                .zip(pxi.iter().zip(pyi))
            {
                let dx = xk - ox;
                let dy = yk - oy;
                let e = dx * dx + dy * dy;
                *m = if e < *m { e } else { *m };
            }
        }
    }
}

/// One obstacle's smallest squared distance to the rollout, in four lanes
/// (step `k` in lane `k % 4` after the first `steps % 4`, which go to lane
/// 0); a standing obstacle (`still`) has the same position at every step.
fn lane_minima(xs: &[f64], ys: &[f64], pxi: &[f64], pyi: &[f64], still: bool) -> [f64; 4] {
    let mut mo = [f64::INFINITY; 4];
    let mut lane = |l: usize, xk: f64, yk: f64, ox: f64, oy: f64| {
        let dx = xk - ox;
        let dy = yk - oy;
        let e = dx * dx + dy * dy;
        mo[l] = if e < mo[l] { e } else { mo[l] };
    };
    let (cx, cy) = (xs.chunks_exact(4), ys.chunks_exact(4));
    if still {
        let (ox, oy) = (pxi[0], pyi[0]);
        for (&xk, &yk) in cx.remainder().iter().zip(cy.remainder()) {
            lane(0, xk, yk, ox, oy);
        }
        for (cx, cy) in cx.zip(cy) {
            for l in 0..4 {
                lane(l, cx[l], cy[l], ox, oy);
            }
        }
    } else {
        let (qx, qy) = (pxi.chunks_exact(4), pyi.chunks_exact(4));
        for ((&xk, &yk), (&ox, &oy)) in cx
            .remainder()
            .iter()
            .zip(cy.remainder())
            .zip(qx.remainder().iter().zip(qy.remainder()))
        {
            lane(0, xk, yk, ox, oy);
        }
        for ((cx, cy), (qx, qy)) in cx.zip(cy).zip(qx.zip(qy)) {
            for l in 0..4 {
                lane(l, cx[l], cy[l], qx[l], qy[l]);
            }
        }
    }
    mo
}

/// One sampled command rolled out over the horizon: what the critics score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectory {
    /// Linear speed of the sample, m/s.
    pub v: f64,
    /// Yaw rate of the sample, rad/s.
    pub omega: f64,
    /// The robot's heading at the start, radians.
    pub start_theta: f64,
    /// The rollout's horizon, seconds (its steps times the step).
    pub horizon: f64,
    /// The end position's x (the last pose before a contact), metres.
    pub x: f64,
    /// The end position's y, metres.
    pub y: f64,
    /// The smallest clearance along the rollout (0 once it meets an
    /// obstacle, at most the clearance cap before).
    pub min_clearance: f64,
    /// Arc length travelled before the first contact (or the whole arc), metres.
    pub arc: f64,
    /// Arc length at the first contact, infinite without one, metres.
    pub hit_arc: f64,
    /// The clearance at the last pose before any contact (infinite when the
    /// first step meets one).
    pub end_clearance: f64,
    /// The clearance at the first contact (negative), infinite without one.
    pub contact: f64,
    /// The rollout passed within `goal_reach_radius` of the local goal.
    pub reached_goal: bool,
}

/// The rollouts of one cycle: the integration step and horizon, the
/// obstacles that can matter (the sensed ones in [`DwaScratch`], the known
/// map's probe when it is within the cap) and the contact threshold.
pub(crate) struct Rollouts<'a> {
    h: f64,
    steps: usize,
    horizon: f64,
    inflate: f64,
    cap: f64,
    map: MapProbe<'a>,
    use_map: bool,
    /// A point "meets" an obstacle when its clearance is below this.
    pub(crate) threshold: f64,
    goal: Point,
    reach2: f64,
    start: (f64, f64, f64, f64),
    theta: f64,
    /// The braking check of `BrakingCheck::Moving` applies (a sensed obstacle moves).
    pub(crate) check_braking: bool,
    braking: Braking,
    /// Obstacles of one radius, their positions at every step precomputed
    /// in [`DwaScratch`]: rollouts take [`Rollouts::roll_batched`].
    batched: bool,
}

impl<'a> Rollouts<'a> {
    /// The rollouts of the cycle of `ctx`; fills `scratch` with the sensed
    /// obstacles that can come within `clearance_cap` of any rollout.
    pub(crate) fn prepare(p: &DwaParams, ctx: &LocalContext<'a>, scratch: &mut DwaScratch) -> Self {
        Self::prepare_with(p, ctx, scratch, true)
    }

    /// [`Rollouts::prepare`], dropping the shadowed obstacles
    /// ([`drop_shadowed`]) only when `shadow` is set.
    fn prepare_with(
        p: &DwaParams,
        ctx: &LocalContext<'a>,
        scratch: &mut DwaScratch,
        shadow: bool,
    ) -> Self {
        let robot = ctx.robot;
        let s = ctx.state;
        let h = p.rollout_dt.unwrap_or(ctx.dt).max(1e-6);
        let steps = ((p.predict_time / h).round() as usize).clamp(1, 100_000);
        let horizon = steps as f64 * h;
        let inflate = robot.radius + p.safety_margin;
        let max_speed = robot.max_speed.abs().max(robot.min_speed.abs());
        let reach_len = max_speed * horizon;
        let origin = s.position();
        nearby_obstacles(p, ctx, horizon, inflate, reach_len, scratch);
        if shadow {
            drop_shadowed(scratch, origin, reach_len);
        }
        let cap = p.clearance_cap;
        // The known map: skipped when every rollout stays farther than the cap
        // from it (the true distance is 1-Lipschitz; the bilinear start value
        // may exceed it by 0.354 cells).
        let field: &'a DistanceField = ctx.field;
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
        let n = scratch.ox.len();
        let batched = scratch.uniform && n > 0 && n.saturating_mul(steps) <= BATCH_LIMIT;
        if batched {
            predict_positions(scratch, h, steps);
        }
        let first_steps = ((ctx.dt / h).round() as usize).max(1);
        let braking = Braking {
            h,
            first_steps,
            accel: robot.max_accel,
        };
        Rollouts {
            h,
            steps,
            horizon,
            inflate,
            cap,
            map,
            use_map,
            threshold,
            goal: ctx.local_goal,
            reach2: p.goal_reach_radius * p.goal_reach_radius,
            start: (s.x, s.y, s.theta.cos(), s.theta.sin()),
            theta: s.theta,
            check_braking,
            braking,
            batched,
        }
    }

    /// Eq. 9-11 for the sample `(v, w)` until the horizon or the first contact.
    #[inline]
    pub(crate) fn roll(&self, o: &mut DwaScratch, v: f64, w: f64) -> Trajectory {
        if self.batched {
            self.headings(o, w);
            o.arcs.clear();
            self.push_arcs(&mut o.arcs, v);
            return self.roll_batched(o, 0, v, w);
        }
        let o = &*o;
        let h = self.h;
        let probe = self.use_map.then_some(&self.map);
        let (inflate, cap, threshold) = (self.inflate, self.cap, self.threshold);
        let goal = self.goal;
        let reach2 = self.reach2;
        let (cr, sr) = ((w * h).cos(), (w * h).sin());
        let (mut x, mut y, mut c, mut sn) = self.start;
        let mut min_clear = f64::INFINITY;
        let mut arc = 0.0;
        let mut hit_arc = f64::INFINITY;
        let mut reached = false;
        let mut end_clear = f64::INFINITY;
        let mut margin = f64::INFINITY;
        let step_len = v.abs() * h;
        for k in 1..=self.steps {
            // Eq. 9-11: position with the old heading, then the heading.
            x += v * c * h;
            y += v * sn * h;
            let nc = c * cr - sn * sr;
            sn = sn * cr + c * sr;
            c = nc;
            let cl = clearance_at(probe, o, x, y, k as f64 * h, inflate, cap);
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
        Trajectory {
            v,
            omega: w,
            start_theta: self.theta,
            horizon: self.horizon,
            x,
            y,
            min_clearance: min_clear,
            arc,
            hit_arc,
            end_clearance: end_clear,
            contact: margin,
            reached_goal: reached,
        }
    }

    /// Whether the cycle's rollouts take the batched path: then
    /// [`Rollouts::roll_batched`] rolls a sample out once
    /// [`Rollouts::arcs`] has been given the cycle's speeds and
    /// [`Rollouts::headings`] the sample's yaw rate.
    pub(crate) fn batched(&self) -> bool {
        self.batched
    }

    /// The batched rollout's headings of yaw rate `w` into `o.heads`: the
    /// point-by-point path's rotation (Eq. 10-11), the cosine and sine before
    /// each step, which are the same for every linear speed.
    pub(crate) fn headings(&self, o: &mut DwaScratch, w: f64) {
        let h = self.h;
        let (cr, sr) = ((w * h).cos(), (w * h).sin());
        let (_, _, mut c, mut sn) = self.start;
        o.heads.clear();
        for _ in 0..self.steps {
            o.heads.push([c, sn]);
            let nc = c * cr - sn * sr;
            sn = sn * cr + c * sr;
            c = nc;
        }
    }

    /// The batched rollout's arc lengths of the cycle's linear speeds
    /// (`o.vs`) into `o.arcs`: `|v| h` added `k` times for `k = 0..=steps`,
    /// as the point-by-point path adds it step by step.
    pub(crate) fn arcs(&self, o: &mut DwaScratch) {
        o.arcs.clear();
        for &v in &o.vs {
            self.push_arcs(&mut o.arcs, v);
        }
    }

    fn push_arcs(&self, arcs: &mut Vec<f64>, v: f64) {
        let step_len = v.abs() * self.h;
        let mut arc = 0.0;
        arcs.push(arc);
        for _ in 0..self.steps {
            arc += step_len;
            arcs.push(arc);
        }
    }

    /// [`Rollouts::roll`] with obstacles of one radius, in passes that do
    /// the point-by-point path's arithmetic on the same values: the poses
    /// (Eq. 9-11, the headings of [`Rollouts::headings`] and the arc
    /// lengths of [`Rollouts::arcs`], computed once a yaw rate and once a
    /// speed); without the map, [`Rollouts::roll_without_map`]; with it, the
    /// smallest squared distance to an obstacle at each step (obstacles
    /// outer, steps inner, so the inner loop vectorises), then the
    /// clearance, contact and terms step by step. `v` is the `vi`-th speed
    /// of the cycle (`o.vs`, given to [`Rollouts::arcs`]), `w` the yaw rate
    /// last given to [`Rollouts::headings`].
    pub(crate) fn roll_batched(&self, o: &mut DwaScratch, vi: usize, v: f64, w: f64) -> Trajectory {
        let steps = self.steps;
        let DwaScratch {
            reach,
            px,
            py,
            pbox,
            pstill,
            xs,
            ys,
            d2,
            heads,
            arcs,
            ..
        } = o;
        let reach = reach[0];
        xs.resize(steps, 0.0);
        ys.resize(steps, 0.0);
        let (xs, ys) = (&mut xs[..steps], &mut ys[..steps]);
        let bbox = self.positions(xs, ys, &heads[..steps], v);
        let b = Batch {
            px,
            py,
            pbox,
            pstill,
            xs,
            ys,
            arcs: &arcs[vi * (steps + 1)..(vi + 1) * (steps + 1)],
            steps,
            reach,
            far2: self.far2(reach),
            bbox,
        };
        if !self.use_map
            && let Some(t) = self.roll_without_map(&b, v, w)
        {
            return t;
        }
        d2.clear();
        d2.resize(steps, f64::INFINITY);
        let d2 = &mut d2[..steps];
        b.least_per_step(d2);
        self.scan_steps(&b, d2, v, w)
    }

    /// Eq. 9-11 at speed `v`: each position with the heading before it
    /// (`heads`, of [`Rollouts::headings`]) into `xs` and `ys`; the box of
    /// the positions, x min, x max, y min, y max.
    fn positions(&self, xs: &mut [f64], ys: &mut [f64], heads: &[[f64; 2]], v: f64) -> [f64; 4] {
        let h = self.h;
        let (mut x, mut y) = (self.start.0, self.start.1);
        let (mut bx0, mut bx1, mut by0, mut by1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for ((xk, yk), &[c, sn]) in xs.iter_mut().zip(ys.iter_mut()).zip(heads) {
            x += v * c * h;
            y += v * sn * h;
            *xk = x;
            *yk = y;
            bx0 = bx0.min(x);
            bx1 = bx1.max(x);
            by0 = by0.min(y);
            by1 = by1.max(y);
        }
        [bx0, bx1, by0, by1]
    }

    /// A squared distance at or above which the clearance is at least the
    /// cap (checked in the clearance's arithmetic; it is monotone), or
    /// infinity when there is none.
    fn far2(&self, reach: f64) -> f64 {
        let cap = self.cap;
        let lim = cap + reach;
        let far2 = lim * lim * (1.0 + 1e-9);
        if lim > 0.0 && uniform_clearance(far2, reach) >= cap {
            far2
        } else {
            f64::INFINITY
        }
    }

    /// The batched rollout with the map (or without a contact bound), step
    /// by step from the smallest squared distance of each step, `d2`: the
    /// clearance against the map and the obstacles, the first contact, and
    /// the terms up to it.
    fn scan_steps(&self, b: &Batch<'_>, d2: &[f64], v: f64, w: f64) -> Trajectory {
        let probe = self.use_map.then_some(&self.map);
        let (inflate, cap, threshold) = (self.inflate, self.cap, self.threshold);
        let (goal, reach2) = (self.goal, self.reach2);
        let (xs, ys, arcs) = (b.xs, b.ys, b.arcs);
        let mut min_clear = f64::INFINITY;
        let mut arc = 0.0;
        let mut hit_arc = f64::INFINITY;
        let mut reached = false;
        let mut end_clear = f64::INFINITY;
        let mut margin = f64::INFINITY;
        let mut end = self.steps - 1;
        for k in 0..self.steps {
            let e = d2[k];
            let (xk, yk) = (xs[k], ys[k]);
            let cl = with_map(probe, uniform_clearance(e, b.reach), xk, yk, inflate, cap);
            if cl < threshold {
                hit_arc = arc;
                margin = cl;
                min_clear = 0.0;
                end = k;
                break;
            }
            arc = arcs[k + 1];
            end_clear = cl;
            if cl < min_clear {
                min_clear = cl;
            }
            let (gx, gy) = (goal.x - xk, goal.y - yk);
            if gx * gx + gy * gy <= reach2 {
                reached = true;
            }
        }
        Trajectory {
            v,
            omega: w,
            start_theta: self.theta,
            horizon: self.horizon,
            x: xs[end],
            y: ys[end],
            min_clearance: min_clear,
            arc,
            hit_arc,
            end_clearance: end_clear,
            contact: margin,
            reached_goal: reached,
        }
    }

    /// Without the map: a bound `b` such that a step meets an obstacle
    /// (`cap.min(fl(fl(sqrt d2) - reach)) < threshold`) only if its squared
    /// distance `d2 < b`; `None` when the cap itself is below the threshold
    /// (every step meets one). A contact needs `sqrt d2 < threshold + reach`
    /// up to rounding; the bound has a margin far above it.
    fn contact_bound(&self, reach: f64) -> Option<f64> {
        let (cap, threshold) = (self.cap, self.threshold);
        if cap.is_nan() || threshold.is_nan() || cap < threshold {
            return None;
        }
        let t = reach + threshold;
        Some(if t > 0.0 {
            let u = t * (1.0 + 1e-9);
            u * u * (1.0 + 1e-9)
        } else {
            f64::NEG_INFINITY
        })
    }

    /// The batched rollout without the map, obstacle by obstacle without
    /// a value a step: the clearance is monotone in the squared distance,
    /// so a step meets an obstacle when its clearance to one of them is
    /// below the threshold (the first contact is the earliest of the
    /// obstacles' first ones, each looked for only when one of its squared
    /// distances is below [`Rollouts::contact_bound`]), the smallest
    /// clearance is that of the smallest squared distance over the steps
    /// and the obstacles, and the end and contact clearances are those of
    /// the smallest squared distance at their step. `None` when the bound
    /// is `None`.
    fn roll_without_map(&self, b: &Batch<'_>, v: f64, w: f64) -> Option<Trajectory> {
        let steps = self.steps;
        let bound = self.contact_bound(b.reach)?;
        let clear = |e: f64| self.cap.min(uniform_clearance(e, b.reach));
        let (m, first, last) = self.first_contact(b, bound);
        let reached = self.reaches_goal(&b.xs[..first], &b.ys[..first]);
        let (min_clear, end_clear, hit_arc, margin, end) = if first < steps {
            let end_clear = if first > 0 {
                clear(b.least_at(first - 1))
            } else {
                f64::INFINITY
            };
            (
                0.0,
                end_clear,
                b.arcs[first],
                clear(b.least_at(first)),
                first,
            )
        } else {
            // No squared distance is NaN (`m` takes one only below its
            // value): the lanes' minimum is the minimum.
            let least = m[0].min(m[1]).min(m[2].min(m[3]));
            let end = steps - 1;
            (clear(least), clear(last), f64::INFINITY, f64::INFINITY, end)
        };
        Some(Trajectory {
            v,
            omega: w,
            start_theta: self.theta,
            horizon: self.horizon,
            x: b.xs[end],
            y: b.ys[end],
            min_clearance: min_clear,
            arc: b.arcs[first],
            hit_arc,
            end_clearance: end_clear,
            contact: margin,
            reached_goal: reached,
        })
    }

    /// Over the obstacles that can come within the cap: the smallest
    /// squared distance in four lanes, the first step that meets one of
    /// them (`steps` when none does; a step is looked at only below
    /// `bound`) and the smallest squared distance at the last step.
    fn first_contact(&self, b: &Batch<'_>, bound: f64) -> ([f64; 4], usize, f64) {
        let (steps, threshold) = (self.steps, self.threshold);
        let clear = |e: f64| self.cap.min(uniform_clearance(e, b.reach));
        let mut m = [f64::INFINITY; 4];
        let mut first = steps;
        let mut last = f64::INFINITY;
        for (pxi, pyi, still) in b.rows() {
            let mo = lane_minima(b.xs, b.ys, pxi, pyi, still);
            let near = mo.iter().any(|&e| e < bound);
            for l in 0..4 {
                m[l] = if mo[l] < m[l] { mo[l] } else { m[l] };
            }
            let e_last = Batch::e_at(b.xs, b.ys, pxi, pyi, steps - 1);
            last = if e_last < last { e_last } else { last };
            if near {
                // This obstacle's first contact, if before the earliest so far.
                for k in 0..first {
                    let e = Batch::e_at(b.xs, b.ys, pxi, pyi, k);
                    if e < bound && clear(e) < threshold {
                        first = k;
                        break;
                    }
                }
            }
        }
        (m, first, last)
    }

    /// Whether one of the positions is within the goal radius: the
    /// smallest squared distance to the goal, in four lanes (none is NaN
    /// when it enters).
    fn reaches_goal(&self, xs: &[f64], ys: &[f64]) -> bool {
        let (goal, reach2) = (self.goal, self.reach2);
        let mut g = [f64::INFINITY; 4];
        let (gx, gy) = (xs.chunks_exact(4), ys.chunks_exact(4));
        let goal2 = |xk: f64, yk: f64| {
            let (dx, dy) = (goal.x - xk, goal.y - yk);
            dx * dx + dy * dy
        };
        for (&xk, &yk) in gx.remainder().iter().zip(gy.remainder()) {
            let e = goal2(xk, yk);
            g[0] = if e < g[0] { e } else { g[0] };
        }
        for (cx, cy) in gx.zip(gy) {
            for l in 0..4 {
                let e = goal2(cx[l], cy[l]);
                g[l] = if e < g[l] { e } else { g[l] };
            }
        }
        g.iter().any(|&e| e <= reach2)
    }

    /// [`BrakingCheck::Moving`] for the sample `(v, w)`: whether braking
    /// from it meets a moving sensed obstacle.
    pub(crate) fn brakes_into_mover(&self, o: &DwaScratch, v: f64, w: f64) -> bool {
        self.braking
            .meets_mover(o, self.start, (v, w), self.threshold)
    }
}

/// The sensed obstacles that can come within `clearance_cap` of any rollout
/// from the robot's position, into `scratch` (by coordinate).
fn nearby_obstacles(
    p: &DwaParams,
    ctx: &LocalContext,
    horizon: f64,
    inflate: f64,
    reach_len: f64,
    scratch: &mut DwaScratch,
) {
    scratch.ox.clear();
    scratch.oy.clear();
    scratch.vx.clear();
    scratch.vy.clear();
    scratch.reach.clear();
    let moving = p.prediction == ObstaclePrediction::ConstantVelocity;
    let origin = ctx.state.position();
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
}

/// Most obstacles [`drop_shadowed`] compares, pair by pair.
const SHADOW_LIMIT: usize = 128;

/// Drops from `scratch` every obstacle that another is nearer than, by a
/// margin, at every point within `reach_len` of `origin`, when the
/// obstacles all stand still and have one radius (and there are at most
/// [`SHADOW_LIMIT`]). Every pose of a rollout is within `reach_len` (the
/// fastest speed for the horizon) of the robot, so such an obstacle is
/// never the nearest at a pose: the smallest squared distance of every
/// step, and with it every clearance, contact and minimum of a rollout,
/// is the same without it (those minima do not depend on the obstacles'
/// order); with none moving, the braking check of moving obstacles does
/// not run.
///
/// `o1` is nearer than `o2` at every point `p` of the disc when the disc
/// lies beyond their bisector on `o1`'s side: with `d = o1 - o2` and `m`
/// their midpoint, `|p - o2|^2 - |p - o1|^2 = 2 d.(p - m)`, at least
/// `2 (d.(s - m) - R |d|)`. That is required to be at least `2e-6 (|s -
/// o2| + R + 1)^2`, so at least `2e-6 |p - o2|^2`: far above the rounding
/// of the squared distances (a few units of 1e-16 of them) and of the
/// test itself.
fn drop_shadowed(scratch: &mut DwaScratch, origin: Point, reach_len: f64) {
    let n = scratch.ox.len();
    if !(2..=SHADOW_LIMIT).contains(&n)
        || !scratch.uniform
        || scratch.vx.iter().chain(&scratch.vy).any(|&v| v != 0.0)
    {
        return;
    }
    let r = reach_len * (1.0 + 1e-6) + 1e-6;
    if !r.is_finite() {
        return;
    }
    let (sx, sy) = (origin.x, origin.y);
    let shadowed = |i: usize, j: usize| -> bool {
        // Whether obstacle j is nearer than obstacle i all over the disc.
        let (x2, y2, x1, y1) = (scratch.ox[i], scratch.oy[i], scratch.ox[j], scratch.oy[j]);
        let (dx, dy) = (x1 - x2, y1 - y2);
        let (mx, my) = (0.5 * (x1 + x2), 0.5 * (y1 + y2));
        let lhs = dx * (sx - mx) + dy * (sy - my);
        let far = (sx - x2).hypot(sy - y2) + r + 1.0;
        lhs >= r * dx.hypot(dy) + 1e-6 * far * far
    };
    // At every pose the nearest obstacle is shadowed by none (one nearer
    // everywhere would be nearer there), so it is kept.
    let keep: Vec<bool> = (0..n)
        .map(|i| !(0..n).any(|j| j != i && shadowed(i, j)))
        .collect();
    if keep.iter().all(|&k| k) {
        return;
    }
    let mut k = 0;
    for (i, _) in keep.iter().enumerate().filter(|(_, kept)| **kept) {
        scratch.ox[k] = scratch.ox[i];
        scratch.oy[k] = scratch.oy[i];
        scratch.reach[k] = scratch.reach[i];
        k += 1;
    }
    for v in [
        &mut scratch.ox,
        &mut scratch.oy,
        &mut scratch.vx,
        &mut scratch.vy,
        &mut scratch.reach,
    ] {
        v.truncate(k);
    }
}

/// The positions of the sensed obstacles of `scratch` at the end of every
/// rollout step `k = 1..=steps` (time `k h`), as the point-by-point path
/// computes them, into `scratch.px` and `scratch.py`.
fn predict_positions(scratch: &mut DwaScratch, h: f64, steps: usize) {
    scratch.px.clear();
    scratch.py.clear();
    scratch.pbox.clear();
    scratch.pstill.clear();
    for i in 0..scratch.ox.len() {
        let (ox, oy, vx, vy) = (scratch.ox[i], scratch.oy[i], scratch.vx[i], scratch.vy[i]);
        let mut b = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for k in 1..=steps {
            let tau = k as f64 * h;
            let (x, y) = (ox + vx * tau, oy + vy * tau);
            scratch.px.push(x);
            scratch.py.push(y);
            b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
        }
        scratch.pbox.push(b);
        scratch.pstill.push(vx == 0.0 && vy == 0.0);
    }
}

/// How a robot brakes from a sample in the braking checks: `first_steps`
/// steps of `h` seconds at the sample, then braking at `accel` with the
/// sample's curvature kept (so it stays on the sample's arc), until it is at
/// rest (at most 10,000 steps).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Braking {
    h: f64,
    first_steps: usize,
    accel: f64,
}

impl Braking {
    /// One control period `dt` at the sample, then the hardest braking of
    /// `robot`, in steps of `dt`.
    pub(crate) fn after_one_period(robot: &RobotSpec, dt: f64) -> Self {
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
    pub(crate) fn meets_map(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::local::SensedObstacle;
    use crate::rng::rng_from_seed;
    use rand::RngExt;

    fn bits(t: &Trajectory) -> [u64; 11] {
        [
            t.v,
            t.omega,
            t.start_theta,
            t.horizon,
            t.x,
            t.y,
            t.min_clearance,
            t.arc,
            t.hit_arc,
            t.end_clearance,
            t.contact,
        ]
        .map(f64::to_bits)
    }

    /// The batched rollout gives every field of the point-by-point path's
    /// trajectory bit for bit: near walls and far from them, static and
    /// moving obstacles, the robot outside and inside the margin, contacts.
    #[test]
    fn the_batched_rollout_equals_the_point_by_point_one() {
        let mut rows: Vec<String> = (0..24).map(|_| ".".repeat(30)).collect();
        for row in rows.iter_mut().take(16).skip(6) {
            row.replace_range(15..16, "#");
        }
        rows[20].replace_range(3..9, "######");
        let walls = Grid::from_rows(&rows).unwrap();
        let walls_field = DistanceField::new(&walls);
        // An open 100 x 100 map, the scene at its middle: the map is skipped.
        let open: Vec<String> = (0..100).map(|_| ".".repeat(100)).collect();
        let open = Grid::from_rows(&open).unwrap();
        let open_field = DistanceField::new(&open);
        let mut skipped_map = 0usize;
        let mut rng = rng_from_seed(24);
        let mut robot = RobotSpec::paper([0.0, 0.0]);
        let mut compared = 0usize;
        let mut contacts = 0usize;
        for case in 0..400 {
            let far = (case / 2) % 2 == 1;
            let (grid, field, shift) = if far {
                (&open, &open_field, 35.0)
            } else {
                (&walls, &walls_field, 0.0)
            };
            robot.radius = [0.5, 1.0, 0.2][case % 3];
            let n = 1 + case % 9;
            let radius = [0.0, 0.5, 0.3][case % 3];
            let sensed: Vec<SensedObstacle> = (0..n)
                .map(|_| SensedObstacle {
                    position: Point::new(
                        shift + rng.random_range(2.0..28.0),
                        shift + rng.random_range(2.0..22.0),
                    ),
                    radius,
                    velocity: if case % 2 == 0 {
                        Point::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5))
                    } else {
                        Point::default()
                    },
                })
                .collect();
            let state = RobotState {
                x: shift + rng.random_range(1.0..29.0),
                y: shift + rng.random_range(1.0..23.0),
                theta: rng.random_range(-3.2..3.2),
                v: rng.random_range(0.0..2.0),
                omega: rng.random_range(-0.7..0.7),
            };
            let ctx = LocalContext {
                state,
                local_goal: Point::new(
                    shift + rng.random_range(0.0..30.0),
                    shift + rng.random_range(0.0..24.0),
                ),
                final_goal: Point::new(28.0, 20.0),
                grid,
                field,
                sensed: &sensed,
                robot: &robot,
                dt: 0.1,
                t: 0.0,
            };
            let p = DwaParams {
                clearance_cap: [3.0, 1.0, 0.05, 1e6][case % 4],
                goal_reach_radius: 0.5,
                ..DwaParams::default()
            };
            let mut scratch = DwaScratch::default();
            let mut rollouts = Rollouts::prepare(&p, &ctx, &mut scratch);
            if !rollouts.batched {
                // Every obstacle beyond the cap's reach: the plain path only.
                assert!(scratch.ox.is_empty(), "case {case}");
                continue;
            }
            skipped_map += usize::from(!rollouts.use_map);
            for _ in 0..40 {
                let v = rng.random_range(-0.5..2.0);
                let w = rng.random_range(-0.8..0.8);
                rollouts.batched = true;
                let batched = rollouts.roll(&mut scratch, v, w);
                rollouts.batched = false;
                let plain = rollouts.roll(&mut scratch, v, w);
                assert_eq!(batched.reached_goal, plain.reached_goal, "case {case}");
                assert_eq!(
                    bits(&batched),
                    bits(&plain),
                    "case {case}: {batched:?} {plain:?}"
                );
                compared += 1;
                contacts += usize::from(plain.hit_arc.is_finite());
            }
        }
        assert!(
            contacts > 100 && contacts < compared / 2,
            "{contacts} of {compared}"
        );
        assert!(skipped_map > 50 && skipped_map < 350, "{skipped_map}");
    }

    /// Dropping the shadowed standing obstacles changes no field of any
    /// rollout of the dynamic window, batched or point by point, near walls
    /// and in the open, and drops some in most scenes: rows of obstacles
    /// (as PythonRobotics' world has), the farther ones behind the nearer.
    #[test]
    fn dropping_shadowed_obstacles_changes_no_rollout() {
        let open: Vec<String> = (0..40).map(|_| ".".repeat(40)).collect();
        let mut walled = open.clone();
        for row in walled.iter_mut().take(30).skip(10) {
            row.replace_range(20..21, "#");
        }
        let grids = [
            Grid::from_rows(&open).unwrap(),
            Grid::from_rows(&walled).unwrap(),
        ];
        let fields = [DistanceField::new(&grids[0]), DistanceField::new(&grids[1])];
        // PythonRobotics' robot: 1 m radius, -0.5 to 1 m/s, 40 deg/s.
        let robot = RobotSpec {
            radius: 1.0,
            min_speed: -0.5,
            max_speed: 1.0,
            max_yaw_rate: 40f64.to_radians(),
            max_accel: 0.2,
            max_yaw_accel: 40f64.to_radians(),
            ..RobotSpec::paper([0.0, 0.0])
        };
        let mut rng = rng_from_seed(31);
        let (mut compared, mut dropped, mut scenes_dropping) = (0usize, 0usize, 0usize);
        for case in 0..120 {
            let g = case % 2;
            let mut sensed = Vec::new();
            for _ in 0..(2 + case % 5) {
                // A row of three to five obstacles 0.5-1.5 m apart.
                let (x0, y0) = (rng.random_range(8.0..32.0), rng.random_range(8.0..32.0));
                let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let gap = rng.random_range(0.5..1.5);
                for k in 0..rng.random_range(3..6) {
                    let t = f64::from(k) * gap;
                    sensed.push(SensedObstacle {
                        position: Point::new(x0 + t * a.cos(), y0 + t * a.sin()),
                        radius: [0.0, 0.2][case % 2],
                        velocity: Point::default(),
                    });
                }
            }
            let state = RobotState {
                x: rng.random_range(10.0..30.0),
                y: rng.random_range(10.0..30.0),
                theta: rng.random_range(-3.2..3.2),
                v: rng.random_range(0.0..1.0),
                omega: rng.random_range(-0.6..0.6),
            };
            let ctx = LocalContext {
                state,
                local_goal: Point::new(rng.random_range(0.0..40.0), rng.random_range(0.0..40.0)),
                final_goal: Point::new(38.0, 38.0),
                grid: &grids[g],
                field: &fields[g],
                sensed: &sensed,
                robot: &robot,
                dt: 0.1,
                t: 0.0,
            };
            let p = DwaParams {
                clearance_cap: [3.0, 1.0, 1e6][case % 3],
                goal_reach_radius: 0.5,
                predict_time: 3.0,
                ..DwaParams::default()
            };
            let window = crate::model::DynamicWindow::of(&robot, state.v, state.omega, ctx.dt);
            let (mut all, mut kept) = (DwaScratch::default(), DwaScratch::default());
            let mut whole = Rollouts::prepare_with(&p, &ctx, &mut all, false);
            let mut fewer = Rollouts::prepare_with(&p, &ctx, &mut kept, true);
            assert!(!kept.ox.is_empty() || all.ox.is_empty(), "case {case}");
            dropped += all.ox.len() - kept.ox.len();
            scenes_dropping += usize::from(kept.ox.len() < all.ox.len());
            // Whether each cycle takes the batched path, kept before the
            // loop sets the flags sample by sample.
            let (whole_batched, fewer_batched) = (whole.batched(), fewer.batched());
            for _ in 0..30 {
                let v = rng.random_range(window.v_min..=window.v_max);
                let w = rng.random_range(window.omega_min..=window.omega_max);
                for batched in [true, false] {
                    whole.batched = batched && whole_batched;
                    fewer.batched = batched && fewer_batched;
                    let a = whole.roll(&mut all, v, w);
                    let b = fewer.roll(&mut kept, v, w);
                    assert_eq!(a.reached_goal, b.reached_goal, "case {case}");
                    assert_eq!(bits(&a), bits(&b), "case {case}: {a:?} {b:?}");
                    compared += 1;
                }
            }
        }
        assert_eq!(compared, 120 * 30 * 2);
        assert!(
            scenes_dropping > 60 && dropped > 200,
            "{scenes_dropping} scenes, {dropped} dropped"
        );
    }

    /// The robot at (10, 10) at 0.5 m/s, heading `theta`, its goal at
    /// (15, 10), on `g` with `sensed`.
    fn heading_at<'a>(
        g: &'a Grid,
        field: &'a DistanceField,
        sensed: &'a [SensedObstacle],
        robot: &'a RobotSpec,
        theta: f64,
    ) -> LocalContext<'a> {
        LocalContext {
            state: RobotState {
                x: 10.0,
                y: 10.0,
                theta,
                v: 0.5,
                omega: 0.0,
            },
            local_goal: Point::new(15.0, 10.0),
            final_goal: Point::new(15.0, 10.0),
            grid: g,
            field,
            sensed,
            robot,
            dt: 0.1,
            t: 0.0,
        }
    }

    /// The robot at (10, 10) heading +x at 0.5 m/s on an open 20 x 20 map,
    /// one sensed obstacle of radius 0.3 at (12, 10) moving at `velocity`:
    /// `f` of the cycle's rollouts (the braking check on moving obstacles)
    /// and their scratch.
    fn with_one_obstacle<R>(velocity: Point, f: impl FnOnce(&Rollouts<'_>, &DwaScratch) -> R) -> R {
        let g = Grid::from_rows(&vec![".".repeat(20); 20]).unwrap();
        let field = DistanceField::new(&g);
        let robot = RobotSpec::paper([0.0, 0.0]);
        let p = DwaParams {
            braking_check: BrakingCheck::Moving,
            ..DwaParams::default()
        };
        let sensed = [SensedObstacle {
            position: Point::new(12.0, 10.0),
            radius: 0.3,
            velocity,
        }];
        let ctx = heading_at(&g, &field, &sensed, &robot, 0.0);
        let mut scratch = DwaScratch::default();
        let rollouts = Rollouts::prepare(&p, &ctx, &mut scratch);
        f(&rollouts, &scratch)
    }

    /// The braking check applies once any sensed obstacle moves, along
    /// either axis alone.
    #[test]
    fn the_braking_check_applies_to_a_mover_along_one_axis() {
        for (velocity, moving) in [
            (Point::new(0.5, 0.0), true),
            (Point::new(0.0, -0.5), true),
            (Point::new(0.3, 0.2), true),
            (Point::default(), false),
        ] {
            with_one_obstacle(velocity, |rollouts, scratch| {
                assert_eq!(scratch.ox.len(), 1);
                assert_eq!(rollouts.check_braking, moving, "{velocity:?}");
            });
        }
    }

    /// One period at the sample's speed, then braking at `accel` until at
    /// rest: from 1 m/s at 1 m/s^2 in steps of 0.1 s, 0.1 m and then 0.45 m.
    #[test]
    fn braking_runs_one_period_then_decelerates_to_rest() {
        let braking = Braking {
            h: 0.1,
            first_steps: 1,
            accel: 1.0,
        };
        let mut points = Vec::new();
        let met = braking.path_any((0.0, 0.0, 1.0, 0.0), (1.0, 0.0), |x, y, tau| {
            points.push((x, y, tau));
            false
        });
        assert!(!met);
        // ten steps to rest, and one more when rounding leaves v just above 0
        assert!((10..=11).contains(&points.len()), "{points:?}");
        let mut x = 0.1;
        for (k, &(px, py, tau)) in points.iter().take(10).enumerate() {
            if k > 0 {
                x += 0.1 * (1.0 - 0.1 * k as f64);
            }
            assert!((px - x).abs() < 1e-12 && py == 0.0, "{k}: {px} vs {x}");
            assert!((tau - 0.1 * (k + 1) as f64).abs() < 1e-12);
        }
        assert!((x - 0.55).abs() < 1e-12);
        assert!((points[points.len() - 1].0 - 0.55).abs() < 1e-12);
        // On a curve the heading turns by w h a step, w = kappa v.
        let mut points = vec![(0.0, 0.0)];
        braking.path_any((0.0, 0.0, 1.0, 0.0), (1.0, 0.5), |x, y, _| {
            points.push((x, y));
            false
        });
        let heading: Vec<f64> = points
            .windows(2)
            .map(|s| (s[1].1 - s[0].1).atan2(s[1].0 - s[0].0))
            .collect();
        for (k, t) in heading.windows(2).take(9).enumerate() {
            let v = if k == 0 { 1.0 } else { 1.0 - 0.1 * k as f64 };
            assert!(
                (t[1] - t[0] - 0.5 * v * 0.1).abs() < 1e-12,
                "{k}: {heading:?}"
            );
        }
    }

    /// Braking toward a wall meets it when the stop comes within `need`
    /// of it, and not when the stop is short of that.
    #[test]
    fn braking_meets_the_map_within_its_stopping_distance() {
        let mut rows = vec![".".repeat(20); 5];
        for row in &mut rows {
            row.replace_range(10..11, "#");
        }
        let g = Grid::from_rows(&rows).unwrap();
        let field = DistanceField::new(&g);
        let braking = Braking {
            h: 0.1,
            first_steps: 1,
            accel: 1.0,
        };
        let at = |x: f64| RobotState {
            x,
            y: 2.5,
            theta: 0.0,
            v: 1.0,
            omega: 0.0,
        };
        // At rest 0.55 m on: 0.25 m short of the wall at x = 10 from 9.2, 0.45 m from 9.0.
        assert!(braking.meets_map(&at(9.2), (1.0, 0.0), &field, 0.3));
        assert!(!braking.meets_map(&at(9.0), (1.0, 0.0), &field, 0.3));
        assert!(!braking.meets_map(&at(9.2), (0.0, 0.5), &field, 0.3));
    }

    /// A robot inside the margin of an obstacle meets it only where it gets
    /// worse than at its start by more than 1e-9 m: a step that ends exactly
    /// at that threshold (exact arithmetic along the x axis) is no contact.
    #[test]
    fn a_rollout_exactly_at_the_contact_threshold_meets_nothing() {
        let g = Grid::new(20, 20)
            .unwrap()
            .with_origin(Point::new(-10.0, -10.0))
            .unwrap();
        let field = DistanceField::new(&g);
        let mut robot = RobotSpec::paper([0.0, 0.0]);
        robot.radius = 0.5;
        let p = DwaParams {
            rollout_dt: Some(1.0),
            predict_time: 1.0,
            safety_margin: 0.0,
            ..DwaParams::default()
        };
        // reach 1.0 + 0.5 at 1 m: the start's clearance is -0.5 m
        let sensed = [SensedObstacle {
            position: Point::new(1.0, 0.0),
            radius: 1.0,
            velocity: Point::default(),
        }];
        let ctx = LocalContext {
            state: RobotState {
                x: 0.0,
                y: 0.0,
                theta: 0.0,
                v: 0.0,
                omega: 0.0,
            },
            local_goal: Point::new(5.0, 0.0),
            final_goal: Point::new(5.0, 0.0),
            grid: &g,
            field: &field,
            sensed: &sensed,
            robot: &robot,
            dt: 0.1,
            t: 0.0,
        };
        let mut scratch = DwaScratch::default();
        let mut rollouts = Rollouts::prepare(&p, &ctx, &mut scratch);
        let threshold = -0.5 - 1e-9;
        assert_eq!(rollouts.threshold, threshold);
        // one step of 1 s at `delta` m/s: the clearance is exactly the threshold
        let delta = -threshold - 0.5;
        assert_eq!((1.0 - delta) - 1.5, threshold);
        assert!(rollouts.batched);
        for batched in [false, true] {
            rollouts.batched = batched;
            let at = rollouts.roll(&mut scratch, delta, 0.0);
            assert!(at.hit_arc.is_infinite(), "{at:?}");
            let past = rollouts.roll(&mut scratch, 2.0 * delta, 0.0);
            assert_eq!(past.hit_arc, 0.0, "{past:?}");
        }
    }

    /// The batched rollouts of a cycle's speeds each read their own speed's
    /// arc lengths: the `i`-th speed's trajectory equals the point-by-point
    /// one's bit for bit, for every speed of the cycle, not only the first.
    #[test]
    fn each_speed_of_a_batched_cycle_reads_its_own_arcs() {
        let mut rows: Vec<String> = (0..20).map(|_| ".".repeat(20)).collect();
        rows[14].replace_range(4..16, "############");
        let g = Grid::from_rows(&rows).unwrap();
        let field = DistanceField::new(&g);
        let robot = RobotSpec::paper([0.0, 0.0]);
        let sensed: Vec<SensedObstacle> = [(13.0, 10.5), (11.0, 7.0), (8.0, 12.0)]
            .iter()
            .map(|&(x, y)| SensedObstacle {
                position: Point::new(x, y),
                radius: 0.3,
                velocity: Point::default(),
            })
            .collect();
        let ctx = heading_at(&g, &field, &sensed, &robot, 0.3);
        let p = DwaParams::default();
        let mut scratch = DwaScratch::default();
        let mut rollouts = Rollouts::prepare(&p, &ctx, &mut scratch);
        assert!(rollouts.batched);
        scratch.vs = vec![0.0, 0.4, 0.9, 1.5, -0.3];
        rollouts.arcs(&mut scratch);
        let mut contacts = 0;
        for w in [-0.6, 0.0, 0.25] {
            rollouts.headings(&mut scratch, w);
            for (i, v) in scratch.vs.clone().into_iter().enumerate() {
                rollouts.batched = true;
                let batched = rollouts.roll_batched(&mut scratch, i, v, w);
                rollouts.batched = false;
                let plain = rollouts.roll(&mut scratch, v, w);
                assert_eq!(
                    bits(&batched),
                    bits(&plain),
                    "v {v} w {w}: {batched:?} {plain:?}"
                );
                contacts += usize::from(plain.hit_arc.is_finite());
            }
        }
        assert!(contacts > 0 && contacts < 15, "{contacts}");
    }

    /// Braking from a sample toward an oncoming mover meets it; braking
    /// from a sample backing away from it, or from a turn in place, does
    /// not.
    #[test]
    fn braking_meets_an_oncoming_mover_only_when_heading_for_it() {
        with_one_obstacle(Point::new(-0.2, 0.0), |rollouts, scratch| {
            assert!(rollouts.check_braking);
            assert!(rollouts.brakes_into_mover(scratch, 1.0, 0.0));
            assert!(!rollouts.brakes_into_mover(scratch, -0.3, 0.0));
            assert!(!rollouts.brakes_into_mover(scratch, 0.0, 0.5));
        });
    }

    /// The goal (15, 10), radius 0.3, counts as reached at any position of
    /// a rollout, the last ones past the four lanes included: 1 to 9
    /// positions 0.5 m apart from (10, 10), short of the goal, and the same
    /// with the last one moved onto the goal.
    #[test]
    fn a_rollout_reaches_the_goal_at_any_of_its_positions() {
        with_one_obstacle(Point::default(), |rollouts, _| {
            let ys = [10.0; 9];
            for n in 1..=9 {
                let mut xs: Vec<f64> = (0..n).map(|k| 10.0 + 0.5 * k as f64).collect();
                assert!(!rollouts.reaches_goal(&xs, &ys[..n]), "{n}");
                xs[n - 1] = 14.8;
                assert!(rollouts.reaches_goal(&xs, &ys[..n]), "{n}");
                xs[n - 1] = 14.6;
                assert!(!rollouts.reaches_goal(&xs, &ys[..n]), "{n}");
            }
        });
    }

    /// The braking is followed until its speed is zero, never cut short by
    /// the step count: one call at the sample, then one a braking step
    /// while the speed, less `accel h` a step, is above zero. From 0.4 m/s
    /// (either way) at 1 m/s^2 in steps of 0.1 s rounding leaves 2.8e-17
    /// m/s after four braking steps, and that step is called too (five
    /// calls); so from 1 m/s (eleven).
    #[test]
    fn braking_is_followed_until_its_speed_is_zero() {
        for (v0, accel, h, expected) in [
            (0.4, 1.0, 0.1, 5),
            (-0.4, 1.0, 0.1, 5),
            (1.0, 1.0, 0.1, 11),
            (0.3, 1.0, 0.1, 3),
            (0.25, 0.5, 0.1, 6),
            (0.7, 2.0, 0.05, 8),
        ] {
            let braking = Braking {
                h,
                first_steps: 1,
                accel,
            };
            let mut calls = 0;
            let met = braking.path_any((0.0, 0.0, 1.0, 0.0), (v0, 0.0), |_, _, _| {
                calls += 1;
                false
            });
            assert!(!met);
            let (mut v, mut moving) = (f64::abs(v0), 1);
            loop {
                v = (v - accel * h).max(0.0);
                if v == 0.0 {
                    break;
                }
                moving += 1;
            }
            assert_eq!((calls, moving), (expected, expected), "{v0} {accel} {h}");
        }
    }

    /// Two standing obstacles 2 mm apart at y = 0.5, their bisector the
    /// line x = `bisector`, the robot at the origin with a reach of 1 m.
    /// With the bisector at x = 0.999 the farther obstacle is the nearer
    /// at (1, 0), a point of the reach, by 4e-6 m: it is kept, though it
    /// misses the margin by less than 1e-6 far^2. With the bisector at
    /// x = 1.1 it is nearer nowhere in the reach and is dropped.
    #[test]
    fn an_obstacle_nearest_at_the_edge_of_the_reach_is_kept() {
        for (bisector, kept) in [(0.999, 2), (1.1, 1)] {
            let (near, far) = (bisector - 1e-3, bisector + 1e-3);
            let mut s = DwaScratch {
                ox: vec![far, near],
                oy: vec![0.5, 0.5],
                vx: vec![0.0, 0.0],
                vy: vec![0.0, 0.0],
                reach: vec![0.3, 0.3],
                uniform: true,
                ..DwaScratch::default()
            };
            drop_shadowed(&mut s, Point::new(0.0, 0.0), 1.0);
            assert_eq!(s.ox.len(), kept, "{bisector}: {:?}", s.ox);
            assert_eq!(s.ox.last(), Some(&near), "{bisector}: {:?}", s.ox);
            assert_eq!(s.reach.len(), kept);
        }
        let edge = Point::new(1.0, 0.0);
        let (a, b) = (Point::new(1.0, 0.5), Point::new(0.998, 0.5));
        assert!(edge.distance(a) < edge.distance(b));
    }

    /// An obstacle moving along one axis alone moves in the batched
    /// rollout as in the point-by-point one: head-on along x and across
    /// along y, on an open map the rollouts never come near.
    #[test]
    fn a_mover_along_one_axis_moves_in_the_batched_rollout() {
        let g = Grid::from_rows(&vec![".".repeat(60); 60]).unwrap();
        let field = DistanceField::new(&g);
        let robot = RobotSpec::paper([0.0, 0.0]);
        let p = DwaParams::default();
        for (at, velocity) in [
            (Point::new(33.0, 30.0), Point::new(-0.8, 0.0)),
            (Point::new(31.5, 28.0), Point::new(0.0, 0.8)),
        ] {
            let sensed = [SensedObstacle {
                position: at,
                radius: 0.3,
                velocity,
            }];
            let mut ctx = heading_at(&g, &field, &sensed, &robot, 0.0);
            ctx.state.x = 30.0;
            ctx.state.y = 30.0;
            let mut scratch = DwaScratch::default();
            let mut rollouts = Rollouts::prepare(&p, &ctx, &mut scratch);
            assert!(rollouts.batched && !rollouts.use_map);
            for (v, w) in [(0.5, 0.0), (0.6, 0.1), (0.4, -0.1)] {
                rollouts.batched = true;
                let batched = rollouts.roll(&mut scratch, v, w);
                rollouts.batched = false;
                let plain = rollouts.roll(&mut scratch, v, w);
                assert!(plain.min_clearance < p.clearance_cap, "{plain:?}");
                assert_eq!(bits(&batched), bits(&plain), "{batched:?} {plain:?}");
            }
        }
    }
}
