//! `experiment compare`, beyond the paper: the hybrid protocol of Table 7 on
//! any scenarios and combinations a user names.
//!
//! `iaco-qdwa experiment compare --scenario S [--scenario S2 ...]
//! [--algorithms a,b,...] [--avoid local|yield] [--replan never|blocked]
//! [--phases fixed|random] [--unknown-blocks K]`
//! runs every (scenario, combination) pair `runs` times (30 by default)
//! exactly as `experiment dynamic` runs Table 7: run `i` of every pair has
//! seed `derive_seed(seed, i)`; QDWA's table is trained once per scenario
//! and combination from `derive_seed(seed, TRAINING_RUN)` on the scenario
//! as written and every run goes on learning online from it; with
//! `--phases random` run `i` starts every patrolling obstacle at the phase
//! `experiment dynamic-phases` draws for it (the same draw for every
//! combination in run `i`); with `--unknown-blocks K` run `i`'s world also
//! has K unknown one-cell blocks on the route (see `random_blocks`, the
//! same for every combination). A scenario is a TOML path or an embedded
//! name (`iaco-qdwa scenarios`); `--set` applies to every one.
//!
//! Per scenario it writes the table `compare-NAME` (a row per combination:
//! success with its Wilson interval, the metrics of Table 7 with Student's
//! t intervals, the failure causes, the known-future yardstick and a note
//! when the runs repeat one another), every failure (series `failures`),
//! and, since run `i` of every combination meets the same world, a paired
//! comparison of every two combinations (series `compare/paired`): the runs
//! only one of them finished, the exact two-sided McNemar test on those, and
//! the mean difference in time to goal over the runs both finished.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::str::FromStr;

use serde::Serialize;
use serde_json::json;

use crate::error::{Error, Result};
use crate::experiment::dynamic::{self, Block, METRICS, Variant, run_blocks_with};
use crate::experiment::phases::{phase_seed, with_random_phases};
use crate::experiment::stats::{Summary, summarize};
use crate::experiment::{ExperimentConfig, ExperimentOutput, Results, table_markdown};
use crate::grid::{Cell, Point};
use crate::model::obstacle::Motion;
use crate::nav::{AvoidPolicy, NavParams, Navigator, Replan};
use crate::pipeline::{COMBOS, Combo};
use crate::scenario::Scenario;
use crate::sim::Outcome;

/// Runs per combination and scenario by default.
pub const DEFAULT_RUNS: usize = 30;

/// Most combinations one comparison takes (the pairs of its paired
/// comparison grow as the square).
pub const MAX_ALGORITHMS: usize = 16;

/// Most scenarios one comparison takes.
pub const MAX_SCENARIOS: usize = 64;

/// Most random unknown blocks per run.
pub const MAX_BLOCKS: usize = 64;

pub use crate::rng::BLOCK_STREAM;

/// The clearance beyond the robot radius the world with random blocks must
/// leave along some route, metres (the corridor refinement's least margin).
pub const MIN_BLOCK_MARGIN: f64 = 0.02;

/// Draws tried per run before the blocks are given up as unplaceable.
pub const BLOCK_DRAWS: usize = 50;

/// Where the moving obstacles start in each run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Phases {
    /// As the scenario writes them, in every run (the paper's protocol).
    #[default]
    Fixed,
    /// Every patrolling obstacle at a random point and direction of its
    /// patrol, drawn per run ([`phase_seed`]).
    Random,
}

impl Phases {
    /// The command-line name: `fixed` or `random`.
    pub fn name(self) -> &'static str {
        match self {
            Phases::Fixed => "fixed",
            Phases::Random => "random",
        }
    }
}

impl FromStr for Phases {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "fixed" => Ok(Phases::Fixed),
            "random" => Ok(Phases::Random),
            _ => Err(
                Error::bad_input(format!("unknown phases {s:?}, expected fixed or random"))
                    .with_field("--phases"),
            ),
        }
    }
}

/// What `experiment compare` compares (its command-line options).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CompareSpec {
    /// The scenarios: TOML paths or embedded names, in table order.
    pub scenarios: Vec<String>,
    /// The combinations, in row order; empty means [`COMBOS`].
    pub algorithms: Vec<Combo>,
    /// The navigator's avoid branch.
    pub avoid: AvoidPolicy,
    /// When the navigator plans again.
    pub replan: Replan,
    /// Where the movers start.
    pub phases: Phases,
    /// Unknown static blocks added in each run at random on the route
    /// ([`random_blocks`]); 0 adds none.
    pub blocks: usize,
}

