//! The robot's map of what stands still: the static layer of the
//! navigator's map beyond the paper (docs/navigator.md, "The robot's map").
//!
//! Algorithm 1 puts sensed unknown *cells* on the robot's map and nothing
//! else: an unknown static disc (or a mover that has stopped) stays a sensed
//! obstacle for ever, so the route is never planned round it and the local
//! planner faces it on every cycle. The [`StaticLayer`] keeps a belief of
//! the discs that stand still:
//!
//! * a sensed disc whose speed is at most [`MapParams::still_speed`] for
//!   [`MapParams::still_time`] seconds becomes a **belief**; its cells (every
//!   closed square the disc touches) enter the robot's map, like a sensed
//!   unknown cell;
//! * a belief that the sensor would see (within the sensing range) but does
//!   not see where it was is **cleared**: its cells leave the map, so a mover
//!   that stood still and left leaves no trail;
//! * a belief matched again stays; a disc that moves again is no belief.
//!
//! The navigator's cycle rebuilds the map (and its distance field) only when
//! the beliefs change and replans when the route meets the new cells (as it
//! does for sensed cells); the discs it believes static leave the perception
//! the local planner sees while the route is clear of them.

pub use crate::scenario::nav::MapParams;

use crate::grid::{Cell, Grid, Point};
use crate::model::SensedObstacle;

/// A disc believed to stand still.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Belief {
    /// Centre, world metres.
    pub position: Point,
    /// Radius, metres.
    pub radius: f64,
}

/// What one update changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Change {
    /// Beliefs were added.
    pub added: bool,
    /// Beliefs were cleared.
    pub cleared: bool,
}

impl Change {
    /// True when the beliefs changed.
    pub fn any(self) -> bool {
        self.added || self.cleared
    }
}

/// The static layer: beliefs and the candidates that may become ones.
#[derive(Debug, Clone, Default)]
pub struct StaticLayer {
    params: MapParams,
    beliefs: Vec<Belief>,
    /// Discs seen standing still, and since when.
    candidates: Vec<(Belief, f64)>,
}

impl StaticLayer {
    /// An empty layer.
    pub fn new(params: MapParams) -> Self {
        StaticLayer {
            params,
            ..StaticLayer::default()
        }
    }

    /// The discs believed static.
    pub fn beliefs(&self) -> &[Belief] {
        &self.beliefs
    }

    /// The beliefs as (centre, radius) pairs.
    pub fn discs(&self) -> Vec<(Point, f64)> {
        self.beliefs
            .iter()
            .map(|b| (b.position, b.radius))
            .collect()
    }

    /// Whether `o` is a sensed disc the layer holds as a belief.
    pub fn holds(&self, o: &SensedObstacle) -> bool {
        self.beliefs.iter().any(|b| self.matches(b, o))
    }

    fn matches(&self, b: &Belief, o: &SensedObstacle) -> bool {
        b.position.distance(o.position) <= self.params.match_distance
            && (b.radius - o.radius).abs() <= self.params.match_distance
            && o.velocity.x.hypot(o.velocity.y) <= self.params.still_speed
    }

    /// Updates the beliefs with what is sensed at time `t` from `robot`
    /// (sensing range `range`).
    pub fn update(
        &mut self,
        sensed: &[SensedObstacle],
        robot: Point,
        range: f64,
        t: f64,
    ) -> Change {
        let mut change = Change::default();
        // Clear what the sensor would see but does not see where it was.
        let before = self.beliefs.len();
        let beliefs = std::mem::take(&mut self.beliefs);
        self.beliefs = beliefs
            .into_iter()
            .filter(|b| {
                let visible = b.position.distance(robot) - b.radius <= range;
                !visible || sensed.iter().any(|o| self.matches(b, o))
            })
            .collect();
        change.cleared = self.beliefs.len() < before;
        // Candidates that are still still stay; new still discs start.
        let mut candidates = Vec::new();
        for o in sensed {
            if o.velocity.x.hypot(o.velocity.y) > self.params.still_speed || self.holds(o) {
                continue;
            }
            let since = self
                .candidates
                .iter()
                .find(|(b, _)| self.matches(b, o))
                .map_or(t, |&(_, s)| s);
            let b = Belief {
                position: o.position,
                radius: o.radius,
            };
            if t - since >= self.params.still_time - 1e-9 {
                self.beliefs.push(b);
                change.added = true;
            } else {
                candidates.push((b, since));
            }
        }
        self.candidates = candidates;
        change
    }
}

/// The grid a global planner plans on: `known` with the cells of `discs`
/// ([`disc_cells`]) blocked, except the cells of `open` (the robot's and the
/// goal's, which a coarse cell beside a disc may touch) that `known` has free.
pub fn planning_grid(known: &Grid, discs: &[(Point, f64)], open: [Point; 2]) -> Grid {
    let mut g = known.clone();
    for &(c, r) in discs {
        for cell in disc_cells(known, c, r) {
            g.set_blocked(cell, true);
        }
    }
    for p in open {
        if let Some(c) = known.world_to_cell(p)
            && known.is_free(c)
        {
            g.set_blocked(c, false);
        }
    }
    g
}

