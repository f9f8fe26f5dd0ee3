//! The map model: an occupancy [`Grid`] of free and blocked cells, with a
//! resolution and an origin, and the two coordinate conventions of the project.
//!
//! * **Cells** ([`Cell`]): `x` = column, `y` = row counted from the **top** line
//!   of a text map, as in MovingAI `.map` / `.scen` files. A cell is the closed
//!   square `[x, x + 1] x [y, y + 1]` in *grid units* (y down).
//! * **World** ([`Point`]): metres, x to the right, y **up**; the map's bottom-left
//!   corner is at [`Grid::origin`], so the bottom text row spans
//!   `y in [origin.y, origin.y + resolution)`.
//!
//! Everything outside the map counts as blocked.
//!
//! Geometry on the grid (see `docs/geometry.md`): exact line of sight under the
//! closed-square rule ([`line_of_sight`]), exact distances to obstacles and the
//! disc collision check ([`DistanceField`]), inflation and a cost layer
//! ([`inflate()`], [`InflationLayer`]), and path metrics ([`metrics`]).

pub mod clearance;
pub mod distance;
pub mod inflate;
mod los;
pub mod metrics;

pub use distance::DistanceField;
pub use inflate::{CostMap, InflationLayer, inflate};
pub use los::{line_of_sight, line_of_sight_points, segment_meets_cell};
pub use metrics::{
    min_clearance, path_length, polyline_heading_change, polyline_length, total_heading_change,
    turning_points,
};

use crate::error::{Error, Result};

/// Largest number of cells a grid may have (about 268 million): beyond this a
/// map is refused with a clear error instead of exhausting memory.
pub const MAX_CELLS: u64 = 1 << 28;

/// A grid cell: `x` = column, `y` = row from the top.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct Cell {
    /// Column, 0 at the left.
    pub x: i32,
    /// Row, 0 at the top line of a text map.
    pub y: i32,
}

impl Cell {
    /// A cell from column and row.
    pub const fn new(x: i32, y: i32) -> Self {
        Cell { x, y }
    }

    /// Euclidean distance between the centres of two cells, in cells.
    pub fn distance(self, other: Cell) -> f64 {
        let dx = f64::from(self.x - other.x);
        let dy = f64::from(self.y - other.y);
        dx.hypot(dy)
    }

    /// Octile distance (diagonal sqrt 2) between two cells.
    pub fn octile(self, other: Cell) -> f64 {
        let dx = (self.x - other.x).unsigned_abs();
        let dy = (self.y - other.y).unsigned_abs();
        let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
        f64::from(hi - lo) + f64::from(lo) * std::f64::consts::SQRT_2
    }

    /// The centre of the cell in grid units (y down): `(x + 0.5, y + 0.5)`.
    pub fn centre(self) -> (f64, f64) {
        (f64::from(self.x) + 0.5, f64::from(self.y) + 0.5)
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// A point in the world frame, metres, y up.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Point {
    /// Metres to the right of the world origin.
    pub x: f64,
    /// Metres above the world origin.
    pub y: f64,
}

impl Point {
    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }

    /// Euclidean distance to another point.
    pub fn distance(self, other: Point) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    /// [`Point::distance`] to `other`, or `None` when the squared distance
    /// already shows it to be at least `r`: `dx^2 + dy^2` at or above
    /// `r^2 (1 + 1e-9)`, a margin far above the rounding of either side, so
    /// `None` is returned only where the distance is at least `r`. The
    /// square root of `hypot` is taken only near `r` and below it.
    #[inline]
    pub fn distance_unless_at_least(self, other: Point, r: f64) -> Option<f64> {
        let (dx, dy) = (self.x - other.x, self.y - other.y);
        // Within these bounds neither square overflows nor loses its
        // relative precision to underflow where it could decide.
        if r > 1e-100 && r < 1e100 && dx * dx + dy * dy >= r * r * (1.0 + 1e-9) {
            return None;
        }
        Some(dx.hypot(dy))
    }
}

/// The eight moves of an 8-connected grid, straight moves first.
pub const MOVES8: [(i32, i32); 8] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
];

/// An occupancy grid: free and blocked cells, a resolution (metres per cell)
/// and the world position of its bottom-left corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    width: usize,
    height: usize,
    blocked: Vec<bool>,
    resolution: f64,
    origin: Point,
}

/// Checks a map size before anything is allocated for it: both sides
/// positive, at most [`MAX_CELLS`] cells (the rule of [`Grid::new`], also
/// applied by the readers before they read the cells).
pub(crate) fn check_size(width: usize, height: usize) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::bad_input(format!(
            "map size {width} x {height} is empty, expected at least 1 x 1"
        )));
    }
    let cells = (width as u64).saturating_mul(height as u64);
    if cells > MAX_CELLS {
        return Err(Error::bad_input(format!(
            "map size {width} x {height} has {cells} cells, more than the limit of {MAX_CELLS}"
        )));
    }
    Ok(())
}