impl CompareSpec {
    /// The combinations compared: the given ones, or [`COMBOS`].
    pub fn combos(&self) -> Vec<Combo> {
        if self.algorithms.is_empty() {
            COMBOS.to_vec()
        } else {
            self.algorithms.clone()
        }
    }
}

/// The table id of a scenario name: `compare-` and the name with every
/// character other than an ASCII letter, digit, `-`, `_` or `.` made `_`
/// (the id names files: `bars/ID-METRIC.svg`).
pub fn table_id(name: &str) -> String {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("compare-{safe}")
}

/// Loads the scenarios of `cfg.compare` with the config's overrides and
/// checks the comparison: at least one scenario, at most [`MAX_SCENARIOS`],
/// distinct table ids, at most [`MAX_ALGORITHMS`] distinct combinations.
/// Bad input names the option.
pub fn load_scenarios(cfg: &ExperimentConfig) -> Result<Vec<Scenario>> {
    let spec = &cfg.compare;
    if spec.scenarios.is_empty() {
        return Err(Error::bad_input(
            "experiment compare needs at least one scenario, expected --scenario FILE.toml or an embedded name (iaco-qdwa scenarios lists them)",
        )
        .with_field("--scenario"));
    }
    if spec.scenarios.len() > MAX_SCENARIOS {
        return Err(Error::out_of_range_count(
            "--scenario",
            spec.scenarios.len() as u64,
            &format!("at most {MAX_SCENARIOS} scenarios"),
        ));
    }
    if spec.blocks > MAX_BLOCKS {
        return Err(Error::out_of_range_count(
            "--unknown-blocks",
            spec.blocks as u64,
            &format!("an integer in [0, {MAX_BLOCKS}]"),
        ));
    }
    let combos = spec.combos();
    if combos.len() > MAX_ALGORITHMS {
        return Err(Error::out_of_range_count(
            "--algorithms",
            combos.len() as u64,
            &format!("at most {MAX_ALGORITHMS} combinations"),
        ));
    }
    for (i, c) in combos.iter().enumerate() {
        if combos[..i].contains(c) {
            return Err(Error::bad_input(format!(
                "{} is given twice, expected each combination once",
                c.name()
            ))
            .with_field("--algorithms"));
        }
    }
    let scenarios: Vec<Scenario> = spec
        .scenarios
        .iter()
        .map(|s| cfg.load(s))
        .collect::<Result<_>>()?;
    for (i, sc) in scenarios.iter().enumerate() {
        if let Some(j) = (0..i).find(|&j| table_id(&scenarios[j].name) == table_id(&sc.name)) {
            if spec.scenarios[j] == spec.scenarios[i] {
                return Err(Error::bad_input(format!(
                    "{} is given twice, expected each scenario once",
                    spec.scenarios[i]
                ))
                .with_field("--scenario"));
            }
            return Err(Error::bad_input(format!(
                "{} and {} are both named {:?} (table {}), expected distinct names: give one a `name = ...` of its own",
                spec.scenarios[j],
                spec.scenarios[i],
                sc.name,
                table_id(&sc.name)
            ))
            .with_field("--scenario"));
        }
    }
    Ok(scenarios)
}

/// [`load_scenarios`] for a comparison not yet run: the command line
/// calls it before it creates the output directory.
pub fn check(spec: &CompareSpec, overrides: &[crate::scenario::overrides::Override]) -> Result<()> {
    let cfg = ExperimentConfig {
        overrides: overrides.to_vec(),
        compare: spec.clone(),
        ..ExperimentConfig::default()
    };
    load_scenarios(&cfg).map(|_| ())
}

/// The cells a random unknown block may take on `scenario`: free in the
/// world, overlapped by the robot disc along the A* route `navigate` would
/// track ([`crate::pipeline::astar_route`], planned on the robot's map), more
/// than the robot radius + 1 m from the start and the goal, and clear by
/// the robot's diameter of every unknown circle's sweep (a block never
/// stands where a mover passes or a static circle stands). In row-major
/// order. Empty when the robot's map has no route.
pub fn block_candidates(scenario: &Scenario) -> Result<Vec<Cell>> {
    Ok(
        match crate::pipeline::astar_route(scenario, &Navigator::default())? {
            Some(route) => candidate_cells(scenario, &route),
            None => Vec::new(),
        },
    )
}

