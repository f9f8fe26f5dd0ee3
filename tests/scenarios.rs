//! The embedded scenarios and the `scenarios` command.
//!
//! The facts that docs/scenarios.md states about each embedded scenario (size,
//! blocked cells, straight-line distance, the 8-connected and any-angle optima,
//! a clearance route for the robot's disc, what the movers cross) are computed
//! here from the scenario files by small, independent reference searches, and
//! every table row of the docs must equal the computed row: the docs cannot
//! drift from the files. Bad input is tested through `scenarios --check`.

use crate::support;

use std::collections::BinaryHeap;
use std::path::{Path, PathBuf};

use iaco_qdwa::grid::{Cell, Grid, Point, line_of_sight, turning_points};
use iaco_qdwa::scenario::{self, Scenario, embedded};
use iaco_qdwa::sim::Motion;
use support::{MinEntry, bin};

// ---------------------------------------------------------------------------
// Reference searches

/// Dijkstra over nodes `0..n`; returns the distance and the node path.
fn dijkstra(
    n: usize,
    s: usize,
    t: usize,
    mut succ: impl FnMut(usize) -> Vec<(usize, f64)>,
) -> Option<(f64, Vec<usize>)> {
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut heap = BinaryHeap::new();
    dist[s] = 0.0;
    heap.push(MinEntry(0.0, s));
    while let Some(MinEntry(d, u)) = heap.pop() {
        if d > dist[u] {
            continue;
        }
        if u == t {
            let mut path = vec![t];
            while *path.last().unwrap() != s {
                path.push(prev[*path.last().unwrap()]);
            }
            path.reverse();
            return Some((d, path));
        }
        for (v, w) in succ(u) {
            let nd = d + w;
            if nd < dist[v] - 1e-12 {
                dist[v] = nd;
                prev[v] = u;
                heap.push(MinEntry(nd, v));
            }
        }
    }
    None
}

/// Shortest 8-connected path without corner cutting (the A* optimum), in cells.
fn octile_optimum(g: &Grid, s: Cell, t: Cell) -> Option<(f64, Vec<Cell>)> {
    let (d, p) = dijkstra(g.width() * g.height(), g.index(s), g.index(t), |u| {
        g.neighbours(g.cell_of(u))
            .map(|(c, w)| (g.index(c), w))
            .collect()
    })?;
    Some((d, p.into_iter().map(|i| g.cell_of(i)).collect()))
}

/// Shortest path between cell centres whose segments have line of sight (the
/// any-angle optimum of docs/design.md), in cells: Dijkstra on the visibility graph.
fn any_angle_optimum(g: &Grid, s: Cell, t: Cell) -> Option<(f64, Vec<Cell>)> {
    let free: Vec<Cell> = (0..g.width() * g.height())
        .map(|i| g.cell_of(i))
        .filter(|&c| g.is_free(c))
        .collect();
    let (d, p) = dijkstra(g.width() * g.height(), g.index(s), g.index(t), |u| {
        let a = g.cell_of(u);
        free.iter()
            .filter(|&&b| b != a && line_of_sight(g, a, b))
            .map(|&b| (g.index(b), a.distance(b)))
            .collect()
    })?;
    Some((d, p.into_iter().map(|i| g.cell_of(i)).collect()))
}

fn dist_point_segment(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p.x - a.x) * dx + (p.y - a.y) * dy) / len2).clamp(0.0, 1.0)
    };
    p.distance(Point::new(a.x + t * dx, a.y + t * dy))
}

/// Distance from a world point to the closed square of a cell.
fn dist_point_cell(g: &Grid, p: Point, c: Cell) -> f64 {
    let r = g.resolution();
    let x0 = g.origin().x + f64::from(c.x) * r;
    let y0 = g.origin().y + (g.height() as f64 - f64::from(c.y) - 1.0) * r;
    let dx = (x0 - p.x).max(0.0).max(p.x - (x0 + r));
    let dy = (y0 - p.y).max(0.0).max(p.y - (y0 + r));
    dx.hypot(dy)
}

/// Distance from a world point to the nearest blocked cell of the truth map or
/// the map's edge.
fn clearance_to_blocks(g: &Grid, p: Point) -> f64 {
    let o = g.origin();
    let (w, h) = (
        g.width() as f64 * g.resolution(),
        g.height() as f64 * g.resolution(),
    );
    let mut best = (p.x - o.x)
        .min(p.y - o.y)
        .min(o.x + w - p.x)
        .min(o.y + h - p.y);
    for i in 0..g.width() * g.height() {
        let c = g.cell_of(i);
        if g.is_blocked(c) {
            best = best.min(dist_point_cell(g, p, c));
        }
    }
    best
}

/// Lattice step and margin of the clearance route.
const STEP: f64 = 0.25;
const MARGIN: f64 = 0.1;

