//! The scoring terms of J (Eq. 16), each a critic with its weight, in the
//! manner of Nav2 DWB's trajectory critics: a critic reads a rolled-out
//! [`Trajectory`] and gives its raw term (larger is better); the terms are
//! normalised over the admissible samples ([`Normalisation`]) and summed with
//! their weights.
//!
//! One file per term: [`heading`], [`clearance`] and [`velocity`]. A new
//! term is a new file here, `NAME.rs`, whose type implements [`Critic`]
//! (its weight and parameters read from [`DwaParams`] in [`Critic::of`]),
//! and one line `NAME: Type,` in the registry below: the registry declares
//! the module, the field of [`Critics`], the raw value in
//! [`super::Sample::terms`] with its accessor `Sample::NAME()`, and the
//! term's place in the sum of J (the order of the registry).

use super::rollout::Trajectory;
use super::{Evaluation, Sample};
use crate::local::dwa_params::Normalisation;
use crate::local::{DwaParams, LocalContext};

/// One scoring term of J.
pub trait Critic {
    /// The critic of `p` for the cycle of `ctx` (its local goal, its robot).
    fn of(p: &DwaParams, ctx: &LocalContext) -> Self
    where
        Self: Sized;
    /// The term's name, as in `DwaParams` (`heading`, `clearance`, `velocity`).
    fn name(&self) -> &'static str;
    /// Its weight in J (mu, eta, lambda of Eq. 16).
    fn weight(&self) -> f64;
    /// Its raw value for one trajectory (larger is better).
    fn raw(&self, t: &Trajectory) -> f64;
}

/// The registry of J's terms: each line `NAME: Type` is the module
/// `critics/NAME.rs` and its critic; the order is the order of Eq. 16 and of
/// the sum.
macro_rules! critics {
    ($($name:ident: $ty:ident,)*) => {
        $(
            pub mod $name;
            pub use $name::$ty;
        )*

        /// Number of terms of J.
        pub const TERMS: usize = [$(stringify!($name)),*].len();

        /// The index of each term in [`Sample::terms`].
        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy)]
        enum Term {
            $($name,)*
        }

        /// The critics of one cycle, in the order of Eq. 16.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Critics {
            $(
                #[doc = concat!("The `", stringify!($name), "` term ([`", stringify!($ty), "`]).")]
                pub $name: $ty,
            )*
            /// How the terms are scaled before weighting.
            pub normalisation: Normalisation,
        }

        impl Critics {
            /// The critics of `p` for the cycle of `ctx` (its local goal, its robot).
            pub fn of(p: &DwaParams, ctx: &LocalContext) -> Self {
                Critics {
                    $($name: <$ty as Critic>::of(p, ctx),)*
                    normalisation: p.normalisation,
                }
            }

            /// Every critic, in the order of Eq. 16.
            pub fn all(&self) -> [&dyn Critic; TERMS] {
                [$(&self.$name),*]
            }

            /// The raw terms of trajectory `t`, in the order of [`Critics::all`].
            pub fn raw(&self, t: &Trajectory) -> [f64; TERMS] {
                [$(self.$name.raw(t)),*]
            }
        }

        impl Sample {
            $(
                #[doc = concat!("The raw `", stringify!($name), "` term ([`", stringify!($ty), "`]).")]
                pub fn $name(&self) -> f64 {
                    self.terms[Term::$name as usize]
                }
            )*
        }
    };
}

critics! {
    heading: HeadingCritic,
    clearance: ClearanceCritic,
    velocity: VelocityCritic,
}

