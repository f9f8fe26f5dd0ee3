//! The scoring terms of J (Eq. 16), each a critic with its weight, in the
//! manner of Nav2 DWB's trajectory critics: a critic reads a rolled-out
//! [`Trajectory`] and gives its raw term (larger is better); the terms are
//! normalised over the admissible samples ([`Normalisation`]) and summed with
//! their weights.
//!
//! One file per term: [`heading`], [`clearance`] and [`velocity`]. A new
//! term is a new file here implementing [`Critic`], a field of [`Critics`]
//! and of [`super::Sample`] (its raw value), and its place in
//! [`Critics::terms`].

pub mod clearance;
pub mod heading;
pub mod velocity;

pub use clearance::ClearanceCritic;
pub use heading::HeadingCritic;
pub use velocity::VelocityCritic;

use super::rollout::Trajectory;
use super::{Evaluation, Sample};
use crate::local::dwa_params::Normalisation;
use crate::local::{DwaParams, LocalContext};

/// One scoring term of J.
pub trait Critic {
    /// The term's name, as in `DwaParams` (`heading`, `clearance`, `velocity`).
    fn name(&self) -> &'static str;
    /// Its weight in J (mu, eta, lambda of Eq. 16).
    fn weight(&self) -> f64;
    /// Its raw value for one trajectory (larger is better).
    fn raw(&self, t: &Trajectory) -> f64;
}

/// Number of terms of J.
pub const TERMS: usize = 3;

/// The critics of one cycle, in the order of Eq. 16.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Critics {
    /// mu: facing the local goal at the rollout's end.
    pub heading: HeadingCritic,
    /// eta: the smallest clearance along the rollout.
    pub clearance: ClearanceCritic,
    /// lambda: speed.
    pub velocity: VelocityCritic,
    /// How the terms are scaled before weighting.
    pub normalisation: Normalisation,
}

impl Critics {
    /// The critics of `p` for the cycle of `ctx` (its local goal, its robot).
    pub fn of(p: &DwaParams, ctx: &LocalContext) -> Self {
        Critics {
            heading: HeadingCritic {
                weight: p.heading_weight,
                goal: ctx.local_goal,
            },
            clearance: ClearanceCritic {
                weight: p.clearance_weight,
                cap: p.clearance_cap,
            },
            velocity: VelocityCritic {
                weight: p.velocity_weight,
                min_speed: ctx.robot.min_speed,
            },
            normalisation: p.normalisation,
        }
    }

    /// Every critic, in the order of Eq. 16.
    pub fn all(&self) -> [&dyn Critic; TERMS] {
        [&self.heading, &self.clearance, &self.velocity]
    }

    /// The raw terms of `s`, in the order of [`Critics::all`].
    pub fn terms(s: &Sample) -> [f64; TERMS] {
        [s.heading, s.clearance, s.velocity]
    }

    /// Eq. 16 over the admissible samples of `out`: each sample's score and
    /// the best one (ties: the first).
    pub fn score(&self, out: &mut Evaluation) {
        let adm = || out.samples.iter().filter(|s| s.admissible);
        if adm().next().is_none() {
            return;
        }
        let mut sum = [0.0; TERMS];
        let mut lo = [f64::INFINITY; TERMS];
        let mut hi = [f64::NEG_INFINITY; TERMS];
        for s in adm() {
            for (k, t) in Critics::terms(s).into_iter().enumerate() {
                sum[k] += t;
                lo[k] = lo[k].min(t);
                hi[k] = hi[k].max(t);
            }
        }
        let weights = self.all().map(|c| c.weight());
        let mut best: Option<(usize, f64)> = None;
        for (i, s) in out.samples.iter_mut().enumerate() {
            if !s.admissible {
                continue;
            }
            let t = Critics::terms(s);
            let mut j = 0.0;
            for k in 0..TERMS {
                let n = match self.normalisation {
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
}
