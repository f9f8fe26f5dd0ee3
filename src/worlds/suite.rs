//! Fixed suites of generated worlds, committed as definitions (families,
//! counts, seeds), never as generated files: [`worlds`] regenerates them
//! bit-identically ([`super::digest`]).

use super::{Family, GenSpec, World, generate};
use crate::error::{Error, Result};

/// One family of a suite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// The family.
    pub family: Family,
    /// Worlds of the family.
    pub count: usize,
    /// The family's base seed.
    pub seed: u64,
}

/// A suite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Suite {
    /// Its name.
    pub name: &'static str,
    /// Its families, in order.
    pub entries: &'static [Entry],
}

/// The map the `movingai` family of the suites crops its windows from:
/// MovingAI's `arena.map` (49 x 49 cells, Dragon Age: Origins), embedded.
pub const MOVINGAI_MAP: &str = include_str!("../../tests/data/arena.map");
/// Its name in the worlds' descriptions.
pub const MOVINGAI_MAP_NAME: &str = "arena.map";

/// Suite `v1`: 8 families x 50 worlds.
pub const V1: Suite = Suite {
    name: "v1",
    entries: &[
        Entry {
            family: Family::Open,
            count: 50,
            seed: 2101,
        },
        Entry {
            family: Family::Blocks,
            count: 50,
            seed: 2102,
        },
        Entry {
            family: Family::Rooms,
            count: 50,
            seed: 2103,
        },
        Entry {
            family: Family::Aisles,
            count: 50,
            seed: 2104,
        },
        Entry {
            family: Family::Traps,
            count: 50,
            seed: 2105,
        },
        Entry {
            family: Family::Crowd,
            count: 50,
            seed: 2106,
        },
        Entry {
            family: Family::Crossers,
            count: 50,
            seed: 2107,
        },
        Entry {
            family: Family::Movingai,
            count: 50,
            seed: 2108,
        },
    ],
};

/// The suites, by name.
pub const SUITES: [Suite; 1] = [V1];

/// The suite of a name; an unknown one is bad input naming `--suite`.
pub fn suite(name: &str) -> Result<Suite> {
    SUITES.into_iter().find(|s| s.name == name).ok_or_else(|| {
        Error::bad_input(format!(
            "unknown suite {name:?}, expected one of {}",
            SUITES.map(|s| s.name).join(", ")
        ))
        .with_field("--suite")
    })
}

/// The generation spec of a suite entry.
pub fn spec(entry: &Entry) -> Result<GenSpec> {
    let map = match entry.family {
        Family::Movingai => Some((
            crate::io::movingai::parse_map(MOVINGAI_MAP, std::path::Path::new(MOVINGAI_MAP_NAME))?,
            MOVINGAI_MAP_NAME.to_string(),
        )),
        _ => None,
    };
    GenSpec::new(entry.family, entry.seed, None, map)
}

/// The worlds of `suite`, family by family in the suite's order: only
/// `family` when given, and the first `limit` of each family when given.
pub fn worlds(suite: &Suite, family: Option<Family>, limit: Option<usize>) -> Result<Vec<World>> {
    let mut out = Vec::new();
    for e in suite.entries {
        if family.is_some_and(|f| f != e.family) {
            continue;
        }
        let spec = spec(e)?;
        let n = limit.map_or(e.count, |l| l.min(e.count));
        for i in 0..n {
            out.push(generate(&spec, i)?);
        }
    }
    Ok(out)
}
