//! `iaco-qdwa scenarios`: list the embedded scenarios, print one's TOML
//! (`--show NAME`), check a scenario file (`--check FILE`) or generate
//! worlds (`scenarios generate`, [`super::generate`]).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use iaco_qdwa::Error;
use iaco_qdwa::scenario::{self, Scenario, embedded};
use iaco_qdwa::sim::Motion;

/// Flags of `iaco-qdwa scenarios`.
#[derive(Debug, Args)]
pub struct ScenariosArgs {
    /// Print the TOML of an embedded scenario exactly, to copy and edit.
    #[arg(long, value_name = "NAME", conflicts_with = "check")]
    pub show: Option<String>,
    /// Load and validate a scenario file (or an embedded name) and print a summary.
    #[arg(long, value_name = "FILE")]
    pub check: Option<PathBuf>,
    /// `generate`: write generated worlds (docs/worlds.md).
    #[command(subcommand)]
    pub action: Option<ScenariosCommand>,
}

/// Subcommands of `iaco-qdwa scenarios`.
#[derive(Debug, clap::Subcommand)]
pub enum ScenariosCommand {
    /// Write N generated worlds of a family as scenario files.
    Generate(super::generate::GenerateArgs),
}

/// Runs the command: `Ok(true)` on success; bad input is an error (exit 2).
pub fn run(args: &ScenariosArgs) -> Result<bool, Error> {
    if let Some(ScenariosCommand::Generate(g)) = &args.action {
        return super::generate::run(g);
    }
    if let Some(name) = &args.show {
        let Some(s) = embedded::get(name) else {
            return Err(Error::bad_input(format!(
                "no embedded scenario named {name:?}; the embedded scenarios are: {}",
                embedded::names()
            ))
            .with_field("--show"));
        };
        super::out(s.toml)?;
        return Ok(true);
    }
    if let Some(path) = &args.check {
        let sc = scenario::load(path)?;
        super::out(&(summary(&sc) + &route_summary(&sc)?))?;
        return Ok(true);
    }
    let width = embedded::list()
        .iter()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(0);
    let mut text = String::new();
    for s in embedded::list() {
        text += &format!("{:width$}  {}\n", s.name, s.summary);
    }
    super::out(&text)?;
    Ok(true)
}

/// Largest map (cells) on which `--check` plans the A* route, so the check
/// stays quick.
const ROUTE_CHECK_CELLS: usize = 1_000_000;

/// The `--check` lines on the route `navigate --global astar` would track
/// and its known-future yardstick: whether the scenario can be won at all
/// by a robot that keeps to that route (a check for scenario designers).
fn route_summary(sc: &Scenario) -> Result<String, Error> {
    use iaco_qdwa::grid::polyline_length;
    use iaco_qdwa::pipeline::astar_route;
    let cells = sc.known.width() * sc.known.height();
    if cells > ROUTE_CHECK_CELLS {
        return Ok(format!(
            "  A* route: not computed (the map has {cells} cells, the check plans on at most {ROUTE_CHECK_CELLS})\n"
        ));
    }
    let nav = iaco_qdwa::nav::Navigator::default();
    let Some(route) = astar_route(sc, &nav)? else {
        return Ok("  A* route: none on the robot's map\n".to_string());
    };
    let mut out = format!(
        "  A* route (as navigate tracks it): {:.2} m, {} waypoints\n  known future: {}\n",
        polyline_length(&route),
        route.len(),
        super::known_future_text(sc, &route, &nav)
    );
    // With unknown cells: what a robot that knew them could do, the
    // yardstick of replanning (`navigate --replan blocked`).
    if !sc.unknown_cells.is_empty() {
        let mut world = sc.clone();
        world.known = world.truth.clone();
        match astar_route(&world, &nav)? {
            Some(r) => {
                let _ = writeln!(
                    out,
                    "  with the unknown cells known: A* route {:.2} m, known future: {}",
                    polyline_length(&r),
                    super::known_future_text(&world, &r, &nav)
                );
            }
            None => out.push_str("  with the unknown cells known: no route (they close the way)\n"),
        }
    }
    Ok(out)
}

/// The `--check` summary: what was loaded, in a few lines.
fn summary(sc: &Scenario) -> String {
    let g = &sc.truth;
    let cells = g.width() * g.height();
    let blocked = g.count_blocked();
    let moving = sc.obstacles.iter().filter(|o| !o.is_static()).count();
    let patrols = sc
        .obstacles
        .iter()
        .filter(|o| matches!(o.motion, Motion::Patrol { .. }))
        .count();
    let (start, goal) = (sc.start(), sc.goal());
    let mut out = String::new();
    let source = sc
        .source
        .as_ref()
        .map_or_else(|| "embedded".to_string(), |p| p.display().to_string());
    let _ = writeln!(out, "ok: {} ({source})", sc.name);
    if !sc.description.is_empty() {
        let _ = writeln!(out, "  description: {}", sc.description);
    }
    let _ = writeln!(
        out,
        "  map: {} columns x {} rows, resolution {} m, origin ({}, {})",
        g.width(),
        g.height(),
        g.resolution(),
        g.origin().x,
        g.origin().y
    );
    let _ = writeln!(
        out,
        "  blocked cells: {blocked} of {cells} ({:.1}%), {} of them unknown to the robot",
        100.0 * blocked as f64 / cells as f64,
        sc.unknown_cells.len()
    );
    let _ = writeln!(
        out,
        "  obstacles: {} ({} static, {moving} moving, {patrols} on a patrol)",
        sc.obstacles.len(),
        sc.obstacles.len() - moving
    );
    let _ = writeln!(
        out,
        "  start: ({}, {}), heading {} rad; goal: ({}, {}), tolerance {} m",
        start.x, start.y, sc.spec.robot.heading, goal.x, goal.y, sc.spec.goal.tolerance
    );
    let _ = writeln!(
        out,
        "  straight-line distance {:.3} m; time limit {} s, dt {} s",
        start.distance(goal),
        sc.spec.sim.time_limit,
        sc.spec.sim.dt
    );
    out
}