/// The clearance route: shortest 8-connected path on a 0.25 m lattice of robot
/// centres that keep `MARGIN` beyond the robot radius from every blocked cell
/// (known or not), the map's edge, every static obstacle and every `capsule`
/// (a segment swept by an obstacle of the given radius). Metres; `None` if the
/// goal cannot be reached. An upper bound of the shortest collision-free route.
fn clearance_route(sc: &Scenario, capsules: &[(Point, Point, f64)]) -> Option<f64> {
    let g = &sc.truth;
    let r = sc.spec.robot.radius + MARGIN;
    let o = g.origin();
    let nx = (g.width() as f64 * g.resolution() / STEP).round() as usize + 1;
    let ny = (g.height() as f64 * g.resolution() / STEP).round() as usize + 1;
    let at = |i: usize| Point::new(o.x + (i % nx) as f64 * STEP, o.y + (i / nx) as f64 * STEP);
    let statics: Vec<(Point, f64)> = sc
        .obstacles
        .iter()
        .filter(|ob| ob.is_static())
        .map(|ob| (ob.position, ob.radius))
        .collect();
    let reach = (r / g.resolution()).ceil() as i32 + 1;
    let free: Vec<bool> = (0..nx * ny)
        .map(|i| {
            let p = at(i);
            let w = g.width() as f64 * g.resolution();
            let h = g.height() as f64 * g.resolution();
            if p.x - o.x < r || p.y - o.y < r || o.x + w - p.x < r || o.y + h - p.y < r {
                return false;
            }
            let Some(c) = g.world_to_cell(p) else {
                return false;
            };
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let n = Cell::new(c.x + dx, c.y + dy);
                    if g.contains(n) && g.is_blocked(n) && dist_point_cell(g, p, n) < r {
                        return false;
                    }
                }
            }
            statics.iter().all(|&(q, rq)| p.distance(q) >= r + rq)
                && capsules
                    .iter()
                    .all(|&(a, b, rq)| dist_point_segment(p, a, b) >= r + rq)
        })
        .collect();
    let snap = |p: Point| {
        let i = ((p.x - o.x) / STEP).round() as usize;
        let j = ((p.y - o.y) / STEP).round() as usize;
        j * nx + i
    };
    let (s, t) = (snap(sc.start()), snap(sc.goal()));
    if !free[s] || !free[t] {
        return None;
    }
    let (d, _) = dijkstra(nx * ny, s, t, |u| {
        let (ux, uy) = ((u % nx) as i64, (u / nx) as i64);
        let mut out = Vec::with_capacity(8);
        for (dx, dy) in iaco_qdwa::grid::MOVES8 {
            let (vx, vy) = (ux + i64::from(dx), uy + i64::from(dy));
            if vx < 0 || vy < 0 || vx >= nx as i64 || vy >= ny as i64 {
                continue;
            }
            let v = vy as usize * nx + vx as usize;
            if free[v] {
                out.push((v, STEP * f64::from(dx).hypot(f64::from(dy))));
            }
        }
        out
    })?;
    Some(d)
}

// ---------------------------------------------------------------------------
// Facts of each scenario, as rows of the tables in docs/scenarios.md

fn docs() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenarios.md"))
        .expect("docs/scenarios.md")
}

fn load(name: &str) -> Scenario {
    embedded::get(name)
        .unwrap_or_else(|| panic!("no embedded scenario {name}"))
        .load()
        .unwrap_or_else(|e| panic!("{e}"))
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "none".to_string(), |v| format!("{v:.3}"))
}

/// `| name | WxH | blocked (unknown) | density | straight | A* | any-angle (turns) | clearance route | true-map any-angle |`
fn facts_row(sc: &Scenario) -> String {
    let g = &sc.known;
    let res = g.resolution();
    let (s, t) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
    let blocked = sc.truth.count_blocked();
    let cells = g.width() * g.height();
    let astar = octile_optimum(g, s, t).map(|(d, _)| d * res);
    let any = any_angle_optimum(g, s, t);
    let any_txt = any.as_ref().map_or_else(
        || "none".to_string(),
        |(d, p)| format!("{:.3} ({} turns)", d * res, turning_points(p)),
    );
    let mut row = format!(
        "| `{}` | {} x {} | {} ({} unknown) | {:.1}% | {:.3} | {} | {} | {} |",
        sc.name,
        g.width(),
        g.height(),
        blocked,
        sc.unknown_cells.len(),
        100.0 * blocked as f64 / cells as f64,
        sc.start().distance(sc.goal()),
        fmt_opt(astar),
        any_txt,
        fmt_opt(clearance_route(sc, &[])),
    );
    // The any-angle optimum of the true map, where it differs from the robot's.
    let truth = if sc.unknown_cells.is_empty() {
        "same".to_string()
    } else {
        any_angle_optimum(&sc.truth, s, t).map_or_else(
            || "none".to_string(),
            |(d, p)| format!("{:.3} ({} turns)", d * res, turning_points(&p)),
        )
    };
    row.push_str(&format!(" {truth} |"));
    row
}

