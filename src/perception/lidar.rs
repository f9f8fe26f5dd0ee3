//! The simulated lidar: exact ray casting against the truth grid and the
//! obstacle discs, then seeded range noise and dropout.
//!
//! * **Grid**: cells are closed squares and the outside of the map is
//!   blocked. A ray walks the cells it crosses in order (Amanatides and Woo,
//!   "A fast voxel traversal algorithm", 1987); at a corner crossed exactly
//!   the three cells beyond it are tested, so a ray never slips between two
//!   diagonal blocked squares that touch.
//! * **Discs**: the nearest intersection with each obstacle circle at its
//!   present position (a ray starting inside a disc returns 0). A radius-0
//!   obstacle (a point) is never hit.
//! * **Noise**: the true range plus a normal draw of standard deviation
//!   [`LidarParams::sigma`]; a beam drops out with probability `dropout`; a
//!   return beyond `range_max` or below `range_min` is lost. Every beam
//!   draws three numbers from the sensor's stream whatever it hits, so the
//!   same seed gives the same scans.
//! * **Free space**: the cells a ray crossed entirely before its return
//!   (or, for a beam with nothing within `range_max`, before `range_max`)
//!   are free along it; a dropped beam says nothing.

use rand::RngExt;

use super::LidarParams;
use crate::grid::{Cell, Grid, Point};
use crate::rng::ProjectRng;

/// An obstacle disc as the rays see it: its centre now and its radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre, world metres.
    pub centre: Point,
    /// Radius, metres.
    pub radius: f64,
}

/// Every obstacle of `obstacles` as the disc the rays meet at time `t`:
/// one smaller than `point_radius` (a point obstacle) at that radius.
pub fn discs_at(
    obstacles: &[crate::model::obstacle::Obstacle],
    t: f64,
    point_radius: f64,
) -> Vec<Disc> {
    obstacles
        .iter()
        .map(|o| Disc {
            centre: o.position_at(t),
            radius: o.radius.max(point_radius),
        })
        .collect()
}

/// One return of a scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Return {
    /// The beam's index in the scan.
    pub beam: usize,
    /// The beam's direction, world radians.
    pub angle: f64,
    /// The measured range, metres.
    pub range: f64,
    /// The return's world point (`origin + range * direction`).
    pub point: Point,
}

/// One scan.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scan {
    /// Where it was taken from.
    pub origin: Point,
    /// The sensor's heading, radians.
    pub heading: f64,
    /// The returns, in beam order.
    pub returns: Vec<Return>,
    /// The cells crossed entirely by some ray before its return or its
    /// maximum range (without repeats, in the order the rays first cross
    /// them).
    pub free: Vec<Cell>,
}

/// A ray from `origin` along the unit vector `dir` against the closed
/// blocked squares of `grid` and the map's outside: the distance to the
/// first one, if within `max` metres. With `visited`, the free cells the ray
/// enters before it are pushed with the distance at which it leaves each.
pub fn cast_grid(
    grid: &Grid,
    origin: Point,
    dir: Point,
    max: f64,
    mut visited: Option<&mut Vec<(Cell, f64)>>,
) -> Option<f64> {
    let res = grid.resolution();
    let (gx, gy) = grid.world_to_grid(origin);
    // Grid units: x to the right, y down (row 0 at the top).
    let (dx, dy) = (dir.x, -dir.y);
    let max_g = max / res;
    let mut cx = gx.floor() as i64;
    let mut cy = gy.floor() as i64;
    let blocked = |x: i64, y: i64| {
        x < 0
            || y < 0
            || x >= grid.width() as i64
            || y >= grid.height() as i64
            || grid.is_blocked(Cell {
                x: x as i32,
                y: y as i32,
            })
    };
    if blocked(cx, cy) {
        return Some(0.0);
    }
    let step_x: i64 = if dx > 0.0 { 1 } else { -1 };
    let step_y: i64 = if dy > 0.0 { 1 } else { -1 };
    let mut t_max_x = if dx > 0.0 {
        (cx as f64 + 1.0 - gx) / dx
    } else if dx < 0.0 {
        (gx - cx as f64) / -dx
    } else {
        f64::INFINITY
    };
    let mut t_max_y = if dy > 0.0 {
        (cy as f64 + 1.0 - gy) / dy
    } else if dy < 0.0 {
        (gy - cy as f64) / -dy
    } else {
        f64::INFINITY
    };
    let t_dx = if dx != 0.0 {
        1.0 / dx.abs()
    } else {
        f64::INFINITY
    };
    let t_dy = if dy != 0.0 {
        1.0 / dy.abs()
    } else {
        f64::INFINITY
    };
    const TIE: f64 = 1e-12;
    loop {
        let t = t_max_x.min(t_max_y);
        if let Some(v) = visited.as_deref_mut() {
            v.push((
                Cell {
                    x: cx as i32,
                    y: cy as i32,
                },
                t.min(max_g) * res,
            ));
        }
        if t > max_g {
            return None;
        }
        if (t_max_x - t_max_y).abs() <= TIE {
            // Through a corner: the three squares beyond it touch the ray.
            if blocked(cx + step_x, cy) || blocked(cx, cy + step_y) {
                return Some(t * res);
            }
            cx += step_x;
            cy += step_y;
            t_max_x += t_dx;
            t_max_y += t_dy;
        } else if t_max_x < t_max_y {
            cx += step_x;
            t_max_x += t_dx;
        } else {
            cy += step_y;
            t_max_y += t_dy;
        }
        if blocked(cx, cy) {
            return Some(t * res);
        }
    }
}

