//! Command-line overrides of scenario parameters: `--set SECTION.KEY=VALUE`.
//!
//! An override changes one key of one parameter section of a loaded scenario
//! (`dwa`, `qdwa`, `aco`, `pso`, `sensing`, `sim`, `robot` or `nav`; the map,
//! goal and obstacles are the scenario itself and are not overridable). A key
//! of a sub-table is written with dots: `nav.tracker.lookahead=1.5`,
//! `nav.refine.margin=0.2`. The value
//! is read as a TOML value (`3`, `0.2`, `true`, `[1.5, 2.5]`, `"moving"`); a
//! bare word that is not a TOML value is taken as a string, so
//! `dwa.braking_check=moving` needs no quotes.
//!
//! [`apply`] serialises the typed section to a TOML table, sets the key,
//! deserialises it back (so unknown keys and wrong types are refused exactly
//! as in a file, every section being `deny_unknown_fields`), then runs every
//! check the scenario loader runs, so ranges are enforced as for a file.

use std::fmt;
use std::str::FromStr;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{Scenario, ScenarioFile, check_spec};
use crate::error::{Error, Result};

/// The sections an override may change, in the order messages list them.
pub const SECTIONS: &[&str] = &[
    "dwa", "qdwa", "aco", "pso", "sensing", "sim", "robot", "nav",
];

/// A parameter section of a scenario file that an override may change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    /// `[dwa]`.
    Dwa,
    /// `[qdwa]`.
    Qdwa,
    /// `[aco]`.
    Aco,
    /// `[pso]`.
    Pso,
    /// `[sensing]`.
    Sensing,
    /// `[sim]`.
    Sim,
    /// `[robot]`.
    Robot,
    /// `[nav]`: the navigator's and the route refinement's parameters.
    Nav,
}

impl Section {
    const ALL: [Section; 8] = [
        Section::Dwa,
        Section::Qdwa,
        Section::Aco,
        Section::Pso,
        Section::Sensing,
        Section::Sim,
        Section::Robot,
        Section::Nav,
    ];

    /// The section's name in files and options (one of [`SECTIONS`]).
    pub fn name(self) -> &'static str {
        match self {
            Section::Dwa => "dwa",
            Section::Qdwa => "qdwa",
            Section::Aco => "aco",
            Section::Pso => "pso",
            Section::Sensing => "sensing",
            Section::Sim => "sim",
            Section::Robot => "robot",
            Section::Nav => "nav",
        }
    }

    fn of(name: &str) -> Option<Section> {
        Section::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// One `--set SECTION.KEY=VALUE` override, parsed.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The section.
    pub section: Section,
    /// The key inside the section.
    pub key: String,
    /// The value, as TOML.
    pub value: toml::Value,
    /// The option text as given (`SECTION.KEY=VALUE`), for messages and records.
    pub text: String,
}

impl Override {
    /// The `SECTION.KEY` the override sets.
    pub fn field(&self) -> String {
        format!("{}.{}", self.section.name(), self.key)
    }
}

impl fmt::Display for Override {
    /// The option text as given: `SECTION.KEY=VALUE`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// A bad-input error about `--set TEXT`: the field is the option as given.
fn bad(text: &str, what: impl fmt::Display) -> Error {
    Error::bad_input(what.to_string()).with_field(format!("--set {text}"))
}

/// Reads VALUE as a TOML value, or as a string when it is not one.
fn parse_value(raw: &str) -> toml::Value {
    let doc = format!("v = {raw}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) if t.len() == 1 => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(raw.to_string())),
        _ => toml::Value::String(raw.to_string()),
    }
}

impl FromStr for Override {
    type Err = Error;