impl Critics {
    /// The raw terms of `s`, in the order of [`Critics::all`].
    pub fn terms(s: &Sample) -> [f64; TERMS] {
        s.terms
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::distance::DistanceField;
    use crate::grid::{Grid, Point};
    use crate::local::{RobotSpec, RobotState};

    fn sample(terms: [f64; TERMS], admissible: bool) -> Sample {
        Sample {
            v: 0.0,
            omega: 0.0,
            terms,
            margin: 1.0,
            dist: f64::INFINITY,
            score: f64::NEG_INFINITY,
            admissible,
        }
    }

    /// J of every sample under `normalisation`, and the best, for three
    /// admissible samples (the velocity term equal in all) and a refused one.
    fn scored(normalisation: Normalisation) -> (Vec<f64>, Option<usize>, [f64; TERMS]) {
        let rows: Vec<String> = (0..10).map(|_| ".".repeat(10)).collect();
        let grid = Grid::from_rows(&rows).unwrap();
        let field = DistanceField::new(&grid);
        let robot = RobotSpec::paper([0.0, 0.0]);
        let ctx = LocalContext {
            state: RobotState {
                x: 5.0,
                y: 5.0,
                theta: 0.0,
                v: 0.5,
                omega: 0.0,
            },
            local_goal: Point::new(8.0, 5.0),
            final_goal: Point::new(8.0, 5.0),
            grid: &grid,
            field: &field,
            sensed: &[],
            robot: &robot,
            dt: 0.1,
            t: 0.0,
        };
        let p = DwaParams {
            normalisation,
            ..DwaParams::default()
        };
        let critics = Critics::of(&p, &ctx);
        let weights = critics.all().map(|c| c.weight());
        let mut e = Evaluation {
            samples: vec![
                sample([1.0, 0.5, 0.3], true),
                sample([3.0, 0.25, 0.3], true),
                sample([9.0, 9.0, 9.0], false),
                sample([2.0, 1.0, 0.3], true),
            ],
            ..Evaluation::default()
        };
        critics.score(&mut e);
        (e.samples.iter().map(|s| s.score).collect(), e.best, weights)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn j_sums_the_weighted_terms_normalised_over_the_admissible_samples() {
        // J of the admissible samples 0, 1 and 3 (terms below) as `want`
        // gives it, sample 2 refused, the best their argmax.
        let check = |j: &[f64], best: Option<usize>, want: &dyn Fn([f64; 3]) -> f64| {
            for (k, t) in [
                (0, [1.0, 0.5, 0.3]),
                (1, [3.0, 0.25, 0.3]),
                (3, [2.0, 1.0, 0.3]),
            ] {
                assert!(close(j[k], want(t)), "{k}: {} != {}", j[k], want(t));
            }
            assert_eq!(j[2], f64::NEG_INFINITY);
            let argmax = [0, 1, 3].into_iter().max_by(|&a, &b| j[a].total_cmp(&j[b]));
            assert_eq!(best, argmax);
        };

        let (j, best, w) = scored(Normalisation::Sum);
        assert!(w.iter().all(|&w| w > 0.0), "{w:?}");
        // Sums over the admissible samples: 6, 1.75, 0.9.
        check(&j, best, &|t| {
            w[0] * t[0] / 6.0 + w[1] * t[1] / 1.75 + w[2] * t[2] / 0.9
        });

        let (j, best, w) = scored(Normalisation::MinMax);
        // Ranges 1..3 and 0.25..1; the equal velocity terms count 0.
        check(&j, best, &|t| {
            w[0] * (t[0] - 1.0) / 2.0 + w[1] * (t[1] - 0.25) / 0.75
        });

        let (j, _, w) = scored(Normalisation::Raw);
        assert!(close(j[1], w[0] * 3.0 + w[1] * 0.25 + w[2] * 0.3));
    }

    /// A term that is 0 in every admissible sample (a stopped window's
    /// velocity term) counts 0 under the sum normalisation, not 0 / 0; of
    /// two samples with the same J the first is the best.
    #[test]
    fn a_term_summing_to_zero_counts_zero_and_ties_keep_the_first() {
        let critics = Critics {
            heading: HeadingCritic {
                weight: 1.0,
                goal: Point::new(1.0, 0.0),
            },
            clearance: ClearanceCritic {
                weight: 1.0,
                cap: 1.0,
            },
            velocity: VelocityCritic {
                weight: 1.0,
                min_speed: 0.0,
            },
            normalisation: Normalisation::Sum,
        };
        let mut e = Evaluation {
            samples: vec![
                sample([1.0, 1.0, 0.0], true),
                sample([3.0, 1.0, 0.0], true),
                sample([3.0, 1.0, 0.0], true),
            ],
            ..Evaluation::default()
        };
        critics.score(&mut e);
        let j: Vec<f64> = e.samples.iter().map(|s| s.score).collect();
        assert!(close(j[0], 1.0 / 7.0 + 1.0 / 3.0), "{j:?}");
        assert!(close(j[1], 3.0 / 7.0 + 1.0 / 3.0), "{j:?}");
        assert_eq!(j[1], j[2]);
        assert_eq!(e.best, Some(1));
    }
}