fn assert_docs_have(rows: &[String]) {
    let text = docs();
    let missing: Vec<&String> = rows.iter().filter(|r| !text.contains(r.as_str())).collect();
    assert!(
        missing.is_empty(),
        "docs/scenarios.md lacks these computed rows (update the docs):\n{}",
        missing
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn facts_in_the_docs_match_the_scenario_files() {
    let rows: Vec<String> = embedded::list()
        .iter()
        .map(|e| facts_row(&e.load().unwrap()))
        .collect();
    for r in &rows {
        println!("{r}");
    }
    assert_docs_have(&rows);
}

#[test]
fn static_maps_match_the_paper() {
    for (name, turns, lo, hi) in [
        ("static-simple", 3, 30.0, 31.537),
        ("static-complex", 5, 32.0, 37.0),
    ] {
        let sc = load(name);
        assert_eq!((sc.truth.width(), sc.truth.height()), (30, 20), "{name}");
        assert!(sc.obstacles.is_empty() && sc.unknown_cells.is_empty());
        let (s, t) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
        let (d, p) = any_angle_optimum(&sc.known, s, t).unwrap();
        // The paper's IACO mean on the simple map (31.537) can only be at or above
        // the any-angle optimum; it is close to it, with 3 (5) turning points.
        assert!((lo..=hi).contains(&d), "{name}: any-angle optimum {d}");
        assert_eq!(turning_points(&p), turns, "{name}");
        // The 8-connected optimum is longer: there is room for the pruning of IACO.
        let (a, _) = octile_optimum(&sc.known, s, t).unwrap();
        assert!(a > d + 1.0, "{name}: {a} vs {d}");
    }
}

#[test]
fn local_scenario_matches_section_5_2() {
    let sc = load("local-20x20");
    let r = &sc.spec.robot;
    assert_eq!((sc.truth.width(), sc.truth.height()), (20, 20));
    assert_eq!(sc.truth.count_blocked(), 0);
    assert_eq!(
        (r.radius, r.max_speed, r.max_yaw_rate, r.max_accel),
        (0.5, 2.0, std::f64::consts::FRAC_PI_4, 0.3)
    );
    assert_eq!(sc.obstacles.len(), 10);
    assert!(
        sc.obstacles
            .iter()
            .all(|o| o.radius == 0.5 && o.motion == Motion::Static)
    );
    // Opposite corners.
    assert!(sc.start().x < 2.0 && sc.start().y < 2.0);
    assert!(sc.goal().x > 18.0 && sc.goal().y > 18.0);
    // Five obstacles meet the straight line (robot and obstacle discs would touch).
    let on_line = sc
        .obstacles
        .iter()
        .filter(|o| dist_point_segment(o.position, sc.start(), sc.goal()) < r.radius + o.radius)
        .count();
    assert_eq!(on_line, 5);
    // Every gap between two obstacles lets the robot through with 0.4 m to spare.
    let mut min_gap = f64::INFINITY;
    for (i, a) in sc.obstacles.iter().enumerate() {
        for b in &sc.obstacles[i + 1..] {
            min_gap = min_gap.min(a.position.distance(b.position) - a.radius - b.radius);
        }
    }
    assert!(min_gap >= 2.0 * r.radius + 0.8 - 1e-9, "{min_gap}");
    // A collision-free route exists and detours from the straight line.
    let route = clearance_route(&sc, &[]).unwrap();
    assert!(route > sc.start().distance(sc.goal()) + 0.5, "{route}");
}

/// `| scenario | mover | x | y range | speed | clearance to blocks | clearance route with its sweep blocked |`
fn mover_rows(sc: &Scenario) -> Vec<String> {
    let base = clearance_route(sc, &[]).unwrap();
    sc.obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let Motion::Patrol { a, b, speed } = o.motion else {
                panic!("{}: obstacle {i} does not patrol", sc.name);
            };
            // Vertical motion, as in the paper.
            assert_eq!(a.x, b.x, "{}: obstacle {i}", sc.name);
            let n = 600;
            let clear = (0..=n)
                .map(|k| {
                    let f = f64::from(k) / f64::from(n);
                    let p = Point::new(a.x, a.y + f * (b.y - a.y));
                    clearance_to_blocks(&sc.truth, p)
                })
                .fold(f64::INFINITY, f64::min);
            // The mover never overlaps a block.
            assert!(clear >= o.radius, "{}: obstacle {i}: {clear}", sc.name);
            let blocked = clearance_route(sc, &[(a, b, o.radius)]);
            // The mover sweeps across the route: with its sweep a wall, the
            // shortest clearance route is longer or gone.
            assert!(
                blocked.is_none_or(|d| d > base + 0.25),
                "{}: obstacle {i} does not cross the route ({base} vs {blocked:?})",
                sc.name
            );
            format!(
                "| `{}` | {i} | {:.2} | {:.2} to {:.2} | {} | {:.2} | {} |",
                sc.name,
                a.x,
                a.y.min(b.y),
                a.y.max(b.y),
                speed,
                clear,
                fmt_opt(blocked)
            )
        })
        .collect()
}