/// Where and how random unknown blocks may be placed on a scenario
/// ([`block_sites`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSites {
    /// The cells a block may take ([`block_candidates`]).
    pub cells: Vec<Cell>,
    /// The clearance a world with blocks must leave along the route the
    /// robot would track knowing them: the robot radius +
    /// [`MIN_BLOCK_MARGIN`], or less where the world without random blocks
    /// already leaves less (a start beside a wall), metres.
    pub clearance: f64,
}

/// [`block_candidates`] and the clearance a world with blocks must keep
/// ([`BlockSites::clearance`]).
/// No route on the robot's map is bad input for `--unknown-blocks`: there
/// is no route to put a block on.
pub fn block_sites(scenario: &Scenario) -> Result<BlockSites> {
    let radius = scenario.spec.robot.radius;
    let Some(route) = crate::pipeline::astar_route(scenario, &Navigator::default())? else {
        return Err(Error::bad_input(format!(
            "cannot place unknown blocks on the route of {}: the robot's map has no route from the start to the goal",
            scenario.name
        ))
        .with_field("--unknown-blocks"));
    };
    let cells = candidate_cells(scenario, &route);
    let base = world_route_clearance(scenario, &[], radius + MIN_BLOCK_MARGIN)?;
    Ok(BlockSites {
        cells,
        clearance: base.map_or(radius + MIN_BLOCK_MARGIN, |c| {
            c.min(radius + MIN_BLOCK_MARGIN)
        }),
    })
}

/// The least clearance, capped at `cap`, of the route `navigate` would track
/// on `scenario`'s world with `cells` blocked and everything known; `None`
/// when there is no route.
fn world_route_clearance(scenario: &Scenario, cells: &[Cell], cap: f64) -> Result<Option<f64>> {
    let mut known = with_blocks(scenario, cells);
    known.known = known.truth.clone();
    let route = crate::pipeline::astar_route(&known, &Navigator::default())?;
    Ok(route.map(|route| {
        route
            .windows(2)
            .map(|w| crate::grid::clearance::segment_clearance(&known.truth, w[0], w[1], cap))
            .fold(cap, f64::min)
    }))
}

/// The cells of [`block_candidates`] along `route`, the scenario's A* route.
fn candidate_cells(scenario: &Scenario, route: &[Point]) -> Vec<Cell> {
    use crate::grid::clearance::{point_square, segment_square};
    let truth = &scenario.truth;
    let res = truth.resolution();
    let r = scenario.spec.robot.radius / res;
    let g = |p: Point| truth.world_to_grid(p);
    let pts: Vec<(f64, f64)> = route.iter().map(|&p| g(p)).collect();
    let ends = [g(scenario.start()), g(scenario.goal())];
    let sweeps: Vec<(Vec<(f64, f64)>, f64)> = scenario
        .obstacles
        .iter()
        .map(|o| {
            let mut path = vec![g(o.position)];
            match &o.motion {
                Motion::Static => {}
                Motion::Patrol { b, .. } => path.push(g(*b)),
                Motion::Loop { points, .. } => {
                    path.extend(points.iter().map(|&p| g(p)));
                    path.push(g(o.position));
                }
                Motion::Track { points, .. } => path.extend(points.iter().map(|&p| g(p))),
            }
            (path, (o.radius + 2.0 * scenario.spec.robot.radius) / res)
        })
        .collect();
    let mut out = Vec::new();
    for y in 0..truth.height() {
        for x in 0..truth.width() {
            let c = Cell::new(x as i32, y as i32);
            let (fx, fy) = (f64::from(c.x), f64::from(c.y));
            if !truth.is_free(c) {
                continue;
            }
            let on_route = pts
                .windows(2)
                .any(|w| segment_square(w[0], w[1], fx, fy) < r);
            let near_end = ends
                .iter()
                .any(|e| point_square(e.0, e.1, fx, fy) <= r + 1.0 / res);
            let in_sweep = sweeps.iter().any(|(path, reach)| {
                if path.len() == 1 {
                    point_square(path[0].0, path[0].1, fx, fy) < *reach
                } else {
                    path.windows(2)
                        .any(|w| segment_square(w[0], w[1], fx, fy) < *reach)
                }
            });
            if on_route && !near_end && !in_sweep {
                out.push(c);
            }
        }
    }
    out
}

