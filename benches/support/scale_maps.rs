//! The generated maps of the scale measurements, shared by
//! `benches/scale.rs` and `examples/scale.rs` (included with `#[path]`).
#![allow(dead_code)]

use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::rng::rng_from_seed;
use rand::RngExt;

/// A random map: `w x w`, `percent` % blocked, corners (1,1) and (w-2,w-2) free.
pub fn random_map(w: usize, percent: u32, seed: u64) -> Grid {
    let mut g = Grid::new(w, w).expect("grid");
    let mut rng = rng_from_seed(seed);
    for y in 0..w {
        for x in 0..w {
            if rng.random_range(0..100u32) < percent {
                g.set_blocked(Cell::new(x as i32, y as i32), true);
            }
        }
    }
    g.set_blocked(Cell::new(1, 1), false);
    g.set_blocked(Cell::new(w as i32 - 2, w as i32 - 2), false);
    g
}

/// A perfect maze of one-cell corridors on a `w x w` grid (depth-first carving).
pub fn maze_map(w: usize, seed: u64) -> Grid {
    let mut g = Grid::new(w, w).expect("grid");
    for y in 0..w {
        for x in 0..w {
            g.set_blocked(Cell::new(x as i32, y as i32), true);
        }
    }
    // Rooms at odd coordinates 1, 3, ..., up to w - 2.
    let rooms = (w - 1) / 2;
    let mut seen = vec![false; rooms * rooms];
    let mut rng = rng_from_seed(seed);
    let mut stack = vec![(0usize, 0usize)];
    seen[0] = true;
    g.set_blocked(Cell::new(1, 1), false);
    while let Some(&(rx, ry)) = stack.last() {
        let mut next = [(0usize, 0usize); 4];
        let mut n = 0;
        for (dx, dy) in [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)] {
            let (nx, ny) = (rx as i64 + dx, ry as i64 + dy);
            if nx >= 0 && ny >= 0 && (nx as usize) < rooms && (ny as usize) < rooms {
                let (nx, ny) = (nx as usize, ny as usize);
                if !seen[ny * rooms + nx] {
                    next[n] = (nx, ny);
                    n += 1;
                }
            }
        }
        if n == 0 {
            stack.pop();
            continue;
        }
        let (nx, ny) = next[rng.random_range(0..n)];
        seen[ny * rooms + nx] = true;
        let wall = Cell::new((rx + nx + 1) as i32, (ry + ny + 1) as i32);
        g.set_blocked(wall, false);
        g.set_blocked(Cell::new(2 * nx as i32 + 1, 2 * ny as i32 + 1), false);
        stack.push((nx, ny));
    }
    // The goal corner (w-2, w-2) is a room when w is odd; for even w the
    // last room is (w-3, w-3): open the cell beside it.
    let last = (2 * (rooms - 1) + 1) as i32;
    for c in [
        Cell::new(w as i32 - 2, last),
        Cell::new(w as i32 - 2, w as i32 - 2),
    ] {
        g.set_blocked(c, false);
    }
    g
}