#[test]
fn movers_cross_the_route_vertically_and_state_2_ranges_further() {
    let c1 = load("dynamic-state1-centred");
    let c2 = load("dynamic-state2-centred");
    let s1 = load("dynamic-state1");
    let s2 = load("dynamic-state2");
    for s in [&c2, &s1, &s2] {
        assert_eq!(c1.truth, s.truth);
        assert_eq!(c1.spec.robot, s.spec.robot);
        assert_eq!(c1.spec.goal, s.spec.goal);
        assert_eq!(c1.spec.sensing, s.spec.sensing);
        assert_eq!(c1.spec.sim, s.spec.sim);
        assert_eq!(c1.obstacles.len(), s.obstacles.len());
    }
    assert!(c1.obstacles.len() >= 3);
    let patrol = |o: &iaco_qdwa::sim::Obstacle| match o.motion {
        Motion::Patrol { a, b, .. } => (a, b),
        _ => panic!("movers patrol"),
    };
    for k in 0..c1.obstacles.len() {
        let (a1, b1) = patrol(&c1.obstacles[k]);
        let (a2, b2) = patrol(&c2.obstacles[k]);
        // Centred: same lane and crossing (the patrol's middle), twice the range in State 2.
        assert_eq!(a1.x, a2.x);
        assert!(((a1.y + b1.y) - (a2.y + b2.y)).abs() < 1e-9);
        assert!((a2.distance(b2) - 2.0 * a1.distance(b1)).abs() < 1e-9);
        // The rule's layout: the centred patrol shifted along its lane
        // (same lane, length and starting end; docs/scenarios.md, rule step 1).
        for (centred, placed) in [(&c1, &s1), (&c2, &s2)] {
            let (a, b) = patrol(&centred.obstacles[k]);
            let (p, q) = patrol(&placed.obstacles[k]);
            assert_eq!((a.x, b.x), (p.x, q.x));
            assert!(((b.y - a.y) - (q.y - p.y)).abs() < 1e-9);
            assert_eq!(placed.obstacles[k].position, p);
            assert_eq!(centred.obstacles[k].radius, placed.obstacles[k].radius);
        }
    }
    let mut rows = Vec::new();
    for sc in [&s1, &s2, &c1, &c2] {
        rows.extend(mover_rows(sc));
    }
    for r in &rows {
        println!("{r}");
    }
    assert_docs_have(&rows);
    // Dense, and the route must detour: the any-angle optimum is well above the straight line.
    let (s, t) = (s1.start_cell().unwrap(), s1.goal_cell().unwrap());
    let (d, _) = any_angle_optimum(&s1.known, s, t).unwrap();
    assert!(d > s1.start().distance(s1.goal()) + 3.0, "{d}");
    assert!(s1.truth.count_blocked() as f64 / 600.0 > 0.24);
    assert_eq!(s1.spec.sim.time_limit, 45.0);
}

#[test]
fn unknown_static_blocks_lie_on_the_planned_route() {
    let sc = load("dynamic-unknown-static");
    let base = load("dynamic-state1");
    assert_eq!(sc.known, base.known);
    assert_eq!(sc.unknown_cells.len(), 3);
    assert!(sc.obstacles.is_empty());
    let (s, t) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
    for &c in &sc.unknown_cells {
        assert!(sc.truth.is_blocked(c) && sc.known.is_free(c));
        // Each block alone lengthens the any-angle optimum of the known map.
        let mut g = sc.known.clone();
        g.set_blocked(c, true);
        let (with, _) = any_angle_optimum(&g, s, t).unwrap();
        let (without, _) = any_angle_optimum(&sc.known, s, t).unwrap();
        assert!(with > without + 0.1, "{c}: {with} vs {without}");
    }
    // The robot can still get through.
    assert!(clearance_route(&sc, &[]).is_some());
}

#[test]
fn pythonrobotics_configuration_is_the_scripts() {
    let sc = load("pythonrobotics-dwa");
    let r = &sc.spec.robot;
    let deg = std::f64::consts::PI / 180.0;
    assert_eq!(r.radius, 1.0);
    assert_eq!((r.min_speed, r.max_speed, r.max_accel), (-0.5, 1.0, 0.2));
    assert!((r.max_yaw_rate - 40.0 * deg).abs() < 1e-15);
    assert!((r.max_yaw_accel - 40.0 * deg).abs() < 1e-15);
    assert!((r.heading - std::f64::consts::PI / 8.0).abs() < 1e-15);
    assert_eq!(sc.start(), Point::new(0.0, 0.0));
    assert_eq!(sc.goal(), Point::new(10.0, 10.0));
    let d = &sc.spec.dwa;
    assert_eq!(d.v_resolution, 0.01);
    assert!((d.yaw_rate_resolution - 0.1 * deg).abs() < 1e-15);
    assert_eq!(d.predict_time, 3.0);
    assert_eq!(
        (d.heading_weight, d.velocity_weight, d.clearance_weight),
        (0.15, 1.0, 1.0)
    );
    assert_eq!(sc.spec.sim.dt, 0.1);
    let ob: Vec<(f64, f64)> = sc
        .obstacles
        .iter()
        .map(|o| {
            assert_eq!(o.radius, 0.0);
            (o.position.x, o.position.y)
        })
        .collect();
    let script = [
        (-1.0, -1.0),
        (0.0, 2.0),
        (4.0, 2.0),
        (5.0, 4.0),
        (5.0, 5.0),
        (5.0, 6.0),
        (5.0, 9.0),
        (8.0, 9.0),
        (7.0, 9.0),
        (8.0, 10.0),
        (9.0, 11.0),
        (12.0, 13.0),
        (12.0, 12.0),
        (15.0, 15.0),
        (13.0, 13.0),
    ];
    assert_eq!(ob, script);
    // Negative coordinates are on the map.
    assert_eq!(sc.truth.origin(), Point::new(-5.0, -5.0));
    assert!(sc.truth.world_to_cell(Point::new(-1.0, -1.0)).is_some());
    assert!(sc.truth.world_to_cell(Point::new(15.0, 15.0)).is_some());
    assert!(clearance_route(&sc, &[]).is_some());
}

// ---------------------------------------------------------------------------
// The command line

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenarios-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn lists_every_embedded_scenario() {
    let out = bin().arg("scenarios").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), embedded::list().len());
    for (line, e) in text.lines().zip(embedded::list()) {
        assert!(
            line.starts_with(e.name) && line.ends_with(e.summary),
            "{line}"
        );
    }
}

