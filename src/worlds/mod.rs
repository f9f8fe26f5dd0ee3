//! Generated dynamic worlds: eight families of scenarios drawn from a seed,
//! their labels (drivable, the known-future yardstick, the oracle) and the
//! fixed suite `v1` (docs/worlds.md).
//!
//! World `i` of a family under seed `s` draws only from
//! `derive_seed(derive_seed(s, i), attempt)` ([`crate::rng`]), attempts
//! counting from 0 until the world is drivable ([`oracle::drivable`]), so a
//! world does not depend on how many others are generated. The generator
//! uses only additions, multiplications, divisions and square roots of
//! uniform draws, rounded to the millimetre, and writes numbers with Rust's
//! shortest round-trip formatting: the TOML text is the same on every
//! machine ([`digest`]).

pub mod movers;
pub mod oracle;

use std::fmt::Write as _;
use std::path::Path;

use rand::RngExt;

use crate::error::{Error, Result, number};
use crate::grid::{Cell, Grid, Point};
use crate::rng::{ProjectRng, derive_seed, rng_from_seed};
use crate::scenario::{self, Scenario};
use movers::{Mover, MoverKind};

/// The robot of every generated world: radius 0.3 m, speed in [0, 1] m/s,
/// the paper's acceleration (0.3 m/s^2) and yaw limits (pi/4 rad/s, pi/4
/// rad/s^2).
pub const ROBOT_RADIUS: f64 = 0.3;
/// The generated robot's top speed, m/s.
pub const ROBOT_MAX_SPEED: f64 = 1.0;
/// Goal tolerance of every generated world, metres.
pub const GOAL_TOLERANCE: f64 = 0.5;
/// Most attempts at drawing a drivable world before the generator gives up.
pub const MAX_ATTEMPTS: u64 = 200;
/// Most worlds one `scenarios generate` writes.
pub const MAX_COUNT: usize = 100_000;

/// A family of generated worlds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Family {
    /// An open field with point and small round static obstacles.
    Open,
    /// Random rectangular blocks on the robot's map.
    Blocks,
    /// Rooms joined by doors, movers crossing the doors.
    Rooms,
    /// Warehouse shelving, movers patrolling along the aisles.
    Aisles,
    /// An unknown concave wall (U or L) across the straight route.
    Traps,
    /// Many movers on random waypoints.
    Crowd,
    /// Fast movers crossing the route.
    Crossers,
    /// A window of a MovingAI map with generated movers.
    Movingai,
}

impl Family {
    /// Every family, in suite order.
    pub const ALL: [Family; 8] = [
        Family::Open,
        Family::Blocks,
        Family::Rooms,
        Family::Aisles,
        Family::Traps,
        Family::Crowd,
        Family::Crossers,
        Family::Movingai,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Open => "open",
            Family::Blocks => "blocks",
            Family::Rooms => "rooms",
            Family::Aisles => "aisles",
            Family::Traps => "traps",
            Family::Crowd => "crowd",
            Family::Crossers => "crossers",
            Family::Movingai => "movingai",
        }
    }

    /// The family of a name; an unknown one is bad input naming `field`.
    pub fn parse(s: &str, field: &str) -> Result<Family> {
        Family::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                Error::bad_input(format!(
                    "unknown family {s:?}, expected one of {}",
                    Family::ALL.map(Family::name).join(", ")
                ))
                .with_field(field)
            })
    }

    /// The family's documented parameters.
    pub fn params(self) -> FamilyParams {
        let base = FamilyParams {
            width: 20.0,
            height: 14.0,
            resolution: 0.5,
            density: None,
            movers: (0, 0),
            mover_speed: (0.0, 0.0),
            mover_radius: (0.2, 0.3),
            sensing_range: 3.0,
            time_limit: 60.0,
        };
        match self {
            Family::Open => FamilyParams {
                density: Some(Density {
                    what: "static obstacles per 100 m^2",
                    range: (2.0, 12.0),
                }),
                ..base
            },
            Family::Blocks => FamilyParams {
                density: Some(Density {
                    what: "blocked fraction of the area",
                    range: (0.10, 0.35),
                }),
                ..base
            },
            Family::Rooms => FamilyParams {
                width: 16.0,
                height: 12.0,
                resolution: 0.25,
                movers: (2, 5),
                mover_speed: (0.3, 0.8),
                ..base
            },
            Family::Aisles => FamilyParams {
                width: 20.0,
                height: 12.0,
                resolution: 0.25,
                movers: (2, 4),
                mover_speed: (0.3, 0.8),
                ..base
            },
            Family::Traps => base,
            Family::Crowd => FamilyParams {
                movers: (10, 40),
                mover_speed: (0.2, 1.2 * ROBOT_MAX_SPEED),
                ..base
            },
            Family::Crossers => FamilyParams {
                movers: (2, 5),
                mover_speed: (0.8, 1.5),
                ..base
            },
            Family::Movingai => FamilyParams {
                movers: (2, 6),
                mover_speed: (0.3, 1.0),
                ..base
            },
        }
    }
}

