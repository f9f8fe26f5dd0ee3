//! Obstacles unknown to the map: circles, static or moving at constant speed
//! along a patrol (back and forth between two points) or a closed loop of
//! waypoints. Motion is a pure function of time, so every run is reproducible
//! and a trace can be checked against it.

use crate::grid::Point;

/// How an obstacle moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// It stays where it is.
    Static,
    /// Back and forth between `a` and `b` at `speed` m/s, starting at `a`.
    Patrol {
        /// Start of the patrol (the obstacle's position at t = 0).
        a: Point,
        /// The far end of the patrol.
        b: Point,
        /// Speed along the patrol, m/s.
        speed: f64,
    },
    /// Around the closed polygon `points[0] -> points[1] -> ... -> points[0]` at `speed` m/s.
    Loop {
        /// The loop's vertices; `points[0]` is the position at t = 0.
        points: Vec<Point>,
        /// Speed along the loop, m/s.
        speed: f64,
    },
}

/// A circular obstacle unknown to the robot's map.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Position at t = 0.
    pub position: Point,
    /// Radius in metres; 0 is a point obstacle.
    pub radius: f64,
    /// How it moves.
    pub motion: Motion,
}

impl Obstacle {
    /// A static circle.
    pub fn fixed(position: Point, radius: f64) -> Self {
        Obstacle {
            position,
            radius,
            motion: Motion::Static,
        }
    }

    /// True when the obstacle never moves.
    pub fn is_static(&self) -> bool {
        match &self.motion {
            Motion::Static => true,
            Motion::Patrol { speed, .. } | Motion::Loop { speed, .. } => *speed == 0.0,
        }
    }

    /// Position at time `t` (seconds, t >= 0).
    pub fn position_at(&self, t: f64) -> Point {
        let t = t.max(0.0);
        match &self.motion {
            Motion::Static => self.position,
            Motion::Patrol { a, b, speed } => {
                let len = a.distance(*b);
                if len == 0.0 || *speed == 0.0 {
                    return *a;
                }
                let s = (speed * t) % (2.0 * len);
                let along = if s <= len { s } else { 2.0 * len - s };
                lerp(*a, *b, along / len)
            }
            Motion::Loop { points, speed } => {
                let n = points.len();
                if n < 2 || *speed == 0.0 {
                    return points.first().copied().unwrap_or(self.position);
                }
                let perimeter: f64 = (0..n)
                    .map(|i| points[i].distance(points[(i + 1) % n]))
                    .sum();
                if perimeter == 0.0 {
                    return points[0];
                }
                let mut s = (speed * t) % perimeter;
                for i in 0..n {
                    let (p, q) = (points[i], points[(i + 1) % n]);
                    let l = p.distance(q);
                    if s <= l && l > 0.0 {
                        return lerp(p, q, s / l);
                    }
                    s -= l;
                }
                points[0]
            }
        }
    }

    /// Velocity at time `t` (m/s), zero for static obstacles.
    pub fn velocity_at(&self, t: f64) -> Point {
        let h = 1e-4;
        let p0 = self.position_at(t);
        let p1 = self.position_at(t + h);
        Point::new((p1.x - p0.x) / h, (p1.y - p0.y) / h)
    }
}

fn lerp(a: Point, b: Point, s: f64) -> Point {
    Point::new(a.x + (b.x - a.x) * s, a.y + (b.y - a.y) * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patrol_goes_back_and_forth() {
        let o = Obstacle {
            position: Point::new(0.0, 0.0),
            radius: 0.5,
            motion: Motion::Patrol {
                a: Point::new(0.0, 0.0),
                b: Point::new(0.0, 4.0),
                speed: 1.0,
            },
        };
        assert!((o.position_at(2.0).y - 2.0).abs() < 1e-12);
        assert!((o.position_at(4.0).y - 4.0).abs() < 1e-12);
        assert!((o.position_at(6.0).y - 2.0).abs() < 1e-12);
        assert!((o.position_at(8.0).y).abs() < 1e-12);
    }

    #[test]
    fn loop_goes_round() {
        let pts = vec![
            Point::new(0.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(2.0, 2.0),
        ];
        let o = Obstacle {
            position: pts[0],
            radius: 0.0,
            motion: Motion::Loop {
                points: pts,
                speed: 1.0,
            },
        };
        assert!(o.position_at(1.0).distance(Point::new(1.0, 0.0)) < 1e-12);
        assert!(o.position_at(3.0).distance(Point::new(2.0, 1.0)) < 1e-12);
        let perimeter = 4.0 + 8f64.sqrt();
        assert!(o.position_at(perimeter).distance(Point::new(0.0, 0.0)) < 1e-9);
    }
}