#[test]
fn show_prints_text_that_loads_to_the_same_scenario() {
    for e in embedded::list() {
        let out = bin()
            .args(["scenarios", "--show", e.name])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", e.name);
        assert_eq!(out.stdout, e.toml.as_bytes(), "{}", e.name);
        let path = tmp(&format!("copy-of-{}.toml", e.name));
        std::fs::write(&path, &out.stdout).unwrap();
        let copy = scenario::load(path.to_str().unwrap()).unwrap();
        let orig = e.load().unwrap();
        assert_eq!(copy.name, orig.name);
        assert_eq!(copy.spec, orig.spec);
        assert_eq!(copy.truth, orig.truth);
        assert_eq!(copy.known, orig.known);
        assert_eq!(copy.unknown_cells, orig.unknown_cells);
        assert_eq!(copy.obstacles, orig.obstacles);
        assert_eq!(copy.source.as_deref(), Some(path.as_path()));
        // And `--check` accepts the copy.
        let out = bin()
            .args(["scenarios", "--check"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.starts_with(&format!("ok: {}", e.name)), "{text}");
    }
    let out = bin()
        .args(["scenarios", "--show", "nope"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("static-simple") && err.contains("\"nope\""),
        "{err}"
    );
}

#[test]
fn load_takes_a_path_or_an_embedded_name() {
    assert_eq!(scenario::load("local-20x20").unwrap().name, "local-20x20");
    let e = scenario::load("no-such-thing").unwrap_err();
    assert_eq!(e.kind(), iaco_qdwa::ErrorKind::BadInput);
    assert!(e.to_string().contains("dynamic-state1"), "{e}");
    let e = scenario::load("dir/missing.toml").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("dir/missing.toml: no such scenario file"),
        "{e}"
    );
}

#[test]
fn check_summarises_a_scenario() {
    let out = bin()
        .args(["scenarios", "--check", "dynamic-unknown-static"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("30 columns x 20 rows"), "{text}");
    assert!(text.contains("blocked cells: 150 of 600"), "{text}");
    assert!(text.contains("3 of them unknown"), "{text}");
    assert!(text.contains("obstacles: 0"), "{text}");
    assert!(
        text.contains("A* route (as navigate tracks it): "),
        "{text}"
    );
    // Its route crosses the unknown blocks; knowing them, a route exists
    // and can be driven within the limit.
    assert!(
        text.contains("crosses an unknown static obstacle"),
        "{text}"
    );
    let known = text
        .lines()
        .find_map(|l| {
            l.trim()
                .strip_prefix("with the unknown cells known: A* route ")
        })
        .unwrap_or_else(|| panic!("{text}"));
    let secs: f64 = known
        .split("known future: ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{known}"));
    assert!(secs > 35.0 && secs <= 45.0, "{known}");
}

/// `--check` says whether a scenario can be won along its A* route at all
/// (the known-future yardstick): the centred State 1 cannot, the others can.
#[test]
fn check_reports_the_known_future_yardstick() {
    let known = |name: &str| -> String {
        let out = bin().args(["scenarios", "--check", name]).output().unwrap();
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        text.lines()
            .find_map(|l| l.trim().strip_prefix("known future: ").map(str::to_string))
            .unwrap_or_else(|| panic!("no yardstick line in:\n{text}"))
    };
    assert!(known("dynamic-state1-centred").starts_with("none"));
    for name in ["dynamic-state2-centred", "dynamic-state1", "dynamic-state2"] {
        let line = known(name);
        let secs: f64 = line
            .split_whitespace()
            .next()
            .and_then(|t| t.parse().ok())
            .unwrap_or_else(|| panic!("{name}: {line}"));
        assert!(secs > 30.0 && secs <= 45.0, "{name}: {line}");
    }
}

/// A valid scenario the bad-input cases edit; line numbers below refer to it.
const BASE: &str = r#"name = "base"

[map]
rows = [
  "....",
  ".##.",
  "....",
]

[robot]
radius = 0.5
start = [0.5, 0.5]

[goal]
position = [3.5, 2.5]

[[obstacles]]
position = [2.0, 0.5]
patrol = [2.0, 2.5]
"#;

/// Runs `scenarios --check` on the file `file` (written with `text` when
/// given) and returns stderr, asserting exit 2.
fn check_fails(file: &str, text: Option<&str>) -> String {
    let path = tmp(file);
    if let Some(t) = text {
        std::fs::write(&path, t).unwrap();
    }
    let out = bin()
        .args(["scenarios", "--check"])
        .arg(&path)
        .output()
        .unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{file}: {err}");
    assert!(out.stdout.is_empty(), "{file}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    err
}

/// Asserts the message names `file:line: field:` and contains `what`.
fn assert_names(err: &str, file: &str, line: usize, field: &str, what: &str) {
    let path = tmp(file);
    let loc = format!("{}:{line}: {field}: ", path.display());
    assert!(err.contains(&loc), "expected {loc:?} in {err}");
    assert!(err.contains(what), "expected {what:?} in {err}");
}

fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from}");
    BASE.replacen(from, to, 1)
}