/// A family's density parameter: what it counts and its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Density {
    /// What the number means.
    pub what: &'static str,
    /// Its range; a world draws uniformly from it unless one is given.
    pub range: (f64, f64),
}

/// The documented parameters of a family (docs/worlds.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyParams {
    /// Map width, metres.
    pub width: f64,
    /// Map height, metres.
    pub height: f64,
    /// Metres per cell.
    pub resolution: f64,
    /// The density parameter, for the families that have one.
    pub density: Option<Density>,
    /// Movers per world, inclusive range.
    pub movers: (usize, usize),
    /// Mover speeds, m/s.
    pub mover_speed: (f64, f64),
    /// Mover radii, metres.
    pub mover_radius: (f64, f64),
    /// Sensing range, metres.
    pub sensing_range: f64,
    /// Episode time limit, seconds.
    pub time_limit: f64,
}

/// What to generate.
#[derive(Debug, Clone)]
pub struct GenSpec {
    /// The family.
    pub family: Family,
    /// Base seed.
    pub seed: u64,
    /// A fixed density (else drawn per world from the family's range).
    pub density: Option<f64>,
    /// For `movingai`: the map and its name.
    pub map: Option<(Grid, String)>,
}

impl GenSpec {
    /// A spec, checked: a density the family does not take or outside its
    /// range, or `movingai` without a map (or another family with one), is
    /// bad input.
    pub fn new(
        family: Family,
        seed: u64,
        density: Option<f64>,
        map: Option<(Grid, String)>,
    ) -> Result<GenSpec> {
        if let Some(d) = density {
            let Some(p) = family.params().density else {
                return Err(Error::bad_input(format!(
                    "family {} has no density parameter (open and blocks have one)",
                    family.name()
                ))
                .with_field("--density"));
            };
            let (lo, hi) = p.range;
            if !(d.is_finite() && d >= lo && d <= hi) {
                return Err(Error::out_of_range(
                    "--density",
                    d,
                    &format!(
                        "[{}, {}], {} for family {}",
                        number(lo),
                        number(hi),
                        p.what,
                        family.name()
                    ),
                ));
            }
        }
        match (&map, family) {
            (None, Family::Movingai) => {
                return Err(Error::bad_input(
                    "family movingai needs a MovingAI map, expected --map FILE.map",
                )
                .with_field("--map"));
            }
            (Some(_), f) if f != Family::Movingai => {
                return Err(Error::bad_input(format!(
                    "--map is for family movingai, not {}",
                    f.name()
                ))
                .with_field("--map"));
            }
            (Some((g, name)), _) => {
                let (w, h) = window_cells(family.params());
                if g.width() < w || g.height() < h {
                    return Err(Error::bad_input(format!(
                        "map {name} has {} x {} cells, expected at least {w} x {h} (the window a world takes)",
                        g.width(),
                        g.height()
                    ))
                    .with_field("--map"));
                }
            }
            _ => {}
        }
        Ok(GenSpec {
            family,
            seed,
            density,
            map,
        })
    }
}

