//! Scenario files (TOML): the map, the robot, the goal, sensing, simulation
//! settings, obstacles unknown to the map, and a section per planner.
//!
//! The keys of docs/design.md are a contract: scenarios written outside the project
//! must load. Every section has documented defaults and rejects unknown keys.
//! Parsing goes in two steps, as ripgrep does with its flags: [`ScenarioFile`]
//! is what the file says; [`Scenario`] is the validated, resolved model the
//! rest of the library uses.

pub mod embedded;
mod locate;
pub mod nav;
pub mod overrides;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, number};
use crate::global::{AcoParams, PsoParams};
use crate::grid::{Cell, Grid, Point};
use crate::local::{DwaParams, QdwaParams};
use crate::model::obstacle::{Motion, Obstacle};
pub use crate::model::{MAX_STEPS, RobotSpec};
use crate::model::{half, point2};

/// The `[map]` section: exactly one of `rows` or `file`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSection {
    /// Metres per cell, for `rows` and MovingAI `.map` files (default 1.0; a ROS
    /// map gives its own and refuses this key).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<f64>,
    /// World position of the map's bottom-left corner, for `rows` and `.map`
    /// files (default [0, 0]; a ROS map gives its own and refuses this key).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "point2::option"
    )]
    pub origin: Option<[f64; 2]>,
    /// Inline rows, top line first: `# @ O T W` blocked, `. G S` free, `X` a
    /// static obstacle cell unknown to the robot's map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows: Option<Vec<String>>,
    /// A map file relative to the scenario file: `.map` (MovingAI) or `.yaml` (ROS map_server).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// For ROS maps: treat unknown cells as free instead of blocked (default false).
    #[serde(default)]
    pub unknown_is_free: bool,
}

/// The `[goal]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Goal position, world metres.
    #[serde(deserialize_with = "point2::one")]
    pub position: [f64; 2],
    /// Success when the robot centre is this close, metres (default 0.5).
    #[serde(default = "half")]
    pub tolerance: f64,
}

/// The `[sensing]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensingSpec {
    /// Sensing range R_s, metres (default 3.0): an unknown obstacle is seen
    /// while the distance from the robot centre to its boundary is at most this.
    pub range: f64,
    /// The sensor: `"exact"` (the default, the paper's) or `"lidar"`
    /// (docs/perception.md). The keys below are the lidar's; each
    /// overrides the preset's figure.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// The lidar's datasheet preset: `"lds-01"` (default), `"rplidar-a1"`
    /// or `"hokuyo-ust-10lx"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Beams per scan, in [1, 100000].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beams: Option<usize>,
    /// Field of view, degrees in (0, 360].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fov_deg: Option<f64>,
    /// Shortest range, metres in [0, range_max).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_min: Option<f64>,
    /// Longest range, metres in (0, inf).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_max: Option<f64>,
    /// Range noise standard deviation, metres in [0, inf).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_std: Option<f64>,
    /// Range noise standard deviation per metre of range, in [0, inf).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_rel: Option<f64>,
    /// Probability that a beam returns nothing, in [0, 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dropout: Option<f64>,
    /// Scans per second, in (0, inf).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
    /// The radius at which the lidar's rays meet a smaller obstacle disc (a
    /// point obstacle is a thin post to them), metres in [0, 1].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point_radius: Option<f64>,
}

impl Default for SensingSpec {
    fn default() -> Self {
        SensingSpec {
            range: 3.0,
            model: None,
            preset: None,
            beams: None,
            fov_deg: None,
            range_min: None,
            range_max: None,
            noise_std: None,
            noise_rel: None,
            dropout: None,
            rate_hz: None,
            point_radius: None,
        }
    }
}

/// The `[sim]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSpec {
    /// Time step, seconds (default 0.1).
    pub dt: f64,
    /// Episode time limit, seconds (default 45).
    pub time_limit: f64,
}

impl Default for SimSpec {
    fn default() -> Self {
        SimSpec {
            dt: 0.1,
            time_limit: 45.0,
        }
    }
}

/// One `[[obstacles]]` entry: a circle unknown to the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Position at t = 0, world metres.
    #[serde(deserialize_with = "point2::one")]
    pub position: [f64; 2],
    /// Radius, metres (default 0.5; 0 is a point obstacle).
    #[serde(default = "half")]
    pub radius: f64,
    /// Moves back and forth between `position` and `patrol`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "point2::option"
    )]
    pub patrol: Option<[f64; 2]>,
    /// Or loops `position -> waypoints... -> position`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "point2::option_list"
    )]
    pub waypoints: Option<Vec<[f64; 2]>>,
    /// Or moves through timed keyframes `[t, x, y]` after `position` at
    /// t = 0 (times in seconds, positive and strictly increasing), straight
    /// between two, standing at the last after it; `speed` is unused.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "point2::option_track"
    )]
    pub track: Option<Vec<[f64; 3]>>,
    /// Speed along the patrol or loop, m/s (default 0.5).
    #[serde(default = "half")]
    pub speed: f64,
}