/// `k` unknown blocks for run `seed` (the run's stream `BLOCK_STREAM`):
/// distinct cells of `candidates` drawn uniformly, such that the world
/// still has a route for the robot (the A* route `navigate` would track on
/// the world with the blocks known keeps [`BlockSites::clearance`] from
/// every blocked cell); up to [`BLOCK_DRAWS`] draws, else an error.
pub fn random_blocks(
    scenario: &Scenario,
    sites: &BlockSites,
    k: usize,
    seed: u64,
) -> Result<Vec<Cell>> {
    use rand::RngExt;
    let candidates = &sites.cells;
    if k == 0 {
        return Ok(Vec::new());
    }
    let bad = |why: String| {
        Error::bad_input(format!(
            "cannot place {k} unknown block(s) on the route of {}: {why}",
            scenario.name
        ))
        .with_field("--unknown-blocks")
    };
    if candidates.len() < k {
        return Err(bad(format!(
            "{} cell(s) of the route can take one, expected at least {k}",
            candidates.len()
        )));
    }
    let mut rng = crate::rng::stream_rng(seed, BLOCK_STREAM);
    for _ in 0..BLOCK_DRAWS {
        let mut pool = candidates.to_vec();
        let mut cells = Vec::with_capacity(k);
        for _ in 0..k {
            let j = rng.random_range(0..pool.len());
            cells.push(pool.swap_remove(j));
        }
        // The route `navigate` would track if the robot knew the blocks
        // must keep its disc clear of the world by the corridor
        // refinement's least margin (a gap as wide as the robot is not a
        // way through), or as clear as the world without them.
        let need = sites.clearance;
        let drivable =
            world_route_clearance(scenario, &cells, need)?.is_some_and(|c| c >= need - 1e-9);
        if drivable {
            cells.sort_by_key(|c| (c.y, c.x));
            return Ok(cells);
        }
    }
    Err(bad(format!(
        "none of {BLOCK_DRAWS} draws left the robot a route to the goal"
    )))
}

/// `scenario` with `cells` blocked in the world and unknown to the robot.
pub fn with_blocks(scenario: &Scenario, cells: &[Cell]) -> Scenario {
    let mut out = scenario.clone();
    for &c in cells {
        if out.truth.is_free(c) {
            out.truth.set_blocked(c, true);
            out.unknown_cells.push(c);
        }
    }
    out
}

/// Every run's random blocks, per scenario (by name), drawn before the
/// runs so that a scenario that cannot take them is refused up front.
fn all_blocks(
    cfg: &ExperimentConfig,
    scenarios: &[Scenario],
    runs: usize,
) -> Result<BTreeMap<String, Vec<Vec<Cell>>>> {
    let k = cfg.compare.blocks;
    let mut out = BTreeMap::new();
    if k == 0 {
        return Ok(out);
    }
    for sc in scenarios {
        let sites = block_sites(sc)?;
        let per_run: Vec<Result<Vec<Cell>>> = super::run_trials(runs, cfg.jobs, None, |i| {
            random_blocks(sc, &sites, k, super::derive_seed(cfg.seed, i as u64))
        });
        out.insert(
            sc.name.clone(),
            per_run.into_iter().collect::<Result<Vec<_>>>()?,
        );
    }
    Ok(out)
}

/// Run `i`'s world under `cfg`: as written or with random phases, then
/// with the run's random blocks, if any.
fn world_of<'a>(
    cfg: &'a ExperimentConfig,
    blocks: &'a BTreeMap<String, Vec<Vec<Cell>>>,
) -> impl Fn(&Scenario, usize) -> Scenario + Sync + 'a {
    move |sc: &Scenario, i: usize| {
        let cells = blocks.get(&sc.name).and_then(|b| b.get(i));
        match (cfg.compare.phases, cells) {
            (Phases::Fixed, None) => sc.clone(),
            (Phases::Fixed, Some(cells)) => with_blocks(sc, cells),
            (Phases::Random, cells) => {
                let phased = with_random_phases(sc, phase_seed(cfg.seed, i as u64));
                match cells {
                    Some(c) => with_blocks(&phased, c),
                    None => phased,
                }
            }
        }
    }
}

