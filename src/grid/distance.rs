//! Exact Euclidean distance to the obstacles of a [`Grid`]: the
//! [`DistanceField`].
//!
//! The blocked set `B` is the union of the blocked cells' **closed** squares and
//! everything outside the map (so the map's edge is at distance 0). Work in
//! *doubled* grid coordinates, where cell `(x, y)` spans `[2x, 2x + 2] x
//! [2y, 2y + 2]`: cell centres are odd lattice points, square corners even ones
//! and edge midpoints mixed. The point of a closed square nearest to an integer
//! point is the point clamped to the square's integer bounds, an integer point
//! again; the same holds for the map edge. So for every lattice point `p` the
//! nearest point of `B` is a lattice point of `B`, and the distance from `p` to
//! `B` equals the distance from `p` to the nearest *blocked lattice point*.
//!
//! [`DistanceField::new`] marks the lattice points of the `(2W + 1) x (2H + 1)`
//! lattice that lie in a blocked square or on the map edge and runs the exact
//! squared Euclidean distance transform of Felzenszwalb and Huttenlocher
//! ("Distance Transforms of Sampled Functions", Theory of Computing 8, 2012) on
//! it, in integer arithmetic with exact rational comparisons. The result is the
//! exact distance from every cell centre, corner and edge midpoint to `B`.
//!
//! Queries at other points ([`DistanceField::clearance`],
//! [`DistanceField::clearance_exact`], [`DistanceField::disc_is_free`]) are
//! built on these lattice values; see each for its guarantee and
//! `docs/geometry.md` for the reasoning.

use super::{Cell, Grid, Point};

/// Exact distances from the lattice of cell centres, corners and edge midpoints
/// to the blocked set (blocked closed squares and the world outside the map).
///
/// Distances returned by the methods are in metres (the grid's resolution);
/// points are world points (metres, y up) unless a method says otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceField {
    /// A copy of the grid the field was built from (size, resolution,
    /// origin and blocked flags), for the exact queries.
    grid: Grid,
    /// Lattice columns, `2 * width + 1`.
    lw: usize,
    /// Lattice rows, `2 * height + 1`.
    lh: usize,
    /// Squared distance to the nearest blocked lattice point, in lattice units
    /// (half cells), row-major: index `j * lw + i` for doubled point `(i, j)`.
    sq: Vec<u32>,
    /// Discs laid over the grid ([`DistanceField::with_discs`]): centre and
    /// radius in grid units (y down, cells).
    discs: Vec<[f64; 3]>,
}

impl DistanceField {
    /// Builds the field of a grid: O(W H) time, `4 (2W + 1)(2H + 1)` bytes for
    /// the lattice plus a copy of the blocked flags (about 17 MB for 1024 x 1024).
    pub fn new(grid: &Grid) -> DistanceField {
        let (w, h) = (grid.width(), grid.height());
        let (lw, lh) = (2 * w + 1, 2 * h + 1);
        let cells = grid.blocked_cells();
        // Lattice point (i, j) lies on the edge, or in the squares of the cells
        // x in {(i - 1) / 2, i / 2}, y in {(j - 1) / 2, j / 2} (one or two each).
        let marked = |i: usize, j: usize| -> bool {
            if i == 0 || j == 0 || i == lw - 1 || j == lh - 1 {
                return true;
            }
            let (x0, x1) = ((i - 1) / 2, i / 2);
            let (y0, y1) = ((j - 1) / 2, j / 2);
            cells[y0 * w + x0] || cells[y0 * w + x1] || cells[y1 * w + x0] || cells[y1 * w + x1]
        };
        let sq = squared_edt(marked, lw, lh);
        DistanceField {
            grid: grid.clone(),
            lw,
            lh,
            sq,
            discs: Vec::new(),
        }
    }

