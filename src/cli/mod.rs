//! Handlers of the subcommands, one file each.

pub mod convert;
pub mod demo;
pub mod experiment;
pub mod navigate;
pub mod plan;
pub mod render;
pub mod scenarios;
pub mod train;

/// The summary's line on the run's known-future yardstick
/// ([`iaco_qdwa::combos::known_future_time`]).
pub fn known_future_line(
    scenario: &iaco_qdwa::scenario::Scenario,
    e: &iaco_qdwa::nav::Episode,
    nav: &iaco_qdwa::nav::Navigator,
) -> String {
    if e.global_path.len() < 2 {
        return String::new();
    }
    let what = match iaco_qdwa::combos::known_future_time(scenario, &e.global_path, nav) {
        Ok(Some(t)) => format!(
            "{t:.1} s (a robot keeping to this route and knowing every obstacle's future)"
        ),
        Ok(None) => "none: no drive along this route meets the time limit, even knowing every obstacle's future".to_string(),
        Err(err) => format!("not computed: {err}"),
    };
    format!("  known future    {what}\n")
}