/// The paired comparison of two combinations on one scenario: run `i` of
/// both met the same world with the same seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Paired {
    /// The scenario.
    pub scenario: String,
    /// The first combination.
    pub a: String,
    /// The second combination.
    pub b: String,
    /// Runs both finished.
    pub both: usize,
    /// Runs only `a` finished.
    pub only_a: usize,
    /// Runs only `b` finished.
    pub only_b: usize,
    /// Runs neither finished.
    pub neither: usize,
    /// The exact two-sided McNemar p-value of `only_a` against `only_b`
    /// (1 when both are 0).
    pub mcnemar_p: f64,
    /// `a`'s time to goal minus `b`'s over the runs both finished, seconds
    /// (mean, std, Student's t interval); absent when none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_to_goal_diff_s: Option<Summary>,
}

/// The exact two-sided McNemar test: the probability, with `k = b + c`
/// discordant runs each going either way with probability 1/2, of a split
/// at least as uneven as `b` : `c` (`min(1, 2 P[X <= min(b, c)])`, X
/// binomial(k, 1/2)).
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let m = b.min(c);
    let ln2 = std::f64::consts::LN_2;
    // ln C(n, k) - n ln 2, summed in a numerically safe order.
    let mut ln_choose = 0.0f64;
    let mut terms = Vec::with_capacity(m + 1);
    for k in 0..=m {
        if k > 0 {
            ln_choose += ((n - k + 1) as f64).ln() - (k as f64).ln();
        }
        terms.push(ln_choose - n as f64 * ln2);
    }
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let sum: f64 = terms.iter().map(|t| (t - top).exp()).sum();
    (2.0 * (top + sum.ln()).exp()).min(1.0)
}

/// The paired comparison of blocks `a` and `b` (the same scenario and runs).
pub fn paired(a: &Block, b: &Block) -> Paired {
    let ok = |r: &crate::pipeline::ComboRun| r.episode.outcome == Outcome::Success;
    let (mut both, mut only_a, mut only_b, mut neither) = (0, 0, 0, 0);
    let mut diffs = Vec::new();
    for (ra, rb) in a.runs.iter().zip(&b.runs) {
        match (ok(ra), ok(rb)) {
            (true, true) => {
                both += 1;
                if let (Some(ta), Some(tb)) = (
                    ra.episode.metrics.time_to_goal_s,
                    rb.episode.metrics.time_to_goal_s,
                ) {
                    diffs.push(ta - tb);
                }
            }
            (true, false) => only_a += 1,
            (false, true) => only_b += 1,
            (false, false) => neither += 1,
        }
    }
    Paired {
        scenario: a.scenario.clone(),
        a: a.combo.name(),
        b: b.combo.name(),
        both,
        only_a,
        only_b,
        neither,
        mcnemar_p: mcnemar_exact(only_a, only_b),
        time_to_goal_diff_s: summarize(&diffs),
    }
}

/// Every paired comparison of the blocks of one scenario, in row order.
fn pairs_of(scenario: &Scenario, blocks: &[Block], combos: &[Combo]) -> Vec<Paired> {
    let mine: Vec<&Block> = combos
        .iter()
        .filter_map(|c| {
            blocks
                .iter()
                .find(|b| b.scenario == scenario.name && b.combo == *c)
        })
        .collect();
    let mut out = Vec::new();
    for (i, a) in mine.iter().enumerate() {
        for b in &mine[i + 1..] {
            out.push(paired(a, b));
        }
    }
    out
}