/// The distance along the unit vector `dir` from `origin` to the disc, if
/// the ray meets it (0 from inside).
pub fn cast_disc(origin: Point, dir: Point, disc: &Disc) -> Option<f64> {
    if disc.radius <= 0.0 {
        return None;
    }
    let wx = origin.x - disc.centre.x;
    let wy = origin.y - disc.centre.y;
    let c = wx * wx + wy * wy - disc.radius * disc.radius;
    if c <= 0.0 {
        return Some(0.0);
    }
    let b = wx * dir.x + wy * dir.y;
    if b >= 0.0 {
        return None;
    }
    let disc2 = b * b - c;
    if disc2 < 0.0 {
        return None;
    }
    Some(-b - disc2.sqrt())
}

/// The exact range of one ray (the nearest of the grid and the discs),
/// if within `max`.
pub fn cast(grid: &Grid, discs: &[Disc], origin: Point, dir: Point, max: f64) -> Option<f64> {
    let mut best = cast_grid(grid, origin, dir, max, None);
    for d in discs {
        if let Some(t) = cast_disc(origin, dir, d)
            && t <= max
            && best.is_none_or(|b| t < b)
        {
            best = Some(t);
        }
    }
    best
}

/// A lidar with its noise stream.
#[derive(Debug, Clone)]
pub struct Lidar {
    /// Its parameters.
    pub params: LidarParams,
    rng: ProjectRng,
    visited: Vec<(Cell, f64)>,
    /// The beams' directions relative to the heading, `(cos, sin)`.
    offsets: Vec<(f64, f64)>,
    /// Per grid cell, the scan that last listed it free (deduplication
    /// without sorting); resized to the grid.
    stamp: Vec<u32>,
    scans: u32,
}

impl Lidar {
    /// A lidar drawing its noise from `rng`.
    pub fn new(params: LidarParams, rng: ProjectRng) -> Self {
        let offsets = (0..params.beams)
            .map(|i| {
                let a = params.beam_angle(i);
                (a.cos(), a.sin())
            })
            .collect();
        Lidar {
            params,
            rng,
            visited: Vec::new(),
            offsets,
            stamp: Vec::new(),
            scans: 0,
        }
    }

