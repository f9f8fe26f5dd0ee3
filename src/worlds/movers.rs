//! The movers of generated worlds: patrol, waypoint loop, random waypoint,
//! stop-and-go and reversing at random. Patrols and loops are written with
//! the scenario keys `patrol` and `waypoints`; the other three as timed
//! keyframes (`track`, [`crate::sim::Motion::Track`]) drawn up to the time
//! limit.

use super::{FamilyParams, f, mm, uniform};
use crate::grid::{Grid, Point};
use crate::rng::ProjectRng;

/// How a generated mover moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MoverKind {
    /// Back and forth between two points at constant speed.
    Patrol,
    /// Round a closed loop of waypoints at constant speed.
    Loop,
    /// From one random point to the next, a speed drawn per leg, a pause of
    /// up to 1 s at each.
    RandomWaypoint,
    /// Back and forth, stopping for 0.5-2.5 s after every 1-4 s of motion.
    StopAndGo,
    /// Back and forth from a random point, turning back at the ends and at
    /// random after every 1-5 s of motion.
    Reversing,
}

/// A generated mover.
#[derive(Debug, Clone, PartialEq)]
pub struct Mover {
    /// Radius, metres.
    pub radius: f64,
    /// How it moves.
    pub kind: MoverKind,
    body: Body,
}

#[derive(Debug, Clone, PartialEq)]
enum Body {
    Patrol { a: Point, b: Point, speed: f64 },
    Loop { points: Vec<Point>, speed: f64 },
    Track { keys: Vec<(f64, Point)> },
}

impl Mover {
    /// Its position at t = 0.
    pub fn start(&self) -> Point {
        match &self.body {
            Body::Patrol { a, .. } => *a,
            Body::Loop { points, .. } => points[0],
            Body::Track { keys } => keys[0].1,
        }
    }

    /// Its `[[obstacles]]` entry.
    pub fn toml(&self) -> String {
        let p = |q: Point| format!("[{}, {}]", f(q.x), f(q.y));
        let head = format!(
            "[[obstacles]] # {}\nposition = {}\nradius = {}\n",
            kind_name(self.kind),
            p(self.start()),
            f(self.radius)
        );
        match &self.body {
            Body::Patrol { b, speed, .. } => {
                format!("{head}patrol = {}\nspeed = {}\n", p(*b), f(*speed))
            }
            Body::Loop { points, speed } => {
                let ws: Vec<String> = points[1..].iter().map(|&q| p(q)).collect();
                format!(
                    "{head}waypoints = [{}]\nspeed = {}\n",
                    ws.join(", "),
                    f(*speed)
                )
            }
            Body::Track { keys } => {
                let ks: Vec<String> = keys[1..]
                    .iter()
                    .map(|(t, q)| format!("[{}, {}, {}]", f(*t), f(q.x), f(q.y)))
                    .collect();
                format!("{head}track = [\n  {},\n]\n", ks.join(",\n  "))
            }
        }
    }
}

/// The name of a kind in the generated files' comments.
pub fn kind_name(kind: MoverKind) -> &'static str {
    match kind {
        MoverKind::Patrol => "patrol",
        MoverKind::Loop => "waypoint loop",
        MoverKind::RandomWaypoint => "random waypoint",
        MoverKind::StopAndGo => "stop-and-go",
        MoverKind::Reversing => "reversing at random",
    }
}

fn lerp(a: Point, b: Point, s: f64) -> Point {
    Point::new(mm(a.x + (b.x - a.x) * s), mm(a.y + (b.y - a.y) * s))
}

/// The time the tracks are drawn up to: the time limit and a second.
fn horizon(p: &FamilyParams) -> f64 {
    p.time_limit + 1.0
}

/// A mover of `kind` on the segment `a b` (patrol, stop-and-go or
/// reversing; the others patrol).
pub fn on_segment(
    rng: &mut ProjectRng,
    kind: MoverKind,
    a: Point,
    b: Point,
    p: &FamilyParams,
) -> Mover {
    let radius = mm(uniform(rng, p.mover_radius));
    let speed = mm(uniform(rng, p.mover_speed));
    let body = match kind {
        MoverKind::StopAndGo => Body::Track {
            keys: back_and_forth(rng, a, b, 0.0, speed, p, true),
        },
        MoverKind::Reversing => {
            let s0 = uniform(rng, (0.0, 1.0));
            Body::Track {
                keys: back_and_forth(rng, a, b, s0, speed, p, false),
            }
        }
        _ => Body::Patrol { a, b, speed },
    };
    Mover {
        radius,
        kind: if matches!(body, Body::Patrol { .. }) {
            MoverKind::Patrol
        } else {
            kind
        },
        body,
    }
}