    /// Parses `SECTION.KEY=VALUE`; refuses a missing `=`, an empty key or
    /// value and a section outside [`SECTIONS`].
    fn from_str(text: &str) -> Result<Self> {
        let Some((path, raw)) = text.split_once('=') else {
            return Err(bad(
                text,
                "no `=`, expected SECTION.KEY=VALUE (for example dwa.predict_time=3)",
            ));
        };
        let path = path.trim();
        let raw = raw.trim();
        let Some((section, key)) = path.split_once('.') else {
            return Err(bad(
                text,
                format!(
                    "`{path}` names no key, expected SECTION.KEY=VALUE with SECTION one of {}",
                    SECTIONS.join(", ")
                ),
            ));
        };
        let Some(section_of) = Section::of(section) else {
            return Err(bad(
                text,
                format!(
                    "unknown section `{section}`, expected one of {} (the map, goal and \
                     obstacles are the scenario itself and cannot be set)",
                    SECTIONS.join(", ")
                ),
            ));
        };
        if key.is_empty() {
            return Err(bad(
                text,
                format!("empty key in `{path}`, expected SECTION.KEY=VALUE"),
            ));
        }
        if raw.is_empty() {
            return Err(bad(
                text,
                "empty value, expected a TOML value after `=` (a number, true/false, a word or \"a string\")",
            ));
        }
        Ok(Override {
            section: section_of,
            key: key.to_string(),
            value: parse_value(raw),
            text: format!("{path}={raw}"),
        })
    }
}

/// Parses every `--set` text in order.
pub fn parse_all<S: AsRef<str>>(texts: &[S]) -> Result<Vec<Override>> {
    texts.iter().map(|t| t.as_ref().parse()).collect()
}

/// Sets `o` on one typed section: serialise, set the key, deserialise back.
fn set_in<T: Serialize + DeserializeOwned>(section: &T, o: &Override) -> Result<T> {
    let mut table = toml::Table::try_from(section).map_err(|e| {
        Error::failed(format!(
            "cannot serialise section [{}]: {e}",
            o.section.name()
        ))
    })?;
    insert_path(&mut table, o)?;
    toml::Value::Table(table).try_into::<T>().map_err(|e| {
        let msg = super::user_message(e.message());
        let keys = if msg.contains("unknown field") {
            "; the keys of every section are listed in docs/parameters.md"
        } else {
            ""
        };
        Error::bad_input(format!(
            "{msg} (section [{}], given as --set {}{keys})",
            o.section.name(),
            o.text
        ))
        .with_field(o.field())
    })
}

/// Sets `o`'s value at its key in `table`; a dotted key (`tracker.lookahead`)
/// walks into the sub-tables, each of which must exist (a section's
/// sub-tables are serialised with all their keys).
fn insert_path(table: &mut toml::Table, o: &Override) -> Result<()> {
    let mut parts: Vec<&str> = o.key.split('.').collect();
    let leaf = parts.pop().unwrap_or_default();
    let mut at = table;
    let mut walked = o.section.name().to_string();
    for part in parts {
        walked = format!("{walked}.{part}");
        at = match at.get_mut(part) {
            Some(toml::Value::Table(t)) => t,
            Some(_) => {
                return Err(Error::bad_input(format!(
                    "`{walked}` is a value, not a table with keys (given as --set {}); \
                     the keys of every section are listed in docs/parameters.md",
                    o.text
                ))
                .with_field(o.field()));
            }
            None => {
                return Err(Error::bad_input(format!(
                    "unknown table `{walked}` (given as --set {}); the keys of every section \
                     are listed in docs/parameters.md",
                    o.text
                ))
                .with_field(o.field()));
            }
        };
    }
    if leaf.is_empty() {
        return Err(bad(&o.text, format!("empty key in `{}`", o.field())));
    }
    at.insert(leaf.to_string(), o.value.clone());
    Ok(())
}

/// Applies one override to a parsed scenario file.
fn set(spec: &mut ScenarioFile, o: &Override) -> Result<()> {
    match o.section {
        Section::Dwa => spec.dwa = set_in(&spec.dwa, o)?,
        Section::Qdwa => spec.qdwa = set_in(&spec.qdwa, o)?,
        Section::Aco => spec.aco = set_in(&spec.aco, o)?,
        Section::Pso => spec.pso = set_in(&spec.pso, o)?,
        Section::Sensing => spec.sensing = set_in(&spec.sensing, o)?,
        Section::Sim => spec.sim = set_in(&spec.sim, o)?,
        Section::Robot => spec.robot = set_in(&spec.robot, o)?,
        Section::Nav => spec.nav = set_in(&spec.nav, o)?,
    }
    Ok(())
}

/// Applies `overrides` in order to `scenario`, then runs every check the
/// scenario loader runs (ranges, the dynamic window, start and goal on free
/// cells). On error `scenario` is unchanged; the error names the option text
/// and the `SECTION.KEY`. The applied overrides are appended to
/// [`Scenario::overrides`].
pub fn apply(scenario: &mut Scenario, overrides: &[Override]) -> Result<()> {
    if overrides.is_empty() {
        return Ok(());
    }
    let mut spec = scenario.spec.clone();
    for o in overrides {
        set(&mut spec, o)?;
    }
    let obstacles = check_spec(&spec, &scenario.truth).map_err(|e| {
        let given: Vec<&str> = overrides.iter().map(|o| o.text.as_str()).collect();
        // The scenario is named: an experiment applies the options to several.
        let err = Error::bad_input(format!(
            "{} (scenario {}, after --set {})",
            e.message(),
            scenario.name,
            given.join(" --set ")
        ))
        .with_field(e.field().unwrap_or("--set").to_string());
        match &scenario.source {
            Some(path) => err.with_file(path),
            None => err,
        }
    })?;
    scenario.spec = spec;
    scenario.obstacles = obstacles;
    scenario.overrides.extend(overrides.iter().cloned());
    Ok(())
}

/// Loads a scenario by path or embedded name ([`crate::scenario::load`])
/// and applies `overrides` to it.
pub fn load(name_or_path: &str, overrides: &[Override]) -> Result<Scenario> {
    let mut scenario = crate::scenario::load(name_or_path)?;
    apply(&mut scenario, overrides)?;
    Ok(scenario)
}

/// The option texts of `overrides` (`["dwa.predict_time=3", ...]`), as
/// results files record them.
pub fn texts(overrides: &[Override]) -> Vec<String> {
    overrides.iter().map(|o| o.text.clone()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::local::dwa_params::BrakingCheck;

    fn scenario() -> Scenario {
        crate::scenario::load("dynamic-state2").unwrap()
    }

    #[test]
    fn parses_values_as_toml_or_bare_words() {
        let o: Override = "dwa.predict_time=3".parse().unwrap();
        assert_eq!((o.section, o.key.as_str()), (Section::Dwa, "predict_time"));
        assert_eq!(Section::ALL.map(Section::name), *SECTIONS);
        for s in Section::ALL {
            assert_eq!(Section::of(s.name()), Some(s));
        }
        assert_eq!(o.value, toml::Value::Integer(3));
        let o: Override = "qdwa.learning_rate=0.2".parse().unwrap();
        assert_eq!(o.value, toml::Value::Float(0.2));
        let o: Override = "dwa.include_window_max=false".parse().unwrap();
        assert_eq!(o.value, toml::Value::Boolean(false));
        let o: Override = "dwa.braking_check=moving".parse().unwrap();
        assert_eq!(o.value, toml::Value::String("moving".into()));
        let o: Override = "dwa.braking_check=\"moving\"".parse().unwrap();
        assert_eq!(o.value, toml::Value::String("moving".into()));
        // A value that would smuggle in a second key is one string.
        let o: Override = "dwa.predict_time=3\nx = 1".parse().unwrap();
        assert!(matches!(o.value, toml::Value::String(_)));
        assert_eq!(o.to_string(), "dwa.predict_time=3\nx = 1");
    }

    #[test]
    fn syntax_and_section_errors_name_the_option() {
        for (text, want) in [
            ("dwa.predict_time", "no `=`"),
            ("predict_time=3", "names no key"),
            ("map.rows=1", "unknown section `map`"),
            (
                "goal.tolerance=1",
                "expected one of dwa, qdwa, aco, pso, sensing, sim, robot",
            ),
            ("dwa.=3", "empty key"),
            ("dwa.predict_time=", "empty value"),
        ] {
            let e = text.parse::<Override>().unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::BadInput);
            let given = format!("--set {text}");
            assert_eq!(e.field(), Some(given.as_str()), "{text}");
            let s = e.to_string();
            assert!(s.starts_with(&format!("{given}: ")), "{s}");
            assert!(s.contains(want), "{text}: {s}");
        }
    }

    #[test]
    fn apply_changes_the_typed_parameter() {
        let mut sc = scenario();
        assert_ne!(sc.spec.dwa.braking_check, BrakingCheck::Moving);
        let os = parse_all(&[
            "dwa.braking_check=moving",
            "dwa.predict_time=3",
            "sensing.range=2.5",
            "qdwa.learning_rate=0.2",
            "aco.alpha=2",
            "robot.max_speed=1.5",
        ])
        .unwrap();
        apply(&mut sc, &os).unwrap();
        assert_eq!(sc.spec.dwa.braking_check, BrakingCheck::Moving);
        assert_eq!(sc.spec.dwa.predict_time, 3.0);
        assert_eq!(sc.spec.sensing.range, 2.5);
        assert_eq!(sc.spec.qdwa.learning_rate, 0.2);
        assert_eq!(sc.spec.aco.alpha, 2.0);
        assert_eq!(sc.spec.robot.max_speed, 1.5);
        assert_eq!(texts(&sc.overrides)[0], "dwa.braking_check=moving");
        // Everything else is as the file gives it.
        let fresh = scenario();
        assert_eq!(sc.spec.dwa.heading_weight, fresh.spec.dwa.heading_weight);
        assert_eq!(sc.spec.pso, fresh.spec.pso);
        // An optional key absent from the file can be set.
        apply(&mut sc, &parse_all(&["dwa.rollout_dt=0.05"]).unwrap()).unwrap();
        assert_eq!(sc.spec.dwa.rollout_dt, Some(0.05));
    }

    #[test]
    fn apply_refuses_unknown_keys_bad_values_and_ranges_unchanged() {
        let before = scenario();
        let cases = [
            ("dwa.colour=1", "dwa.colour", "docs/parameters.md"),
            (
                "dwa.braking_check=sometimes",
                "dwa.braking_check",
                "unknown variant",
            ),
            ("dwa.predict_time=-1", "dwa.predict_time", "out of range"),
            ("sensing.range=nan", "sensing.range", "out of range"),
            ("sim.dt=0", "sim.dt", "out of range"),
            (
                "qdwa.learning_rate=fast",
                "qdwa.learning_rate",
                "invalid type",
            ),
            ("robot.start=[-5.0, 0.5]", "robot.start", "outside the map"),
        ];
        for (text, field, want) in cases {
            let mut sc = scenario();
            let os = parse_all(&[text]).unwrap();
            let e = apply(&mut sc, &os).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::BadInput, "{text}");
            assert_eq!(e.field(), Some(field), "{text}: {e}");
            let s = e.to_string();
            assert!(s.contains(want), "{text}: {s}");
            assert!(s.contains(text), "{text}: {s}");
            assert_eq!(sc.spec, before.spec, "{text}: unchanged on error");
            assert!(sc.overrides.is_empty());
        }
    }