/// The markdown table of paired comparisons.
pub fn paired_markdown(pairs: &[Paired]) -> String {
    if pairs.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "Paired comparison (run i of both met the same world and seed): runs only one finished, the exact two-sided McNemar p-value on those, and the time to goal of the first minus the second over the runs both finished (mean [Student's t 95% interval]).\n\n\
         | first | second | both | only first | only second | neither | McNemar p | time to goal, first - second (s) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for p in pairs {
        let diff = p.time_to_goal_diff_s.as_ref().map_or("-".to_string(), |s| {
            format!(
                "{} [{}, {}] (n = {})",
                super::fmt_num(s.mean),
                super::fmt_num(s.ci95[0]),
                super::fmt_num(s.ci95[1]),
                s.n
            )
        });
        let _ = writeln!(
            md,
            "| `{}` | `{}` | {} | {} | {} | {} | {} | {diff} |",
            p.a,
            p.b,
            p.both,
            p.only_a,
            p.only_b,
            p.neither,
            fmt_p(p.mcnemar_p)
        );
    }
    md.push('\n');
    md
}

/// A p-value for a report: four decimals, or `< 1e-6`.
fn fmt_p(p: f64) -> String {
    if p < 1e-6 {
        "< 1e-6".to_string()
    } else {
        format!("{p:.4}")
    }
}

/// Runs the protocol (see the module documentation).
pub fn run(cfg: &ExperimentConfig) -> Result<ExperimentOutput> {
    let runs = dynamic::run_count(cfg)?;
    let scenarios = load_scenarios(cfg)?;
    let spec = &cfg.compare;
    let combos = spec.combos();
    let pairs: Vec<(&Scenario, Combo)> = scenarios
        .iter()
        .flat_map(|s| combos.iter().map(move |&c| (s, c)))
        .collect();
    let nav = Navigator {
        params: NavParams {
            avoid: spec.avoid,
            replan: spec.replan,
            ..NavParams::default()
        },
    };
    let blocks = all_blocks(cfg, &scenarios, runs)?;
    let world = world_of(cfg, &blocks);
    let variant: Option<Variant> =
        (spec.phases == Phases::Random || spec.blocks > 0).then_some(&world as Variant);
    let runs_of = run_blocks_with(cfg, &pairs, runs, variant, &[], &nav)?;

    let report = scenario_reports(spec, &scenarios, &runs_of, &combos, variant)?;
    let mut sections = report.sections;
    if let Some(n) = dynamic::training_note(&runs_of) {
        let _ = writeln!(sections, "{n}\n");
    }
    sections.push_str("## Failures\n\n");
    sections.push_str(&dynamic::failures_markdown(&report.fails));
    sections.push_str(
        "Trajectories (run 0 of each combination and scenario): `compare-*.svg`, with run files `compare-*.json` for `iaco-qdwa render FILE.json --out FILE.html`.\n",
    );
    let mut md = report_header(cfg, &scenarios, &combos, runs);
    md.push_str(&sections);
    let series = report_series(spec, &combos, &report.fails, &report.paired, &blocks);
    Ok(ExperimentOutput {
        results: Results::new("compare", cfg, runs, report.tables, series),
        markdown: md,
        files: report.files,
    })
}

/// What the scenarios of a comparison give: a table, failures, paired
/// comparisons, a markdown section and run 0's figures each.
struct ScenarioReports {
    tables: Vec<crate::experiment::Table>,
    fails: Vec<crate::pipeline::Failure>,
    paired: Vec<Paired>,
    sections: String,
    files: Vec<crate::experiment::OutputFile>,
}

/// The table, the paired comparisons and the figures of run 0 of every
/// combination, scenario by scenario.
fn scenario_reports(
    spec: &CompareSpec,
    scenarios: &[Scenario],
    runs_of: &[Block],
    combos: &[Combo],
    variant: Option<Variant>,
) -> Result<ScenarioReports> {
    let mut out = ScenarioReports {
        tables: Vec::new(),
        fails: Vec::new(),
        paired: Vec::new(),
        sections: String::new(),
        files: Vec::new(),
    };
    for sc in scenarios {
        let id = table_id(&sc.name);
        let title = format!(
            "Comparison on `{}` (avoid `{}`, replan `{}`, mover phases {}{})",
            sc.name,
            spec.avoid.name(),
            spec.replan.name(),
            spec.phases.name(),
            match spec.blocks {
                0 => String::new(),
                k => format!(", {k} random unknown block(s) per run"),
            }
        );
        let (table, f) = dynamic::state_table(sc, runs_of, combos, variant, id.clone(), title);
        let pairs = pairs_of(sc, runs_of, combos);
        let mut metrics = METRICS.to_vec();
        if spec.replan != Replan::Never {
            metrics.push("replans");
        }
        out.sections.push_str(&table_markdown(&table, &metrics));
        out.sections.push_str(&paired_markdown(&pairs));
        // Run 0's world: its movers are in the record, its blocks are not.
        let world0 = variant.map(|f| f(sc, 0));
        for b in runs_of.iter().filter(|b| b.scenario == sc.name) {
            if let Some(r) = b.runs.first() {
                out.files.extend(dynamic::figure_files(
                    world0.as_ref().unwrap_or(sc),
                    &r.episode,
                    &format!("{id}-{}", b.combo.name()),
                )?);
            }
        }
        out.tables.push(table);
        out.fails.extend(f);
        out.paired.extend(pairs);
    }
    Ok(out)
}