/// A scenario file as written: the serde model of the TOML.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name; defaults to the file stem.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The map.
    pub map: MapSection,
    /// The robot.
    pub robot: RobotSpec,
    /// The goal.
    pub goal: GoalSpec,
    /// Sensing.
    #[serde(default)]
    pub sensing: SensingSpec,
    /// Simulation settings.
    #[serde(default)]
    pub sim: SimSpec,
    /// Obstacles unknown to the map.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// DWA parameters.
    #[serde(default)]
    pub dwa: DwaParams,
    /// QDWA parameters.
    #[serde(default)]
    pub qdwa: QdwaParams,
    /// ACO parameters, shared by every ACO variant.
    #[serde(default)]
    pub aco: AcoParams,
    /// PSO parameters.
    #[serde(default)]
    pub pso: PsoParams,
    /// The navigator's and the route refinement's parameters (`[nav]`,
    /// written only when not the defaults).
    #[serde(default, skip_serializing_if = "nav::NavParams::is_default")]
    pub nav: nav::NavParams,
}

/// A validated scenario, ready to run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name (from the file, or its stem).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The world as it is: every blocked cell, known or not.
    pub truth: Grid,
    /// The robot's map: blocked cells known before the run.
    pub known: Grid,
    /// Blocked cells unknown to the robot (in `truth`, free in `known`).
    pub unknown_cells: Vec<Cell>,
    /// Obstacles unknown to the map.
    pub obstacles: Vec<Obstacle>,
    /// The file as parsed (robot, goal, sensing, sim and planner sections).
    pub spec: ScenarioFile,
    /// The file it was read from, if any.
    pub source: Option<PathBuf>,
    /// The command-line overrides (`--set SECTION.KEY=VALUE`) applied to
    /// `spec` after loading, in order ([`overrides::apply`]); empty for a
    /// scenario as its file gives it.
    pub overrides: Vec<overrides::Override>,
    /// Discs the robot believes stand still (centre, radius; metres): the
    /// static layer of its map ([`crate::nav::map`]) when it replans. Never
    /// read from a file; empty for a loaded scenario. Planners plan with
    /// their cells blocked, route making keeps the robot clear of the discs
    /// themselves.
    pub map_discs: Vec<(crate::grid::Point, f64)>,
}

impl Scenario {
    /// The robot's start position.
    pub fn start(&self) -> Point {
        Point::new(self.spec.robot.start[0], self.spec.robot.start[1])
    }

    /// The goal position.
    pub fn goal(&self) -> Point {
        Point::new(self.spec.goal.position[0], self.spec.goal.position[1])
    }

    /// The cell of the start on the robot's map.
    pub fn start_cell(&self) -> Option<Cell> {
        self.known.world_to_cell(self.start())
    }

    /// The cell of the goal on the robot's map.
    pub fn goal_cell(&self) -> Option<Cell> {
        self.known.world_to_cell(self.goal())
    }
}

/// Loads a scenario by path or by embedded name: an existing file is read as a
/// scenario file, otherwise `name_or_path` must name an embedded scenario
/// ([`embedded::list`]). Anything else is a bad-input error that lists the
/// embedded names.
/// A path is read as given, whether or not it is UTF-8.
pub fn load(name_or_path: impl AsRef<Path>) -> Result<Scenario> {
    let path = name_or_path.as_ref();
    if path.exists() {
        return load_scenario(path);
    }
    if let Some(e) = path.to_str().and_then(embedded::get) {
        return e.load();
    }
    let looks_like_path =
        path.to_string_lossy().contains(['/', '\\']) || path.extension().is_some();
    let what = if looks_like_path {
        "no such scenario file"
    } else {
        "no such scenario file or embedded scenario"
    };
    Err(Error::bad_input(format!(
        "{what}; give a TOML file or one of the embedded scenarios: {}",
        embedded::names()
    ))
    .with_file(path))
}

/// A TOML/serde error message for a user: trimmed, and "a non-negative
/// integer" where serde names the Rust type `usize`.
fn user_message(message: &str) -> String {
    message
        .trim()
        .replace("expected usize", "expected a non-negative integer")
}

/// Reads and validates a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario> {
    let text = crate::io::read_text(path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut sc = parse_scenario(&text, path, base, &stem)?;
    sc.source = Some(path.to_path_buf());
    Ok(sc)
}

/// Parses and validates scenario text. `file` names the source in messages,
/// `base` resolves a relative `map.file`, `default_name` is used when the file has no `name`.
pub fn parse_scenario(
    text: &str,
    file: &Path,
    base: &Path,
    default_name: &str,
) -> Result<Scenario> {
    if text.trim().is_empty() {
        return Err(Error::bad_input(
            "scenario file is empty, expected TOML with [map], [robot] and [goal]",
        )
        .with_file(file));
    }
    let spec: ScenarioFile = toml::from_str(text).map_err(|e| {
        // A missing section is reported against the whole document, where
        // no key or line applies.
        for section in ["map", "robot", "goal"] {
            if e.message().trim() == format!("missing field `{section}`") {
                return Error::bad_input(format!(
                    "missing section [{section}], expected a file with [map], [robot] and [goal]"
                ))
                .with_file(file);
            }
        }
        let mut err = Error::bad_input(user_message(e.message())).with_file(file);
        if let Some(span) = e.span() {
            err = err.with_line(locate::line_of_offset(text, span.start));
            if let Some(key) = locate::key_at_offset(text, span.start) {
                err = err.with_field(key);
            }
        }
        err
    })?;
    resolve(spec, base, default_name).map_err(|e| {
        // An error that already names a file (a map file) is located there.
        if e.file().is_some() {
            return e;
        }
        let line = e.field().and_then(|f| locate::line_of_key(text, f));
        let e = e.with_file(file);
        match line {
            Some(l) => e.with_line(l),
            None => e,
        }
    })
}