    #[test]
    fn nav_keys_and_sub_tables_are_set_and_checked() {
        use crate::scenario::nav::{AvoidPolicy, NavParams, Replan};
        let mut sc = scenario();
        assert_eq!(sc.spec.nav, NavParams::default());
        let os = parse_all(&[
            "nav.avoid=yield",
            "nav.replan=blocked",
            "nav.prune_window=8",
            "nav.plan_margin=-1",
            "nav.tracker.lookahead=0.75",
            "nav.yielding.hold=1.5",
            "nav.refine.margin=0.2",
            "nav.refine.enabled=false",
        ])
        .unwrap();
        apply(&mut sc, &os).unwrap();
        let nav = &sc.spec.nav;
        assert_eq!(
            (nav.avoid, nav.replan),
            (AvoidPolicy::Yield, Replan::Blocked)
        );
        assert_eq!((nav.prune_window, nav.plan_margin), (8, -1.0));
        assert_eq!(nav.tracker.lookahead, 0.75);
        assert_eq!(nav.yielding.hold, 1.5);
        assert_eq!((nav.refine.margin, nav.refine.enabled), (0.2, false));
        assert_eq!(nav.refine.step, NavParams::default().refine.step);
        for (text, field, want) in [
            ("nav.refine.margin=-1", "nav.refine.margin", "out of range"),
            ("nav.refine.step=100", "nav.refine.step", "[0.01, 10]"),
            ("nav.prune_window=0", "nav.prune_window", "out of range"),
            (
                "nav.tracker.speed_fraction=2",
                "nav.tracker.speed_fraction",
                "out of range",
            ),
            ("nav.avoid=sideways", "nav.avoid", "unknown variant"),
            (
                "nav.refine.colour=1",
                "nav.refine.colour",
                "docs/parameters.md",
            ),
            ("nav.prune.deep=1", "nav.prune.deep", "not a table"),
            (
                "nav.brakes.hard=1",
                "nav.brakes.hard",
                "unknown table `nav.brakes`",
            ),
        ] {
            let mut sc = scenario();
            let e = apply(&mut sc, &parse_all(&[text]).unwrap()).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::BadInput, "{text}");
            assert_eq!(e.field(), Some(field), "{text}: {e}");
            assert!(e.to_string().contains(want), "{text}: {e}");
            assert_eq!(
                sc.spec.nav,
                NavParams::default(),
                "{text}: unchanged on error"
            );
        }
    }
}
