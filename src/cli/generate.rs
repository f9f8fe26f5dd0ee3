//! `iaco-qdwa scenarios generate --family F --count N --seed S --out DIR`:
//! N generated worlds of a family as scenario files (docs/worlds.md).

use std::path::PathBuf;

use clap::Args;
use iaco_qdwa::Error;
use iaco_qdwa::io::output_dir::{OutputSpec, Prepared};
use iaco_qdwa::worlds::{self, Family, GenSpec, MAX_COUNT};

/// Flags of `iaco-qdwa scenarios generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// The family: open, blocks, rooms, aisles, traps, crowd, crossers or movingai.
    #[arg(long)]
    pub family: String,
    /// How many worlds.
    #[arg(long)]
    pub count: usize,
    /// Base seed: world i draws from derive_seed(seed, i) only.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The family's density (open: static obstacles per 100 m^2 in [2, 12];
    /// blocks: the blocked fraction in [0.10, 0.35]); drawn per world when absent.
    #[arg(long)]
    pub density: Option<f64>,
    /// For movingai: the MovingAI `.map` file the worlds are cut from.
    #[arg(long, value_name = "FILE.map")]
    pub map: Option<PathBuf>,
    /// Output directory for FAMILY-SEED-INDEX.toml.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into a non-empty directory not written by iaco-qdwa.
    #[arg(long)]
    pub force: bool,
}

/// Runs the command: every check before anything is written.
pub fn run(args: &GenerateArgs) -> Result<bool, Error> {
    let family = Family::parse(&args.family, "--family")?;
    if !(1..=MAX_COUNT).contains(&args.count) {
        return Err(Error::out_of_range_count(
            "--count",
            args.count as u64,
            &format!("an integer in [1, {MAX_COUNT}]"),
        ));
    }
    let map = args.map.as_deref().map(worlds::load_movingai).transpose()?;
    let spec = GenSpec::new(family, args.seed, args.density, map)?;
    let generated = (0..args.count)
        .map(|i| worlds::generate(&spec, i))
        .collect::<Result<Vec<_>, Error>>()?;
    let mut manifest_args = vec![
        "--family".to_string(),
        family.name().to_string(),
        "--count".to_string(),
        args.count.to_string(),
        "--seed".to_string(),
        args.seed.to_string(),
    ];
    if let Some(d) = args.density {
        manifest_args.extend(["--density".to_string(), d.to_string()]);
    }
    if let Some(m) = &args.map {
        manifest_args.extend(["--map".to_string(), m.display().to_string()]);
    }
    let target = Prepared::new(
        &args.out,
        OutputSpec {
            command: "scenarios generate".to_string(),
            args: manifest_args,
            force: args.force,
        },
    )?;
    if let Some(notice) = target.notice() {
        super::note(&notice);
    }
    let files: Vec<(String, &[u8])> = generated
        .iter()
        .map(|w| (format!("{}.toml", w.name), w.toml.as_bytes()))
        .collect();
    target.write(files.iter().map(|(n, b)| (n.as_str(), *b)))?;
    super::out(&format!(
        "wrote {} {} world(s) to {} (digest {:016x})\n",
        generated.len(),
        family.name(),
        args.out.display(),
        worlds::digest(&generated)
    ))?;
    Ok(true)
}