impl Grid {
    /// An all-free grid of `width` x `height` cells, resolution 1 m, origin (0, 0).
    ///
    /// Fails on a zero size or one above [`MAX_CELLS`].
    pub fn new(width: usize, height: usize) -> Result<Self> {
        check_size(width, height)?;
        Ok(Grid {
            width,
            height,
            blocked: vec![false; width * height],
            resolution: 1.0,
            origin: Point::new(0.0, 0.0),
        })
    }

    /// A grid from text rows (top line first): `# @ O T W` blocked, `. G S` free.
    ///
    /// All rows must have the same length. Errors name the 1-based row and column.
    pub fn from_rows<S: AsRef<str>>(rows: &[S]) -> Result<Self> {
        let height = rows.len();
        if height == 0 {
            return Err(Error::bad_input("map has no rows, expected at least one"));
        }
        let width = rows[0].as_ref().chars().count();
        // Every row is checked before the grid is allocated, so a long first
        // row and many short ones never reserve width x height cells.
        for (y, row) in rows.iter().enumerate() {
            let n = row.as_ref().chars().count();
            if n != width {
                return Err(Error::bad_input(format!(
                    "row {} has {n} cells, expected {width} like the first row",
                    y + 1
                )));
            }
        }
        let mut grid = Grid::new(width, height)?;
        for (y, row) in rows.iter().enumerate() {
            let row = row.as_ref();
            for (x, ch) in row.chars().enumerate() {
                match cell_char(ch) {
                    Some(b) => grid.blocked[y * width + x] = b,
                    None => {
                        return Err(Error::bad_input(format!(
                            "row {}, column {}: unknown map character {ch:?}, expected one of . G S (free) or # @ O T W (blocked)",
                            y + 1,
                            x + 1
                        )));
                    }
                }
            }
        }
        Ok(grid)
    }

    /// Sets the resolution (metres per cell); must be finite and positive.
    pub fn with_resolution(mut self, resolution: f64) -> Result<Self> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Error::out_of_range("resolution", resolution, "(0, inf)"));
        }
        self.resolution = resolution;
        Ok(self)
    }

    /// Sets the world position of the bottom-left corner; must be finite.
    pub fn with_origin(mut self, origin: Point) -> Result<Self> {
        if !(origin.x.is_finite() && origin.y.is_finite()) {
            return Err(Error::bad_input(format!(
                "origin ({}, {}) is not finite",
                origin.x, origin.y
            ))
            .with_field("origin"));
        }
        self.origin = origin;
        Ok(self)
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// World position of the map's bottom-left corner.
    pub fn origin(&self) -> Point {
        self.origin
    }

    /// True when the cell lies on the map.
    pub fn contains(&self, c: Cell) -> bool {
        c.x >= 0 && c.y >= 0 && (c.x as usize) < self.width && (c.y as usize) < self.height
    }

    /// Row-major index of a cell on the map.
    #[inline]
    pub fn index(&self, c: Cell) -> usize {
        c.y as usize * self.width + c.x as usize
    }

    /// The cell of a row-major index.
    #[inline]
    pub fn cell_of(&self, index: usize) -> Cell {
        Cell::new((index % self.width) as i32, (index / self.width) as i32)
    }

    /// True when the cell is blocked; cells outside the map are blocked.
    #[inline]
    pub fn is_blocked(&self, c: Cell) -> bool {
        !self.contains(c) || self.blocked[self.index(c)]
    }

    /// True when the cell is on the map and free.
    #[inline]
    pub fn is_free(&self, c: Cell) -> bool {
        !self.is_blocked(c)
    }

    /// Marks a cell blocked or free; cells outside the map are ignored.
    pub fn set_blocked(&mut self, c: Cell, blocked: bool) {
        if self.contains(c) {
            let i = self.index(c);
            self.blocked[i] = blocked;
        }
    }

    /// The blocked flags, row-major from the top row.
    pub fn blocked_cells(&self) -> &[bool] {
        &self.blocked
    }

    /// Number of blocked cells on the map.
    pub fn count_blocked(&self) -> usize {
        self.blocked.iter().filter(|&&b| b).count()
    }

    /// The free 8-connected neighbours of a cell, without corner cutting: a
    /// diagonal move needs both cells beside it free (docs/design.md's closed-square
    /// rule for unit moves). Yields each neighbour with the move's length.
    pub fn neighbours(&self, c: Cell) -> impl Iterator<Item = (Cell, f64)> + '_ {
        MOVES8.iter().filter_map(move |&(dx, dy)| {
            let n = Cell::new(c.x + dx, c.y + dy);
            if self.is_blocked(n) {
                return None;
            }
            if dx != 0 && dy != 0 {
                if self.is_blocked(Cell::new(c.x + dx, c.y))
                    || self.is_blocked(Cell::new(c.x, c.y + dy))
                {
                    return None;
                }
                Some((n, std::f64::consts::SQRT_2))
            } else {
                Some((n, 1.0))
            }
        })
    }

    /// World position (metres, y up) of a cell's centre.
    pub fn cell_to_world(&self, c: Cell) -> Point {
        Point::new(
            self.origin.x + (f64::from(c.x) + 0.5) * self.resolution,
            self.origin.y + (self.height as f64 - f64::from(c.y) - 0.5) * self.resolution,
        )
    }

    /// Grid units (y down, cell `(x, y)` spans `[x, x+1] x [y, y+1]`) of a world point.
    pub fn world_to_grid(&self, p: Point) -> (f64, f64) {
        (
            (p.x - self.origin.x) / self.resolution,
            self.height as f64 - (p.y - self.origin.y) / self.resolution,
        )
    }

    /// World point of a position in grid units.
    pub fn grid_to_world(&self, gx: f64, gy: f64) -> Point {
        Point::new(
            self.origin.x + gx * self.resolution,
            self.origin.y + (self.height as f64 - gy) * self.resolution,
        )
    }

    /// The cell containing a world point, or `None` outside the map. A point on
    /// a shared edge belongs to the cell to its right / below it in the world
    /// (half-open intervals `[origin + k r, origin + (k+1) r)`).
    pub fn world_to_cell(&self, p: Point) -> Option<Cell> {
        let fx = ((p.x - self.origin.x) / self.resolution).floor();
        let fy = ((p.y - self.origin.y) / self.resolution).floor();
        if !(fx.is_finite() && fy.is_finite()) || fx < 0.0 || fy < 0.0 {
            return None;
        }
        if fx >= self.width as f64 || fy >= self.height as f64 {
            return None;
        }
        let row_from_bottom = fy as usize;
        Some(Cell::new(
            fx as i32,
            (self.height - 1 - row_from_bottom) as i32,
        ))
    }

    /// The map as text rows, top first: `.` free, `@` blocked.
    pub fn to_rows(&self) -> Vec<String> {
        (0..self.height)
            .map(|y| {
                self.blocked[y * self.width..(y + 1) * self.width]
                    .iter()
                    .map(|&b| if b { '@' } else { '.' })
                    .collect()
            })
            .collect()
    }
}

