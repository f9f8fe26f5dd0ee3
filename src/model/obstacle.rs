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
    /// Through timed keyframes: at `times[k]` seconds at `points[k]`,
    /// straight and at constant speed between two keyframes, standing at
    /// the last one after it. `times[0]` is 0 and the times increase
    /// strictly. Random waypoints, stop-and-go (a keyframe repeated) and
    /// reversing at random are written this way.
    Track {
        /// The keyframes' positions; `points[0]` is the position at t = 0.
        points: Vec<Point>,
        /// The keyframes' times, seconds.
        times: Vec<f64>,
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
            Motion::Track { .. } => self.max_speed() == 0.0,
        }
    }

    /// The fastest the obstacle ever moves, m/s.
    pub fn max_speed(&self) -> f64 {
        match &self.motion {
            Motion::Static => 0.0,
            Motion::Patrol { speed, .. } | Motion::Loop { speed, .. } => *speed,
            Motion::Track { points, times } => points
                .windows(2)
                .zip(times.windows(2))
                .map(|(p, t)| p[0].distance(p[1]) / (t[1] - t[0]))
                .fold(0.0, f64::max),
        }
    }

    /// The polyline the obstacle's centre sweeps: every position it ever
    /// takes lies on it (one point for a static obstacle; a loop is closed).
    pub fn sweep(&self) -> Vec<Point> {
        match &self.motion {
            Motion::Static => vec![self.position],
            Motion::Patrol { a, b, .. } => vec![*a, *b],
            Motion::Loop { points, .. } => {
                let mut out = points.clone();
                out.extend(points.first().copied());
                out
            }
            Motion::Track { points, .. } => points.clone(),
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
            Motion::Track { points, times } => {
                let Some(k) = times.iter().rposition(|&tk| tk <= t) else {
                    return points.first().copied().unwrap_or(self.position);
                };
                if k + 1 >= points.len() {
                    return points[k];
                }
                let span = times[k + 1] - times[k];
                lerp(points[k], points[k + 1], (t - times[k]) / span)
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

    #[test]
    fn a_track_passes_its_keyframes_and_stands_after_the_last() {
        let o = Obstacle {
            position: Point::new(0.0, 0.0),
            radius: 0.2,
            motion: Motion::Track {
                points: vec![
                    Point::new(0.0, 0.0),
                    Point::new(2.0, 0.0),
                    Point::new(2.0, 0.0),
                    Point::new(0.0, 0.0),
                ],
                times: vec![0.0, 2.0, 5.0, 6.0],
            },
        };
        assert!(o.position_at(1.0).distance(Point::new(1.0, 0.0)) < 1e-12);
        // Stopped from 2 s to 5 s, then back twice as fast.
        assert!(o.position_at(4.0).distance(Point::new(2.0, 0.0)) < 1e-12);
        assert!(o.position_at(5.5).distance(Point::new(1.0, 0.0)) < 1e-12);
        assert!(o.position_at(60.0).distance(Point::new(0.0, 0.0)) < 1e-12);
        assert_eq!(o.max_speed(), 2.0);
        assert!(!o.is_static());
        assert_eq!(o.sweep().len(), 4);
    }
}
