//! The scenarios compiled into the binary: the paper's experiments (Section 5)
//! and a reference configuration, each a TOML file under `scenarios/` of the
//! repository, included verbatim so `iaco-qdwa scenarios --show NAME` prints
//! exactly the text that is parsed. Their maps are inline rows, so every text is
//! self-contained and can be copied, edited and loaded as a file.
//!
//! The designs and their measured facts are documented in `docs/scenarios.md`.

use std::path::Path;

use crate::error::Result;

use super::{Scenario, parse_scenario};

/// A scenario compiled into the binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EmbeddedScenario {
    /// The name it is known by (`iaco-qdwa navigate NAME`); equals the file's `name` key.
    pub name: &'static str,
    /// A one-line summary for listings.
    pub summary: &'static str,
    /// The TOML text, exactly as in `scenarios/NAME.toml`.
    pub toml: &'static str,
}

impl EmbeddedScenario {
    /// Parses and validates the scenario. Errors name `embedded:NAME.toml`.
    pub fn load(&self) -> Result<Scenario> {
        let file = format!("embedded:{}.toml", self.name);
        parse_scenario(
            self.toml,
            Path::new(&file),
            Path::new("scenarios"),
            self.name,
        )
    }
}

macro_rules! embedded {
    ($name:literal, $summary:literal) => {
        EmbeddedScenario {
            name: $name,
            summary: $summary,
            toml: include_str!(concat!("../../scenarios/", $name, ".toml")),
        }
    };
}

static SCENARIOS: &[EmbeddedScenario] = &[
    embedded!(
        "static-simple",
        "Sec. 5.1, Fig. 4: simple 20 x 30 static map, seven blocks (global planners)"
    ),
    embedded!(
        "static-complex",
        "Sec. 5.1, Fig. 5: complex 20 x 30 static map with walls and dead-end pockets (global planners)"
    ),
    embedded!(
        "local-20x20",
        "Sec. 5.2: free 20 x 20 map, 10 unknown circular obstacles, corner to corner (DWA vs QDWA)"
    ),
    embedded!(
        "dynamic-state1",
        "Sec. 5.3, Fig. 9, State 1: dense 20 x 30 map, three movers patrol 3 m vertically (hybrids)"
    ),
    embedded!(
        "dynamic-state2",
        "Sec. 5.3, Fig. 9, State 2: the State 1 map, movers patrol 6 m vertically (hybrids)"
    ),
    embedded!(
        "dynamic-state1-centred",
        "Sec. 5.3, Fig. 9, State 1, the centred layout: each 3 m patrol centred on the route (impossible)"
    ),
    embedded!(
        "dynamic-state2-centred",
        "Sec. 5.3, Fig. 9, State 2, the centred layout: each 6 m patrol centred on the route"
    ),
    embedded!(
        "dynamic-unknown-static",
        "Sec. 5.3, Fig. 8a: the dense map with three unknown static blocks on the route"
    ),
    embedded!(
        "pythonrobotics-dwa",
        "PythonRobotics dynamic_window_approach.py defaults: 15 point obstacles, goal (10, 10)"
    ),
];

/// Every embedded scenario, in a fixed order (the paper's sections, then references).
pub fn list() -> &'static [EmbeddedScenario] {
    SCENARIOS
}

/// The embedded scenario of that name.
pub fn get(name: &str) -> Option<&'static EmbeddedScenario> {
    SCENARIOS.iter().find(|s| s.name == name)
}

/// The embedded names, comma-separated, for messages.
pub fn names() -> String {
    SCENARIOS
        .iter()
        .map(|s| s.name)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_embedded_scenario_loads_under_its_name() {
        for s in list() {
            let sc = s.load().unwrap_or_else(|e| panic!("{}: {e}", s.name));
            assert_eq!(sc.name, s.name);
            assert!(!sc.description.is_empty(), "{}", s.name);
            assert!(!s.summary.contains('\n'));
            assert_eq!(get(s.name), Some(s));
        }
        assert_eq!(get("no-such-scenario"), None);
    }
}