/// Whether the robot disc of `radius` would meet a belief along the rest of
/// its route: the smooth reference from sample `progress` when there is one,
/// else the polyline from `pos` through `path[target..]`.
pub fn route_meets(
    beliefs: &[Belief],
    (path, target): (&[Point], usize),
    (reference, progress): (&crate::local::Reference, usize),
    pos: Point,
    radius: f64,
) -> bool {
    let meets = |a: Point, b: Point| {
        beliefs.iter().any(|d| {
            crate::grid::clearance::world_point_segment(d.position, a, b) < radius + d.radius
        })
    };
    if !reference.is_empty() {
        let rest = &reference.points()[progress.min(reference.len() - 1)..];
        return rest.windows(2).any(|w| meets(w[0], w[1])) || rest.iter().any(|&p| meets(p, p));
    }
    let mut a = pos;
    for &q in &path[target.min(path.len())..] {
        if meets(a, q) {
            return true;
        }
        a = q;
    }
    false
}

/// The cells of `grid` a disc overlaps with positive area, and the cell
/// holding its centre: a point obstacle is its one cell, a disc of radius
/// 0.4 m at a 1 m cell's centre that cell alone.
pub fn disc_cells(grid: &Grid, centre: Point, radius: f64) -> Vec<Cell> {
    let (gx, gy) = grid.world_to_grid(centre);
    let r = radius.max(0.0) / grid.resolution();
    let lo = |v: f64| (v - r).floor() as i64 - 1;
    let hi = |v: f64| (v + r).floor() as i64 + 1;
    let mut out = Vec::new();
    for y in lo(gy).max(0)..=hi(gy).min(grid.height() as i64 - 1) {
        for x in lo(gx).max(0)..=hi(gx).min(grid.width() as i64 - 1) {
            let dx = (x as f64 - gx).max(gx - (x + 1) as f64).max(0.0);
            let dy = (y as f64 - gy).max(gy - (y + 1) as f64).max(0.0);
            if dx.hypot(dy) < r {
                out.push(Cell::new(x as i32, y as i32));
            }
        }
    }
    if let Some(c) = grid.world_to_cell(centre)
        && !out.contains(&c)
    {
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc(x: f64, y: f64, vx: f64) -> SensedObstacle {
        SensedObstacle {
            position: Point::new(x, y),
            radius: 0.3,
            velocity: Point::new(vx, 0.0),
        }
    }

    fn layer() -> StaticLayer {
        StaticLayer::new(MapParams {
            static_discs: false,
            ..MapParams::default()
        })
    }

    #[test]
    fn a_still_disc_enters_after_still_time_and_a_moving_one_never() {
        let mut l = layer();
        let robot = Point::new(0.0, 0.0);
        let sensed = [disc(2.0, 0.0, 0.0), disc(0.0, 2.0, 0.5)];
        assert!(!l.update(&sensed, robot, 5.0, 0.0).any());
        assert!(!l.update(&sensed, robot, 5.0, 0.3).any());
        let c = l.update(&sensed, robot, 5.0, 0.5);
        assert!(c.added && !c.cleared);
        assert_eq!(l.beliefs().len(), 1);
        assert!(l.holds(&sensed[0]) && !l.holds(&sensed[1]));
        // Matched again: no change.
        assert!(!l.update(&sensed, robot, 5.0, 0.6).any());
    }

    #[test]
    fn a_belief_seen_gone_is_cleared_and_one_out_of_range_is_kept() {
        let mut l = layer();
        let robot = Point::new(0.0, 0.0);
        l.update(
            &[disc(2.0, 0.0, 0.0), disc(9.0, 0.0, 0.0)],
            robot,
            10.0,
            0.0,
        );
        l.update(
            &[disc(2.0, 0.0, 0.0), disc(9.0, 0.0, 0.0)],
            robot,
            10.0,
            1.0,
        );
        assert_eq!(l.beliefs().len(), 2);
        // The robot now senses 5 m: the far disc is out of range, kept; the
        // near one is not where it was, cleared.
        let c = l.update(&[], robot, 5.0, 1.1);
        assert!(c.cleared && !c.added);
        assert_eq!(l.beliefs().len(), 1);
        assert_eq!(l.beliefs()[0].position, Point::new(9.0, 0.0));
    }

    #[test]
    fn disc_cells_are_the_closed_squares_it_touches() {
        let g = Grid::from_rows(&vec![".".repeat(10); 10]).unwrap();
        // A point on a corner is the one cell holding it (to its right,
        // above it in the world: grid row 4 of 10).
        assert_eq!(
            disc_cells(&g, Point::new(5.0, 5.0), 0.0),
            vec![Cell::new(5, 4)]
        );
        // A disc of radius 0.2 on that corner overlaps the four cells there.
        assert_eq!(disc_cells(&g, Point::new(5.0, 5.0), 0.2).len(), 4);
        // A disc of radius 0.4 at a cell centre touches that cell only.
        assert_eq!(
            disc_cells(&g, Point::new(2.5, 2.5), 0.4),
            vec![Cell::new(2, 7)]
        );
        // Radius 0.6 reaches the four edge neighbours, not the diagonals
        // (their corner is 0.707 away).
        assert_eq!(disc_cells(&g, Point::new(2.5, 2.5), 0.6).len(), 5);
    }
}
