//! The planner registry: the combinations of a global and a local planner
//! ([`Combo`], the paper's [`COMBOS`]) and the planners of a kind configured
//! from a scenario's sections.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};
use crate::global::registry::{PlannerParams, planner};
use crate::global::{GlobalPlanner, PlannerKind};
use crate::local::qdwa::{Mode as QdwaMode, QdwaPlanner};
use crate::local::qtable::QTable;
use crate::local::{Dwa, LocalPlanner};
use crate::scenario::Scenario;

/// The local planners.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum LocalKind {
    /// The dynamic window approach (Eq. 12-16).
    Dwa,
    /// DWA with the Q-learning policy (Section 3.2).
    Qdwa,
}

impl LocalKind {
    /// Both local planners.
    pub const ALL: [LocalKind; 2] = [LocalKind::Dwa, LocalKind::Qdwa];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            LocalKind::Dwa => "dwa",
            LocalKind::Qdwa => "qdwa",
        }
    }
}

impl fmt::Display for LocalKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LocalKind {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        LocalKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                Error::bad_input(format!("unknown local planner {s:?}, expected dwa or qdwa"))
                    .with_field("local")
            })
    }
}

/// A global and a local planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Combo {
    /// The global planner.
    pub global: PlannerKind,
    /// The local planner.
    pub local: LocalKind,
    /// The navigator preset the combination runs with, when it is one
    /// (`default`); `None` runs it with the navigator it is given.
    pub preset: Option<super::preset::Preset>,
}

/// The paper's combinations, in the order of Tables 7 and 8.
pub const COMBOS: [Combo; 5] = [
    Combo::new(PlannerKind::Aco, LocalKind::Dwa),
    Combo::new(PlannerKind::Iaco, LocalKind::Dwa),
    Combo::new(PlannerKind::Aco, LocalKind::Qdwa),
    Combo::new(PlannerKind::Iaco, LocalKind::Qdwa),
    Combo::new(PlannerKind::Pso, LocalKind::Dwa),
];

impl Combo {
    /// A combination.
    pub const fn new(global: PlannerKind, local: LocalKind) -> Self {
        Combo {
            global,
            local,
            preset: None,
        }
    }

    /// The default navigator ([`super::preset::Preset::Default`]) as a
    /// combination: `default` in `--algorithms`.
    pub const fn default_navigator() -> Self {
        Combo {
            global: PlannerKind::Iaco,
            local: LocalKind::Qdwa,
            preset: Some(super::preset::Preset::Default),
        }
    }

    /// The algorithm id: `GLOBAL-LOCAL` (`iaco-qdwa`, ...), or the preset's
    /// name (`default`).
    pub fn name(&self) -> String {
        match self.preset {
            Some(p) => p.name().to_string(),
            None => format!("{}-{}", self.global.name(), self.local.name()),
        }
    }
}

impl fmt::Display for Combo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for Combo {
    type Err = Error;

    /// Parses `GLOBAL-LOCAL`, the local planner after the last `-`, or
    /// `default` (the default navigator).
    fn from_str(s: &str) -> Result<Self> {
        if s == "default" {
            return Ok(Combo::default_navigator());
        }
        let bad = || {
            Error::bad_input(format!(
                "unknown algorithm {s:?}, expected default or GLOBAL-LOCAL such as {}",
                COMBOS.map(|c| c.name()).join(", ")
            ))
            .with_field("algorithm")
        };
        let (g, l) = s.rsplit_once('-').ok_or_else(bad)?;
        Ok(Combo::new(
            g.parse().map_err(|_| bad())?,
            l.parse().map_err(|_| bad())?,
        ))
    }
}

/// The iterative planners' parameters of a scenario (its `[aco]` and `[pso]` sections).
pub fn planner_params(scenario: &Scenario) -> PlannerParams {
    PlannerParams {
        aco: scenario.spec.aco.clone(),
        pso: scenario.spec.pso.clone(),
    }
}

/// The global planner of `kind` with the scenario's parameters.
pub fn global_planner(
    kind: PlannerKind,
    scenario: &Scenario,
) -> Result<Box<dyn GlobalPlanner + Send + Sync>> {
    planner(kind, &planner_params(scenario))
}

/// The local planner registry: `kind` with the scenario's `[dwa]` (and
/// `[qdwa]`) sections. QDWA starts from `table` (else the biased initial
/// table of Section 3.2.5) and learns online, its exploration seeded by `seed`.
pub fn local_planner(
    kind: LocalKind,
    scenario: &Scenario,
    table: Option<QTable>,
    seed: u64,
) -> Result<Box<dyn LocalPlanner + Send>> {
    local_planner_in(kind, scenario, table, QdwaMode::Learning, seed)
}

/// [`local_planner`] with QDWA's mode (learning or frozen) chosen.
pub fn local_planner_in(
    kind: LocalKind,
    scenario: &Scenario,
    table: Option<QTable>,
    mode: QdwaMode,
    seed: u64,
) -> Result<Box<dyn LocalPlanner + Send>> {
    let dwa_params = scenario.spec.dwa.clone();
    dwa_params.validate().map_err(|e| e.in_section("dwa"))?;
    let dwa = Dwa::new(dwa_params);
    match kind {
        LocalKind::Dwa => Ok(Box::new(dwa)),
        LocalKind::Qdwa => {
            let params = scenario.spec.qdwa.clone();
            let table = match table {
                Some(t) => t,
                None => QdwaPlanner::initial_table(&params, &scenario.spec.robot)
                    .map_err(|e| e.in_section("qdwa"))?,
            };
            Ok(Box::new(
                QdwaPlanner::new(dwa, params, table, mode, seed)
                    .map_err(|e| e.in_section("qdwa"))?,
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for c in COMBOS {
            assert_eq!(c.name().parse::<Combo>().unwrap(), c);
        }
        let c: Combo = "aco-elitist-qdwa".parse().unwrap();
        assert_eq!(c.global, PlannerKind::AcoElitist);
        assert_eq!(c.local, LocalKind::Qdwa);
        assert!("iaco".parse::<Combo>().is_err());
        assert!("iaco-foo".parse::<Combo>().is_err());
        assert!("foo-dwa".parse::<Combo>().is_err());
        assert_eq!(COMBOS[3].name(), "iaco-qdwa");
    }
}
