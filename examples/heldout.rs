//! The held-out runs behind the design choices and the fresh-seed figures
//! of `docs/algorithms.md` and `docs/experiments.md`: one combination on a
//! dense-map scenario, runs `FIRST` to `FIRST + COUNT - 1`, run `s` with
//! seed `s` for the planners and for its mover phases
//! (`experiment::phases::with_random_phases(scenario, s)`). Prints every
//! failure and then the success count with its Wilson 95% interval, the
//! median time to goal and the failures by cause.
//!
//! `cargo run --release --example heldout -- SCENARIO COMBO FIRST COUNT
//! [--avoid local|yield] [--train N] [--fixed] [--base B] [--out DIR]
//! [--set SECTION.KEY=VALUE]...`
//!
//! `--avoid` defaults to `local` (Algorithm 1); `--train N` gives QDWA N
//! training episodes on the run's world before the measured one (default
//! 0); `--fixed` keeps the movers' phases as the scenario writes them.
//! `--base B` runs instead trials `FIRST` to `FIRST + COUNT - 1` of
//! `iaco-qdwa experiment dynamic-phases --seed B` exactly as the experiment
//! does (run `i` with seed `derive_seed(B, i)`, phases from
//! `experiment::phases::phase_seed(B, i)`, QDWA's table trained once from
//! `derive_seed(B, TRAINING_RUN)` on the scenario as written), so that one
//! of its failures can be looked at alone; `--train` is then ignored.
//! `--out DIR` writes each failed run's file (as `navigate --out` writes
//! `run.json`: the record with its map, start and goal) to
//! `DIR/seed-S.json` or `DIR/trial-I.json`, for `iaco-qdwa render FILE
//! --out FILE.html` to replay. `--set` changes a scenario parameter as the
//! command line's `--set` does (for example `--set sensing.range=5`).
//!
//! For example the fourth estimate of the yielding navigator's State 1
//! rate, in about 4 s: `cargo run --release --example heldout --
//! dynamic-state1 iaco-qdwa 7000 200 --avoid yield` (192/200).

use std::collections::BTreeMap;

use iaco_qdwa::combos::{
    Combo, LocalKind, QdwaSetup, RefineParams, TRAIN_EPISODES, failure, known_future_time,
    run_combo, train_combo,
};
use iaco_qdwa::experiment::dynamic::{TRAINING_RUN, run_file};
use iaco_qdwa::experiment::phases::{phase_seed, with_random_phases};
use iaco_qdwa::experiment::stats::{summarize, wilson95};
use iaco_qdwa::io::write_output_file;
use iaco_qdwa::nav::{AvoidPolicy, NavParams, Navigator};
use iaco_qdwa::rng::derive_seed;

const USAGE: &str = "usage: heldout SCENARIO COMBO FIRST COUNT [--avoid local|yield] [--train N] \
                     [--fixed] [--base B] [--out DIR] [--set SECTION.KEY=VALUE]...";

fn main() {
    if let Err(e) = run() {
        eprintln!("heldout: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 4 {
        return Err(USAGE.into());
    }
    let mut scenario = iaco_qdwa::scenario::load(&args[0])?;
    let mut sets: Vec<String> = Vec::new();
    let combo: Combo = args[1].parse()?;
    let first: u64 = args[2].parse().map_err(|e| format!("FIRST: {e}"))?;
    let count: u64 = args[3].parse().map_err(|e| format!("COUNT: {e}"))?;
    let last = first
        .checked_add(count.checked_sub(1).ok_or("COUNT must be at least 1")?)
        .ok_or("FIRST + COUNT - 1 must fit in 64 bits")?;
    let mut params = NavParams::default();
    let mut train = 0;
    let mut fixed = false;
    let mut base: Option<u64> = None;
    let mut out: Option<std::path::PathBuf> = None;
    let mut rest = args[4..].iter();
    while let Some(flag) = rest.next() {
        match flag.as_str() {
            "--avoid" => {
                params.avoid = match rest.next().map(String::as_str).unwrap_or("") {
                    "local" => AvoidPolicy::Local,
                    "yield" => AvoidPolicy::Yield,
                    other => {
                        return Err(format!("--avoid: `{other}`, expected local or yield").into());
                    }
                }
            }
            "--train" => {
                let n = rest.next().ok_or("--train needs a count")?;
                train = n.parse().map_err(|e| format!("--train: {e}"))?;
            }
            "--fixed" => fixed = true,
            "--base" => {
                let b = rest.next().ok_or("--base needs a seed")?;
                base = Some(b.parse().map_err(|e| format!("--base: {e}"))?);
            }
            "--out" => out = Some(rest.next().ok_or("--out needs a directory")?.into()),
            "--set" => sets.push(rest.next().ok_or("--set needs SECTION.KEY=VALUE")?.clone()),
            other => return Err(format!("{other}: unknown option; {USAGE}").into()),
        }
    }
    iaco_qdwa::scenario::overrides::apply(
        &mut scenario,
        &iaco_qdwa::scenario::overrides::parse_all(&sets)?,
    )?;
    let nav = Navigator::new(params)?;
    let refine = RefineParams::default();
    let setup = match base {
        Some(b) if combo.local == LocalKind::Qdwa => {
            let seed = derive_seed(b, TRAINING_RUN);
            match train_combo(&scenario, combo, seed, TRAIN_EPISODES, &nav, &refine)? {
                Some(t) => QdwaSetup::Table(t.table),
                None => QdwaSetup::Train(0),
            }
        }
        Some(_) => QdwaSetup::Train(0),
        None => QdwaSetup::Train(train),
    };
    let label = if base.is_some() { "trial" } else { "seed" };
    let mut times = Vec::new();
    let mut causes: BTreeMap<String, usize> = BTreeMap::new();
    for i in first..=last {
        let (seed, phases) = match base {
            Some(b) => (derive_seed(b, i), phase_seed(b, i)),
            None => (i, i),
        };
        let world = if fixed {
            scenario.clone()
        } else {
            with_random_phases(&scenario, phases)
        };
        let run = run_combo(&world, combo, seed, &setup, &nav, &refine)?;
        let Some(f) = failure(&world, i as usize, &run) else {
            times.extend(run.episode.metrics.time_to_goal_s);
            continue;
        };
        let yardstick = match known_future_time(&world, &run.episode.global_path, &nav)? {
            Some(t) => format!("{t:.1} s"),
            None => "none".to_string(),
        };
        println!(
            "{label} {i}: {} at {:.1} s at ({:.2}, {:.2}), {:.2} m to the goal, {}: {}; known future {yardstick}",
            f.outcome, f.time_s, f.position[0], f.position[1], f.goal_distance_m, f.mode, f.cause
        );
        *causes.entry(f.cause).or_default() += 1;
        if let Some(dir) = &out {
            let text = serde_json::to_string(&run_file(&world, &run.episode)?)? + "\n";
            write_output_file(&dir.join(format!("{label}-{i}.json")), text.as_bytes())?;
        }
    }
    let n = count as usize;
    let [lo, hi] = wilson95(times.len(), n);
    let median = summarize(&times).map_or(f64::NAN, |s| s.median);
    let range = match base {
        Some(b) => format!("trials {first}-{last} of base seed {b}"),
        None => format!("seeds {first}-{last}"),
    };
    println!(
        "{} {combo} {range}: {}/{n} success, Wilson 95% [{:.1}, {:.1}]%, median time {median:.1} s, failures {causes:?}",
        args[0],
        times.len(),
        100.0 * lo,
        100.0 * hi,
    );
    Ok(())
}
