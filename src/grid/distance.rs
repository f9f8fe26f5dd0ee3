//! TEMPORARY stand-in for the distance field of branch `geometry` (same API):
//! the integrator keeps `geometry`'s file when both land. Distances are from a
//! point to the nearest blocked closed square (cells off the map count as
//! blocked), in metres; 0 inside a blocked square.

use super::{Cell, Grid, Point};

/// Clearance to the nearest blocked cell, precomputed at the cell corners.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceField {
    grid: Grid,
    /// Exact clearance (grid units) at the `(width + 1) x (height + 1)` corners.
    nodes: Vec<f64>,
}

impl DistanceField {
    /// The field of a grid.
    pub fn new(grid: &Grid) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let mut nodes = Vec::with_capacity((w + 1) * (h + 1));
        for gy in 0..=h {
            for gx in 0..=w {
                nodes.push(exact_grid(grid, gx as f64, gy as f64));
            }
        }
        DistanceField {
            grid: grid.clone(),
            nodes,
        }
    }

    /// Bilinear clearance in metres (fast); 0 off the map.
    pub fn clearance(&self, p: Point) -> f64 {
        let (gx, gy) = self.grid.world_to_grid(p);
        let (w, h) = (self.grid.width(), self.grid.height());
        if !(gx > 0.0 && gy > 0.0 && gx < w as f64 && gy < h as f64) {
            return 0.0;
        }
        let (ix, iy) = (gx.floor() as usize, gy.floor() as usize);
        let (fx, fy) = (gx - ix as f64, gy - iy as f64);
        let s = w + 1;
        let n = |x: usize, y: usize| self.nodes[y * s + x];
        let top = n(ix, iy) * (1.0 - fx) + n(ix + 1, iy) * fx;
        let bot = n(ix, iy + 1) * (1.0 - fx) + n(ix + 1, iy + 1) * fx;
        (top * (1.0 - fy) + bot * fy) * self.grid.resolution()
    }

    /// Exact clearance in metres.
    pub fn clearance_exact(&self, p: Point) -> f64 {
        let (gx, gy) = self.grid.world_to_grid(p);
        exact_grid(&self.grid, gx, gy) * self.grid.resolution()
    }
}

/// Exact distance in grid units from `(gx, gy)` to the nearest blocked square or the outside.
fn exact_grid(grid: &Grid, gx: f64, gy: f64) -> f64 {
    let (w, h) = (grid.width() as f64, grid.height() as f64);
    let edge = gx.min(w - gx).min(gy).min(h - gy).max(0.0);
    let mut best = edge;
    let (cx, cy) = (gx.floor() as i64, gy.floor() as i64);
    let mut ring = 0i64;
    while (ring as f64 - 1.0) < best {
        for y in (cy - ring)..=(cy + ring) {
            for x in (cx - ring)..=(cx + ring) {
                if (y - cy).abs() != ring && (x - cx).abs() != ring {
                    continue;
                }
                if x < 0 || y < 0 || x >= grid.width() as i64 || y >= grid.height() as i64 {
                    continue;
                }
                let c = Cell::new(x as i32, y as i32);
                if grid.is_blocked(c) {
                    let dx = (x as f64 - gx).max(gx - (x as f64 + 1.0)).max(0.0);
                    let dy = (y as f64 - gy).max(gy - (y as f64 + 1.0)).max(0.0);
                    best = best.min(dx.hypot(dy));
                }
            }
        }
        ring += 1;
    }
    best
}
