//! Generates and labels every world of suite v1 on `--jobs` threads (default
//! 2) and prints the wall time per family and in all:
//! `cargo run --release --example label_suite -- [JOBS]`.

use std::time::Instant;

use iaco_qdwa::experiment::run_trials;
use iaco_qdwa::worlds::{oracle, suite};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let jobs: usize = std::env::args().nth(1).map_or(Ok(2), |s| s.parse())?;
    let all = Instant::now();
    let clock = Instant::now();
    let worlds = suite::worlds(&suite::V1, None, None)?;
    println!(
        "generated {} worlds in {:.1} s (digest {:016x})",
        worlds.len(),
        clock.elapsed().as_secs_f64(),
        iaco_qdwa::worlds::digest(&worlds)
    );
    for e in suite::V1.entries {
        let mine: Vec<_> = worlds.iter().filter(|w| w.family == e.family).collect();
        let clock = Instant::now();
        let labels = run_trials(mine.len(), jobs, None, |i| {
            let sc = mine[i].scenario()?;
            let t = Instant::now();
            let l = oracle::label(&sc)?;
            Ok::<_, iaco_qdwa::Error>((l, t.elapsed().as_secs_f64() * 1e3))
        });
        let labels: Vec<_> = labels.into_iter().collect::<Result<_, _>>()?;
        let winnable = labels.iter().filter(|(l, _)| l.oracle_s.is_some()).count();
        let worst = labels.iter().map(|(_, ms)| *ms).fold(0.0, f64::max);
        println!(
            "{:9} {} worlds, {winnable} winnable, labelled in {:.1} s wall on {jobs} threads (slowest world {worst:.0} ms)",
            e.family.name(),
            mine.len(),
            clock.elapsed().as_secs_f64()
        );
    }
    println!("all of v1: {:.1} s wall", all.elapsed().as_secs_f64());
    Ok(())
}