/// Reads one map character: `Some(true)` blocked, `Some(false)` free, `None` unknown.
pub fn cell_char(ch: char) -> Option<bool> {
    match ch {
        '.' | 'G' | 'S' => Some(false),
        '#' | '@' | 'O' | 'T' | 'W' => Some(true),
        _ => None,
    }
}

/// Unit tests' pseudo-random numbers: the high 31 bits of Knuth's MMIX
/// linear congruential generator from `seed`, with no dependency.
#[cfg(test)]
pub(crate) fn test_numbers(mut state: u64) -> impl FnMut() -> u32 {
    move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_and_cell_conventions() {
        let g = Grid::new(4, 3).unwrap().with_resolution(0.5).unwrap();
        // Top-left cell: world x in [0, 0.5), y in [1.0, 1.5).
        assert_eq!(g.cell_to_world(Cell::new(0, 0)), Point::new(0.25, 1.25));
        // Bottom-left cell spans y in [0, 0.5).
        assert_eq!(g.cell_to_world(Cell::new(0, 2)), Point::new(0.25, 0.25));
        assert_eq!(g.world_to_cell(Point::new(0.0, 0.0)), Some(Cell::new(0, 2)));
        assert_eq!(
            g.world_to_cell(Point::new(1.99, 1.49)),
            Some(Cell::new(3, 0))
        );
        assert_eq!(g.world_to_cell(Point::new(2.0, 0.0)), None);
        assert_eq!(g.world_to_cell(Point::new(0.0, -0.01)), None);
        for y in 0..3 {
            for x in 0..4 {
                let c = Cell::new(x, y);
                assert_eq!(g.world_to_cell(g.cell_to_world(c)), Some(c));
            }
        }
    }

    #[test]
    fn neighbours_do_not_cut_corners() {
        let g = Grid::from_rows(&["...", ".#.", "..."]).unwrap();
        let n: Vec<Cell> = g.neighbours(Cell::new(0, 0)).map(|(c, _)| c).collect();
        assert_eq!(n, vec![Cell::new(1, 0), Cell::new(0, 1)]);
        assert!(g.is_blocked(Cell::new(-1, 0)));
    }

    #[test]
    fn rejects_bad_rows() {
        assert!(Grid::from_rows(&["..", "."]).is_err());
        let e = Grid::from_rows(&["..", ".x"]).unwrap_err();
        assert!(e.message().contains("row 2, column 2"), "{e}");
        assert!(Grid::new(0, 3).is_err());
        assert!(Grid::new(1 << 20, 1 << 20).is_err());
    }
}
