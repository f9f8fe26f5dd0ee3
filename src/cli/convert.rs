//! `iaco-qdwa convert IN --out OUT.map [--unknown-free]`: reads any supported
//! map (MovingAI `.map`, ROS map_server `.yaml`) and writes it as a MovingAI
//! `.map` file.

use std::path::PathBuf;

use iaco_qdwa::Error;
use iaco_qdwa::error::number;
use iaco_qdwa::io::movingai::write_map;
use iaco_qdwa::io::{MapLoadOptions, check_output_file, load_map, write_output_file};

/// Arguments of `convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// The map to read: .map (MovingAI) or .yaml/.yml (ROS map_server with its PGM image).
    pub input: PathBuf,
    /// The MovingAI .map file to write (replaced atomically).
    #[arg(long, value_name = "OUT.map")]
    pub out: PathBuf,
    /// Treat cells of unknown occupancy in a ROS map as free (default: blocked).
    #[arg(long)]
    pub unknown_free: bool,
}

/// Runs `convert`: `Ok(true)` when the map was written.
pub fn run(args: &ConvertArgs) -> Result<bool, Error> {
    let is_map = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("map"));
    if !is_map {
        return Err(Error::bad_input(format!(
            "{} is not a .map file, expected an output path ending in .map (MovingAI is the only output format)",
            args.out.display()
        ))
        .with_field("--out"));
    }
    let opts = MapLoadOptions {
        unknown_is_free: args.unknown_free,
    };
    check_output_file(&args.out)?;
    let grid = load_map(&args.input, &opts)?;
    write_output_file(&args.out, write_map(&grid).as_bytes())?;
    super::out(&format!(
        "wrote {}: {} x {} cells, {} blocked\n",
        args.out.display(),
        grid.width(),
        grid.height(),
        grid.count_blocked()
    ))?;
    let o = grid.origin();
    if grid.resolution() != 1.0 || o.x != 0.0 || o.y != 0.0 {
        super::note(&format!(
            "note: the .map format has no resolution or origin; {} m per cell and origin ({}, {}) are not kept",
            number(grid.resolution()),
            number(o.x),
            number(o.y)
        ));
    }
    Ok(true)
}
