//! Navigator presets: the default navigator and Algorithm 1 as the paper
//! states it (docs/navigator.md).
//!
//! | | `default` | `paper` |
//! | --- | --- | --- |
//! | global planner | IACO | IACO |
//! | local planner | QDWA | QDWA |
//! | while an unknown obstacle is sensed | yield to movers, else QDWA | QDWA |
//! | replanning | when the robot's map blocks the route | never |
//! | the robot's map | sensed cells and discs that stand still | sensed cells |
//! | recoveries | replan, back up, rotate, wait | none |
//!
//! `navigate SCENARIO` with no options runs `default`; every experiment of
//! the paper (`experiment paper` and its parts) runs `paper`, whose
//! navigator parameters are [`NavParams::default`].

use crate::global::PlannerKind;
use crate::nav::{AvoidPolicy, NavParams, Replan};

use super::registry::{Combo, LocalKind};

/// A navigator preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, clap::ValueEnum)]
pub enum Preset {
    /// The project's best navigator.
    #[default]
    Default,
    /// Algorithm 1 as the paper states it.
    Paper,
}

impl Preset {
    /// Its name: `default` or `paper`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Default => "default",
            Preset::Paper => "paper",
        }
    }

    /// Its global and local planners.
    pub fn combo(self) -> Combo {
        match self {
            Preset::Default => Combo::default_navigator(),
            Preset::Paper => Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
        }
    }

    /// Its navigator parameters: [`Preset::apply`] on the code defaults.
    pub fn nav_params(self) -> NavParams {
        let mut p = NavParams::default();
        self.apply(&mut p);
        p
    }

    /// Sets the preset's choices in `params` (a scenario's `[nav]`): the
    /// paper's changes nothing (the code defaults are Algorithm 1); the
    /// default navigator's yields, replans, maps what stands still,
    /// recovers, supposes that a mover it follows may stop or turn back,
    /// falls back to an evasive manoeuvre (else the least close one) when
    /// no speed is passively safe, and refines routes on finer lattices
    /// when needed. The passage layer
    /// (`nav.passage.enabled`) stays off: on the paper's State 1 it holds
    /// the robot at gaps the movers keep crossing (docs/navigator.md,
    /// "Passages").
    pub fn apply(self, params: &mut NavParams) {
        if self == Preset::Default {
            params.avoid = AvoidPolicy::Yield;
            params.replan = Replan::Blocked;
            params.map.static_discs = true;
            params.recovery.enabled = true;
            params.yielding.fallback = crate::local::yielding::Fallback::Evade;
            params.yielding.follow = crate::local::yielding::Follow::Reverse;
            params.refine.finer = 2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_preset_is_algorithm_1_and_the_default_adds_the_layers() {
        let paper = Preset::Paper.nav_params();
        assert_eq!(paper, NavParams::default());
        assert_eq!(paper.avoid, AvoidPolicy::Local);
        assert_eq!(paper.replan, Replan::Never);
        assert!(!paper.map.static_discs && !paper.recovery.enabled);
        let d = Preset::Default.nav_params();
        assert!(d.map.static_discs && d.recovery.enabled);
        assert!(!paper.passage.enabled && !d.passage.enabled);
        assert_eq!((d.avoid, d.replan), (AvoidPolicy::Yield, Replan::Blocked));
        // Supposing that every mover may stop is an option; a followed
        // one may stop or turn back (docs/navigator.md).
        use crate::local::yielding::{Fallback, Follow, Predict};
        assert_eq!(d.yielding.predict, Predict::Constant);
        assert_eq!(
            (d.yielding.follow, d.yielding.fallback),
            (Follow::Reverse, Fallback::Evade)
        );
        assert_eq!(d.yielding.head_on_hold, 0.0);
        assert!(d.validate().is_ok());
    }
}