/// The largest magnitude of a world coordinate, a map's far corner or an
/// obstacle radius, metres: far beyond any map, and small enough that every
/// difference and distance of such values stays finite.
pub const MAX_COORDINATE: f64 = 1e9;

fn finite_point(field: &str, p: [f64; 2]) -> Result<Point> {
    match p
        .iter()
        .find(|v| !(v.is_finite() && v.abs() <= MAX_COORDINATE))
    {
        None => Ok(Point::new(p[0], p[1])),
        Some(&bad) => Err(Error::out_of_range(
            field,
            bad,
            &format!(
                "a finite coordinate in metres, at most {MAX_COORDINATE:e} in magnitude; [{}, {}] is \
                 not a finite point within {MAX_COORDINATE:e} m",
                number(p[0]),
                number(p[1])
            ),
        )),
    }
}

/// Checks that the map's corners, `origin` and `origin + (width, height)
/// resolution`, stay within [`MAX_COORDINATE`]. `field` names what set them
/// (`map.resolution` for inline rows and `.map` files, `map.file` for a ROS
/// map, whose YAML gives its own).
fn check_extent(grid: &Grid, field: &str) -> Result<()> {
    let o = grid.origin();
    let far = [
        o.x + grid.width() as f64 * grid.resolution(),
        o.y + grid.height() as f64 * grid.resolution(),
    ];
    if [o.x, o.y, far[0], far[1]]
        .iter()
        .all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE)
    {
        return Ok(());
    }
    Err(Error::bad_input(format!(
        "the map spans ({}, {}) to ({}, {}) = origin + {} x {} cells x {} m, beyond \
         {MAX_COORDINATE:e} m, expected a map within {MAX_COORDINATE:e} m of the world's zero",
        number(o.x),
        number(o.y),
        number(far[0]),
        number(far[1]),
        grid.width(),
        grid.height(),
        number(grid.resolution())
    ))
    .with_field(field))
}

fn check_positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(field, v, "(0, inf)"))
    }
}

fn check_non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(field, v, "[0, inf)"))
    }
}

/// Checks inline rows before they become grids, so that an error names the
/// offending row as `map.rows[i]` (0-based, the TOML array index) and the
/// error's line is that row's line in the file.
fn check_rows(rows: &[String]) -> Result<()> {
    let Some(first) = rows.first() else {
        return Err(Error::bad_input(
            "`rows` is empty, expected at least one row of map characters",
        )
        .with_field("map.rows"));
    };
    let width = first.chars().count();
    for (y, row) in rows.iter().enumerate() {
        let field = || format!("map.rows[{y}]");
        if let Some((x, ch)) = row
            .chars()
            .enumerate()
            .find(|&(_, ch)| ch != 'X' && crate::grid::cell_char(ch).is_none())
        {
            return Err(Error::bad_input(format!(
                "row {} (from the top), column {}: unknown map character {ch:?}, expected one of \
                 . G S (free), # @ O T W (blocked) or X (blocked, unknown to the robot)",
                y + 1,
                x + 1
            ))
            .with_field(field()));
        }
        let n = row.chars().count();
        if n == 0 {
            return Err(Error::bad_input(format!(
                "row {} (from the top) is empty, expected {width} map characters",
                y + 1
            ))
            .with_field(field()));
        }
        if n != width {
            return Err(Error::bad_input(format!(
                "row {} (from the top) has {n} cells, expected {width} like the first row",
                y + 1
            ))
            .with_field(field()));
        }
    }
    Ok(())
}

/// Builds the truth and known grids from the `[map]` section.
fn build_maps(map: &MapSection, base: &Path) -> Result<(Grid, Grid, Vec<Cell>)> {
    let (truth, known, unknown) = match (&map.rows, &map.file) {
        (Some(_), Some(_)) => {
            return Err(
                Error::bad_input("give exactly one of `rows` or `file`, not both")
                    .with_field("map.file"),
            );
        }
        (None, None) => {
            return Err(
                Error::bad_input("missing map: give `rows` (inline) or `file`").with_field("map"),
            );
        }
        (Some(rows), None) => {
            check_rows(rows)?;
            let mut unknown = Vec::new();
            let known_rows: Vec<String> = rows
                .iter()
                .enumerate()
                .map(|(y, r)| {
                    r.chars()
                        .enumerate()
                        .map(|(x, ch)| {
                            if ch == 'X' {
                                unknown.push(Cell::new(x as i32, y as i32));
                                '.'
                            } else {
                                ch
                            }
                        })
                        .collect()
                })
                .collect();
            let known = Grid::from_rows(&known_rows).map_err(|e| e.with_field("map.rows"))?;
            let mut truth = known.clone();
            for &c in &unknown {
                truth.set_blocked(c, true);
            }
            (truth, known, unknown)
        }
        (None, Some(path)) => {
            let full = base.join(path);
            let grid = crate::io::load_map(
                &full,
                &crate::io::MapLoadOptions {
                    unknown_is_free: map.unknown_is_free,
                },
            )
            .map_err(|e| e.with_field("map.file"))?;
            (grid.clone(), grid, Vec::new())
        }
    };
    // A ROS map carries its own resolution and origin; inline rows and MovingAI
    // maps (which have neither) take them from the section.
    let ros = map.file.as_ref().is_some_and(|f| {
        f.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"))
    });
    if ros {
        for (key, given) in [
            ("map.resolution", map.resolution.is_some()),
            ("map.origin", map.origin.is_some()),
        ] {
            if given {
                return Err(Error::bad_input(
                    "a ROS map gives its own resolution and origin in its YAML file; remove this key",
                )
                .with_field(key));
            }
        }
        return Ok((truth, known, unknown));
    }
    let resolution = map.resolution.unwrap_or(1.0);
    check_positive("map.resolution", resolution)?;
    let origin = finite_point("map.origin", map.origin.unwrap_or([0.0, 0.0]))?;
    let fix = |g: Grid| g.with_resolution(resolution)?.with_origin(origin);
    Ok((fix(truth)?, fix(known)?, unknown))
}