/// Keyframes back and forth along `a b` from the fraction `s0`: with
/// `stops`, a pause of 0.5-2.5 s after every 1-4 s of motion; without, a
/// turn back after every 1-5 s of motion (and at the ends).
fn back_and_forth(
    rng: &mut ProjectRng,
    a: Point,
    b: Point,
    s0: f64,
    speed: f64,
    p: &FamilyParams,
    stops: bool,
) -> Vec<(f64, Point)> {
    let len = a.distance(b);
    let mut s = mm(s0 * len); // metres along a b
    let mut dir = 1.0;
    let mut t = 0.0;
    let mut keys = vec![(0.0, lerp(a, b, s / len))];
    while t < horizon(p) {
        let run = mm(uniform(rng, if stops { (1.0, 4.0) } else { (1.0, 5.0) }));
        // Move for `run` seconds, turning back at the ends.
        let mut left = run * speed;
        while left > 1e-9 {
            let room = if dir > 0.0 { len - s } else { s };
            let step = left.min(room);
            if step > 1e-9 {
                s = mm(s + dir * step);
                t = mm(t + (step / speed).max(0.002));
                keys.push((t, lerp(a, b, s / len)));
            }
            left -= step;
            if left > 1e-9 || room <= 1e-9 {
                dir = -dir;
            }
        }
        if stops {
            t = mm(t + uniform(rng, (0.5, 2.5)));
            keys.push((t, keys[keys.len() - 1].1));
        } else {
            dir = -dir;
        }
    }
    keys
}

/// A free point for a mover of radius `r` on `grid`, if 100 draws find one.
fn free_point(rng: &mut ProjectRng, grid: &Grid, r: f64) -> Option<Point> {
    let w = grid.width() as f64 * grid.resolution();
    let h = grid.height() as f64 * grid.resolution();
    (0..100).find_map(|_| {
        let q = Point::new(
            mm(uniform(rng, (0.5, w - 0.5))),
            mm(uniform(rng, (0.5, h - 0.5))),
        );
        clear(grid, q, q, r).then_some(q)
    })
}

/// Whether a disc of radius `r` along `a b` keeps off every blocked cell.
fn clear(grid: &Grid, a: Point, b: Point, r: f64) -> bool {
    crate::grid::clearance::segment_clearance(grid, a, b, r + 0.05) > r
}

/// A point in sight of `from` for a mover of radius `r`, at least 2 m away.
fn next_point(rng: &mut ProjectRng, grid: &Grid, from: Point, r: f64) -> Option<Point> {
    (0..30).find_map(|_| {
        let q = free_point(rng, grid, r)?;
        (q.distance(from) >= 2.0 && clear(grid, from, q, r)).then_some(q)
    })
}

/// A mover of `kind` roaming the free space of `grid`, if one can be drawn.
pub fn roaming(
    rng: &mut ProjectRng,
    kind: MoverKind,
    grid: &Grid,
    p: &FamilyParams,
) -> Option<Mover> {
    let radius = mm(uniform(rng, p.mover_radius));
    let speed = mm(uniform(rng, p.mover_speed));
    let a = free_point(rng, grid, radius)?;
    let body = match kind {
        MoverKind::Patrol => Body::Patrol {
            a,
            b: next_point(rng, grid, a, radius)?,
            speed,
        },
        MoverKind::StopAndGo | MoverKind::Reversing => {
            let b = next_point(rng, grid, a, radius)?;
            let stops = kind == MoverKind::StopAndGo;
            let s0 = if stops { 0.0 } else { uniform(rng, (0.0, 1.0)) };
            Body::Track {
                keys: back_and_forth(rng, a, b, s0, speed, p, stops),
            }
        }
        MoverKind::Loop => {
            let b = next_point(rng, grid, a, radius)?;
            let c = next_point(rng, grid, b, radius)?;
            if !clear(grid, c, a, radius) {
                return None;
            }
            Body::Loop {
                points: vec![a, b, c],
                speed,
            }
        }
        MoverKind::RandomWaypoint => {
            let mut keys = vec![(0.0, a)];
            let (mut t, mut at) = (0.0, a);
            while t < horizon(p) {
                let q = next_point(rng, grid, at, radius)?;
                let v = mm(uniform(rng, p.mover_speed)).max(0.05);
                t = mm(t + at.distance(q) / v);
                keys.push((t, q));
                let pause = mm(uniform(rng, (0.0, 1.0)));
                if pause >= 0.01 {
                    t = mm(t + pause);
                    keys.push((t, q));
                }
                at = q;
            }
            Body::Track { keys }
        }
    };
    Some(Mover { radius, kind, body })
}
