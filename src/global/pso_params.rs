//! Parameters of the particle swarm planner (the `[pso]` section of a scenario).
//!
//! The defaults and why they were chosen are in `docs/algorithms.md`, section "PSO".

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::global::aco_params::{check_count, check_f64, check_work};

/// Parameters of the PSO global planner ([`crate::global::pso::Pso`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PsoParams {
    /// Particles in the swarm.
    pub particles: usize,
    /// Iterations (swarm evaluations; the first evaluates the initial swarm).
    pub iterations: usize,
    /// Intermediate waypoints each particle encodes (K).
    pub waypoints: usize,
    /// Inertia weight at the first iteration (the linear schedule starts here).
    pub w_max: f64,
    /// Inertia weight at the last iteration; `w_min <= w_max`.
    pub w_min: f64,
    /// Cognitive coefficient c1 (pull towards the particle's own best).
    pub c1: f64,
    /// Social coefficient c2 (pull towards the swarm's best).
    pub c2: f64,
    /// Velocity clamp per coordinate, as a fraction of the map's width (x) or height (y).
    pub v_max: f64,
    /// Fitness penalty, in cells of length, per blocked cell a decoded path meets.
    pub collision_penalty: f64,
    /// Iterations without improvement of the swarm's best before the escape rule fires.
    pub stagnation: usize,
    /// Fraction of the swarm (the worst personal bests) re-initialised on stagnation.
    pub reinit_fraction: f64,
    /// Personal bests (best fitness first) repaired and pruned at the end as
    /// candidates for the result, besides the swarm's best; at most `particles` count.
    pub finalists: usize,
}

impl Default for PsoParams {
    fn default() -> Self {
        PsoParams {
            particles: 40,
            iterations: 100,
            waypoints: 4,
            w_max: 0.9,
            w_min: 0.4,
            c1: 2.0,
            c2: 2.0,
            v_max: 0.1,
            collision_penalty: 2.0,
            stagnation: 15,
            reinit_fraction: 0.5,
            finalists: 40,
        }
    }
}

impl PsoParams {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<()> {
        check_count("particles", self.particles, 1, 100_000)?;
        check_count("iterations", self.iterations, 1, 1_000_000)?;
        check_work("iterations", self.iterations, "particles", self.particles)?;
        check_count("waypoints", self.waypoints, 1, 64)?;
        check_f64("w_max", self.w_max, 0.0, 2.0, "[0, 2]")?;
        check_f64("w_min", self.w_min, 0.0, 2.0, "[0, 2]")?;
        if self.w_min > self.w_max {
            return Err(Error::out_of_range(
                "w_min",
                self.w_min,
                &format!("[0, w_max = {}]", self.w_max),
            ));
        }
        check_f64("c1", self.c1, 0.0, 10.0, "[0, 10]")?;
        check_f64("c2", self.c2, 0.0, 10.0, "[0, 10]")?;
        if !(self.v_max.is_finite() && self.v_max > 0.0 && self.v_max <= 1.0) {
            return Err(Error::out_of_range("v_max", self.v_max, "(0, 1]"));
        }
        if !(self.collision_penalty.is_finite()
            && self.collision_penalty > 0.0
            && self.collision_penalty <= 1e6)
        {
            return Err(Error::out_of_range(
                "collision_penalty",
                self.collision_penalty,
                "(0, 1e6]",
            ));
        }
        check_count("stagnation", self.stagnation, 1, 1_000_000)?;
        check_f64("reinit_fraction", self.reinit_fraction, 0.0, 1.0, "[0, 1]")?;
        check_count("finalists", self.finalists, 0, 100_000)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        PsoParams::default().validate().unwrap();
    }

    #[test]
    fn rejects_bad_values_naming_the_field() {
        let cases: Vec<(&str, PsoParams)> = vec![
            (
                "particles",
                PsoParams {
                    particles: 0,
                    ..PsoParams::default()
                },
            ),
            (
                "iterations",
                PsoParams {
                    iterations: 0,
                    ..PsoParams::default()
                },
            ),
            (
                "waypoints",
                PsoParams {
                    waypoints: 0,
                    ..PsoParams::default()
                },
            ),
            (
                "w_max",
                PsoParams {
                    w_max: f64::NAN,
                    ..PsoParams::default()
                },
            ),
            (
                "w_min",
                PsoParams {
                    w_min: 0.95,
                    ..PsoParams::default()
                },
            ),
            (
                "c1",
                PsoParams {
                    c1: -1.0,
                    ..PsoParams::default()
                },
            ),
            (
                "c2",
                PsoParams {
                    c2: f64::INFINITY,
                    ..PsoParams::default()
                },
            ),
            (
                "v_max",
                PsoParams {
                    v_max: 0.0,
                    ..PsoParams::default()
                },
            ),
            (
                "collision_penalty",
                PsoParams {
                    collision_penalty: f64::NAN,
                    ..PsoParams::default()
                },
            ),
            (
                "stagnation",
                PsoParams {
                    stagnation: 0,
                    ..PsoParams::default()
                },
            ),
            (
                "finalists",
                PsoParams {
                    finalists: 100_001,
                    ..PsoParams::default()
                },
            ),
            (
                "reinit_fraction",
                PsoParams {
                    reinit_fraction: 1.5,
                    ..PsoParams::default()
                },
            ),
        ];
        for (field, p) in cases {
            let e = p.validate().unwrap_err();
            assert_eq!(e.field(), Some(field), "{e}");
            assert!(e.message().contains("expected"), "{e}");
        }
    }

    #[test]
    fn toml_rejects_unknown_keys_and_fills_defaults() {
        let p: PsoParams = toml::from_str("particles = 12").unwrap();
        assert_eq!(p.particles, 12);
        assert_eq!(p.iterations, PsoParams::default().iterations);
        assert!(toml::from_str::<PsoParams>("swarm = 3").is_err());
    }
}