fn resolve(spec: ScenarioFile, base: &Path, default_name: &str) -> Result<Scenario> {
    let (truth, known, unknown_cells) = build_maps(&spec.map, base)?;
    let ros = spec.map.file.is_some() && spec.map.resolution.is_none() && spec.map.origin.is_none();
    check_extent(&truth, if ros { "map.file" } else { "map.resolution" })?;
    let obstacles = check_spec(&spec, &truth)?;
    Ok(Scenario {
        name: spec
            .name
            .clone()
            .unwrap_or_else(|| default_name.to_string()),
        description: spec.description.clone().unwrap_or_default(),
        truth,
        known,
        unknown_cells,
        obstacles,
        spec,
        source: None,
        overrides: Vec::new(),
        map_discs: Vec::new(),
    })
}

/// Every check of a parsed file beyond its map (`truth` is the built map):
/// the robot, goal, sensing, sim and planner sections and the obstacles,
/// which it returns resolved. The loader and [`overrides::apply`] both run it.
fn check_spec(spec: &ScenarioFile, truth: &Grid) -> Result<Vec<Obstacle>> {
    let r = &spec.robot;
    check_non_negative("robot.radius", r.radius)?;
    check_positive("robot.max_speed", r.max_speed)?;
    if !(r.min_speed.is_finite() && r.min_speed <= r.max_speed) {
        return Err(Error::out_of_range(
            "robot.min_speed",
            r.min_speed,
            &format!(
                "a finite speed at most max_speed = {} m/s (negative allows reversing)",
                r.max_speed
            ),
        ));
    }
    check_positive("robot.max_yaw_rate", r.max_yaw_rate)?;
    check_positive("robot.max_accel", r.max_accel)?;
    check_positive("robot.max_yaw_accel", r.max_yaw_accel)?;
    if !r.heading.is_finite() {
        return Err(Error::out_of_range(
            "robot.heading",
            r.heading,
            "a finite angle in radians",
        ));
    }
    let start = finite_point("robot.start", r.start)?;
    let goal = finite_point("goal.position", spec.goal.position)?;
    check_non_negative("goal.tolerance", spec.goal.tolerance)?;
    check_non_negative("sensing.range", spec.sensing.range)?;
    crate::perception::LidarParams::from_spec(&spec.sensing)?;
    check_positive("sim.dt", spec.sim.dt)?;
    check_positive("sim.time_limit", spec.sim.time_limit)?;
    let steps = spec.sim.time_limit / spec.sim.dt;
    if !(spec.sim.time_limit >= spec.sim.dt && steps <= MAX_STEPS as f64) {
        // Plain digits up to 10^15 steps (six decimals at most, trailing
        // zeros dropped, so 0.6 s / 1 s reads 0.6), scientific notation beyond.
        let steps = if steps <= 1e15 {
            let s = format!("{steps:.6}");
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            format!("{steps:e}")
        };
        return Err(Error::out_of_range(
            "sim.time_limit",
            spec.sim.time_limit,
            &format!(
                "[dt, 10,000,000 dt] = [{}, {}] s, from one step to the limit of 10,000,000 steps; \
                 time_limit {} s / dt {} s = {steps} steps",
                number(spec.sim.dt),
                number(spec.sim.dt * MAX_STEPS as f64),
                number(spec.sim.time_limit),
                number(spec.sim.dt)
            ),
        ));
    }
    for (what, p) in [("robot.start", start), ("goal.position", goal)] {
        match truth.world_to_cell(p) {
            None => {
                return Err(
                    Error::bad_input(format!("({}, {}) is outside the map", p.x, p.y))
                        .with_field(what),
                );
            }
            Some(c) if truth.is_blocked(c) => {
                return Err(Error::bad_input(format!(
                    "({}, {}) lies on blocked cell {c}",
                    p.x, p.y
                ))
                .with_field(what));
            }
            Some(_) => {}
        }
    }
    spec.dwa.validate().map_err(|e| e.in_section("dwa"))?;
    spec.dwa
        .check_window(&spec.robot, spec.sim.dt)
        .map_err(|e| e.in_section("dwa"))?;
    spec.qdwa.validate().map_err(|e| e.in_section("qdwa"))?;
    spec.aco.validate().map_err(|e| e.in_section("aco"))?;
    spec.pso.validate().map_err(|e| e.in_section("pso"))?;
    spec.nav.validate().map_err(|e| e.in_section("nav"))?;
    let obstacles = spec
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| check_obstacle(i, o))
        .collect::<Result<Vec<_>>>()?;
    check_start_clear(start, r.radius, truth, &obstacles)?;
    Ok(obstacles)
}