/// Loads a MovingAI map for `--map`.
pub fn load_movingai(path: &Path) -> Result<(Grid, String)> {
    let grid = crate::io::movingai::read_map(path).map_err(|e| {
        if e.field().is_none() {
            e.with_field("--map")
        } else {
            e
        }
    })?;
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok((grid, name))
}

/// One generated world.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Its name (`FAMILY-SEED-INDEX`), also its file stem.
    pub name: String,
    /// Its family.
    pub family: Family,
    /// Its index in the family's sequence.
    pub index: usize,
    /// The scenario file's text.
    pub toml: String,
}

impl World {
    /// The world as a scenario (it always loads: [`generate`] checked it).
    pub fn scenario(&self) -> Result<Scenario> {
        scenario::parse_scenario(
            &self.toml,
            Path::new(&format!("{}.toml", self.name)),
            Path::new("."),
            &self.name,
        )
    }
}

/// World `index` of `spec`: the first drivable draw.
pub fn generate(spec: &GenSpec, index: usize) -> Result<World> {
    let world_seed = derive_seed(spec.seed, index as u64);
    let name = format!("{}-{}-{index:03}", spec.family.name(), spec.seed);
    for attempt in 0..MAX_ATTEMPTS {
        let mut rng = rng_from_seed(derive_seed(world_seed, attempt));
        let Some(draft) = draw(spec, &mut rng)? else {
            continue;
        };
        let toml = draft.toml(&name, spec, index, attempt);
        let world = World {
            name: name.clone(),
            family: spec.family,
            index,
            toml,
        };
        let sc = world.scenario().map_err(|e| {
            Error::failed(format!(
                "generated world {name} does not load ({e}); this is a bug of the generator"
            ))
        })?;
        if oracle::drivable(&sc).route_m.is_some() {
            return Ok(world);
        }
    }
    Err(Error::failed(format!(
        "no drivable draw of world {name} in {MAX_ATTEMPTS} attempts"
    )))
}

/// A world before it is written: the map, what is unknown, the robot's
/// start and goal, the static discs and the movers.
struct Draft {
    grid: Grid,
    unknown: Vec<Cell>,
    start: Point,
    goal: Point,
    discs: Vec<(Point, f64)>,
    movers: Vec<Mover>,
    params: FamilyParams,
    density: Option<f64>,
    note: String,
}

/// Rounds to the millimetre.
pub fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

fn uniform(rng: &mut ProjectRng, (lo, hi): (f64, f64)) -> f64 {
    if hi <= lo {
        return lo;
    }
    rng.random_range(lo..hi)
}

fn count(rng: &mut ProjectRng, (lo, hi): (usize, usize)) -> usize {
    if hi <= lo {
        return lo;
    }
    rng.random_range(lo..=hi)
}

fn empty_grid(p: &FamilyParams) -> Result<Grid> {
    let (w, h) = window_cells(*p);
    Grid::new(w, h)?.with_resolution(p.resolution)
}

/// The cells of a family's map.
fn window_cells(p: FamilyParams) -> (usize, usize) {
    (
        (p.width / p.resolution).round() as usize,
        (p.height / p.resolution).round() as usize,
    )
}

