//! Labels one world of suite v1 and prints the time of each stage:
//! `cargo run --release --example label_world -- FAMILY INDEX`.

use std::time::Instant;

use iaco_qdwa::worlds::{Family, generate, oracle, suite};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let family = Family::parse(args.get(1).map_or("rooms", String::as_str), "FAMILY")?;
    let index: usize = args.get(2).map_or(Ok(0), |s| s.parse())?;
    let entry = suite::V1
        .entries
        .iter()
        .find(|e| e.family == family)
        .ok_or("no such family in v1")?;
    let clock = Instant::now();
    let world = generate(&suite::spec(entry)?, index)?;
    let sc = world.scenario()?;
    let gen_ms = clock.elapsed().as_secs_f64() * 1e3;
    let clock = Instant::now();
    let drivable = oracle::drivable(&sc);
    let drivable_ms = clock.elapsed().as_secs_f64() * 1e3;
    let clock = Instant::now();
    let (t, expanded) = oracle::oracle_time(&sc)?;
    let oracle_ms = clock.elapsed().as_secs_f64() * 1e3;
    let clock = Instant::now();
    let labels = oracle::label(&sc)?;
    let label_ms = clock.elapsed().as_secs_f64() * 1e3;
    println!(
        "{}: generated in {gen_ms:.1} ms; drivable {:?} ({drivable_ms:.1} ms); oracle {t:?} s, {expanded} states ({oracle_ms:.1} ms); all labels {label_ms:.1} ms: {labels:?}",
        world.name, drivable.route_m
    );
    Ok(())
}