/// Obstacle `i` of a file checked and resolved: a finite position, radius
/// and speed, and one motion (static, a patrol, a waypoint loop or a track).
fn check_obstacle(i: usize, o: &ObstacleSpec) -> Result<Obstacle> {
    let field = |f: &str| format!("obstacles[{i}].{f}");
    let position = finite_point(&field("position"), o.position)?;
    check_non_negative(&field("radius"), o.radius)?;
    if o.radius > MAX_COORDINATE {
        return Err(Error::out_of_range(
            &field("radius"),
            o.radius,
            &format!("[0, {MAX_COORDINATE:e}] m"),
        ));
    }
    check_non_negative(&field("speed"), o.speed)?;
    if let Some(track) = &o.track {
        if o.patrol.is_some() || o.waypoints.is_some() {
            return Err(Error::bad_input(
                "give one of `patrol`, `waypoints` or `track`, not several",
            )
            .with_field(field("track")));
        }
        return Ok(Obstacle {
            position,
            radius: o.radius,
            motion: track_motion(position, track).map_err(|e| e.with_field(field("track")))?,
        });
    }
    let motion = match (&o.patrol, &o.waypoints) {
        (Some(_), Some(_)) => {
            return Err(Error::bad_input("give `patrol` or `waypoints`, not both")
                .with_field(field("patrol")));
        }
        (None, None) => Motion::Static,
        (Some(p), None) => {
            let b = finite_point(&field("patrol"), *p)?;
            if b.distance(position) == 0.0 {
                return Err(Error::bad_input(
                    "patrol has zero length: its end equals `position`, expected a different point",
                )
                .with_field(field("patrol")));
            }
            Motion::Patrol {
                a: position,
                b,
                speed: o.speed,
            }
        }
        (None, Some(ws)) => {
            let mut points = vec![position];
            for w in ws {
                points.push(finite_point(&field("waypoints"), *w)?);
            }
            let n = points.len();
            let perimeter: f64 = (0..n)
                .map(|k| points[k].distance(points[(k + 1) % n]))
                .sum();
            if ws.is_empty() || perimeter == 0.0 {
                return Err(Error::bad_input(
                    "waypoint loop has zero length, expected at least one waypoint away from `position`",
                )
                .with_field(field("waypoints")));
            }
            Motion::Loop {
                points,
                speed: o.speed,
            }
        }
    };
    Ok(Obstacle {
        position,
        radius: o.radius,
        motion,
    })
}

/// How much closer than touching a start may be, metres: the rounding of the
/// clearance, far below anything a map resolves.
const TOUCH: f64 = 1e-9;

