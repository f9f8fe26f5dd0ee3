//! `iaco-qdwa` with no arguments: the default demo of docs/design.md. One run of
//! the default navigator ([`Preset::Default`]: IACO and QDWA with the layers
//! beyond the paper) on the dense dynamic map of the paper (State 1,
//! `dynamic-state1`) with seed 1, and beside it the outcome of Algorithm 1
//! as the paper states it ([`Preset::Paper`]) on the same world and seed: a
//! short summary on stdout, and under `out/` the default navigator's run file
//! (`run.json`, the `navigate --json` record), its map figure (`demo.svg`),
//! the speed and heading plot (`demo-speed.svg`) and the HTML replay
//! (`demo.html`). `out/` follows the output-directory rule
//! ([`iaco_qdwa::io::output_dir`]): a second run replaces the first;
//! `iaco-qdwa --force` writes into an `out/` this tool did not write.

use std::path::Path;

use iaco_qdwa::Error;
use iaco_qdwa::io::output_dir::{OutputSpec, Prepared};
use iaco_qdwa::pipeline::record::run_file;
use iaco_qdwa::pipeline::{Preset, QdwaSetup, run_combo};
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
    let run_of = |preset: Preset| -> Result<_, Error> {
        let mut params = scenario.spec.nav.clone();
        preset.apply(&mut params);
        let nav = iaco_qdwa::nav::Navigator::new(params)?;
        let run = run_combo(
            &scenario,
            preset.combo(),
            SEED,
            &QdwaSetup::default(),
            &nav,
            &nav.params.refine,
        )?;
        Ok((run, nav))
    };
    let combo = Preset::Default.combo();
    let (run, nav) = run_of(Preset::Default)?;
    let (paper, _) = run_of(Preset::Paper)?;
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
        "iaco-qdwa demo: the default navigator ({}-{} with the layers of docs/navigator.md) \
         on {} (Section 5.3, State 1), seed {SEED}: {}\n",
        combo.global.name(),
        combo.local.name(),
        scenario.name,
        e.outcome.name()
    );
    let training = (run.train_episodes > 0).then_some((run.train_episodes, run.train_ms));
    text += &super::episode_summary(&scenario, e, &nav, training);
    let p = &paper.episode;
    text += &format!(
        "  Algorithm 1 as stated (--preset paper) on the same world: {}{}\n",
        p.outcome.name(),
        match p.metrics.time_to_goal_s {
            Some(t) => format!(" in {t:.1} s"),
            None => format!(
                " at {:.1} s, {:.2} m from the goal",
                p.trace.t.last().copied().unwrap_or(0.0),
                goal_distance(&scenario, p)
            ),
        }
    );
    text += "  wrote out/run.json, out/demo.svg, out/demo-speed.svg, out/demo.html\n";
    text += &format!(
        "  the same runs: iaco-qdwa navigate {SCENARIO} --seed {SEED}; \
         iaco-qdwa navigate {SCENARIO} --preset paper --seed {SEED}\n"
    );
    text += "  more: iaco-qdwa --help; iaco-qdwa experiment paper\n";
    super::out(&text)?;
    Ok(true)
}

/// Distance from the end of `e`'s trace to the goal, metres.
fn goal_distance(scenario: &iaco_qdwa::scenario::Scenario, e: &iaco_qdwa::nav::Episode) -> f64 {
    let n = e.trace.x.len();
    if n == 0 {
        return f64::NAN;
    }
    let end = iaco_qdwa::grid::Point::new(e.trace.x[n - 1], e.trace.y[n - 1]);
    end.distance(scenario.goal())
}
