//! Pictures of runs: the paper's figures as SVG or PNG, and a self-contained
//! HTML replay of a navigation run.
//!
//! Every renderer takes plain data ([`schema`]) deserialised from the
//! project's JSON, so figures can be drawn and tested without running the
//! simulator:
//!
//! - [`map::render_run_map`], [`map::render_plan_map`]: the map figure
//!   (the paper's Figs. 4, 5, 8, 9);
//! - [`timeseries::render_speed`]: speed, yaw rate and heading over time (Fig. 7);
//! - [`convergence::render_convergence`]: best length per iteration, mean and band;
//! - [`bars::render_bars`]: one metric of an experiment table with 95% intervals;
//! - [`replay::replay_html`]: the animated replay.
//!
//! [`input::parse_input`] tells the JSON files apart. PNG text is drawn with an
//! embedded DejaVu Sans, so no system font is needed. See `docs/render.md`.

pub mod bars;
mod canvas;
pub mod convergence;
pub mod csv;
pub mod input;
pub mod map;
pub mod replay;
pub mod schema;
mod text;
pub mod timeseries;

pub use bars::render_bars;
pub use canvas::Format;
/// The palette colour of series `i` (for tests that look for a series in an SVG).
#[cfg(test)]
pub(crate) use canvas::series_colour;
pub use convergence::{render_convergence, render_convergence_labelled};
pub use input::{RenderInput, parse_input};
pub use map::{render_plan_map, render_run_map};
pub use replay::replay_html;
pub use schema::{
    Band, CheckedMap, ConvergenceFile, ConvergenceSeries, MapData, ObstacleData, PlanFigure,
    PlanResult, RunFile, TraceData,
};
pub use timeseries::{render_speed, render_speed_compare};