/// The robot disc at its start (t = 0) overlaps nothing: no blocked square of
/// `truth` (known or unknown cells), not the outside of the map, no obstacle
/// disc. Touching is allowed, as in the simulator's collision test
/// ([`crate::sim::collision`]); otherwise the episode would end in a
/// collision at step 0.
fn check_start_clear(
    start: Point,
    radius: f64,
    truth: &Grid,
    obstacles: &[Obstacle],
) -> Result<()> {
    let at = format!("({}, {})", number(start.x), number(start.y));
    // Distances to 9 decimals (a nanometre), trailing zeros dropped: the
    // clearance is computed in grid units and carries their rounding.
    let metres = |d: f64| {
        let s = format!("{d:.9}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    let wall = crate::grid::clearance::segment_clearance(truth, start, start, radius);
    // Touching within a nanometre is touching: the clearance carries the
    // rounding of grid units (a disc of half a cell at a cell's centre, the
    // map's origin off zero, comes out 1e-15 short).
    if wall < radius - TOUCH {
        return Err(Error::bad_input(format!(
            "the robot disc (robot.radius {} m) at {at} overlaps a blocked cell or the map's edge: \
             its centre is {} m from the nearest, expected at least {} m (the radius)",
            number(radius),
            metres(wall),
            number(radius)
        ))
        .with_field("robot.start"));
    }
    for (i, o) in obstacles.iter().enumerate() {
        let c = o.position_at(0.0);
        let d = start.distance(c);
        let reach = radius + o.radius;
        if d < reach - TOUCH {
            return Err(Error::bad_input(format!(
                "the robot disc (robot.radius {} m) at {at} overlaps obstacles[{i}] (radius {} m) \
                 at ({}, {}) at t = 0: the centres are {} m apart, expected at least {} m \
                 (robot.radius + obstacles[{i}].radius)",
                number(radius),
                number(o.radius),
                number(c.x),
                number(c.y),
                metres(d),
                metres(reach)
            ))
            .with_field("robot.start"));
        }
    }
    Ok(())
}

/// The motion of a `track = [[t, x, y], ...]` obstacle starting at `position`.
fn track_motion(position: Point, track: &[[f64; 3]]) -> Result<Motion> {
    if track.is_empty() {
        return Err(Error::bad_input(
            "the track is empty, expected at least one keyframe [t, x, y]",
        ));
    }
    let (mut points, mut times) = (vec![position], vec![0.0]);
    for (k, &[t, x, y]) in track.iter().enumerate() {
        let last = times[times.len() - 1];
        if !(t.is_finite() && t > last && t <= MAX_COORDINATE) {
            return Err(Error::bad_input(format!(
                "keyframe {k}: time {} s, expected a finite time after the previous keyframe's {} s",
                number(t),
                number(last)
            )));
        }
        points.push(finite_point("track", [x, y])?);
        times.push(t);
    }
    Ok(Motion::Track { points, times })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
name = "tiny"
[map]
rows = ["....", ".#X.", "...."]
[robot]
start = [0.5, 0.5]
[goal]
position = [3.5, 2.5]
[[obstacles]]
position = [2.0, 0.5]
patrol = [2.0, 2.5]
speed = 0.25
"#;

    #[test]
    fn parses_minimal_scenario() {
        let s = parse_scenario(MINIMAL, Path::new("tiny.toml"), Path::new("."), "stem").unwrap();
        assert_eq!(s.name, "tiny");
        assert_eq!(s.unknown_cells, vec![Cell::new(2, 1)]);
        assert!(s.truth.is_blocked(Cell::new(2, 1)));
        assert!(s.known.is_free(Cell::new(2, 1)));
        assert_eq!(s.start_cell(), Some(Cell::new(0, 2)));
        assert_eq!(s.goal(), Point::new(3.5, 2.5));
        assert_eq!(s.goal_cell(), Some(Cell::new(3, 0)));
        assert_eq!(s.spec.sim.dt, 0.1);
        assert_eq!(s.obstacles.len(), 1);
    }

    #[test]
    fn errors_name_file_line_and_field() {
        let bad = MINIMAL.replace("start = [0.5, 0.5]", "start = [0.5, 0.5]\nradius = -1.0");
        let e = parse_scenario(&bad, Path::new("tiny.toml"), Path::new("."), "x").unwrap_err();
        assert_eq!(e.field(), Some("robot.radius"));
        assert_eq!(e.line(), Some(7));
        assert!(
            e.to_string()
                .starts_with("tiny.toml:7: robot.radius: -1 is out of range"),
            "{e}"
        );
        let bad = MINIMAL.replace("speed = 0.25", "speed = 0.25\ncolour = 1");
        let e = parse_scenario(&bad, Path::new("t.toml"), Path::new("."), "x").unwrap_err();
        assert!(e.to_string().contains("unknown field `colour`"), "{e}");
        assert_eq!(e.line(), Some(13), "{e}");
        let bad = MINIMAL.replace("patrol = [2.0, 2.5]", "patrol = [2.0, 0.5]");
        let e = parse_scenario(&bad, Path::new("t.toml"), Path::new("."), "x").unwrap_err();
        assert!(e.to_string().contains("zero length"), "{e}");
        let bad = MINIMAL.replace("start = [0.5, 0.5]", "start = [1.5, 1.5]");
        let e = parse_scenario(&bad, Path::new("t.toml"), Path::new("."), "x").unwrap_err();
        assert!(e.to_string().contains("blocked cell"), "{e}");
        let bad = MINIMAL.replace("speed = 0.25", "speed = nan");
        let e = parse_scenario(&bad, Path::new("t.toml"), Path::new("."), "x").unwrap_err();
        assert!(e.to_string().contains("obstacles[0].speed"), "{e}");
    }

    fn parse(text: &str) -> Result<Scenario> {
        parse_scenario(text, Path::new("t.toml"), Path::new("."), "x")
    }

    /// The inline rows are checked before they become grids: an unknown
    /// character or a short row names its row and column.
    #[test]
    fn bad_rows_name_the_row_and_column() {
        let e = parse(&MINIMAL.replace(r#"".#X.""#, r#"".#Z.""#)).unwrap_err();
        assert_eq!(e.field(), Some("map.rows[1]"), "{e}");
        assert!(
            e.to_string().contains("row 2 (from the top), column 3"),
            "{e}"
        );
        let e = parse(&MINIMAL.replace(r#"".#X.""#, r#"".#X""#)).unwrap_err();
        assert_eq!(e.field(), Some("map.rows[1]"), "{e}");
    }

    /// A time limit shorter than one step, or longer than the step limit,
    /// is refused with the quotient as computed: plain digits up to 10^15
    /// steps, scientific notation beyond.
    #[test]
    fn the_step_limit_message_computes_the_steps() {
        let with = |sim: &str| {
            parse(&format!("{MINIMAL}[sim]\n{sim}\n"))
                .unwrap_err()
                .to_string()
        };
        let short = with("dt = 0.1\ntime_limit = 0.06");
        assert!(short.contains("= 0.6 steps"), "{short}");
        let long = with("dt = 1e-6\ntime_limit = 1e12");
        assert!(long.contains("= 1e18 steps"), "{long}");
        let plain = with("dt = 1e-6\ntime_limit = 1e8");
        assert!(plain.contains("= 100000000000000 steps"), "{plain}");
    }

    /// A start whose disc reaches into a blocked cell is refused; one that
    /// stops short of it is not.
    #[test]
    fn a_start_overlapping_a_wall_is_refused() {
        // The blocked cell (1, 1) of MINIMAL spans x 1-2, y 1-2; a robot of
        // radius 0.2 below it, clear of the mover at (2, 0.5).
        let at = |y: f64| {
            MINIMAL.replace(
                "start = [0.5, 0.5]",
                &format!("start = [1.2, {y}]\nradius = 0.2"),
            )
        };
        let e = parse(&at(0.85)).unwrap_err();
        assert!(e.to_string().contains("overlaps a blocked cell"), "{e}");
        assert_eq!(e.field(), Some("robot.start"), "{e}");
        assert!(parse(&at(0.75)).is_ok());
    }

    #[test]
    fn start_loop_and_track_are_read_as_written() {
        let s = parse(&MINIMAL.replace("start = [0.5, 0.5]", "start = [0.5, 0.75]")).unwrap();
        assert_eq!(s.start(), Point::new(0.5, 0.75));
        let looped = MINIMAL.replace("patrol = [2.0, 2.5]", "waypoints = [[2.0, 2.5]]");
        let s = parse(&looped).unwrap();
        let Motion::Loop { points, speed } = &s.obstacles[0].motion else {
            panic!("{:?}", s.obstacles[0].motion);
        };
        assert_eq!(points, &vec![Point::new(2.0, 0.5), Point::new(2.0, 2.5)]);
        assert_eq!(*speed, 0.25);
        let track = MINIMAL.replace(
            "patrol = [2.0, 2.5]",
            "track = [[1.0, 2.0, 2.5], [3.0, 2.0, 0.5]]",
        );
        let s = parse(&track).unwrap();
        assert_eq!(
            s.obstacles[0].motion,
            Motion::Track {
                points: vec![
                    Point::new(2.0, 0.5),
                    Point::new(2.0, 2.5),
                    Point::new(2.0, 0.5)
                ],
                times: vec![0.0, 1.0, 3.0],
            }
        );
    }

    /// A loop whose waypoints all sit at its start, a time limit shorter
    /// than one step or beyond the step limit, and a mover overlapping the
    /// robot at t = 0 are refused, each naming its field.
    #[test]
    fn degenerate_motions_runs_and_starts_are_refused() {
        let still = MINIMAL.replace("patrol = [2.0, 2.5]", "waypoints = [[2.0, 0.5]]");
        let e = parse(&still).unwrap_err();
        assert_eq!(e.field(), Some("obstacles[0].waypoints"), "{e}");
        assert!(e.message().contains("zero length"), "{e}");
        for limit in ["0.05", "2e6"] {
            let bad = format!("{MINIMAL}[sim]\ndt = 0.1\ntime_limit = {limit}\n");
            let e = parse(&bad).unwrap_err();
            assert_eq!(e.field(), Some("sim.time_limit"), "{limit}: {e}");
        }
        assert!(parse(&format!("{MINIMAL}[sim]\ndt = 0.1\ntime_limit = 0.1\n")).is_ok());
        // centres 0.5 m apart, radii 0.3 + 0.4 m
        let near = MINIMAL
            .replace("start = [0.5, 0.5]", "start = [0.5, 0.5]\nradius = 0.3")
            .replace("position = [2.0, 0.5]", "position = [1.0, 0.5]")
            .replace("speed = 0.25", "speed = 0.25\nradius = 0.4");
        let e = parse(&near).unwrap_err();
        assert_eq!(e.field(), Some("robot.start"), "{e}");
        assert!(e.message().contains("overlaps obstacles[0]"), "{e}");
    }

    #[test]
    fn keyframe_times_must_increase_strictly() {
        for keys in ["[[1.0, 2.0, 2.5], [1.0, 2.0, 0.5]]", "[[0.0, 2.0, 2.5]]"] {
            let bad = MINIMAL.replace("patrol = [2.0, 2.5]", &format!("track = {keys}"));
            let e = parse(&bad).unwrap_err();
            assert_eq!(e.field(), Some("obstacles[0].track"), "{e}");
            assert!(e.message().contains("expected a finite time after"), "{e}");
        }
    }

    #[test]
    fn a_huge_obstacle_radius_and_a_map_beyond_the_coordinate_limit_are_refused() {
        let bad = MINIMAL.replace("speed = 0.25", "speed = 0.25\nradius = 2e9");
        let e = parse(&bad).unwrap_err();
        assert_eq!(e.field(), Some("obstacles[0].radius"), "{e}");
        assert!(e.message().contains("out of range"), "{e}");
        // 4 x 3 cells of 3 m from x = 1e9 - 10: the far corner is 2 m beyond the limit
        let far = MINIMAL.replace(
            "[map]\n",
            "[map]\nresolution = 3.0\norigin = [999999990.0, 0.0]\n",
        );
        let e = parse(&far).unwrap_err();
        assert!(e.message().contains("the map spans"), "{e}");
        // 3 rows of 3 m from y = 1e9 - 7: the top edge is 2 m beyond it
        let high = MINIMAL.replace(
            "[map]\n",
            "[map]\nresolution = 3.0\norigin = [0.0, 999999993.0]\n",
        );
        let e = parse(&high).unwrap_err();
        assert!(e.message().contains("the map spans"), "{e}");
        // a radius of exactly the limit is accepted (here far from the start)
        let edge = MINIMAL.replace(
            "position = [2.0, 0.5]\npatrol = [2.0, 2.5]",
            "position = [1e9, 1e9]\nradius = 1e9",
        );
        assert_eq!(parse(&edge).unwrap().obstacles[0].radius, 1e9);
    }

    /// A map whose far corner is only just beyond the coordinate limit is
    /// refused, and one far inside it accepted, by the sum of its origin
    /// and its extent: 4 columns of 0.25 m from x = 1e9 - 0.5 end 0.5 m
    /// beyond the limit; 4 of 3 m from x = 1e8 end well inside it.
    #[test]
    fn the_map_extent_is_its_origin_plus_its_size() {
        let beyond = MINIMAL.replace(
            "[map]\n",
            "[map]\nresolution = 0.25\norigin = [999999999.5, 0.0]\n",
        );
        let e = parse(&beyond).unwrap_err();
        assert!(e.message().contains("the map spans"), "{e}");
        let inside = MINIMAL
            .replace(
                "[map]\n",
                "[map]\nresolution = 3.0\norigin = [100000000.0, 0.0]\n",
            )
            .replace("start = [0.5, 0.5]", "start = [100000001.5, 1.5]")
            .replace("position = [3.5, 2.5]", "position = [100000010.5, 7.5]")
            .replace("position = [2.0, 0.5]", "position = [100000004.5, 1.5]")
            .replace("patrol = [2.0, 2.5]", "patrol = [100000004.5, 7.5]");
        let s = parse(&inside).unwrap();
        assert_eq!(s.truth.origin().x, 1e8);
    }

    /// The robot's minimum speed is finite and at most its maximum; a
    /// track comes alone, without a patrol or waypoints.
    #[test]
    fn a_minimum_speed_above_the_maximum_and_a_track_with_a_patrol_are_refused() {
        for min in ["2.0", "-inf", "nan"] {
            let bad = MINIMAL.replace(
                "start = [0.5, 0.5]",
                &format!("start = [0.5, 0.5]\nmax_speed = 1.0\nmin_speed = {min}"),
            );
            let e = parse(&bad).unwrap_err();
            assert_eq!(e.field(), Some("robot.min_speed"), "{min}: {e}");
        }
        let ok = MINIMAL.replace(
            "start = [0.5, 0.5]",
            "start = [0.5, 0.5]\nmax_speed = 1.0\nmin_speed = -0.5",
        );
        assert!(parse(&ok).is_ok());
        let both = MINIMAL.replace("speed = 0.25", "speed = 0.25\ntrack = [[1.0, 2.0, 2.5]]");
        let e = parse(&both).unwrap_err();
        assert_eq!(e.field(), Some("obstacles[0].track"), "{e}");
        assert!(e.message().contains("not several"), "{e}");
    }

    /// A robot of radius 0.2 at (0.5, 0.5) and a mover of radius 0.25 on
    /// the same row: centres 0.45 - 1e-9 m apart (to the bit) touch within
    /// a nanometre and are accepted, one step of the last bit closer
    /// overlaps and is refused.
    #[test]
    fn a_mover_within_a_nanometre_of_touching_the_start_is_accepted() {
        let at = |x: &str| {
            MINIMAL
                .replace("start = [0.5, 0.5]", "start = [0.5, 0.5]\nradius = 0.2")
                .replace(
                    "position = [2.0, 0.5]",
                    &format!("position = [{x}, 0.5]\nradius = 0.25"),
                )
        };
        assert_eq!(0.949_999_999 - 0.5, 0.2 + 0.25 - TOUCH);
        assert!(parse(&at("0.95")).is_ok());
        assert!(parse(&at("0.949999999")).is_ok());
        let e = parse(&at("0.9499999989999999")).unwrap_err();
        assert!(e.to_string().contains("overlaps obstacles[0]"), "{e}");
        assert_eq!(e.field(), Some("robot.start"), "{e}");
    }

    /// A map file named `.yml` is a ROS map as `.yaml` is: its YAML gives
    /// the resolution and origin, and `map.resolution` or `map.origin`
    /// beside it is refused; with either extension.
    #[test]
    fn a_yml_map_file_is_a_ros_map() {
        let dir = crate::io::scratch_dir("yml-map");
        let mut pgm = String::from("P2\n8 8\n255\n");
        for _ in 0..8 {
            pgm.push_str("254 254 254 254 254 254 254 254\n");
        }
        std::fs::write(dir.join("m.pgm"), pgm).unwrap();
        let yaml = "image: m.pgm\nresolution: 0.5\norigin: [-1.0, -2.0, 0.0]\n\
                    negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        for ext in ["yml", "yaml", "YML"] {
            std::fs::write(dir.join(format!("m.{ext}")), yaml).unwrap();
            let text = |extra: &str| {
                format!(
                    "[map]\nfile = \"m.{ext}\"\n{extra}[robot]\nstart = [0.0, 0.0]\n[goal]\nposition = [2.0, 1.0]\n"
                )
            };
            let s = parse_scenario(&text(""), Path::new("s.toml"), &dir, "s").unwrap();
            assert_eq!(s.truth.resolution(), 0.5, "{ext}");
            assert_eq!(s.truth.origin(), Point::new(-1.0, -2.0), "{ext}");
            for (extra, key) in [
                ("resolution = 0.5\n", "map.resolution"),
                ("origin = [0.0, 0.0]\n", "map.origin"),
            ] {
                let e = parse_scenario(&text(extra), Path::new("s.toml"), &dir, "s").unwrap_err();
                assert!(e.message().contains("ROS map"), "{ext}: {e}");
                assert_eq!(e.field(), Some(key), "{ext}: {e}");
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
