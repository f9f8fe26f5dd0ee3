//! `iaco-qdwa` with no arguments: the default demo of docs/design.md. One run of
//! IACO-QDWA on the dense dynamic map of the paper (State 1, `dynamic-state1`)
//! with seed 1: a short summary on stdout, and under `out/` the run file
//! (`run.json`, the `navigate --json` record), its map figure (`demo.svg`),
//! the speed and heading plot (`demo-speed.svg`) and the HTML replay
//! (`demo.html`). `out/` follows the output-directory rule
//! ([`iaco_qdwa::io::output_dir`]): a second run replaces the first;
//! `iaco-qdwa --force` writes into an `out/` this tool did not write.

use std::path::Path;

use iaco_qdwa::Error;
use iaco_qdwa::io::output_dir::{OutputSpec, Prepared};
use iaco_qdwa::pipeline::record::run_file;
use iaco_qdwa::pipeline::{COMBOS, QdwaSetup, run_combo};
use iaco_qdwa::render::{Format, render_run_map, render_speed, replay_html};

/// The demo's scenario.
pub const SCENARIO: &str = "dynamic-state1";
/// The demo's run seed.
pub const SEED: u64 = 1;

/// Runs the demo: `Ok(true)` whenever the run was made and its files written.
pub fn run(force: bool) -> Result<bool, Error> {
    let scenario = iaco_qdwa::scenario::load(SCENARIO)?;
    // Checked before the run: a refused `out/` costs nothing.
    let target = Prepared::new(
        Path::new("out"),
        OutputSpec {
            command: "demo".to_string(),
            args: Vec::new(),
            force,
        },
    )?;
    let combo = COMBOS[3];
    let nav = iaco_qdwa::pipeline::navigate::navigator(&scenario)?;
    let run = run_combo(
        &scenario,
        combo,
        SEED,
        &QdwaSetup::default(),
        &nav,
        &nav.params.refine,
    )?;
    let e = &run.episode;
    let file = run_file(&scenario, e)?;
    let record = serde_json::to_string(&file)
        .map_err(|err| Error::failed(format!("cannot encode the run: {err}")))?;
    let record = format!("{record}\n");
    let map_svg = render_run_map(&file, Format::Svg)?;
    let speed_svg = render_speed(&file, Format::Svg)?;
    let replay = replay_html(&file)?;
    if let Some(notice) = target.notice() {
        super::note(&notice);
    }
    // The record last: it marks a complete output.
    target.write([
        ("demo.svg", map_svg.as_slice()),
        ("demo-speed.svg", speed_svg.as_slice()),
        ("demo.html", replay.as_bytes()),
        ("run.json", record.as_bytes()),
    ])?;
    let mut text = format!(
        "iaco-qdwa demo: {} on {} (Section 5.3, State 1), seed {SEED}\n",
        combo.name(),
        scenario.name
    );
    let training = (run.train_episodes > 0).then_some((run.train_episodes, run.train_ms));
    text += &super::episode_summary(&scenario, e, &nav, training);
    text += "  wrote out/run.json, out/demo.svg, out/demo-speed.svg, out/demo.html\n";
    text += &format!(
        "  the same run: iaco-qdwa navigate {SCENARIO} --global {} --local {} --seed {SEED}\n",
        combo.global.name(),
        combo.local.name()
    );
    text += "  more: iaco-qdwa --help; iaco-qdwa experiment paper\n";
    super::out(&text)?;
    Ok(true)
}