/// The report's title and protocol paragraphs.
fn report_header(
    cfg: &ExperimentConfig,
    scenarios: &[Scenario],
    combos: &[Combo],
    runs: usize,
) -> String {
    let spec = &cfg.compare;
    let names: Vec<String> = scenarios
        .iter()
        .zip(&spec.scenarios)
        .map(|(s, given)| {
            if s.name == *given {
                format!("`{}`", s.name)
            } else {
                format!("`{}` ({given})", s.name)
            }
        })
        .collect();
    let limits: Vec<String> = scenarios
        .iter()
        .map(|s| format!("{} s", s.spec.sim.time_limit))
        .collect();
    let mut md = format!(
        "# Experiment `compare`: {} on {}\n\n\
         {runs} runs per combination and scenario, base seed {}, avoid branch `{}`, replanning `{}`, mover phases {}. \
         Run i of every combination uses seed derive_seed(seed, i){}; QDWA's table is trained once per scenario and combination on the scenario as written (at most {} episodes, from the base seed) and every run goes on learning online from it. \
         Success: goal without collision within the scenario's time limit ({}). Lengths and times to goal over successful runs.\n\n",
        combos.iter().map(|c| format!("`{}`", c.name())).collect::<Vec<_>>().join(", "),
        names.join(", "),
        cfg.seed,
        spec.avoid.name(),
        spec.replan.name(),
        spec.phases.name(),
        match spec.phases {
            Phases::Fixed => "; the movers start as the scenario writes them".to_string(),
            Phases::Random => " and starts each patrolling obstacle at a point and direction of its patrol drawn from derive_seed(derive_seed(seed, i), PHASE_STREAM), the same draw for every combination".to_string(),
        },
        crate::pipeline::TRAIN_EPISODES,
        limits.join(", "),
    );
    if spec.blocks > 0 {
        let _ = write!(
            md,
            "Each run also adds {} unknown static block(s), one cell each, blocked in the world and free on the robot's map: distinct cells drawn uniformly from the stream derive_seed(derive_seed(seed, i), BLOCK_STREAM) among those the robot disc overlaps along the scenario's A* route, away from the start, the goal and every unknown circle's sweep, redrawn until the world still has a route for the robot (the same blocks for every combination in run i; series `compare/unknown_blocks`). QDWA trains on the scenario as written.\n\n",
            spec.blocks
        );
    }
    md
}

