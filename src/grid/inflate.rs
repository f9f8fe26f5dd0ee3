//! Obstacle inflation: growing the blocked cells by a robot radius
//! ([`inflate`]) and a Nav2-style graded cost layer ([`InflationLayer`]).
//!
//! Both read the exact clearance of each cell centre from a
//! [`DistanceField`]: the distance from the centre to the nearest blocked
//! closed square or to the map edge (the world outside the map is blocked, so
//! cells along the edge are inflated as well).

use super::{Cell, DistanceField, Grid};
use crate::error::{Error, Result};

/// Cost of a blocked cell.
pub const LETHAL: u8 = 254;
/// Cost of a free cell whose centre is closer than the inscribed radius to an
/// obstacle: a robot centred there certainly collides.
pub const INSCRIBED: u8 = 253;
/// Cost of a cell beyond the inflation radius.
pub const FREE: u8 = 0;

/// The grid with every cell blocked whose centre is closer than `radius_m`
/// metres to a blocked square or the map edge (`clearance_cell < radius_m`,
/// strictly, the same rule as [`DistanceField::disc_is_free`] at cell
/// centres); blocked cells stay blocked. Resolution and origin are kept.
///
/// `radius_m` must be finite and `>= 0`; 0 returns a copy of the grid.
pub fn inflate(grid: &Grid, radius_m: f64) -> Result<Grid> {
    if !(radius_m.is_finite() && radius_m >= 0.0) {
        return Err(Error::out_of_range("radius", radius_m, "[0, inf)"));
    }
    let field = DistanceField::new(grid);
    let mut out = grid.clone();
    for y in 0..grid.height() {
        for x in 0..grid.width() {
            let c = Cell::new(x as i32, y as i32);
            if field.clearance_cell(c) < radius_m {
                out.set_blocked(c, true);
            }
        }
    }
    Ok(out)
}

/// A graded cost per cell in the manner of the Nav2 inflation layer: 254
/// (lethal) on blocked cells, 253 (inscribed) where the centre is closer than
/// `inscribed_radius` to an obstacle, `252 exp(-k (d - inscribed_radius))`
/// (rounded down) for `inscribed_radius <= d <= inflation_radius`, and 0 beyond.
/// `d` is the exact clearance of the cell centre in metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InflationLayer {
    /// Metres: the robot's inscribed radius (default 0.5, the robot radius of
    /// the scenario files); must be finite and `>= 0`.
    pub inscribed_radius: f64,
    /// Metres: how far costs spread from obstacles (default 0.55, Nav2's
    /// default); must be finite and `>= inscribed_radius`.
    pub inflation_radius: f64,
    /// Per metre: the exponential decay `k` (default 10.0, Nav2's default);
    /// must be finite and `>= 0`.
    pub cost_scaling_factor: f64,
}

impl Default for InflationLayer {
    fn default() -> Self {
        InflationLayer {
            inscribed_radius: 0.5,
            inflation_radius: 0.55,
            cost_scaling_factor: 10.0,
        }
    }
}

/// Costs per cell, row-major from the top row, as produced by
/// [`InflationLayer::costs`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CostMap {
    width: usize,
    height: usize,
    costs: Vec<u8>,
}

impl CostMap {
    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The cost of a cell, `None` off the map.
    pub fn get(&self, c: Cell) -> Option<u8> {
        if c.x < 0 || c.y < 0 || c.x as usize >= self.width || c.y as usize >= self.height {
            return None;
        }
        Some(self.costs[c.y as usize * self.width + c.x as usize])
    }

    /// All costs, row-major from the top row.
    pub fn as_slice(&self) -> &[u8] {
        &self.costs
    }
}

impl InflationLayer {
    /// Checks every parameter: finite, non-negative, and
    /// `inflation_radius >= inscribed_radius`.
    pub fn validate(&self) -> Result<()> {
        let r = self.inscribed_radius;
        if !(r.is_finite() && r >= 0.0) {
            return Err(Error::out_of_range("inscribed_radius", r, "[0, inf)"));
        }
        let ri = self.inflation_radius;
        if !(ri.is_finite() && ri >= r) {
            return Err(Error::out_of_range(
                "inflation_radius",
                ri,
                &format!("[inscribed_radius = {r}, inf)"),
            ));
        }
        let k = self.cost_scaling_factor;
        if !(k.is_finite() && k >= 0.0) {
            return Err(Error::out_of_range("cost_scaling_factor", k, "[0, inf)"));
        }
        Ok(())
    }

    /// The cost of a cell whose centre is `distance_m` metres from the nearest
    /// obstacle: 0 (or less, or NaN) means the centre is in an obstacle, lethal.
    pub fn cost(&self, distance_m: f64) -> u8 {
        if distance_m.is_nan() || distance_m <= 0.0 {
            LETHAL
        } else if distance_m < self.inscribed_radius {
            INSCRIBED
        } else if distance_m <= self.inflation_radius {
            let factor = (-self.cost_scaling_factor * (distance_m - self.inscribed_radius)).exp();
            // In [0, 252]; the cast rounds down like Nav2's.
            (f64::from(INSCRIBED - 1) * factor) as u8
        } else {
            FREE
        }
    }