    /// One scan from `origin` with heading `heading` of the world `grid`
    /// (the truth) and `discs` (every obstacle at its present position).
    pub fn scan(&mut self, grid: &Grid, discs: &[Disc], origin: Point, heading: f64) -> Scan {
        let p = self.params;
        // Only the discs the rays can reach.
        let near: Vec<Disc> = discs
            .iter()
            .filter(|d| d.radius > 0.0 && d.centre.distance(origin) - d.radius <= p.range_max)
            .copied()
            .collect();
        let mut returns = Vec::with_capacity(p.beams);
        let mut free = Vec::new();
        let n_cells = grid.width() * grid.height();
        if self.stamp.len() != n_cells {
            self.stamp = vec![0; n_cells];
            self.scans = 0;
        }
        self.scans = self.scans.wrapping_add(1);
        if self.scans == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.scans = 1;
        }
        let stamp = self.scans;
        let (hc, hs) = (heading.cos(), heading.sin());
        for i in 0..p.beams {
            let (oc, os) = self.offsets[i];
            let dir = Point::new(hc * oc - hs * os, hs * oc + hc * os);
            let angle = heading + p.beam_angle(i);
            // Three draws per beam, whatever it hits.
            let u_drop: f64 = self.rng.random();
            let u1: f64 = self.rng.random();
            let u2: f64 = self.rng.random();
            if u_drop < p.dropout {
                continue;
            }
            self.visited.clear();
            let wall = cast_grid(grid, origin, dir, p.range_max, Some(&mut self.visited));
            let mut truth = wall;
            for d in &near {
                if let Some(t) = cast_disc(origin, dir, d)
                    && t <= p.range_max
                    && truth.is_none_or(|b| t < b)
                {
                    truth = Some(t);
                }
            }
            let clear_to = match truth {
                None => p.range_max,
                Some(r) => {
                    // Box-Muller: a standard normal from two uniforms.
                    let z = (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                    let m = r + p.sigma(r) * z;
                    if m < p.range_min || m > p.range_max {
                        continue;
                    }
                    returns.push(Return {
                        beam: i,
                        angle,
                        range: m,
                        point: Point::new(origin.x + m * dir.x, origin.y + m * dir.y),
                    });
                    m.min(r)
                }
            };
            for &(c, exit) in &self.visited {
                if exit > clear_to {
                    break;
                }
                let k = grid.index(c);
                if self.stamp[k] != stamp {
                    self.stamp[k] = stamp;
                    free.push(c);
                }
            }
        }
        Scan {
            origin,
            heading,
            returns,
            free,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: &[&str]) -> Grid {
        Grid::from_rows(rows).unwrap()
    }

    #[test]
    fn a_ray_stops_at_the_first_closed_square() {
        // 5 x 3, a wall cell at column 3 of the middle row.
        let g = grid(&[".....", "...#.", "....."]);
        // Middle row is y in [1, 2]; from (0.5, 1.5) eastwards the wall's face is x = 3.
        let t = cast_grid(&g, Point::new(0.5, 1.5), Point::new(1.0, 0.0), 10.0, None);
        assert!((t.unwrap() - 2.5).abs() < 1e-12, "{t:?}");
        // Westwards the map's edge at x = 0.
        let t = cast_grid(&g, Point::new(0.5, 1.5), Point::new(-1.0, 0.0), 10.0, None);
        assert!((t.unwrap() - 0.5).abs() < 1e-12, "{t:?}");
        // Out of range.
        assert_eq!(
            cast_grid(&g, Point::new(0.5, 1.5), Point::new(1.0, 0.0), 2.0, None),
            None
        );
    }

    #[test]
    fn a_ray_through_a_corner_of_two_diagonal_squares_is_stopped() {
        // Blocked cells (1, 0) and (0, 1): world squares [1,2]x[2,3] and
        // [0,1]x[1,2], touching at the corner (1, 2).
        let g = grid(&[".#.", "#..", "..."]);
        let o = Point::new(1.5, 1.5);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let t = cast_grid(&g, o, Point::new(-s, s), 10.0, None).unwrap();
        assert!((t - s).abs() < 1e-9, "{t}");
        // Without the two squares the ray goes on to the map's edge at (0, 3).
        let open = grid(&["...", "...", "..."]);
        let t = cast_grid(&open, o, Point::new(-s, s), 10.0, None).unwrap();
        assert!((t - 1.5 * 2f64.sqrt()).abs() < 1e-9, "{t}");
    }

    #[test]
    fn discs_occlude_and_walls_occlude_discs() {
        let g = grid(&["..........", "..........", ".........."]);
        let o = Point::new(0.5, 1.5);
        let east = Point::new(1.0, 0.0);
        let near = Disc {
            centre: Point::new(3.0, 1.5),
            radius: 0.5,
        };
        let far = Disc {
            centre: Point::new(6.0, 1.5),
            radius: 0.5,
        };
        let t = cast(&g, &[far, near], o, east, 20.0).unwrap();
        assert!((t - 2.0).abs() < 1e-12, "{t}");
        let walled = grid(&["..........", "..#.......", ".........."]);
        let t = cast(&walled, &[near], o, east, 20.0).unwrap();
        assert!((t - 1.5).abs() < 1e-12, "{t}");
    }

    #[test]
    fn a_point_obstacle_is_seen_as_a_post_of_the_point_radius() {
        use crate::model::obstacle::Obstacle;
        let g = grid(&["..........", "..........", ".........."]);
        let origin = Point::new(0.5, 1.5);
        let point = [Obstacle::fixed(Point::new(2.5, 1.5), 0.0)];
        let mut p = super::super::Preset::Lds01.params();
        p.noise_rel = 0.0;
        p.noise_std = 0.0;
        let hits = |point_radius: f64| -> Vec<f64> {
            let discs = discs_at(&point, 0.0, point_radius);
            Lidar::new(p, crate::rng::rng_from_seed(1))
                .scan(&g, &discs, origin, 0.0)
                .returns
                .iter()
                .filter(|r| r.point.distance(Point::new(2.5, 1.5)) < 0.2)
                .map(|r| r.range)
                .collect()
        };
        // A ray of zero width never meets a point.
        assert!(hits(0.0).is_empty());
        // As a post of 0.05 m, 2 m away: 2.9 degrees wide, so the beams at
        // -1, 0 and 1 degree meet it, each short of the centre by at most
        // the radius.
        let post = hits(0.05);
        assert_eq!(post.len(), 3, "{post:?}");
        assert!(post.iter().all(|&r| (1.95..2.0).contains(&r)), "{post:?}");
        // A disc larger than the point radius keeps its own radius.
        let disc = [Obstacle::fixed(Point::new(2.5, 1.5), 0.3)];
        assert_eq!(discs_at(&disc, 0.0, 0.05)[0].radius, 0.3);
    }

    #[test]
    fn the_same_seed_gives_the_same_scan_and_noise_has_its_spread() {
        let g = grid(&[
            "....................",
            "....................",
            "....................",
            "....................",
        ]);
        let mut p = super::super::Preset::Lds01.params();
        p.noise_rel = 0.0;
        p.noise_std = 0.05;
        p.range_max = 30.0;
        let origin = Point::new(10.0, 2.0);
        let a = Lidar::new(p, crate::rng::rng_from_seed(3)).scan(&g, &[], origin, 0.0);
        let b = Lidar::new(p, crate::rng::rng_from_seed(3)).scan(&g, &[], origin, 0.0);
        let c = Lidar::new(p, crate::rng::rng_from_seed(4)).scan(&g, &[], origin, 0.0);
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_eq!(a.returns.len(), 360);
        // Residuals against the exact ranges: mean ~0, std ~0.05.
        let res: Vec<f64> = a
            .returns
            .iter()
            .map(|r| {
                let dir = Point::new(r.angle.cos(), r.angle.sin());
                r.range - cast(&g, &[], origin, dir, 30.0).unwrap()
            })
            .collect();
        let n = res.len() as f64;
        let mean = res.iter().sum::<f64>() / n;
        let sd = (res.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((sd - 0.05).abs() < 0.01, "{sd}");
        // Dropout drops about its share.
        p.dropout = 0.5;
        let d = Lidar::new(p, crate::rng::rng_from_seed(3)).scan(&g, &[], origin, 0.0);
        assert!((130..230).contains(&d.returns.len()), "{}", d.returns.len());
    }

    #[test]
    fn free_cells_are_the_ones_crossed_before_the_return() {
        let g = grid(&["......#..."]);
        let mut p = super::super::Preset::Lds01.params();
        p.noise_rel = 0.0;
        p.noise_std = 0.0;
        p.beams = 1;
        p.fov_deg = 1.0;
        let s =
            Lidar::new(p, crate::rng::rng_from_seed(1)).scan(&g, &[], Point::new(3.5, 0.5), 0.0);
        // Range 2.5 m; cells 3, 4, 5 crossed (3 from its inside), 6 is the wall.
        assert_eq!(s.returns.len(), 1);
        let xs: Vec<i32> = s.free.iter().map(|c| c.x).collect();
        assert_eq!(xs, vec![3, 4, 5]);
    }
}
