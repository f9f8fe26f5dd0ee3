//! Exact geometry of the robot disc against the map (the distances of
//! [`crate::grid::clearance`], re-exported here) and the closest approach of
//! two linearly moving points.
//!
//! The robot moves on a straight segment during a step (Eq. 9-11 use the
//! heading at the start of the step), so testing the segment swept by its
//! centre against squares inflated by its radius is exact: no step can tunnel.

pub use crate::grid::clearance::segment_clearance;
use crate::grid::{Grid, Point};
use crate::model::obstacle::Obstacle;

/// True when a disc of radius `radius` whose centre sweeps the segment `a b`
/// overlaps a blocked square or leaves the map: some point of the sweep is
/// **closer than** `radius` to one (touching is not a collision).
pub fn disc_sweep_hits_map(grid: &Grid, a: Point, b: Point, radius: f64) -> bool {
    segment_clearance(grid, a, b, radius) < radius
}

/// Closest distance over `s in [0, 1]` between two points moving linearly:
/// the first from `p0` to `p1`, the second from `q0` to `q1`.
pub fn closest_approach(p0: Point, p1: Point, q0: Point, q1: Point) -> f64 {
    let (rx, ry) = (p0.x - q0.x, p0.y - q0.y);
    let (dx, dy) = ((p1.x - q1.x) - rx, (p1.y - q1.y) - ry);
    let d2 = dx * dx + dy * dy;
    let s = if d2 > 0.0 {
        (-(rx * dx + ry * dy) / d2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (rx + s * dx).hypot(ry + s * dy)
}

/// Whether the robot disc of `radius`, moving straight from `a` to `b`
/// during `[t0, t0 + dt]`, meets `obstacle`: the step is cut into pieces
/// in which the obstacle moves at most 5 mm (at most 64), and the closest
/// approach of the two linear motions is taken in each, so an obstacle that
/// turns back inside the step is not missed. The simulator's collision test
/// and the failure classification both use it.
pub fn disc_sweep_hits_obstacle(
    a: Point,
    b: Point,
    t0: f64,
    dt: f64,
    radius: f64,
    obstacle: &Obstacle,
) -> bool {
    let reach = radius + obstacle.radius;
    if obstacle.is_static() || dt == 0.0 {
        let c = obstacle.position_at(t0);
        return closest_approach(a, b, c, c) < reach;
    }
    let speed = obstacle.max_speed();
    let n = ((speed * dt / 0.005).ceil() as usize).clamp(1, 64);
    let lerp = |s: f64| Point::new(a.x + (b.x - a.x) * s, a.y + (b.y - a.y) * s);
    (0..n).any(|j| {
        let (s0, s1) = (j as f64 / n as f64, (j + 1) as f64 / n as f64);
        let q0 = obstacle.position_at(t0 + s0 * dt);
        let q1 = obstacle.position_at(t0 + s1 * dt);
        closest_approach(lerp(s0), lerp(s1), q0, q1) < reach
    })
}

/// Distance from `q` to the segment `a b`.
pub fn point_segment_distance(q: Point, a: Point, b: Point) -> f64 {
    closest_approach(a, b, q, q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Motion;

    /// The distance to a segment: perpendicular within it, to the nearer
    /// end beyond it, to the point itself for a segment of zero length.
    #[test]
    fn the_distance_to_a_segment_is_to_its_nearest_point() {
        let (a, b) = (Point::new(0.0, 0.0), Point::new(4.0, 0.0));
        let d = |x: f64, y: f64| point_segment_distance(Point::new(x, y), a, b);
        assert!((d(2.0, 3.0) - 3.0).abs() < 1e-12);
        assert!((d(7.0, 4.0) - 5.0).abs() < 1e-12);
        assert!((d(-3.0, -4.0) - 5.0).abs() < 1e-12);
        assert_eq!(d(1.0, 0.0), 0.0);
        assert!((point_segment_distance(Point::new(3.0, 4.0), a, a) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn an_obstacle_turning_back_inside_a_step_is_met() {
        // A 0.5 m mover patrols (0, 0) -> (0, 1) at 1 m/s; over [0.9, 1.1] s
        // it goes up to (0, 1) and back to (0, 0.9). The robot stands at
        // (0, 1.95): 1.05 m away at both ends of the step, 0.95 m at the turn.
        let mover = Obstacle {
            position: Point::new(0.0, 0.0),
            radius: 0.5,
            motion: Motion::Patrol {
                a: Point::new(0.0, 0.0),
                b: Point::new(0.0, 1.0),
                speed: 1.0,
            },
        };
        let p = Point::new(0.0, 1.95);
        let (q0, q1) = (mover.position_at(0.9), mover.position_at(1.1));
        assert!(
            closest_approach(p, p, q0, q1) > 1.0,
            "one linear piece misses it"
        );
        assert!(disc_sweep_hits_obstacle(p, p, 0.9, 0.2, 0.5, &mover));
        assert!(!disc_sweep_hits_obstacle(p, p, 0.9, 0.2, 0.44, &mover));
    }

    /// A fast mover is cut into pieces of at most 5 mm of its motion: at
    /// 4 m/s over a 0.1 s step that is 64 pieces (the cap, 6.25 mm each),
    /// one of whose ends is the turn of a patrol 0.01875 s into the step.
    /// The robot stands 3 mm inside the contact distance of the turn's
    /// point; 24 or 25 pieces would pass 5 mm or more short of it.
    #[test]
    fn a_fast_mover_turning_inside_a_step_is_met_by_its_pieces() {
        let mover = Obstacle {
            position: Point::new(0.0, 0.0),
            radius: 0.5,
            motion: Motion::Patrol {
                a: Point::new(0.0, 0.0),
                b: Point::new(1.0, 0.0),
                speed: 4.0,
            },
        };
        let t0 = 0.25 - 0.01875;
        let near = Point::new(1.997, 0.0);
        assert!(disc_sweep_hits_obstacle(near, near, t0, 0.1, 0.5, &mover));
        let far = Point::new(2.003, 0.0);
        assert!(!disc_sweep_hits_obstacle(far, far, t0, 0.1, 0.5, &mover));
    }

    #[test]
    fn clearance_to_squares_and_the_outside() {
        let g = Grid::from_rows(&["....", ".#..", "...."]).unwrap();
        // Cell (1,1) spans world x [1,2], y [1,2] (3 rows, y up).
        let p = Point::new(3.0, 1.5);
        assert!((segment_clearance(&g, p, p, 10.0) - 1.0).abs() < 1e-12);
        let d = segment_clearance(&g, Point::new(0.5, 2.5), Point::new(3.5, 2.5), 10.0);
        assert!((d - 0.5).abs() < 1e-12, "{d}");
        // Passing exactly through the corner (2, 2).
        let d = segment_clearance(&g, Point::new(1.5, 2.5), Point::new(2.5, 1.5), 10.0);
        assert_eq!(d, 0.0);
        // Near the map edge.
        let p = Point::new(3.8, 0.5);
        assert!((segment_clearance(&g, p, p, 10.0) - 0.2).abs() < 1e-12);
        assert!(disc_sweep_hits_map(
            &g,
            Point::new(3.0, 0.3),
            Point::new(3.0, 0.7),
            0.31
        ));
        assert!(!disc_sweep_hits_map(
            &g,
            Point::new(3.0, 0.5),
            Point::new(3.5, 0.5),
            0.5
        ));
    }

    #[test]
    fn closest_approach_of_crossing_points() {
        let d = closest_approach(
            Point::new(0.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(1.0, -1.0),
        );
        assert!(d < 1e-12);
        let d = closest_approach(
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(5.0, 3.0),
            Point::new(5.0, 3.0),
        );
        assert!((d - 5.0).abs() < 1e-12);
    }

    #[test]
    fn a_segment_that_meets_a_square_only_in_its_middle_hits() {
        let g = Grid::from_rows(&[".....", "..#..", ".....", ".....", "....."]).unwrap();
        // The square spans x [2, 3], y [3, 4]; the segment y = 2.85 passes
        // 0.15 m below it, its ends 1.5 m and 0.5 m to the side.
        let (a, b) = (Point::new(0.5, 2.85), Point::new(3.5, 2.85));
        assert!(!disc_sweep_hits_map(&g, a, a, 0.2));
        assert!(!disc_sweep_hits_map(&g, b, b, 0.2));
        assert!(disc_sweep_hits_map(&g, a, b, 0.2));
        assert!(disc_sweep_hits_map(&g, b, a, 0.2), "either direction");
        assert!((segment_clearance(&g, a, b, 10.0) - 0.15).abs() < 1e-12);
        // 0.25 m below the square, a disc of radius 0.25 touches it: no hit.
        let (a, b) = (Point::new(0.5, 2.75), Point::new(3.5, 2.75));
        assert!(
            !disc_sweep_hits_map(&g, a, b, 0.25),
            "touching is not a hit"
        );
        assert!(disc_sweep_hits_map(&g, a, b, 0.2500001));
    }

    #[test]
    fn a_segment_that_meets_a_circle_only_in_its_middle_hits() {
        let rock = Obstacle {
            position: Point::new(2.0, 1.3),
            radius: 0.3,
            motion: Motion::Static,
        };
        let (a, b) = (Point::new(0.5, 0.85), Point::new(3.5, 0.85));
        assert!(!disc_sweep_hits_obstacle(a, a, 0.0, 1.0, 0.2, &rock));
        assert!(!disc_sweep_hits_obstacle(b, b, 0.0, 1.0, 0.2, &rock));
        assert!(disc_sweep_hits_obstacle(a, b, 0.0, 1.0, 0.2, &rock));
        assert!(disc_sweep_hits_obstacle(a, b, 0.0, 0.0, 0.2, &rock));
        // 0.45 m from the segment: a hit for reach 0.5, not for 0.45.
        assert!(!disc_sweep_hits_obstacle(a, b, 0.0, 1.0, 0.15, &rock));
        // Touching (centres exactly the sum of the radii apart) is not a hit.
        let o = Obstacle {
            position: Point::new(1.0, 0.0),
            radius: 0.5,
            motion: Motion::Static,
        };
        let p = Point::new(0.0, 0.0);
        assert!(!disc_sweep_hits_obstacle(p, p, 0.0, 0.1, 0.5, &o));
        assert!(disc_sweep_hits_obstacle(p, p, 0.0, 0.1, 0.5 + 1e-9, &o));
        // A mover that crosses the segment's middle half-way through the
        // step, 2 m away at both ends of it.
        let mover = Obstacle {
            position: Point::new(2.0, 2.85),
            radius: 0.1,
            motion: Motion::Patrol {
                a: Point::new(2.0, 2.85),
                b: Point::new(2.0, -1.15),
                speed: 4.0,
            },
        };
        assert!(disc_sweep_hits_obstacle(a, b, 0.0, 1.0, 0.2, &mover));
        assert!(
            !disc_sweep_hits_obstacle(a, a, 0.0, 1.0, 0.2, &mover),
            "standing still"
        );
        assert!(
            !disc_sweep_hits_obstacle(a, b, 0.25, 1.0, 0.2, &mover),
            "a quarter second later"
        );
    }

    #[test]
    fn closest_approach_is_taken_inside_the_interval() {
        // Parallel motion, same velocity: constant distance.
        let d = closest_approach(
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(0.0, 2.0),
            Point::new(1.0, 2.0),
        );
        assert!((d - 2.0).abs() < 1e-12);
        // The closest point would lie before s = 0: the distance at s = 0.
        let d = closest_approach(
            Point::new(1.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(0.0, 1.0),
            Point::new(0.0, 1.0),
        );
        assert!((d - 2f64.sqrt()).abs() < 1e-12, "{d}");
        // And after s = 1: the distance at s = 1.
        let d = closest_approach(
            Point::new(-2.0, 0.0),
            Point::new(-1.0, 0.0),
            Point::new(0.0, 1.0),
            Point::new(0.0, 1.0),
        );
        assert!((d - 2f64.sqrt()).abs() < 1e-12, "{d}");
        // Relative motion with both components (the squared length of the
        // relative velocity sums dx^2 and dy^2): q from (3, 1) to (-1, 5)
        // passes the still point (0, 0) closest at s = 1/4, at (2, 2).
        let o = Point::new(0.0, 0.0);
        let d = closest_approach(o, o, Point::new(3.0, 1.0), Point::new(-1.0, 5.0));
        assert!((d - 8f64.sqrt()).abs() < 1e-12, "{d}");
    }

    /// Each piece of a step starts at its own time: a mover coming at
    /// 1 m/s from 2 m away is not met in a step of 0.1 s, though it will
    /// be at the robot 2 s later, and is met in the step that brings it
    /// within reach.
    #[test]
    fn a_mover_is_met_in_the_step_it_arrives_not_before() {
        let mover = Obstacle {
            position: Point::new(-3.0, 0.0),
            radius: 0.2,
            motion: Motion::Patrol {
                a: Point::new(-3.0, 0.0),
                b: Point::new(3.0, 0.0),
                speed: 1.0,
            },
        };
        let p = Point::new(0.0, 0.0);
        assert!(!disc_sweep_hits_obstacle(p, p, 1.0, 0.1, 0.3, &mover));
        assert!(!disc_sweep_hits_obstacle(p, p, 2.3, 0.1, 0.3, &mover));
        assert!(disc_sweep_hits_obstacle(p, p, 2.45, 0.1, 0.3, &mover));
    }

    /// Touching a moving obstacle is not a collision either: a mover
    /// leaving the robot's side at the contact distance exactly.
    #[test]
    fn a_mover_that_only_touches_is_not_met() {
        let mover = Obstacle {
            position: Point::new(0.0, 0.5),
            radius: 0.2,
            motion: Motion::Patrol {
                a: Point::new(0.0, 0.5),
                b: Point::new(0.0, 5.0),
                speed: 1.0,
            },
        };
        assert_eq!(mover.position_at(0.0), Point::new(0.0, 0.5));
        let p = Point::new(0.0, 0.0);
        assert!(!disc_sweep_hits_obstacle(p, p, 0.0, 0.1, 0.3, &mover));
        assert!(disc_sweep_hits_obstacle(p, p, 0.0, 0.1, 0.3 + 1e-9, &mover));
    }

    /// A step longer than a second is cut by the mover's travel in it
    /// too: a mover patrolling 1 cm at 1 cm/s goes out and back in a step
    /// of 2 s (four pieces of 5 mm), and a robot 6 mm beyond the contact
    /// distance of the turn's start point (within it of the turn) is met;
    /// one piece from the start to the end, both at the start, misses it.
    #[test]
    fn a_slow_mover_turning_inside_a_long_step_is_met() {
        let mover = Obstacle {
            position: Point::new(0.0, 0.0),
            radius: 0.2,
            motion: Motion::Patrol {
                a: Point::new(0.0, 0.0),
                b: Point::new(0.0, 0.01),
                speed: 0.01,
            },
        };
        assert!(mover.position_at(1.0).distance(Point::new(0.0, 0.01)) < 1e-12);
        assert!(mover.position_at(2.0).distance(Point::new(0.0, 0.0)) < 1e-12);
        let p = Point::new(0.0, 0.506);
        let (q0, q1) = (mover.position_at(0.0), mover.position_at(2.0));
        assert!(closest_approach(p, p, q0, q1) > 0.5, "one piece misses it");
        assert!(disc_sweep_hits_obstacle(p, p, 0.0, 2.0, 0.3, &mover));
        assert!(!disc_sweep_hits_obstacle(p, p, 0.0, 2.0, 0.29, &mover));
    }

    /// The robot's sweep follows its segment along either axis against a
    /// slow mover 1.45 m ahead (0.5 m of contact distance): moving 1 m
    /// toward it meets it, moving 1 m away from it does not.
    #[test]
    fn the_sweep_against_a_mover_follows_the_robot_along_either_axis() {
        let o = Point::new(0.0, 0.0);
        for (ahead, side) in [
            (Point::new(0.0, 1.0), Point::new(1.0, 0.0)),
            (Point::new(1.0, 0.0), Point::new(0.0, 1.0)),
        ] {
            let at = Point::new(1.45 * ahead.x, 1.45 * ahead.y);
            let mover = Obstacle {
                position: at,
                radius: 0.2,
                motion: Motion::Patrol {
                    a: at,
                    b: Point::new(at.x + side.x, at.y + side.y),
                    speed: 0.1,
                },
            };
            let back = Point::new(-ahead.x, -ahead.y);
            assert!(
                disc_sweep_hits_obstacle(o, ahead, 0.0, 0.1, 0.3, &mover),
                "{ahead:?}"
            );
            assert!(
                !disc_sweep_hits_obstacle(o, back, 0.0, 0.1, 0.3, &mover),
                "{ahead:?}"
            );
        }
    }
}