/// The series of `results.json`: failures, paired comparisons, the random
/// blocks and the comparison's specification.
fn report_series(
    spec: &CompareSpec,
    combos: &[Combo],
    fails: &[crate::pipeline::Failure],
    paired_all: &[Paired],
    blocks: &BTreeMap<String, Vec<Vec<Cell>>>,
) -> BTreeMap<String, serde_json::Value> {
    let mut series = BTreeMap::new();
    series.insert("failures".to_string(), json!(fails));
    series.insert("compare/paired".to_string(), json!(paired_all));
    if !blocks.is_empty() {
        // Run i's blocks per scenario: `[x, y]` cells, rows from the top.
        let cells: BTreeMap<&String, Vec<Vec<[i32; 2]>>> = blocks
            .iter()
            .map(|(name, runs)| {
                (
                    name,
                    runs.iter()
                        .map(|cs| cs.iter().map(|c| [c.x, c.y]).collect())
                        .collect(),
                )
            })
            .collect();
        series.insert("compare/unknown_blocks".to_string(), json!(cells));
    }
    series.insert(
        "compare/spec".to_string(),
        json!({
            "scenarios": spec.scenarios,
            "algorithms": combos.iter().map(|c| c.name()).collect::<Vec<_>>(),
            "avoid": spec.avoid.name(),
            "replan": spec.replan.name(),
            "phases": spec.phases.name(),
            "unknown_blocks": spec.blocks,
        }),
    );
    series
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exact_mcnemar_test_matches_the_binomial_tails() {
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        // 0 : 5 -> 2 / 32.
        assert!((mcnemar_exact(0, 5) - 0.0625).abs() < 1e-12);
        assert!((mcnemar_exact(5, 0) - 0.0625).abs() < 1e-12);
        // 1 : 9 -> 2 (1 + 10) / 1024.
        assert!((mcnemar_exact(1, 9) - 22.0 / 1024.0).abs() < 1e-12);
        // An even split is no evidence.
        assert_eq!(mcnemar_exact(4, 4), 1.0);
        // Large counts: 2^-999, far below the naive product's underflow.
        let p = mcnemar_exact(0, 1000);
        assert!((p / 2f64.powi(-999) - 1.0).abs() < 1e-9, "{p}");
        assert!(mcnemar_exact(20_000, 20_100) > 0.5);
    }

    #[test]
    fn table_ids_are_file_names() {
        assert_eq!(table_id("dynamic-state1"), "compare-dynamic-state1");
        assert_eq!(table_id("my map/v2 (b)"), "compare-my_map_v2__b_");
    }

    #[test]
    fn random_blocks_stand_on_the_route_away_from_the_ends_and_the_movers() {
        let sc = crate::scenario::load("dynamic-state2").unwrap();
        let cands = block_candidates(&sc).unwrap();
        assert!(cands.len() > 10, "{}", cands.len());
        let route = crate::pipeline::astar_route(&sc, &Navigator::default())
            .unwrap()
            .unwrap();
        let r = sc.spec.robot.radius;
        for c in &cands {
            assert!(sc.truth.is_free(*c));
            let centre = sc.truth.cell_to_world(*c);
            // The disc along the route overlaps the cell: its centre is
            // within r + half a diagonal of the route.
            let d = route
                .windows(2)
                .map(|w| crate::sim::point_segment_distance(centre, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d < r + 0.5 * std::f64::consts::SQRT_2, "{c:?} {d}");
            assert!(centre.distance(sc.start()) > r + 1.0 && centre.distance(sc.goal()) > r + 1.0);
            // Never where a mover passes.
            for o in &sc.obstacles {
                let Motion::Patrol { a, b, .. } = o.motion else {
                    panic!("movers patrol");
                };
                let d = crate::sim::point_segment_distance(centre, a, b);
                assert!(d > o.radius + 2.0 * r, "{c:?} in a sweep");
            }
        }
        let sites = block_sites(&sc).unwrap();
        assert_eq!(sites.cells, cands);
        assert!((sites.clearance - (r + MIN_BLOCK_MARGIN)).abs() < 1e-12);
        let a = random_blocks(&sc, &sites, 3, 7).unwrap();
        assert_eq!(a, random_blocks(&sc, &sites, 3, 7).unwrap());
        assert_ne!(a, random_blocks(&sc, &sites, 3, 8).unwrap());
        assert_eq!(a.len(), 3);
        assert!(a.iter().all(|c| cands.contains(c)));
        let world = with_blocks(&sc, &a);
        assert_eq!(world.unknown_cells.len(), sc.unknown_cells.len() + 3);
        assert!(
            a.iter()
                .all(|c| !world.truth.is_free(*c) && world.known.is_free(*c))
        );
        // More blocks than cells to take them: refused, naming the option.
        let few = BlockSites {
            cells: cands[..2].to_vec(),
            ..sites.clone()
        };
        let e = random_blocks(&sc, &few, 3, 7).unwrap_err();
        assert_eq!(e.field(), Some("--unknown-blocks"));
        assert!(random_blocks(&sc, &sites, 0, 7).unwrap().is_empty());
    }

    #[test]
    fn phases_parse() {
        assert_eq!("random".parse::<Phases>().unwrap(), Phases::Random);
        assert_eq!("fixed".parse::<Phases>().unwrap(), Phases::Fixed);
        let e = "sometimes".parse::<Phases>().unwrap_err();
        assert_eq!(e.field(), Some("--phases"));
    }
}