    /// The field with `discs` (world centre, radius in metres) added to the
    /// blocked set, exactly, for [`DistanceField::clearance`],
    /// [`DistanceField::clearance_exact`], [`DistanceField::clearance_cell`]
    /// and [`DistanceField::disc_is_free`] (the robot's map of discs that
    /// stand still, [`crate::nav::map`]). The lattice values
    /// ([`DistanceField::lattice_squared`]) are the grid's alone.
    pub fn with_discs(mut self, discs: &[(Point, f64)]) -> DistanceField {
        let res = self.grid.resolution();
        self.discs = discs
            .iter()
            .map(|&(c, r)| {
                let (gx, gy) = self.grid.world_to_grid(c);
                [gx, gy, r.max(0.0) / res]
            })
            .collect();
        self
    }

    /// Distance in grid units from `(gx, gy)` to the nearest overlaid disc
    /// (0 inside one; infinite without discs).
    #[inline]
    fn disc_distance(&self, gx: f64, gy: f64) -> f64 {
        self.discs
            .iter()
            .map(|d| ((gx - d[0]).hypot(gy - d[1]) - d[2]).max(0.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// Number of columns of the grid the field was built from.
    pub fn width(&self) -> usize {
        self.grid.width()
    }

    /// Number of rows of the grid the field was built from.
    pub fn height(&self) -> usize {
        self.grid.height()
    }

    /// Metres per cell of the grid the field was built from.
    pub fn resolution(&self) -> f64 {
        self.grid.resolution()
    }

    /// True when `grid` has the size, resolution and origin of the grid this
    /// field was built from (the blocked cells are not compared).
    pub fn matches(&self, grid: &Grid) -> bool {
        grid.width() == self.grid.width()
            && grid.height() == self.grid.height()
            && grid.resolution() == self.grid.resolution()
            && grid.origin() == self.grid.origin()
    }

    /// Squared distance, in lattice units (half cells), from the doubled lattice
    /// point `(i, j)` (grid point `(i / 2, j / 2)`, y down) to the blocked set;
    /// `None` off the lattice `0..=2W x 0..=2H`. Exact.
    pub fn lattice_squared(&self, i: usize, j: usize) -> Option<u32> {
        (i < self.lw && j < self.lh).then(|| self.sq[j * self.lw + i])
    }

    /// Distance in grid units (cells) of lattice point `(i, j)`, both in range.
    #[inline]
    fn lattice_cells(&self, i: usize, j: usize) -> f64 {
        0.5 * f64::from(self.sq[j * self.lw + i]).sqrt()
    }

    /// Exact distance in metres from the centre of cell `c` to the nearest
    /// blocked square or the map edge; 0 for blocked cells and cells off the map.
    pub fn clearance_cell(&self, c: Cell) -> f64 {
        if !self.grid.contains(c) {
            return 0.0;
        }
        let d = self.lattice_cells(2 * c.x as usize + 1, 2 * c.y as usize + 1);
        if self.discs.is_empty() {
            return d * self.grid.resolution();
        }
        let (gx, gy) = c.centre();
        d.min(self.disc_distance(gx, gy)) * self.grid.resolution()
    }

    /// Grid units (y down) of a world point.
    #[inline]
    fn to_grid(&self, p: Point) -> (f64, f64) {
        self.grid.world_to_grid(p)
    }

    /// True when the grid point lies strictly inside the map rectangle.
    #[inline]
    fn strictly_inside(&self, gx: f64, gy: f64) -> bool {
        gx > 0.0 && gy > 0.0 && gx < self.width() as f64 && gy < self.height() as f64
    }

    /// Fast clearance in metres at a world point, for scoring (DWA): bilinear
    /// interpolation of the exact distances at the four lattice points around
    /// `p`. O(1), no allocation; 0 off the map and for non-finite points.
    ///
    /// Error bound: the distance function is 1-Lipschitz, so the interpolant
    /// differs from the exact distance by at most `sum_k w_k |p - q_k|` over the
    /// four corners `q_k` with weights `w_k`, whose maximum over a lattice square
    /// of side `h = 1/2` cell is `h / sqrt 2` at its centre: half a lattice
    /// diagonal, `sqrt(2) / 4` cells (about 0.354 cells). The value is exact at
    /// lattice points (cell centres, corners, edge midpoints).
    pub fn clearance(&self, p: Point) -> f64 {
        let (gx, gy) = self.to_grid(p);
        if !self.strictly_inside(gx, gy) {
            return 0.0;
        }
        let (u, v) = (2.0 * gx, 2.0 * gy);
        // Strictly inside: u in (0, 2W), so the lower corner is in 0..2W.
        // `x as usize` is `x.floor() as usize` for every f64 (the cast
        // truncates and takes negatives to 0) without a libm call.
        let i0 = (u as usize).min(self.lw - 2);
        let j0 = (v as usize).min(self.lh - 2);
        let fu = u - i0 as f64;
        let fv = v - j0 as f64;
        let d00 = self.lattice_cells(i0, j0);
        let d10 = self.lattice_cells(i0 + 1, j0);
        let d01 = self.lattice_cells(i0, j0 + 1);
        let d11 = self.lattice_cells(i0 + 1, j0 + 1);
        let top = d00 + (d10 - d00) * fu;
        let bottom = d01 + (d11 - d01) * fu;
        let d = top + (bottom - top) * fv;
        if self.discs.is_empty() {
            return d * self.grid.resolution();
        }
        d.min(self.disc_distance(gx, gy)) * self.grid.resolution()
    }

    /// Exact clearance in metres at any world point: the distance from `p` to
    /// the nearest blocked closed square or the map edge (0 on or off the map
    /// edge, inside a blocked square, and for non-finite points).
    ///
    /// The nearest lattice point `q` (at most `sqrt(2)/4` cells away) has exact
    /// distance `D`, so the answer lies in `[D - |p q|, D + |p q|]`: only the
    /// cells meeting that annulus around `p` are examined, each exactly (a
    /// blocked cell coming nearer than `D - |p q|` would contradict `D`). The
    /// work is O(D + 1) cells: a ring less than 0.71 cells wide plus the cells
    /// it cuts.
    pub fn clearance_exact(&self, p: Point) -> f64 {
        let (gx, gy) = self.to_grid(p);
        self.clearance_exact_grid(gx, gy) * self.grid.resolution()
    }

    /// [`DistanceField::clearance_exact`] for a point in grid units (y down),
    /// returning cells.
    pub fn clearance_exact_grid(&self, gx: f64, gy: f64) -> f64 {
        let d = self.clearance_exact_cells(gx, gy);
        if self.discs.is_empty() || d == 0.0 {
            return d;
        }
        d.min(self.disc_distance(gx, gy))
    }

    /// [`DistanceField::clearance_exact_grid`] of the grid alone.
    fn clearance_exact_cells(&self, gx: f64, gy: f64) -> f64 {
        if !self.strictly_inside(gx, gy) {
            return 0.0;
        }
        let (w, h) = (self.width() as f64, self.height() as f64);
        let edge = gx.min(w - gx).min(gy).min(h - gy);
        let i = (2.0 * gx).round().clamp(0.0, (self.lw - 1) as f64);
        let j = (2.0 * gy).round().clamp(0.0, (self.lh - 1) as f64);
        let offset = (gx - 0.5 * i).hypot(gy - 0.5 * j);
        let d = self.lattice_cells(i as usize, j as usize);
        // Outer radius: every point of B nearer than the answer lies within it.
        let outer = (d + offset).min(edge) * (1.0 + 1e-12) + 1e-12;
        // Inner radius, below the answer: a cell with any point this close to
        // `p` cannot be blocked, so only the ring between the radii is read.
        let inner = d - offset - 1e-9;
        let mut best = edge;
        let row_lo = (gy - outer - 1.0).ceil().max(0.0) as usize;
        let row_hi = ((gy + outer) as usize).min(self.height() - 1);
        for cy in row_lo..=row_hi {
            let y0 = cy as f64;
            let dy = (y0 - gy).max(gy - (y0 + 1.0)).max(0.0);
            if dy > outer {
                continue;
            }
            let hw = (outer * outer - dy * dy).sqrt();
            let x_lo = (gx - hw - 1.0).ceil().max(0.0) as usize;
            let x_hi = ((gx + hw) as usize).min(self.width() - 1);
            if x_lo > x_hi {
                continue;
            }
            // Cells with x in (gx - hw_in - 1, gx + hw_in) come within `inner`.
            let (skip_lo, skip_hi) = if inner > dy {
                let hw_in = (inner * inner - dy * dy).sqrt();
                ((gx - hw_in - 1.0).floor() + 1.0, (gx + hw_in).ceil() - 1.0)
            } else {
                (f64::INFINITY, f64::NEG_INFINITY)
            };
            let w = self.width();
            let row = &self.grid.blocked_cells()[cy * w..(cy + 1) * w];
            let mut visit = |from: usize, to: usize| {
                for (cx, &b) in row.iter().enumerate().take(to + 1).skip(from) {
                    if b {
                        best = best.min(super::clearance::point_square(gx, gy, cx as f64, y0));
                    }
                }
            };
            if skip_lo > skip_hi {
                visit(x_lo, x_hi);
            } else {
                // Left arc: cells below skip_lo; right arc: cells above skip_hi.
                if skip_lo > x_lo as f64 {
                    visit(x_lo, (skip_lo as usize - 1).min(x_hi));
                }
                if skip_hi < x_hi as f64 {
                    visit((skip_hi + 1.0).max(x_lo as f64) as usize, x_hi);
                }
            }
        }
        best
    }

    /// Exact collision check of a disc (the simulator's robot): true when the
    /// disc of `radius` metres around `centre` is collision-free.
    ///
    /// Rule: a disc **collides** when its centre is closer than `radius` to the
    /// blocked set (distance `< radius`, strictly): touching a blocked square or
    /// the map edge is not a collision. A centre lying in the blocked set itself
    /// (inside or on a blocked square, on or beyond the map edge) always
    /// collides, which is what `radius = 0` (a point robot) means. Non-finite or
    /// negative input is reported as a collision.
    ///
    /// `grid` must be the grid the field was built from. When its size,
    /// resolution and origin match, a lattice lower bound accepts most free
    /// discs in O(1); otherwise, and near obstacles, only the cells overlapping
    /// the disc's bounding box are examined, exactly.
    pub fn disc_is_free(&self, grid: &Grid, centre: Point, radius: f64) -> bool {
        if !(radius.is_finite() && radius >= 0.0 && centre.x.is_finite() && centre.y.is_finite()) {
            return false;
        }
        let (gx, gy) = grid.world_to_grid(centre);
        let r = radius / grid.resolution();
        let (w, h) = (grid.width() as f64, grid.height() as f64);
        let edge = gx.min(w - gx).min(gy).min(h - gy);
        if edge.is_nan() || edge <= 0.0 || edge < r {
            return false;
        }
        if !self.discs.is_empty() && self.matches(grid) {
            // Overlaid discs: touching is not a collision, as for squares.
            let meets = |d: &[f64; 3]| (gx - d[0]).hypot(gy - d[1]) < r + d[2];
            if self.discs.iter().any(meets) {
                return false;
            }
        }
        if self.matches(grid) {
            let i = (2.0 * gx).round().clamp(0.0, (self.lw - 1) as f64);
            let j = (2.0 * gy).round().clamp(0.0, (self.lh - 1) as f64);
            let offset = (gx - 0.5 * i).hypot(gy - 0.5 * j);
            let lower = self.lattice_cells(i as usize, j as usize) - offset;
            if lower > r * (1.0 + 1e-12) + 1e-12 {
                return true;
            }
        }
        let row_lo = (gy - r - 1.0).ceil().max(0.0) as usize;
        let row_hi = ((gy + r) as usize).min(grid.height() - 1);
        let col_lo = (gx - r - 1.0).ceil().max(0.0) as usize;
        let col_hi = ((gx + r) as usize).min(grid.width() - 1);
        let cells = grid.blocked_cells();
        for cy in row_lo..=row_hi {
            for cx in col_lo..=col_hi {
                if cells[cy * grid.width() + cx] {
                    let d = super::clearance::point_square(gx, gy, cx as f64, cy as f64);
                    if d < r || d == 0.0 {
                        return false;
                    }
                }
            }
        }
        true
    }
}

/// Exact squared Euclidean distance transform of a binary lattice (`marked(i,
/// j)` = feature point), `lw` columns by `lh` rows, every row and column containing
/// at least one feature point (the border is marked). Values in lattice units.
///
/// First the distance to the nearest feature in each column (two linear
/// scans), then along each row the lower envelope of the parabolas
/// `f(q) + (p - q)^2` (Felzenszwalb-Huttenlocher), with intersections compared
/// as exact rationals. Column values are capped at `u32::MAX`: the final
/// values are at most `min(W, H)^2 <= 2^28` (every point is within `min(W, H)`
/// half cells of the border), and a term `cap + (p - q)^2` can never beat
/// that, so the cap does not change the result.
fn squared_edt(marked: impl Fn(usize, usize) -> bool, lw: usize, lh: usize) -> Vec<u32> {
    let mut sq = vec![u32::MAX; lw * lh];
    // Column pass.
    let mut col = vec![0i64; lh];
    let mut col_marked = vec![false; lh];
    for i in 0..lw {
        for (j, m) in col_marked.iter_mut().enumerate() {
            *m = marked(i, j);
        }
        let mut last: Option<usize> = None;
        for (j, c) in col.iter_mut().enumerate() {
            if col_marked[j] {
                last = Some(j);
            }
            *c = last.map_or(i64::MAX, |l| (j - l) as i64);
        }
        let mut next: Option<usize> = None;
        for j in (0..lh).rev() {
            if col_marked[j] {
                next = Some(j);
            }
            let d = col[j].min(next.map_or(i64::MAX, |n| (n - j) as i64));
            sq[j * lw + i] = u32::try_from(d.saturating_mul(d)).unwrap_or(u32::MAX);
        }
    }
    // Row pass.
    let mut f = vec![0i64; lw];
    let mut v = vec![0usize; lw];
    // z[k] = (numerator, denominator > 0): left end of parabola k's interval.
    let mut z = vec![(0i64, 1i64); lw];
    for j in 0..lh {
        let row = &mut sq[j * lw..(j + 1) * lw];
        for (fi, &s) in f.iter_mut().zip(row.iter()) {
            *fi = i64::from(s);
        }
        // Intersection abscissa of the parabolas of p < q.
        let meet = |p: usize, q: usize| -> (i64, i64) {
            let (pi, qi) = (p as i64, q as i64);
            ((f[q] + qi * qi) - (f[p] + pi * pi), 2 * (qi - pi))
        };
        let le = |a: (i64, i64), b: (i64, i64)| -> bool {
            i128::from(a.0) * i128::from(b.1) <= i128::from(b.0) * i128::from(a.1)
        };
        let mut k = 0usize;
        v[0] = 0;
        for q in 1..lw {
            let mut s = meet(v[k], q);
            while k > 0 && le(s, z[k]) {
                k -= 1;
                s = meet(v[k], q);
            }
            k += 1;
            v[k] = q;
            z[k] = s;
        }
        let parabolas = k + 1;
        let mut k = 0usize;
        for (q, out) in row.iter_mut().enumerate() {
            // Advance while z[k + 1] < q.
            while k + 1 < parabolas
                && i128::from(z[k + 1].0) < i128::from(q as i64) * i128::from(z[k + 1].1)
            {
                k += 1;
            }
            let dq = q as i64 - v[k] as i64;
            let val = dq * dq + f[v[k]];
            *out = u32::try_from(val).unwrap_or(u32::MAX);
        }
    }
    sq
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force squared lattice distance.
    fn brute_sq(marked: &[bool], lw: usize, lh: usize, i: usize, j: usize) -> u64 {
        let mut best = u64::MAX;
        for b in 0..lh {
            for a in 0..lw {
                if marked[b * lw + a] {
                    let dx = a.abs_diff(i) as u64;
                    let dy = b.abs_diff(j) as u64;
                    best = best.min(dx * dx + dy * dy);
                }
            }
        }
        best
    }

    #[test]
    fn edt_matches_brute_force_on_a_pattern() {
        let (lw, lh) = (13, 9);
        let mut marked = vec![false; lw * lh];
        for i in 0..lw {
            marked[i] = true;
            marked[(lh - 1) * lw + i] = true;
        }
        for j in 0..lh {
            marked[j * lw] = true;
            marked[j * lw + lw - 1] = true;
        }
        marked[4 * lw + 5] = true;
        marked[2 * lw + 9] = true;
        let sq = squared_edt(|i, j| marked[j * lw + i], lw, lh);
        for j in 0..lh {
            for i in 0..lw {
                assert_eq!(
                    u64::from(sq[j * lw + i]),
                    brute_sq(&marked, lw, lh, i, j),
                    "({i}, {j})"
                );
            }
        }
    }

    #[test]
    fn open_map_clearance_is_distance_to_the_edge() {
        let g = Grid::new(7, 5).unwrap().with_resolution(0.5).unwrap();
        let f = DistanceField::new(&g);
        // Centre cell (3, 2): 2.5 cells from top/bottom edges, 3.5 from the sides.
        assert_eq!(f.clearance_cell(Cell::new(3, 2)), 2.5 * 0.5);
        assert_eq!(f.clearance_cell(Cell::new(0, 0)), 0.5 * 0.5);
        assert_eq!(f.clearance_cell(Cell::new(-1, 0)), 0.0);
    }

    #[test]
    fn diagonal_clearance_to_a_corner_is_exact() {
        let g = Grid::from_rows(&[".....", ".....", "..#..", ".....", "....."]).unwrap();
        let f = DistanceField::new(&g);
        assert_eq!(f.clearance_cell(Cell::new(2, 2)), 0.0);
        assert_eq!(f.clearance_cell(Cell::new(2, 1)), 0.5);
        // (1, 1) centre (1.5, 1.5) to the corner (2, 2): sqrt(0.5); the edge is 1.5 away.
        assert!((f.clearance_cell(Cell::new(1, 1)) - 0.5f64.sqrt()).abs() < 1e-15);
        // clearance_exact at an arbitrary point near the obstacle.
        let p = g.grid_to_world(1.2, 2.5);
        assert!((f.clearance_exact(p) - 0.8).abs() < 1e-12);
        let p = g.grid_to_world(1.7, 1.6);
        assert!((f.clearance_exact(p) - 0.3f64.hypot(0.4)).abs() < 1e-12);
    }

    #[test]
    fn disc_collision_rule_is_strict() {
        let g = Grid::from_rows(&["....", "..#.", "...."]).unwrap();
        let f = DistanceField::new(&g);
        // Centre of (0, 1) is 1.5 from the blocked square's left edge x = 2.
        let c = g.cell_to_world(Cell::new(0, 1));
        assert!(f.disc_is_free(&g, c, 0.5)); // touches the map edge x = 0: free
        assert!(!f.disc_is_free(&g, c, 0.5 + 1e-9));
        let c = Point::new(1.5, 1.5);
        assert!(f.disc_is_free(&g, c, 0.5));
        assert!(!f.disc_is_free(&g, c, 0.51));
        // A point on the blocked square's edge collides even with radius 0.
        assert!(!f.disc_is_free(&g, Point::new(2.0, 1.5), 0.0));
        assert!(f.disc_is_free(&g, Point::new(1.9, 1.5), 0.0));
        assert!(!f.disc_is_free(&g, Point::new(1.9, 1.5), f64::NAN));
        assert!(!f.disc_is_free(&g, Point::new(-0.1, 1.5), 0.0));
        // So does a centre on the map edge.
        assert!(!f.disc_is_free(&g, Point::new(0.0, 1.5), 0.0));
        assert!(!f.disc_is_free(&g, Point::new(4.0, 0.5), 0.0));
        assert!(f.disc_is_free(&g, Point::new(0.1, 0.5), 0.0));
    }

    #[test]
    fn bilinear_is_within_its_bound() {
        let g = Grid::from_rows(&["......", ".#....", "....#.", "......"]).unwrap();
        let f = DistanceField::new(&g);
        let bound = std::f64::consts::SQRT_2 / 4.0;
        for a in 0..=60 {
            for b in 0..=40 {
                let p = g.grid_to_world(f64::from(a) * 0.1, f64::from(b) * 0.1);
                let e = f.clearance_exact(p);
                let c = f.clearance(p);
                assert!((c - e).abs() <= bound + 1e-12, "{p:?}: {c} vs {e}");
            }
        }
    }

    #[test]
    fn lattice_squared_is_none_past_the_last_column_and_row() {
        let g = Grid::new(3, 2).unwrap();
        let f = DistanceField::new(&g);
        // the lattice is 7 x 5 points; (6, 4) is the last
        assert_eq!(f.lattice_squared(6, 4), Some(0));
        assert_eq!(f.lattice_squared(3, 2), Some(4));
        assert_eq!(f.lattice_squared(7, 0), None);
        assert_eq!(f.lattice_squared(7, 4), None);
        assert_eq!(f.lattice_squared(0, 5), None);
    }

    #[test]
    fn bilinear_clearance_is_in_metres() {
        let g = Grid::new(8, 6).unwrap().with_resolution(0.25).unwrap();
        let f = DistanceField::new(&g);
        // the centre of cell (2, 2) is a lattice point, 2.5 cells from the top and left edges
        let p = g.cell_to_world(Cell::new(2, 2));
        assert!((f.clearance(p) - 2.5 * 0.25).abs() < 1e-12);
        assert!((f.clearance(p) - f.clearance_exact(p)).abs() < 1e-12);
    }

    /// A disc laid over the field counts by its radius in metres, on a map
    /// of 0.5 m cells: 1.5 m from the centre of a 1 m disc the clearance is
    /// 0.5 m, below the 1 m to the map's edge.
    #[test]
    fn an_overlaid_disc_is_measured_in_metres() {
        let g = Grid::new(10, 10).unwrap().with_resolution(0.5).unwrap();
        let centre = Point::new(2.5, 2.5);
        let f = DistanceField::new(&g).with_discs(&[(centre, 1.0)]);
        let p = Point::new(2.5, 4.0);
        assert!((f.clearance(p) - 0.5).abs() < 1e-12, "{}", f.clearance(p));
        assert!(
            (f.clearance_exact(p) - 0.5).abs() < 1e-12,
            "{}",
            f.clearance_exact(p)
        );
        // inside the disc, and beside it where the edge is nearer
        assert_eq!(f.clearance(centre), 0.0);
        let q = Point::new(0.25, 2.5);
        assert!((f.clearance(q) - 0.25).abs() < 1e-12, "{}", f.clearance(q));
    }

    #[test]
    fn exact_clearance_far_from_two_blocked_cells_is_the_brute_force_distance() {
        let mut g = Grid::new(24, 24).unwrap();
        let blocked = [(6, 6), (17, 15)];
        for &(x, y) in &blocked {
            g.set_blocked(Cell::new(x, y), true);
        }
        let f = DistanceField::new(&g);
        let brute = |gx: f64, gy: f64| {
            let mut best = gx.min(24.0 - gx).min(gy).min(24.0 - gy);
            for &(x, y) in &blocked {
                let (x0, y0) = (f64::from(x), f64::from(y));
                let dx = (x0 - gx).max(gx - (x0 + 1.0)).max(0.0);
                let dy = (y0 - gy).max(gy - (y0 + 1.0)).max(0.0);
                best = best.min(dx.hypot(dy));
            }
            best
        };
        for a in 1..60 {
            for b in 1..60 {
                let (gx, gy) = (f64::from(a) * 0.4 + 0.013, f64::from(b) * 0.4 + 0.029);
                let e = f.clearance_exact_grid(gx, gy);
                assert!((e - brute(gx, gy)).abs() < 1e-9, "({gx}, {gy}): {e}");
            }
        }
        // On the lattice the ring's outer radius is the answer itself, so
        // the nearest cell lies on the ring's edge: from (8, 5) the corner
        // (7, 6) of the cell (6, 6) is sqrt 2 away, in the next row.
        for a in 1..48 {
            for b in 1..48 {
                let (gx, gy) = (f64::from(a) * 0.5, f64::from(b) * 0.5);
                let e = f.clearance_exact_grid(gx, gy);
                assert!((e - brute(gx, gy)).abs() < 1e-9, "({gx}, {gy}): {e}");
            }
        }
        assert!((f.clearance_exact_grid(8.0, 5.0) - 2f64.sqrt()).abs() < 1e-12);
    }
}
