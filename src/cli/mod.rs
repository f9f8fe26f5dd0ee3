//! Handlers of the subcommands, one file each.

pub mod benchmark;
pub mod convert;
pub mod demo;
pub mod experiment;
pub mod generate;
pub mod navigate;
pub mod plan;
pub mod render;
pub mod scenarios;
pub mod train;

/// Writes `text` to standard output and flushes it. A closed pipe
/// (`| head -1`) is not an error of the run: the rest is dropped quietly and
/// the command exits as it would have. Any other failure (a full disk) is a
/// run failure: `cannot write to standard output: ...`, exit status 1.
pub fn out(text: &str) -> Result<(), iaco_qdwa::error::Error> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let written = stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush());
    stdout_result(written).map(|_closed| ())
}

/// The rule of [`out`] for one write: `Ok(true)` when the pipe was closed.
fn stdout_result(r: std::io::Result<()>) -> Result<bool, iaco_qdwa::error::Error> {
    match r {
        Ok(()) => Ok(false),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(true),
        Err(e) => Err(iaco_qdwa::error::Error::failed(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

/// Standard output written line by line as a command goes on, with the
/// rule of [`out`]: after a closed pipe the remaining lines are dropped and
/// the command carries on (its files are still written).
pub struct Lines {
    out: std::io::BufWriter<std::io::StdoutLock<'static>>,
    closed: bool,
}

impl Default for Lines {
    fn default() -> Lines {
        Lines::new()
    }
}

impl Lines {
    /// Standard output, buffered.
    pub fn new() -> Lines {
        Lines {
            out: std::io::BufWriter::new(std::io::stdout().lock()),
            closed: false,
        }
    }

    /// Writes `line` and a newline.
    pub fn line(&mut self, line: &str) -> Result<(), iaco_qdwa::error::Error> {
        use std::io::Write;
        let r = writeln!(self.out, "{line}");
        self.check(r)
    }

    /// Flushes what is buffered.
    pub fn flush(&mut self) -> Result<(), iaco_qdwa::error::Error> {
        use std::io::Write;
        let r = self.out.flush();
        self.check(r)
    }

    fn check(&mut self, r: std::io::Result<()>) -> Result<(), iaco_qdwa::error::Error> {
        if !self.closed {
            self.closed = stdout_result(r)?;
        }
        Ok(())
    }
}

/// Writes one line to standard error. Where stderr cannot be written there
/// is nobody to tell, so a failure is ignored (never a panic).
pub fn note(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// `--set SECTION.KEY=VALUE`, shared by `navigate`, `experiment` and `train`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SetArgs {
    /// Change one scenario parameter (for `experiment`, of every scenario it
    /// loads), `SECTION.KEY=VALUE` (repeatable; later ones win): SECTION is
    /// dwa, qdwa, aco, pso, sensing, sim, robot or nav, KEY a row of
    /// docs/parameters.md (a sub-table's key with dots: nav.refine.margin),
    /// VALUE a TOML value or a bare word
    /// (`--set dwa.braking_check=moving --set dwa.predict_time=3`).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
}

impl SetArgs {
    /// The overrides, parsed in order (a bad one is a bad-input error).
    pub fn overrides(
        &self,
    ) -> Result<Vec<iaco_qdwa::scenario::overrides::Override>, iaco_qdwa::error::Error> {
        iaco_qdwa::scenario::overrides::parse_all(&self.set)
    }
}

/// `--avoid` and `--replan`, shared by `navigate`, `train`, `experiment
/// compare` and `experiment benchmark`: shorthands for `--set nav.avoid=X`
/// and `--set nav.replan=X` that beat the scenario file and `--set`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PolicyArgs {
    /// While an unknown obstacle is sensed: `local` hands every cycle to the
    /// local planner (Algorithm 1, the default); `yield` first keeps to the
    /// route and yields to moving obstacles by speed (beyond the paper,
    /// docs/algorithms.md "Yielding to moving obstacles"). Beats the
    /// scenario's `nav.avoid`.
    #[arg(long, value_name = "local|yield")]
    pub avoid: Option<iaco_qdwa::nav::AvoidPolicy>,
    /// When to plan the route again: `never` (Algorithm 1 plans once, the
    /// default) or `blocked` (beyond the paper: when sensed unknown cells
    /// block the rest of the route, plan again from where the robot is;
    /// docs/algorithms.md "Replanning"). Beats the scenario's `nav.replan`.
    #[arg(long, value_name = "never|blocked")]
    pub replan: Option<iaco_qdwa::nav::Replan>,
}

/// What the known-future yardstick says of `path` on `scenario`
/// ([`iaco_qdwa::pipeline::known_future_time`]), in words for a summary.
pub fn known_future_text(
    scenario: &iaco_qdwa::scenario::Scenario,
    path: &[iaco_qdwa::grid::Point],
    nav: &iaco_qdwa::nav::Navigator,
) -> String {
    match iaco_qdwa::pipeline::known_future_time(scenario, path, nav) {
        Ok(Some(t)) => {
            format!("{t:.1} s (a robot keeping to this route and knowing every obstacle's future)")
        }
        Ok(None) if iaco_qdwa::pipeline::route_crosses_unknown(scenario, path, nav) => {
            "none: this route crosses an unknown static obstacle, which no robot keeping to it can pass".to_string()
        }
        Ok(None) => "none: no drive along this route meets the time limit, even knowing every obstacle's future".to_string(),
        Err(err) => format!("not computed: {err}"),
    }
}

/// The summary's line on the run's known-future yardstick.
pub fn known_future_line(
    scenario: &iaco_qdwa::scenario::Scenario,
    e: &iaco_qdwa::nav::Episode,
    nav: &iaco_qdwa::nav::Navigator,
) -> String {
    if e.global_path.len() < 2 {
        return String::new();
    }
    format!(
        "  known future    {}\n",
        known_future_text(scenario, &e.global_path, nav)
    )
}

/// The summary of one episode that `navigate` and the demo print below
/// their first line: outcome (with the failure's cause), time, path
/// lengths, steps, compute time (and QDWA's training, `(episodes, ms)`,
/// when it ran), the route's clearance and the known-future yardstick.
pub fn episode_summary(
    scenario: &iaco_qdwa::scenario::Scenario,
    e: &iaco_qdwa::nav::Episode,
    nav: &iaco_qdwa::nav::Navigator,
    training: Option<(usize, f64)>,
) -> String {
    let m = &e.metrics;
    let mut s = format!("  outcome         {}", e.outcome.name());
    if let Some(cause) = iaco_qdwa::pipeline::classify(scenario, e) {
        s += &format!(" ({})", cause.name());
    }
    s += "\n";
    s += &match m.time_to_goal_s {
        Some(t) => format!("  time to goal    {t:.1} s\n"),
        None => format!(
            "  time to goal    - (ended at {:.1} s)\n",
            e.trace.t.last().copied().unwrap_or(0.0)
        ),
    };
    s += &format!("  path travelled  {:.2} m\n", m.path_length_m);
    s += &format!(
        "  global path     {:.2} m, {} waypoints\n",
        m.global_path_length_m,
        e.global_path.len()
    );
    s += &format!(
        "  steps           {} ({} in avoid mode)\n",
        m.steps, m.avoid_steps
    );
    s += &match training {
        Some((episodes, ms)) => format!(
            "  compute         {:.1} ms (and QDWA training before the run: {episodes} episodes, {ms:.0} ms)\n",
            m.compute_ms
        ),
        None => format!("  compute         {:.1} ms\n", m.compute_ms),
    };
    s += &route_clearance_line(scenario, e);
    s += &known_future_line(scenario, e, nav);
    s += &iaco_qdwa::perception::metrics::summary_line(scenario, &e.trace, &e.perception);
    s
}

/// The tracked route's least clearance from the known walls, with a warning
/// when it is not more than the robot radius: the disc cannot follow such a
/// route without touching (a map drawn for grid planners, with passages one
/// cell wide, as `static-complex`). Empty without a route.
fn route_clearance_line(
    scenario: &iaco_qdwa::scenario::Scenario,
    e: &iaco_qdwa::nav::Episode,
) -> String {
    if e.global_path.len() < 2 {
        return String::new();
    }
    let radius = scenario.spec.robot.radius;
    let limit = radius + 1.0;
    let least = e
        .global_path
        .windows(2)
        .map(|w| iaco_qdwa::grid::clearance::segment_clearance(&scenario.known, w[0], w[1], limit))
        .fold(limit, f64::min);
    let shown = if least >= limit {
        format!("more than {limit:.2} m")
    } else {
        format!("{least:.2} m")
    };
    // Touching a blocked square is a collision (cells are closed squares).
    let warning = if least <= radius + 1e-9 {
        format!(
            "; not more than the robot radius {radius} m: the disc cannot follow this route \
             without touching a wall"
        )
    } else {
        String::new()
    };
    format!("  route clearance {shown} from the known walls{warning}\n")
}

/// A `--global` value of `navigate` and `train`: a global planner of `plan`,
/// or `straight` (the start-goal segment, no planning).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GlobalArg {
    /// A* with the octile heuristic.
    Astar,
    /// Theta*.
    ThetaStar,
    /// The exact any-angle shortest path.
    AnyAngle,
    /// Classic ACO.
    Aco,
    /// The improved ACO.
    Iaco,
    /// The elitist improved ACO.
    AcoElitist,
    /// Particle swarm optimisation.
    Pso,
    /// The start-goal segment.
    Straight,
}

impl GlobalArg {
    /// The planner, `None` for `straight`.
    pub fn planner(self) -> Option<iaco_qdwa::global::PlannerKind> {
        use iaco_qdwa::global::PlannerKind;
        Some(match self {
            GlobalArg::Astar => PlannerKind::Astar,
            GlobalArg::ThetaStar => PlannerKind::ThetaStar,
            GlobalArg::AnyAngle => PlannerKind::AnyAngle,
            GlobalArg::Aco => PlannerKind::Aco,
            GlobalArg::Iaco => PlannerKind::Iaco,
            GlobalArg::AcoElitist => PlannerKind::AcoElitist,
            GlobalArg::Pso => PlannerKind::Pso,
            GlobalArg::Straight => return None,
        })
    }
}

/// The command-line name of a `ValueEnum` value (what was typed).
pub fn value_name<T: clap::ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}