    /// The cost of every cell of the field's grid (after validating the layer).
    pub fn costs(&self, field: &DistanceField) -> Result<CostMap> {
        self.validate()?;
        let (width, height) = (field.width(), field.height());
        let mut costs = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                costs.push(self.cost(field.clearance_cell(Cell::new(x as i32, y as i32))));
            }
        }
        Ok(CostMap {
            width,
            height,
            costs,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inflate_blocks_cells_closer_than_the_radius() {
        let g = Grid::from_rows(&[
            ".......", ".......", ".......", "...#...", ".......", ".......", ".......",
        ])
        .unwrap()
        .with_resolution(0.5)
        .unwrap();
        // Radius 0.5 m = 1 cell: the four side neighbours are 0.5 cells away, the
        // diagonal ones sqrt(0.5) = 0.707 cells, (3, 1) exactly 1.5 cells; the
        // edge cells are 0.5 cells from the map edge.
        let out = inflate(&g, 0.5).unwrap();
        assert_eq!(
            out.to_rows(),
            vec![
                "@@@@@@@", "@.....@", "@.@@@.@", "@.@@@.@", "@.@@@.@", "@.....@", "@@@@@@@"
            ]
        );
        assert_eq!(out.resolution(), 0.5);
        // Radius 0.25 m = 0.5 cells: strict, so nothing new is blocked.
        assert_eq!(inflate(&g, 0.25).unwrap(), g);
        assert_eq!(inflate(&g, 0.0).unwrap(), g);
        // Just above 0.5 cells: side neighbours and the edge ring.
        let out = inflate(&g, 0.26).unwrap();
        assert_eq!(out.to_rows()[3], "@.@@@.@");
        assert_eq!(out.to_rows()[2], "@..@..@");
    }

    #[test]
    fn inflate_rejects_bad_radii() {
        let g = Grid::new(3, 3).unwrap();
        for r in [-0.1, f64::NAN, f64::INFINITY] {
            let e = inflate(&g, r).unwrap_err();
            assert_eq!(e.field(), Some("radius"), "{e}");
        }
    }

    #[test]
    fn cost_profile_matches_nav2_form() {
        let layer = InflationLayer {
            inscribed_radius: 1.0,
            inflation_radius: 3.0,
            cost_scaling_factor: 1.0,
        };
        layer.validate().unwrap();
        assert_eq!(layer.cost(0.0), LETHAL);
        assert_eq!(layer.cost(0.5), INSCRIBED);
        assert_eq!(layer.cost(1.0), 252);
        assert_eq!(layer.cost(2.0), (252.0 * (-1.0f64).exp()) as u8);
        assert_eq!(layer.cost(2.0), 92);
        assert_eq!(layer.cost(3.0), (252.0 * (-2.0f64).exp()) as u8);
        assert_eq!(layer.cost(3.0001), FREE);
        // Costs never increase with distance.
        let mut prev = u8::MAX;
        for i in 0..400 {
            let c = layer.cost(f64::from(i) * 0.01);
            assert!(c <= prev);
            prev = c;
        }
    }

    #[test]
    fn costs_over_a_grid() {
        let g = Grid::from_rows(&[".....", ".....", "..#..", ".....", "....."]).unwrap();
        let field = DistanceField::new(&g);
        let layer = InflationLayer {
            inscribed_radius: 0.6,
            inflation_radius: 1.5,
            cost_scaling_factor: 2.0,
        };
        let costs = layer.costs(&field).unwrap();
        assert_eq!(costs.get(Cell::new(2, 2)), Some(LETHAL));
        // (2, 1): 0.5 from the square, and (0, 0): 0.5 from the edge.
        assert_eq!(costs.get(Cell::new(2, 1)), Some(INSCRIBED));
        assert_eq!(costs.get(Cell::new(0, 0)), Some(INSCRIBED));
        // (1, 1): sqrt(0.5) from the corner (2, 2).
        let d = 0.5f64.sqrt();
        assert_eq!(
            costs.get(Cell::new(1, 1)),
            Some((252.0 * (-2.0 * (d - 0.6)).exp()) as u8)
        );
        assert_eq!(costs.get(Cell::new(5, 0)), None);
        assert_eq!(costs.as_slice().len(), 25);
        // A map wider than tall keeps its shape.
        let wide = DistanceField::new(&Grid::from_rows(&["......", "......"]).unwrap());
        let costs = layer.costs(&wide).unwrap();
        assert_eq!((costs.width(), costs.height()), (6, 2));
        assert_eq!(costs.get(Cell::new(5, 1)), Some(INSCRIBED));
        assert_eq!(costs.get(Cell::new(0, 2)), None);
    }

    #[test]
    fn layer_validation_names_the_parameter() {
        let bad = [
            (
                InflationLayer {
                    inscribed_radius: -1.0,
                    ..Default::default()
                },
                "inscribed_radius",
            ),
            (
                InflationLayer {
                    inscribed_radius: f64::NAN,
                    ..Default::default()
                },
                "inscribed_radius",
            ),
            (
                InflationLayer {
                    inflation_radius: 0.4,
                    ..Default::default()
                },
                "inflation_radius",
            ),
            (
                InflationLayer {
                    inflation_radius: f64::INFINITY,
                    ..Default::default()
                },
                "inflation_radius",
            ),
            (
                InflationLayer {
                    cost_scaling_factor: -2.0,
                    ..Default::default()
                },
                "cost_scaling_factor",
            ),
        ];
        for (layer, field) in bad {
            let e = layer.validate().unwrap_err();
            assert_eq!(e.field(), Some(field), "{e}");
            let grid = Grid::new(2, 2).unwrap();
            assert!(layer.costs(&DistanceField::new(&grid)).is_err());
        }
        InflationLayer::default().validate().unwrap();
        let parsed: InflationLayer = toml::from_str("inflation_radius = 2.0").unwrap();
        assert_eq!(parsed.inflation_radius, 2.0);
        assert_eq!(parsed.inscribed_radius, 0.5);
        assert!(toml::from_str::<InflationLayer>("radius = 2.0").is_err());
    }
}