#[test]
fn base_scenario_is_valid() {
    let path = tmp("base.toml");
    std::fs::write(&path, BASE).unwrap();
    let out = bin()
        .args(["scenarios", "--check"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Points are exactly two numbers; coordinates, the map's corners and
/// obstacle radii stay within 1e9 m (so no difference overflows); a missing
/// section is named as a section.
#[test]
fn points_extents_and_sections_are_checked_at_load() {
    // (file, edit from, edit to, line, field, what the message says)
    let cases = [
        (
            "start3.toml",
            "start = [0.5, 0.5]",
            "start = [0.5, 0.5, 9.0]",
            12,
            "robot.start",
            "invalid length 3, expected two numbers [x, y]",
        ),
        (
            "junk.toml",
            "position = [3.5, 2.5]",
            "position = [3.5, 2.5, \"junk\"]",
            15,
            "goal.position",
            "invalid type",
        ),
        (
            "waypoint3.toml",
            "patrol = [2.0, 2.5]",
            "waypoints = [[2.0, 2.5], [3.0, 2.5, 1.0]]",
            19,
            "obstacles[0].waypoints",
            "waypoint 1: invalid length 3",
        ),
        // Finite but far: the patrol's length would overflow.
        (
            "far.toml",
            "patrol = [2.0, 2.5]",
            "patrol = [-1e308, 2.5]",
            19,
            "obstacles[0].patrol",
            "-1e308 is out of range, expected a finite coordinate in metres, at most 1e9",
        ),
        (
            "huge_radius.toml",
            "patrol = [2.0, 2.5]",
            "patrol = [2.0, 2.5]\nradius = 1e300",
            20,
            "obstacles[0].radius",
            "1e300 is out of range",
        ),
        (
            "huge_map.toml",
            "[map]\n",
            "[map]\nresolution = 1e300\n",
            4,
            "map.resolution",
            "the map spans (0, 0) to (4e300, 3e300)",
        ),
    ];
    for (file, from, to, line, field, what) in cases {
        let err = check_fails(file, Some(&edit(from, to)));
        assert_names(&err, file, line, field, what);
        assert!(err.len() < 400, "numbers in scientific notation: {err}");
    }
    // A missing section, with no key or line that does not apply.
    let no_goal = BASE.replace("[goal]\nposition = [3.5, 2.5]\n", "");
    let err = check_fails("no_goal.toml", Some(&no_goal));
    let path = tmp("no_goal.toml");
    assert!(
        err.contains(&format!("{}: missing section [goal]", path.display())),
        "{err}"
    );
}

/// The line of a bad value is found however the file writes it: in an
/// inline table inside an array, as a dotted key, or in an inline table
/// spread over lines.
#[test]
fn lines_are_found_in_inline_tables_and_dotted_keys() {
    let cases = [
        (
            "inline.toml",
            "obstacles = [\n  { position = [3.0, 1.5] },\n  { position = [3.0, 1.5], radius = -1 },\n]\n\
             [map]\nrows = [\"......\", \"......\", \"......\"]\n[robot]\nstart = [0.5, 0.5]\n\
             [goal]\nposition = [5.5, 2.5]\n",
            3,
            "obstacles[1].radius",
        ),
        (
            "dotted.toml",
            "map.rows = [\"......\", \"......\", \"......\"]\nrobot.start = [0.5, 0.5]\n\
             goal.position = [5.5, 2.5]\nrobot.radius = -1\n",
            4,
            "robot.radius",
        ),
        (
            "spread.toml",
            "map = { rows = [\"......\", \"......\", \"......\"] }\nrobot = { start = [0.5, 0.5],\n  \
             radius = 0.5 }\ngoal = { position = [5.5, 2.5],\n  tolerance = -1 }\n",
            5,
            "goal.tolerance",
        ),
    ];
    for (file, text, line, field) in cases {
        let err = check_fails(file, Some(text));
        assert_names(&err, file, line, field, "-1 is out of range");
    }
}

/// A scenario file whose name is not UTF-8 is read by its path as given.
#[cfg(unix)]
#[test]
fn a_file_name_that_is_not_utf8_is_checked() {
    use std::os::unix::ffi::OsStrExt;
    let dir = tmp("not-utf8");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(std::ffi::OsStr::from_bytes(b"\xff.toml"));
    std::fs::write(&path, BASE).unwrap();
    let out = bin()
        .args(["scenarios", "--check"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("ok: base"));
}

#[test]
fn bad_input_names_file_line_and_field() {
    // Missing and empty files.
    let _ = std::fs::remove_file(tmp("missing.toml"));
    let err = check_fails("missing.toml", None);
    assert!(err.contains("missing.toml: no such scenario file"), "{err}");
    let err = check_fails("empty.toml", Some("  \n"));
    assert!(err.contains("empty.toml: scenario file is empty"), "{err}");

    // Unknown field, with its line.
    let err = check_fails(
        "unknown.toml",
        Some(&edit("radius = 0.5", "radius = 0.5\ncolour = 1")),
    );
    assert_names(
        &err,
        "unknown.toml",
        12,
        "robot.colour",
        "unknown field `colour`",
    );
    // Wrong type.
    let err = check_fails("type.toml", Some(&edit("radius = 0.5", "radius = \"big\"")));
    assert_names(&err, "type.toml", 11, "robot.radius", "invalid type");
    // Negative radius.
    let err = check_fails("neg.toml", Some(&edit("radius = 0.5", "radius = -0.5")));
    assert_names(
        &err,
        "neg.toml",
        11,
        "robot.radius",
        "-0.5 is out of range, expected [0, inf)",
    );
    // NaN.
    let err = check_fails(
        "nan.toml",
        Some(&edit("position = [3.5, 2.5]", "position = [nan, 2.5]")),
    );
    assert_names(&err, "nan.toml", 15, "goal.position", "not a finite point");
    let err = check_fails(
        "nan2.toml",
        Some(&edit(
            "patrol = [2.0, 2.5]",
            "patrol = [2.0, 2.5]\nspeed = nan",
        )),
    );
    assert_names(
        &err,
        "nan2.toml",
        20,
        "obstacles[0].speed",
        "NaN is out of range",
    );
    // A patrol of zero length.
    let err = check_fails(
        "patrol.toml",
        Some(&edit("patrol = [2.0, 2.5]", "patrol = [2.0, 0.5]")),
    );
    assert_names(
        &err,
        "patrol.toml",
        19,
        "obstacles[0].patrol",
        "zero length",
    );
    // Start on a blocked cell, goal outside the map.
    let err = check_fails(
        "blocked.toml",
        Some(&edit("start = [0.5, 0.5]", "start = [1.5, 1.5]")),
    );
    assert_names(
        &err,
        "blocked.toml",
        12,
        "robot.start",
        "lies on blocked cell (1, 1)",
    );
    let err = check_fails(
        "outside.toml",
        Some(&edit("position = [3.5, 2.5]", "position = [4.5, 2.5]")),
    );
    assert_names(&err, "outside.toml", 15, "goal.position", "outside the map");
    let err = check_fails(
        "outside2.toml",
        Some(&edit("start = [0.5, 0.5]", "start = [0.5, -0.1]")),
    );
    assert_names(&err, "outside2.toml", 12, "robot.start", "outside the map");
    // Both and neither of rows / file.
    let err = check_fails(
        "both.toml",
        Some(&edit("[map]\n", "[map]\nfile = \"x.map\"\n")),
    );
    assert_names(
        &err,
        "both.toml",
        4,
        "map.file",
        "exactly one of `rows` or `file`",
    );
    let neither = BASE.replace(
        "rows = [\n  \"....\",\n  \".##.\",\n  \"....\",\n]\n",
        "resolution = 1.0\n",
    );
    let err = check_fails("neither.toml", Some(&neither));
    assert_names(&err, "neither.toml", 3, "map", "missing map");
    // Rows too short, too long, an unknown character: the row's own line.
    let err = check_fails("short.toml", Some(&edit("  \".##.\",", "  \".##\",")));
    assert_names(
        &err,
        "short.toml",
        6,
        "map.rows[1]",
        "has 3 cells, expected 4",
    );
    let err = check_fails(
        "long.toml",
        Some(&edit("  \"....\",\n]", "  \".....\",\n]")),
    );
    assert_names(
        &err,
        "long.toml",
        7,
        "map.rows[2]",
        "has 5 cells, expected 4",
    );
    let err = check_fails("char.toml", Some(&edit("  \".##.\",", "  \".#?.\",")));
    assert_names(
        &err,
        "char.toml",
        6,
        "map.rows[1]",
        "column 3: unknown map character '?'",
    );
    let err = check_fails(
        "norows.toml",
        Some(&edit(
            "rows = [\n  \"....\",\n  \".##.\",\n  \"....\",\n]",
            "rows = []",
        )),
    );
    assert_names(&err, "norows.toml", 4, "map.rows", "`rows` is empty");
    // A missing required key: the section is named.
    let err = check_fails("nostart.toml", Some(&edit("start = [0.5, 0.5]\n", "")));
    assert!(err.contains("missing field `start`"), "{err}");
    // Not TOML at all.
    let err = check_fails("garbage.toml", Some("[map\nrows = 1\n"));
    assert!(err.contains("garbage.toml:1:"), "{err}");
}

#[test]
fn map_files_load_relative_to_the_scenario_file() {
    let dir = tmp("with-map-files");
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    // MovingAI: no resolution or origin of its own; the section's apply.
    std::fs::write(
        dir.join("maps/small.map"),
        "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n",
    )
    .unwrap();
    let movingai = "[map]\nfile = \"maps/small.map\"\nresolution = 0.5\norigin = [10.0, 20.0]\n\
                    [robot]\nradius = 0.25\nstart = [10.25, 20.25]\n[goal]\nposition = [11.75, 21.25]\n";
    std::fs::write(dir.join("a.toml"), movingai).unwrap();
    let sc = scenario::load(dir.join("a.toml").to_str().unwrap()).unwrap();
    assert_eq!(sc.name, "a");
    assert_eq!((sc.truth.width(), sc.truth.height()), (4, 3));
    assert_eq!(sc.truth.count_blocked(), 2);
    assert_eq!(sc.truth.resolution(), 0.5);
    assert_eq!(sc.truth.origin(), Point::new(10.0, 20.0));
    assert_eq!(sc.start_cell(), Some(Cell::new(0, 2)));
    assert_eq!(sc.goal_cell(), Some(Cell::new(3, 0)));
    assert_eq!(sc.known, sc.truth);
    // ROS map_server: its YAML gives resolution 0.05 and origin (-1, 2).
    for f in ["tiny.yaml", "tiny.pgm"] {
        std::fs::copy(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data/ros")
                .join(f),
            dir.join("maps").join(f),
        )
        .unwrap();
    }
    let ros = "[map]\nfile = \"maps/tiny.yaml\"\n[robot]\nradius = 0.01\nstart = [-0.975, 2.025]\n\
               [goal]\nposition = [-0.925, 2.025]\ntolerance = 0.01\n";
    std::fs::write(dir.join("b.toml"), ros).unwrap();
    let sc = scenario::load(dir.join("b.toml").to_str().unwrap()).unwrap();
    assert_eq!((sc.truth.width(), sc.truth.height()), (4, 3));
    assert_eq!(sc.truth.resolution(), 0.05);
    assert_eq!(sc.truth.origin(), Point::new(-1.0, 2.0));
    assert_eq!(sc.start_cell(), Some(Cell::new(0, 2)));
    assert!(sc.truth.is_blocked(Cell::new(0, 0)));
    // The CLI checks them too.
    let out = bin()
        .args(["scenarios", "--check"])
        .arg(dir.join("b.toml"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A ROS map refuses a resolution of the section; a missing map file is named.
    let bad = ros.replace("[robot]", "resolution = 0.1\n[robot]");
    std::fs::write(dir.join("c.toml"), bad).unwrap();
    let err = check_fails("with-map-files/c.toml", None);
    assert_names(
        &err,
        "with-map-files/c.toml",
        3,
        "map.resolution",
        "ROS map gives its own",
    );
    let bad = movingai.replace("small.map", "absent.map");
    std::fs::write(dir.join("d.toml"), bad).unwrap();
    let err = check_fails("with-map-files/d.toml", None);
    assert!(
        err.contains("absent.map: map.file: cannot read file"),
        "{err}"
    );
    // A map file with an error is located in the map file.
    std::fs::write(
        dir.join("maps/broken.map"),
        "type octile\nheight 3\nwidth 4\nmap\n....\n.@?.\n....\n",
    )
    .unwrap();
    let bad = movingai.replace("small.map", "broken.map");
    std::fs::write(dir.join("e.toml"), bad).unwrap();
    let err = check_fails("with-map-files/e.toml", None);
    assert!(err.contains("broken.map:6:"), "{err}");
}

#[test]
fn the_projects_exact_planners_agree_with_the_reference_searches() {
    use iaco_qdwa::global::GlobalPlanner;
    use iaco_qdwa::global::any_angle::AnyAngle;
    use iaco_qdwa::global::astar::Astar;
    for e in embedded::list() {
        let sc = e.load().unwrap();
        let (s, t) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
        for g in [&sc.known, &sc.truth] {
            let (want_any, _) = any_angle_optimum(g, s, t).unwrap();
            let (want_oct, _) = octile_optimum(g, s, t).unwrap();
            let any = AnyAngle.plan(g, s, t, 0).unwrap();
            let oct = Astar.plan(g, s, t, 0).unwrap();
            assert!(any.found && oct.found, "{}", e.name);
            println!(
                "{}: any-angle {:.3} ({} turns), A* {:.3} ({} turns)",
                e.name, any.length, any.turns, oct.length, oct.turns
            );
            assert!(
                (any.length - want_any).abs() < 1e-9,
                "{}: {} vs {want_any}",
                e.name,
                any.length
            );
            assert!(
                (oct.length - want_oct).abs() < 1e-9,
                "{}: {} vs {want_oct}",
                e.name,
                oct.length
            );
        }
    }
}

#[test]
fn maps_and_positions_quoted_in_the_docs_are_the_files() {
    let text = docs();
    let lines: Vec<&str> = text.lines().collect();
    let mut quoted = 0;
    for (i, l) in lines.iter().enumerate() {
        // A scenario heading followed by a code block: the block is its map.
        let Some(rest) = l.strip_prefix("### `") else {
            continue;
        };
        let name = rest.split('`').next().unwrap();
        if embedded::get(name).is_none() {
            continue; // a format section such as `[map]`
        }
        let sc = load(name);
        let Some(open) = lines[i + 1..].iter().position(|l| !l.trim().is_empty()) else {
            continue;
        };
        if lines[i + 1 + open] != "```" {
            continue;
        }
        let body: Vec<&str> = lines[i + 2 + open..]
            .iter()
            .take_while(|l| **l != "```")
            .copied()
            .collect();
        let rows = sc.spec.map.rows.as_ref().unwrap();
        assert_eq!(body, *rows, "the map of {name} in docs/scenarios.md");
        quoted += 1;
    }
    assert_eq!(quoted, 3, "static-simple, static-complex, the dense map");
    // Obstacle centres of local-20x20 and the X cells, as the docs list them.
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let centres: Vec<String> = load("local-20x20")
        .obstacles
        .iter()
        .map(|o| format!("({:.1}, {:.1})", o.position.x, o.position.y))
        .collect();
    let list = format!(
        "Obstacle centres: {}, {}.",
        centres[..9].join(", "),
        centres[9]
    );
    assert!(flat.contains(&list), "docs lack {list}");
    let cells: Vec<String> = load("dynamic-unknown-static")
        .unknown_cells
        .iter()
        .map(|c| c.to_string())
        .collect();
    let list = format!("at cells {}, {} and {},", cells[0], cells[1], cells[2]);
    assert!(flat.contains(&list), "docs lack {list}");
}