/// Blocks every cell whose centre lies in `[x0, x1] x [y0, y1]` (world
/// metres); returns the cells newly blocked.
fn block_rect(grid: &mut Grid, x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Cell> {
    let mut out = Vec::new();
    for y in 0..grid.height() {
        for x in 0..grid.width() {
            let c = Cell::new(x as i32, y as i32);
            let p = grid.cell_to_world(c);
            if p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1 && grid.is_free(c) {
                grid.set_blocked(c, true);
                out.push(c);
            }
        }
    }
    out
}

/// A start on the left and a goal on the right, `margin` m in from the
/// sides, at random heights.
fn ends(rng: &mut ProjectRng, p: &FamilyParams, margin: f64) -> (Point, Point) {
    let y = |rng: &mut ProjectRng| mm(uniform(rng, (2.0, p.height - 2.0)));
    let start = Point::new(margin, y(rng));
    let goal = Point::new(p.width - margin, y(rng));
    (start, goal)
}

fn draw(spec: &GenSpec, rng: &mut ProjectRng) -> Result<Option<Draft>> {
    let p = spec.family.params();
    let density = p
        .density
        .map(|d| spec.density.unwrap_or_else(|| mm(uniform(rng, d.range))));
    let mut d = Draft {
        grid: empty_grid(&p)?,
        unknown: Vec::new(),
        start: Point::new(0.0, 0.0),
        goal: Point::new(0.0, 0.0),
        discs: Vec::new(),
        movers: Vec::new(),
        params: p,
        density,
        note: String::new(),
    };
    let ok = match spec.family {
        Family::Open => draw_open(&mut d, rng),
        Family::Blocks => draw_blocks(&mut d, rng),
        Family::Rooms => draw_rooms(&mut d, rng),
        Family::Aisles => draw_aisles(&mut d, rng),
        Family::Traps => draw_traps(&mut d, rng),
        Family::Crowd => draw_crowd(&mut d, rng),
        Family::Crossers => draw_crossers(&mut d, rng),
        Family::Movingai => match &spec.map {
            Some((map, name)) => draw_movingai(&mut d, rng, map, name)?,
            None => false,
        },
    };
    Ok(ok.then_some(d))
}

fn far_from(p: Point, others: &[Point], gap: f64) -> bool {
    others.iter().all(|q| p.distance(*q) > gap)
}

fn draw_open(d: &mut Draft, rng: &mut ProjectRng) -> bool {
    let p = d.params;
    (d.start, d.goal) = ends(rng, &p, 1.5);
    let n = (d.density.unwrap_or(5.0) * p.width * p.height / 100.0).round() as usize;
    let mut tries = 0;
    while d.discs.len() < n && tries < 50 * n.max(1) {
        tries += 1;
        let r = if rng.random_range(0..2u32) == 0 {
            0.0
        } else {
            mm(uniform(rng, (0.1, 0.4)))
        };
        let c = Point::new(
            mm(uniform(rng, (3.0, p.width - 3.0))),
            mm(uniform(rng, (1.0, p.height - 1.0))),
        );
        if far_from(c, &[d.start, d.goal], ROBOT_RADIUS + r + 1.0) {
            d.discs.push((c, r));
        }
    }
    d.note = format!(
        "{} static discs (points and radii up to 0.4 m)",
        d.discs.len()
    );
    d.discs.len() == n
}

fn draw_blocks(d: &mut Draft, rng: &mut ProjectRng) -> bool {
    let p = d.params;
    (d.start, d.goal) = ends(rng, &p, 1.5);
    let cells = (d.grid.width() * d.grid.height()) as f64;
    let target = d.density.unwrap_or(0.2) * cells;
    let keep = [d.start, d.goal];
    let mut tries = 0;
    while (d.grid.count_blocked() as f64) < target && tries < 2000 {
        tries += 1;
        let (w, h) = (mm(uniform(rng, (1.0, 3.0))), mm(uniform(rng, (1.0, 3.0))));
        let x0 = mm(uniform(rng, (0.0, p.width - w)));
        let y0 = mm(uniform(rng, (0.0, p.height - h)));
        // Keep 1.5 m of free ground round the start and the goal.
        let near = keep.iter().any(|q| {
            let cx = q.x.clamp(x0, x0 + w);
            let cy = q.y.clamp(y0, y0 + h);
            Point::new(cx, cy).distance(*q) < 1.5
        });
        if !near {
            block_rect(&mut d.grid, x0, y0, x0 + w, y0 + h);
        }
    }
    d.note = format!(
        "{:.1}% of the cells blocked, in rectangles of 1-3 m",
        100.0 * d.grid.count_blocked() as f64 / cells
    );
    true
}

fn draw_rooms(d: &mut Draft, rng: &mut ProjectRng) -> bool {
    let p = d.params;
    let (cols, rows) = (3usize, 2usize);
    let (rw, rh) = (p.width / cols as f64, p.height / rows as f64);
    let t = 0.25; // half the wall thickness
    // Outer walls and the walls between rooms.
    block_rect(&mut d.grid, 0.0, 0.0, p.width, t);
    block_rect(&mut d.grid, 0.0, p.height - t, p.width, p.height);
    block_rect(&mut d.grid, 0.0, 0.0, t, p.height);
    block_rect(&mut d.grid, p.width - t, 0.0, p.width, p.height);
    let mut doors: Vec<(Point, bool)> = Vec::new(); // centre, wall vertical
    for i in 1..cols {
        let x = rw * i as f64;
        block_rect(&mut d.grid, x - t, 0.0, x + t, p.height);
        for j in 0..rows {
            doors.push((Point::new(x, 0.0), true));
            let last = doors.len() - 1;
            let w = door_width(rng);
            let y = mm(uniform(
                rng,
                (rh * j as f64 + 0.5 + w, rh * (j + 1) as f64 - 0.5 - w),
            ));
            doors[last].0.y = y;
            clear_rect(
                &mut d.grid,
                x - t - 0.01,
                y - w / 2.0,
                x + t + 0.01,
                y + w / 2.0,
            );
        }
    }
    for j in 1..rows {
        let y = rh * j as f64;
        block_rect(&mut d.grid, 0.0, y - t, p.width, y + t);
        for i in 0..cols {
            let w = door_width(rng);
            let x = mm(uniform(
                rng,
                (rw * i as f64 + 0.5 + w, rw * (i + 1) as f64 - 0.5 - w),
            ));
            doors.push((Point::new(x, y), false));
            clear_rect(
                &mut d.grid,
                x - w / 2.0,
                y - t - 0.01,
                x + w / 2.0,
                y + t + 0.01,
            );
        }
    }
    let row_y = |rng: &mut ProjectRng, j: usize| {
        mm(uniform(
            rng,
            (rh * j as f64 + 1.0, rh * (j + 1) as f64 - 1.0),
        ))
    };
    let (js, jg) = (rng.random_range(0..rows), rng.random_range(0..rows));
    d.start = Point::new(mm(uniform(rng, (1.0, rw - 1.0))), row_y(rng, js));
    d.goal = Point::new(
        mm(uniform(rng, (p.width - rw + 1.0, p.width - 1.0))),
        row_y(rng, jg),
    );
    let n = count(rng, p.movers);
    for _ in 0..n {
        let (c, vertical) = doors[rng.random_range(0..doors.len())];
        let reach = 1.5;
        let (a, b) = if vertical {
            (Point::new(c.x - reach, c.y), Point::new(c.x + reach, c.y))
        } else {
            (Point::new(c.x, c.y - reach), Point::new(c.x, c.y + reach))
        };
        let kind = [
            MoverKind::Patrol,
            MoverKind::StopAndGo,
            MoverKind::Reversing,
        ][rng.random_range(0..3usize)];
        let m = movers::on_segment(rng, kind, a, b, &p);
        if m.start().distance(d.start) > ROBOT_RADIUS + m.radius + 1.0 {
            d.movers.push(m);
        }
    }
    d.note = format!(
        "{cols} x {rows} rooms, {} doors 0.75-1.25 m wide, {} movers crossing doors",
        doors.len(),
        d.movers.len()
    );
    true
}

/// A door or aisle width: 3 to 5 cells of 0.25 m, 1.25 to 2.1 robot widths.
fn door_width(rng: &mut ProjectRng) -> f64 {
    0.25 * rng.random_range(3..=5u32) as f64
}

fn clear_rect(grid: &mut Grid, x0: f64, y0: f64, x1: f64, y1: f64) {
    for y in 0..grid.height() {
        for x in 0..grid.width() {
            let c = Cell::new(x as i32, y as i32);
            let q = grid.cell_to_world(c);
            if q.x >= x0 && q.x <= x1 && q.y >= y0 && q.y <= y1 {
                grid.set_blocked(c, false);
            }
        }
    }
}

fn draw_aisles(d: &mut Draft, rng: &mut ProjectRng) -> bool {
    let p = d.params;
    let (x0, x1) = (3.0, p.width - 3.0);
    // Shelves from the bottom up: an aisle, a shelf, an aisle, ...
    let mut aisles: Vec<(f64, f64)> = Vec::new(); // (centre y, width)
    let mut y = 0.5;
    loop {
        let w = door_width(rng);
        let shelf = 0.25 * rng.random_range(2..=4u32) as f64;
        if y + w + shelf > p.height - 0.5 {
            break;
        }
        aisles.push((y + w / 2.0, w));
        block_rect(&mut d.grid, x0, y + w, x1, y + w + shelf - 0.01);
        y += w + shelf;
    }
    // One cross aisle through the shelving at a random x, in some worlds.
    if rng.random_range(0..2u32) == 0 {
        let xc = mm(uniform(rng, (x0 + 3.0, x1 - 3.0)));
        let w = door_width(rng);
        clear_rect(&mut d.grid, xc - w / 2.0, 0.0, xc + w / 2.0, p.height);
    }
    d.start = Point::new(1.5, mm(uniform(rng, (1.0, p.height - 1.0))));
    d.goal = Point::new(p.width - 1.5, mm(uniform(rng, (1.0, p.height - 1.0))));
    let n = count(rng, p.movers);
    for _ in 0..n {
        let (ay, _) = aisles[rng.random_range(0..aisles.len())];
        let a = Point::new(x0 + 0.5, ay);
        let b = Point::new(x1 - 0.5, ay);
        let (a, b) = if rng.random_range(0..2u32) == 0 {
            (a, b)
        } else {
            (b, a)
        };
        let kind = [
            MoverKind::Patrol,
            MoverKind::Reversing,
            MoverKind::StopAndGo,
        ][rng.random_range(0..3usize)];
        d.movers.push(movers::on_segment(rng, kind, a, b, &p));
    }
    d.note = format!(
        "{} aisles 0.75-1.25 m wide between shelves, {} movers along the aisles",
        aisles.len(),
        d.movers.len()
    );
    true
}

fn draw_traps(d: &mut Draft, rng: &mut ProjectRng) -> bool {
    let p = d.params;
    let y0 = mm(uniform(rng, (4.0, p.height - 4.0)));
    d.start = Point::new(1.5, y0);
    d.goal = Point::new(p.width - 1.5, mm(y0 + uniform(rng, (-1.5, 1.5))));
    let cx = mm(uniform(rng, (8.0, 12.0)));
    let half = mm(uniform(rng, (1.5, 3.0))); // half the base's width
    let arm = mm(uniform(rng, (1.5, 3.5)));
    let u_shape = rng.random_range(0..2u32) == 0;
    let up = rng.random_range(0..2u32) == 0;
    // The base across the route, the arms reaching back towards the start.
    let mut segments = vec![(Point::new(cx, y0 - half), Point::new(cx, y0 + half))];
    let arm_at = |y: f64| (Point::new(cx, y), Point::new(cx - arm, y));
    if u_shape {
        segments.push(arm_at(y0 - half));
        segments.push(arm_at(y0 + half));
    } else {
        segments.push(arm_at(if up { y0 + half } else { y0 - half }));
    }
    let discs = rng.random_range(0..2u32) == 0;
    if discs {
        // Static discs 0.25 m in radius, 0.4 m apart: no gap a robot passes.
        for (a, b) in &segments {
            let n = (a.distance(*b) / 0.4).ceil() as usize;
            for k in 0..=n {
                let s = k as f64 / n as f64;
                let q = Point::new(mm(a.x + (b.x - a.x) * s), mm(a.y + (b.y - a.y) * s));
                if !d.discs.iter().any(|(c, _)| c.distance(q) < 1e-9) {
                    d.discs.push((q, 0.25));
                }
            }
        }
    } else {
        for (a, b) in &segments {
            let (lx, hx) = (a.x.min(b.x) - 0.25, a.x.max(b.x) + 0.25);
            let (ly, hy) = (a.y.min(b.y) - 0.25, a.y.max(b.y) + 0.25);
            let cells = block_rect(&mut d.grid, lx, ly, hx, hy);
            d.unknown.extend(cells);
        }
    }
    d.note = format!(
        "an unknown {} wall ({}) across the straight route at x = {cx} m",
        if u_shape { "U" } else { "L" },
        if discs {
            "static discs"
        } else {
            "cells unknown to the map"
        }
    );
    true
}

fn draw_crowd(d: &mut Draft, rng: &mut ProjectRng) -> bool {
    let p = d.params;
    (d.start, d.goal) = ends(rng, &p, 1.5);
    let n = count(rng, p.movers);
    let mut tries = 0;
    while d.movers.len() < n && tries < 20 * n {
        tries += 1;
        let kind = match rng.random_range(0..10u32) {
            0..=5 => MoverKind::RandomWaypoint,
            6 | 7 => MoverKind::StopAndGo,
            _ => MoverKind::Reversing,
        };
        if let Some(m) = movers::roaming(rng, kind, &d.grid, &p)
            && m.start().distance(d.start) > ROBOT_RADIUS + m.radius + 1.5
        {
            d.movers.push(m);
        }
    }
    d.note = format!("{} movers on random waypoints", d.movers.len());
    d.movers.len() == n
}

fn draw_crossers(d: &mut Draft, rng: &mut ProjectRng) -> bool {
    let p = d.params;
    (d.start, d.goal) = ends(rng, &p, 1.5);
    let n = count(rng, p.movers);
    for _ in 0..n {
        // Where along the route it crosses, and across it from side to side.
        let s = uniform(rng, (0.2, 0.8));
        let x = mm(d.start.x + (d.goal.x - d.start.x) * s);
        let (a, b) = (Point::new(x, 0.5), Point::new(x, p.height - 0.5));
        let (a, b) = if rng.random_range(0..2u32) == 0 {
            (a, b)
        } else {
            (b, a)
        };
        let kind = [MoverKind::Patrol, MoverKind::Reversing][rng.random_range(0..2usize)];
        d.movers.push(movers::on_segment(rng, kind, a, b, &p));
    }
    d.note = format!(
        "{} movers crossing the route at 0.8-1.5 m/s",
        d.movers.len()
    );
    true
}

fn draw_movingai(d: &mut Draft, rng: &mut ProjectRng, map: &Grid, name: &str) -> Result<bool> {
    let p = d.params;
    let (w, h) = window_cells(p);
    let (ox, oy) = (
        rng.random_range(0..=map.width() - w),
        rng.random_range(0..=map.height() - h),
    );
    for y in 0..h {
        for x in 0..w {
            let src = Cell::new((ox + x) as i32, (oy + y) as i32);
            d.grid
                .set_blocked(Cell::new(x as i32, y as i32), map.is_blocked(src));
        }
    }
    let field = crate::grid::distance::DistanceField::new(&d.grid);
    let free_at = |rng: &mut ProjectRng, x: (f64, f64)| -> Option<Point> {
        (0..100).find_map(|_| {
            let q = Point::new(mm(uniform(rng, x)), mm(uniform(rng, (0.5, p.height - 0.5))));
            field
                .disc_is_free(&d.grid, q, ROBOT_RADIUS + 0.2)
                .then_some(q)
        })
    };
    let (Some(s), Some(g)) = (
        free_at(rng, (0.5, p.width / 3.0)),
        free_at(rng, (2.0 * p.width / 3.0, p.width - 0.5)),
    ) else {
        return Ok(false);
    };
    (d.start, d.goal) = (s, g);
    let n = count(rng, p.movers);
    let mut tries = 0;
    while d.movers.len() < n && tries < 20 * n {
        tries += 1;
        let kind = [
            MoverKind::Patrol,
            MoverKind::Loop,
            MoverKind::RandomWaypoint,
            MoverKind::StopAndGo,
            MoverKind::Reversing,
        ][rng.random_range(0..5usize)];
        if let Some(m) = movers::roaming(rng, kind, &d.grid, &p)
            && m.start().distance(d.start) > ROBOT_RADIUS + m.radius + 1.5
        {
            d.movers.push(m);
        }
    }
    d.note = format!(
        "the {w} x {h} window at cell ({ox}, {oy}) of {name}, {} movers",
        d.movers.len()
    );
    Ok(d.movers.len() == n)
}

impl Draft {
    fn toml(&self, name: &str, spec: &GenSpec, index: usize, attempt: u64) -> String {
        let p = &self.params;
        let mut t = String::new();
        let _ = writeln!(
            t,
            "# Generated by `iaco-qdwa scenarios generate --family {} --seed {}`: world {index}, draw {attempt}.",
            spec.family.name(),
            spec.seed
        );
        let _ = writeln!(t, "name = \"{name}\"");
        let density = match (self.density, p.density) {
            (Some(v), Some(d)) => format!("; density {v} ({})", d.what),
            _ => String::new(),
        };
        let _ = writeln!(
            t,
            "description = \"Family {}: {}{density}.\"\n",
            spec.family.name(),
            self.note
        );
        let mut rows = self.grid.to_rows();
        for c in &self.unknown {
            let row = &mut rows[c.y as usize];
            let mut chars: Vec<char> = row.chars().collect();
            chars[c.x as usize] = 'X';
            *row = chars.into_iter().collect();
        }
        let _ = writeln!(
            t,
            "[map]\nresolution = {}\norigin = [0.0, 0.0]\nrows = [",
            p.resolution
        );
        for r in rows {
            let _ = writeln!(t, "  \"{}\",", r.replace('@', "#"));
        }
        t.push_str("]\n\n");
        // Facing +x, towards the goal's side (an angle to the goal would
        // need atan2, whose last bit may differ between machines).
        let heading = 0.0;
        let _ = writeln!(
            t,
            "[robot]\nradius = {ROBOT_RADIUS}\nmin_speed = 0.0\nmax_speed = {ROBOT_MAX_SPEED}\nmax_yaw_rate = 0.7853981633974483\nmax_accel = 0.3\nmax_yaw_accel = 0.7853981633974483\nstart = [{}, {}]\nheading = {}\n",
            f(self.start.x),
            f(self.start.y),
            f(heading)
        );
        let _ = writeln!(
            t,
            "[goal]\nposition = [{}, {}]\ntolerance = {GOAL_TOLERANCE}\n",
            f(self.goal.x),
            f(self.goal.y)
        );
        let _ = writeln!(
            t,
            "[sensing]\nrange = {}\n\n[sim]\ndt = 0.1\ntime_limit = {}",
            f(p.sensing_range),
            f(p.time_limit)
        );
        for (c, r) in &self.discs {
            let _ = write!(
                t,
                "\n[[obstacles]]\nposition = [{}, {}]\nradius = {}\nspeed = 0.0\n",
                f(c.x),
                f(c.y),
                f(*r)
            );
        }
        for m in &self.movers {
            t.push('\n');
            t.push_str(&m.toml());
        }
        t
    }
}

/// A number as TOML writes it: always with a decimal point.
pub(crate) fn f(v: f64) -> String {
    let s = format!("{v}");
    if s.contains(['.', 'e', 'E']) || !v.is_finite() {
        s
    } else {
        format!("{s}.0")
    }
}

/// FNV-1a, 64 bits: the digest of generated text.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The digest of a list of worlds: FNV-1a of their names and texts in order.
pub fn digest(worlds: &[World]) -> u64 {
    let mut all = Vec::new();
    for w in worlds {
        all.extend_from_slice(w.name.as_bytes());
        all.push(0);
        all.extend_from_slice(w.toml.as_bytes());
        all.push(0);
    }
    fnv1a(&all)
}

pub mod suite;
