//! Handlers of the subcommands, one file each.

pub mod convert;
pub mod demo;
pub mod experiment;
pub mod navigate;
pub mod plan;
pub mod render;
pub mod scenarios;
pub mod train;

/// `--set SECTION.KEY=VALUE`, shared by `navigate`, `experiment` and `train`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SetArgs {
    /// Change one scenario parameter (for `experiment`, of every scenario it
    /// loads), `SECTION.KEY=VALUE` (repeatable; later ones win): SECTION is
    /// dwa, qdwa, aco, pso, sensing, sim or robot, KEY a row of
    /// docs/parameters.md, VALUE a TOML value or a bare word
    /// (`--set dwa.braking_check=moving --set dwa.predict_time=3`).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
}

impl SetArgs {
    /// The overrides, parsed in order (a bad one is a bad-input error).
    pub fn overrides(
        &self,
    ) -> Result<Vec<iaco_qdwa::scenario::overrides::Override>, iaco_qdwa::error::Error> {
        iaco_qdwa::scenario::overrides::parse_all(&self.set)
    }
}

/// What the known-future yardstick says of `path` on `scenario`
/// ([`iaco_qdwa::combos::known_future_time`]), in words for a summary.
pub fn known_future_text(
    scenario: &iaco_qdwa::scenario::Scenario,
    path: &[iaco_qdwa::grid::Point],
    nav: &iaco_qdwa::nav::Navigator,
) -> String {
    match iaco_qdwa::combos::known_future_time(scenario, path, nav) {
        Ok(Some(t)) => {
            format!("{t:.1} s (a robot keeping to this route and knowing every obstacle's future)")
        }
        Ok(None) => "none: no drive along this route meets the time limit, even knowing every obstacle's future".to_string(),
        Err(err) => format!("not computed: {err}"),
    }
}

/// The summary's line on the run's known-future yardstick.
pub fn known_future_line(
    scenario: &iaco_qdwa::scenario::Scenario,
    e: &iaco_qdwa::nav::Episode,
    nav: &iaco_qdwa::nav::Navigator,
) -> String {
    if e.global_path.len() < 2 {
        return String::new();
    }
    format!(
        "  known future    {}\n",
        known_future_text(scenario, &e.global_path, nav)
    )
}
