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
use super::route::RefineParams;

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

    /// Its route refinement: the paper's keeps [`RefineParams::default`];
    /// the default navigator searches finer lattices when the first finds
    /// no route ([`RefineParams::finer`] = 2).
    pub fn refine_params(self) -> RefineParams {
        match self {
            Preset::Paper => RefineParams::default(),
            Preset::Default => RefineParams {
                finer: 2,
                ..RefineParams::default()
            },
        }
    }

    /// Its navigator parameters.
    pub fn nav_params(self) -> NavParams {
        let paper = NavParams::default();
        match self {
            Preset::Paper => paper,
            Preset::Default => {
                let mut p = paper;
                p.avoid = AvoidPolicy::Yield;
                p.replan = Replan::Blocked;
                p.map.static_discs = true;
                p.recovery.enabled = true;
                p.yielding.fallback = crate::local::yielding::Fallback::Least;
                p
            }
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
        assert_eq!((d.avoid, d.replan), (AvoidPolicy::Yield, Replan::Blocked));
        assert!(d.validate().is_ok());
    }
}
