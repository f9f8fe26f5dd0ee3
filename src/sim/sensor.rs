//! Sensing behind a trait: what the robot perceives of the world each
//! control cycle. [`ExactSensor`] is the simulator's exact sensing
//! ([`Simulator::sense`]: every unknown circle and cell within R_s, exact
//! positions and velocities, no noise, no delay); [`LidarSensor`] is the
//! simulated lidar and its tracker (docs/perception.md). The navigator's
//! cycle calls either the same way; [`sensor_for`] picks the one of the
//! scenario's `[sensing] model`.

use super::{Perception, Simulator};
use crate::grid::{Cell, Grid, Point};
use crate::model::SensedObstacle;
use crate::perception::LidarParams;
use crate::perception::lidar::{Lidar, Return};
use crate::perception::metrics::PerceptionStep;
use crate::perception::tracking::{Cluster, MultiTracker, TrackerParams, cluster};
use crate::scenario::Scenario;

/// A sensor: the perception of `world` at its present time and state.
/// A sensor may keep state between calls (a tracker does).
pub trait Sensor {
    /// Its name, for records and messages.
    fn name(&self) -> &'static str;

    /// What the robot senses now.
    fn sense(&mut self, world: &Simulator) -> Perception;

    /// The record of what it perceived, one entry per call (empty for a
    /// sensor that keeps none, as the exact one).
    fn take_record(&mut self) -> Vec<PerceptionStep> {
        Vec::new()
    }
}

/// The exact sensor of the paper's setting ([`Simulator::sense`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct ExactSensor;

impl Sensor for ExactSensor {
    fn name(&self) -> &'static str {
        "exact"
    }

    fn sense(&mut self, world: &Simulator) -> Perception {
        world.sense()
    }
}

/// The sensor of `scenario`'s `[sensing] model` for an episode with seed
/// `seed` (the lidar's noise stream is [`crate::rng::LIDAR_STREAM`] under it).
pub fn sensor_for(scenario: &Scenario, seed: u64) -> Box<dyn Sensor> {
    match LidarParams::from_spec(&scenario.spec.sensing) {
        Ok(Some(params)) => Box::new(LidarSensor::new(scenario, params, seed)),
        // A scenario is validated on loading: an error cannot reach here,
        // and the exact sensor is the default.
        _ => Box::new(ExactSensor),
    }
}

/// The simulated lidar and the pipeline from its scans to the robot's
/// beliefs:
///
/// 1. a scan is due every `1 / rate_hz` seconds (at most one per control
///    cycle); between scans the tracks are predicted to the present;
/// 2. a return is explained by the robot's map when its point lies within
///    three noise deviations at its range (at least 1 cm, at most half a
///    cell) of a blocked square of that map or of the map's outside;
/// 3. the other returns are clustered; a cluster wider than two maximum
///    radii is structure, and so is one that touches a sensed cell where a
///    track has stood still: the cells at its points (pushed in along the
///    ray as above) that are free on the map become sensed cells
///    ([`Perception::cells`], and explained from then on); the others are
///    circle-fitted and tracked ([`MultiTracker`]);
/// 4. the confirmed tracks whose grown disc (radius plus two position
///    deviations) comes within R_s are [`Perception::obstacles`], with
///    their estimated velocity; [`Perception::tracks`] has every
///    confirmed track and [`Perception::free`] the cells the scan's rays
///    crossed.
#[derive(Debug, Clone)]
pub struct LidarSensor {
    lidar: Lidar,
    tracker: MultiTracker,
    /// The robot's map as the sensor knows it: the known cells and those
    /// it has sensed.
    known: Grid,
    sensed: Vec<Cell>,
    /// Per cell of `known`, whether it is in `sensed`.
    sensed_mask: Vec<bool>,
    scans: u64,
    record: Vec<PerceptionStep>,
}

impl LidarSensor {
    /// The lidar of `scenario` with `params`, its noise seeded from `seed`.
    pub fn new(scenario: &Scenario, params: LidarParams, seed: u64) -> Self {
        LidarSensor {
            lidar: Lidar::new(
                params,
                crate::rng::stream_rng(seed, crate::rng::LIDAR_STREAM),
            ),
            tracker: MultiTracker::new(TrackerParams {
                range_noise: (params.noise_std, params.noise_rel),
                ..TrackerParams::default()
            }),
            known: scenario.known.clone(),
            sensed: Vec::new(),
            sensed_mask: vec![false; scenario.known.width() * scenario.known.height()],
            scans: 0,
            record: Vec::new(),
        }
    }

    /// Its parameters.
    pub fn params(&self) -> &LidarParams {
        &self.lidar.params
    }

    /// Whether `p` lies within `tol` of a blocked closed square of the
    /// sensor's map or of the map's outside.
    fn near_blocked(&self, p: Point, tol: f64) -> bool {
        let g = &self.known;
        let (gx, gy) = g.world_to_grid(p);
        let t = tol / g.resolution();
        if gx - t < 0.0 || gy - t < 0.0 || gx + t > g.width() as f64 || gy + t > g.height() as f64 {
            return true;
        }
        let (x0, x1) = ((gx - t).floor() as i32, (gx + t).floor() as i32);
        let (y0, y1) = ((gy - t).floor() as i32, (gy + t).floor() as i32);
        (y0..=y1).any(|y| {
            (x0..=x1).any(|x| {
                let c = Cell { x, y };
                if !g.contains(c) || !g.is_blocked(c) {
                    return false;
                }
                let dx = (f64::from(x) - gx).max(gx - f64::from(x + 1)).max(0.0);
                let dy = (f64::from(y) - gy).max(gy - f64::from(y + 1)).max(0.0);
                dx.hypot(dy) <= t
            })
        })
    }

    /// Whether a cluster no wider than an object is the rest of sensed
    /// structure: a return's cell (pushed in along its ray) is a sensed
    /// cell or one of the eight around one, and every return lies within
    /// [`STANDING_SPREAD`] of one of the `standing` tracks' discs
    /// ([`MultiTracker::standing`]). A piece of an unknown wall seen apart
    /// from the rest (past an occluding corner, or beyond a gap in the
    /// returns) is then mapped with it instead of tracked as a circle,
    /// which leaves a square's corners outside; a mover passing the wall
    /// is not mapped.
    fn joins_structure(&self, c: &Cluster, standing: &[(Point, f64)]) -> bool {
        !standing.is_empty()
            && c.returns
                .iter()
                .any(|r| self.next_to_sensed(self.beyond(r)))
            && c.returns.iter().all(|r| {
                standing
                    .iter()
                    .any(|&(at, radius)| at.distance(r.point) <= radius + STANDING_SPREAD)
            })
    }

    /// Whether the cell at `p` is a sensed cell or touches one (of the
    /// eight around it).
    fn next_to_sensed(&self, p: Point) -> bool {
        let Some(c) = self.known.world_to_cell(p) else {
            return false;
        };
        (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let n = Cell {
                    x: c.x + dx,
                    y: c.y + dy,
                };
                self.known.contains(n) && self.sensed_mask[self.known.index(n)]
            })
        })
    }

    /// The tolerance of a return's test against the map: three noise
    /// deviations at its range (at least 1 cm, at most half a cell).
    fn tolerance(&self, r: &Return) -> f64 {
        (3.0 * self.lidar.params.sigma(r.range)).clamp(0.01, 0.5 * self.known.resolution())
    }

    /// The point `r.point` pushed along its ray by two noise deviations, at
    /// most half a cell.
    fn beyond(&self, r: &Return) -> Point {
        let d = (2.0 * self.lidar.params.sigma(r.range)).min(0.45 * self.known.resolution());
        Point::new(r.point.x + d * r.angle.cos(), r.point.y + d * r.angle.sin())
    }

    /// One scan at the world's present and its processing; the scan's
    /// points and free cells.
    fn scan(&mut self, world: &Simulator) -> (Vec<[f64; 2]>, Vec<Cell>) {
        let scenario = world.scenario();
        let t = world.time();
        let s = world.state();
        let discs = crate::perception::lidar::discs_at(
            &scenario.obstacles,
            t,
            self.lidar.params.point_radius,
        );
        let scan = self
            .lidar
            .scan(&scenario.truth, &discs, s.position(), s.theta);
        let unexplained: Vec<Return> = scan
            .returns
            .iter()
            .filter(|r| !self.near_blocked(r.point, self.tolerance(r)))
            .copied()
            .collect();
        let params = self.lidar.params;
        let tp = self.tracker.params;
        let clusters = cluster(
            &unexplained,
            &scan.returns,
            params.full_circle(),
            tp.gap,
            |r| params.sigma(r),
            params.range_max,
        );
        // The tracks a cluster next to sensed structure may stand on
        // (none can while nothing is sensed).
        let standing = if self.sensed.is_empty() {
            Vec::new()
        } else {
            self.tracker.standing(STANDING_SCANS, STANDING_SPREAD)
        };
        let (objects, structure): (Vec<_>, Vec<_>) = clusters.into_iter().partition(|c| {
            c.returns
                .first()
                .zip(c.returns.last())
                .is_some_and(|(a, b)| a.point.distance(b.point) <= 2.0 * tp.max_radius)
                && !self.joins_structure(c, &standing)
        });
        for c in &structure {
            for r in &c.returns {
                if let Some(cell) = self.known.world_to_cell(self.beyond(r))
                    && self.known.is_free(cell)
                {
                    self.known.set_blocked(cell, true);
                    self.sensed.push(cell);
                    let k = self.known.index(cell);
                    self.sensed_mask[k] = true;
                }
            }
        }
        let spacing = if params.full_circle() {
            params.fov_deg.to_radians() / params.beams as f64
        } else {
            params.fov_deg.to_radians() / (params.beams.max(2) - 1) as f64
        };
        self.tracker.update(t, s.position(), spacing, &objects);
        let points = scan
            .returns
            .iter()
            .map(|r| [round3(r.point.x), round3(r.point.y)])
            .collect();
        (points, scan.free)
    }
}

/// The updates a track must have stood for (0.8 s at 5 Hz) before a
/// cluster on it joins sensed structure: a mover at 0.2 m/s covers 0.16 m
/// in that time.
const STANDING_SCANS: usize = 5;

/// How far from their mean those updates may lie, metres; the most a
/// standing track's estimated speed may be, metres per second; and how far
/// outside its disc a return of the cluster may lie, metres.
const STANDING_SPREAD: f64 = 0.15;

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

impl Sensor for LidarSensor {
    fn name(&self) -> &'static str {
        "lidar"
    }

    fn sense(&mut self, world: &Simulator) -> Perception {
        let t = world.time();
        let rate = self.lidar.params.rate_hz;
        // Scan k is due at k / rate; at most one per call.
        let due = self.scans as f64 / rate <= t + 1e-9;
        let (points, free) = if due {
            let out = self.scan(world);
            while self.scans as f64 / rate <= t + 1e-9 {
                self.scans += 1;
            }
            out
        } else {
            (Vec::new(), Vec::new())
        };
        let tracks = self.tracker.estimates(t);
        let range = world.scenario().spec.sensing.range;
        let p = world.state().position();
        let obstacles = tracks
            .iter()
            .filter_map(|e| {
                let c = Point::new(e.position[0], e.position[1]);
                let radius = e.radius + 2.0 * e.sigma();
                (c.distance(p) - radius <= range).then_some(SensedObstacle {
                    position: c,
                    radius,
                    velocity: Point::new(e.velocity[0], e.velocity[1]),
                })
            })
            .collect();
        let cells = super::cells_within(&self.sensed, &self.known, p, range);
        self.record.push(PerceptionStep {
            t,
            tracks: tracks.clone(),
            scan: points,
        });
        Perception {
            obstacles,
            cells,
            free,
            tracks,
        }
    }

    fn take_record(&mut self) -> Vec<PerceptionStep> {
        std::mem::take(&mut self.record)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Mode;
    use crate::scenario::parse_scenario;
    use std::path::Path;

    /// What `sensor` reports at the last of `calls` calls in `sc`, the
    /// robot standing (a control period between calls).
    fn sense_standing(sensor: &mut dyn Sensor, sc: &Scenario, calls: usize) -> Perception {
        let mut sim = Simulator::new(sc);
        let mut last = Perception::default();
        for _ in 0..calls {
            last = sensor.sense(&sim);
            sim.step((0.0, 0.0), Mode::Track);
        }
        last
    }

    /// The sensor of `sc` (seed 1) after twelve calls with the robot
    /// standing, and what it reported at the last.
    fn twelve_calls(sc: &Scenario) -> (Box<dyn Sensor>, Perception) {
        let mut sensor = sensor_for(sc, 1);
        let last = sense_standing(sensor.as_mut(), sc, 12);
        (sensor, last)
    }

    /// A 14 x 8 room, the robot at rest at (2, 4), one mover of radius 0.4
    /// patrolling x = 6 between y = 1.5 and y = 6.5; `sensing` is the
    /// `[sensing]` section.
    fn room(sensing: &str) -> Scenario {
        let rows: Vec<String> = (0..8).map(|_| "\"..............\"".to_string()).collect();
        let text = format!(
            "[map]\nrows = [{}]\n\n[robot]\nradius = 0.3\nstart = [2.0, 4.0]\n\n\
             [goal]\nposition = [12.5, 4.0]\n\n[sensing]\n{sensing}\n\n\
             [[obstacles]]\nposition = [6.0, 1.5]\npatrol = [6.0, 6.5]\nradius = 0.4\nspeed = 0.5\n",
            rows.join(", ")
        );
        parse_scenario(&text, Path::new("room.toml"), Path::new("."), "room").expect("room loads")
    }

    const QUIET: &str = "range = 6.0\nmodel = \"lidar\"\nnoise_rel = 0.0\nrange_max = 8.0";

    #[test]
    fn the_lidar_scans_at_its_rate_and_reports_the_tracked_mover() {
        let sc = room(QUIET);
        let (mut sensor, last) = twelve_calls(&sc);
        assert_eq!(sensor.name(), "lidar");
        let record = sensor.take_record();
        assert_eq!(record.len(), 12);
        assert!(sensor.take_record().is_empty(), "the record is taken");
        // 5 Hz with dt = 0.1: a scan every other call, from t = 0.
        for (k, s) in record.iter().enumerate() {
            assert_eq!(s.scan.is_empty(), k % 2 == 1, "call {k} at t = {}", s.t);
            assert!((s.t - 0.1 * k as f64).abs() < 1e-9);
        }
        // The mover is tracked and reported within R_s at about its true
        // place, grown by its uncertainty.
        assert!(!record[11].tracks.is_empty());
        assert_eq!(last.obstacles.len(), 1, "{last:?}");
        assert_eq!(last.tracks.len(), 1);
        let o = &last.obstacles[0];
        let truth = sc.obstacles[0].position_at(1.1);
        assert!(o.position.distance(truth) < 0.3, "{o:?} vs {truth:?}");
        assert!(o.radius >= 0.35 && o.radius < 0.8, "{o:?}");
        assert!(last.cells.is_empty(), "no structure off the map");
        // The scan's points, rounded to the millimetre, lie in the room.
        assert!(record[0].scan.windows(2).any(|w| w[0] != w[1]));
        for &[x, y] in &record[0].scan {
            assert!(
                (-0.1..=14.1).contains(&x) && (-0.1..=8.1).contains(&y),
                "({x}, {y})"
            );
            assert!((x * 1000.0 - (x * 1000.0).round()).abs() < 1e-6, "{x}");
        }
    }

    #[test]
    fn a_mover_beyond_the_sensing_range_is_tracked_but_not_reported() {
        let sc = room("range = 1.5\nmodel = \"lidar\"\nnoise_rel = 0.0\nrange_max = 8.0");
        let (_, last) = twelve_calls(&sc);
        assert_eq!(last.tracks.len(), 1);
        assert!(last.obstacles.is_empty(), "{last:?}");
    }

    /// A track is reported when its grown disc comes within R_s, though
    /// its centre lies beyond.
    #[test]
    fn a_mover_whose_disc_reaches_into_the_sensing_range_is_reported() {
        let sc = room("range = 4.2\nmodel = \"lidar\"\nnoise_rel = 0.0\nrange_max = 8.0");
        let (_, last) = twelve_calls(&sc);
        assert_eq!(last.obstacles.len(), 1, "{last:?}");
        let o = &last.obstacles[0];
        let d = o.position.distance(sc.start());
        assert!(d > 4.2 && d - o.radius <= 4.2, "{d} {o:?}");
    }

    #[test]
    fn the_exact_sensor_is_the_default_and_keeps_no_record() {
        let sc = room("range = 6.0");
        let mut sensor = sensor_for(&sc, 1);
        assert_eq!(sensor.name(), "exact");
        let sim = Simulator::new(&sc);
        let p = sensor.sense(&sim);
        assert_eq!(p.obstacles.len(), 1);
        assert!(sensor.take_record().is_empty());
    }

    /// What stands in front of the unknown wall of [`wall_scene`].
    #[derive(Clone, Copy, PartialEq)]
    enum Front {
        Nothing,
        /// An unknown cell at x = 4.5-5.0 m, y = 3.0-3.5 m.
        Piece,
        /// A mover of radius 0.2 patrolling x = 4.75 m, y = 2.0-4.5 m.
        Mover,
    }

    /// A 16 x 12 map of 0.5 m cells: an unknown wall along x = 5.0-5.5 m,
    /// the whole height, with `front` before it; the robot at rest at
    /// (3, 3.25) facing the wall.
    fn wall_scene(front: Front) -> Scenario {
        let rows: Vec<String> = (0..12)
            .map(|r| {
                let at = if front == Front::Piece && r == 5 {
                    "X"
                } else {
                    "."
                };
                format!("\".........{at}X.....\"")
            })
            .collect();
        let mover = if front == Front::Mover {
            "[[obstacles]]\nposition = [4.75, 2.0]\npatrol = [4.75, 4.5]\nradius = 0.2\nspeed = 0.5\n"
        } else {
            ""
        };
        let text = format!(
            "[map]\nresolution = 0.5\nrows = [{}]\n\n[robot]\nradius = 0.2\nstart = [3.0, 3.25]\n\n\
             [goal]\nposition = [7.5, 3.25]\n\n[sensing]\nrange = 6.0\nmodel = \"lidar\"\n\
             noise_rel = 0.0\n\n{mover}",
            rows.join(", ")
        );
        parse_scenario(&text, Path::new("wall.toml"), Path::new("."), "wall").unwrap()
    }

    /// The cells the lidar has sensed and the confirmed tracks after 2 s
    /// at rest in `sc`.
    fn sensed_after_2_s(sc: &Scenario) -> (Vec<Cell>, usize) {
        let params = LidarParams::from_spec(&sc.spec.sensing).unwrap().unwrap();
        let mut sensor = LidarSensor::new(sc, params, 1);
        let last = sense_standing(&mut sensor, sc, 20);
        (sensor.sensed.clone(), last.tracks.len())
    }

    #[test]
    fn a_piece_of_sensed_structure_is_mapped_with_it_and_a_mover_beside_it_is_not() {
        let (wall, tracks) = sensed_after_2_s(&wall_scene(Front::Nothing));
        assert!(wall.iter().filter(|c| c.x == 10).count() >= 10, "{wall:?}");
        assert_eq!(tracks, 0);
        let sc = wall_scene(Front::Piece);
        let piece = sc.truth.world_to_cell(Point::new(4.75, 3.25)).unwrap();
        assert!(sc.truth.is_blocked(piece) && sc.known.is_free(piece));
        assert!(!wall.contains(&piece));
        // The wall beside the piece is wider than an object: structure at
        // once. The piece alone is object-sized; it stands next to the
        // sensed wall, so once it has stood for its scans it is mapped too
        // and its track ends.
        let (sensed, tracks) = sensed_after_2_s(&sc);
        assert!(sensed.contains(&piece), "{sensed:?}");
        assert_eq!(tracks, 0);
        // A mover patrolling in front of the wall as close: tracked, and
        // none of the cells its disc crosses in the 2 s (y 1.8-3.15 m)
        // mapped, beyond those the wall's own noisy returns map without it.
        let (sensed, tracks) = sensed_after_2_s(&wall_scene(Front::Mover));
        assert!(tracks >= 1);
        let crossed = |c: &&Cell| c.x == piece.x && (3..=6).contains(&c.y);
        let extra: Vec<&Cell> = sensed
            .iter()
            .filter(crossed)
            .filter(|c| !wall.contains(c))
            .collect();
        assert!(extra.is_empty(), "{extra:?} of {sensed:?}");
    }

    /// A 10 x 6 map of 0.5 m cells with the cell (6, 1) blocked, and its
    /// lidar with range noise `noise_std` (m).
    fn half_metre_lidar(noise_std: f64) -> LidarSensor {
        let text = "[map]\nresolution = 0.5\nrows = [\"..........\", \"......#...\", \"..........\", \
                    \"..........\", \"..........\", \"..........\"]\n\n[robot]\nradius = 0.2\n\
                    start = [1.0, 1.0]\n\n[goal]\nposition = [4.0, 1.0]\n\n[sensing]\n\
                    range = 2.0\nmodel = \"lidar\"\nnoise_rel = 0.0\n";
        let sc = parse_scenario(text, Path::new("half.toml"), Path::new("."), "half").unwrap();
        let mut params = LidarParams::from_spec(&sc.spec.sensing).unwrap().unwrap();
        params.noise_std = noise_std;
        LidarSensor::new(&sc, params, 1)
    }

    /// The map test is in metres on a map of 0.5 m cells, on either side
    /// of a blocked square.
    #[test]
    fn near_blocked_measures_metres_from_the_blocked_square() {
        let s = half_metre_lidar(0.01);
        let at = |gx: f64, gy: f64| s.known.grid_to_world(gx, gy);
        // 0.5 cells = 0.25 m from the square's right and left sides
        assert!(s.near_blocked(at(7.5, 1.5), 0.3));
        assert!(s.near_blocked(at(5.5, 1.5), 0.3));
        assert!(!s.near_blocked(at(7.5, 1.5), 0.2));
        assert!(!s.near_blocked(at(5.5, 1.5), 0.2));
        // 0.7 cells = 0.35 m away, and a point in the open
        assert!(!s.near_blocked(at(7.7, 1.5), 0.3));
        assert!(!s.near_blocked(at(3.5, 3.5), 0.3));
        // within the tolerance of the map's outside
        assert!(s.near_blocked(at(0.4, 3.5), 0.3));
    }

    /// The tolerance and the push along the ray stay within a fraction of
    /// a cell (0.5 and 0.45 of 0.5 m) for a noisy lidar, and follow its
    /// noise for a quiet one.
    #[test]
    fn tolerance_and_push_are_bounded_by_the_cell() {
        let ray = |angle: f64| Return {
            beam: 0,
            angle,
            range: 2.0,
            point: Point::new(1.0, 1.0),
        };
        let noisy = half_metre_lidar(1.0);
        assert!((noisy.tolerance(&ray(0.0)) - 0.25).abs() < 1e-12);
        let quiet = half_metre_lidar(0.02);
        assert!((quiet.tolerance(&ray(0.0)) - 0.06).abs() < 1e-12);
        let third = std::f64::consts::FRAC_PI_3;
        for (s, d) in [(&noisy, 0.225), (&quiet, 0.04)] {
            let b = s.beyond(&ray(third));
            assert!((b.x - (1.0 + 0.5 * d)).abs() < 1e-12, "{b:?}");
            assert!((b.y - (1.0 + 0.75f64.sqrt() * d)).abs() < 1e-12, "{b:?}");
        }
    }

    /// A lidar of 270 degrees (271 beams, one a degree, its ends included)
    /// fits the mover with its own beam spacing: tracked and reported at
    /// about its true place and size, as with the full circle.
    #[test]
    fn a_lidar_short_of_the_full_circle_fits_the_mover_with_its_beam_spacing() {
        let sc = room(&format!("{QUIET}\nfov_deg = 270.0\nbeams = 271"));
        let (_, last) = twelve_calls(&sc);
        assert_eq!(last.obstacles.len(), 1, "{last:?}");
        let o = &last.obstacles[0];
        let truth = sc.obstacles[0].position_at(1.1);
        assert!(o.position.distance(truth) < 0.3, "{o:?} vs {truth:?}");
        assert!(o.radius >= 0.35 && o.radius < 0.8, "{o:?}");
    }

    /// A point is next to the sensed structure when its cell or one of the
    /// eight around it is sensed, and not two cells away.
    #[test]
    fn next_to_sensed_is_the_cell_and_its_eight_neighbours() {
        let mut s = half_metre_lidar(0.01);
        let sensed = Cell::new(5, 3);
        let k = s.known.index(sensed);
        s.sensed_mask[k] = true;
        for y in 0..6 {
            for x in 0..10 {
                let p = s
                    .known
                    .grid_to_world(f64::from(x) + 0.5, f64::from(y) + 0.5);
                assert_eq!(s.known.world_to_cell(p), Some(Cell::new(x, y)));
                let near = (x - sensed.x).abs() <= 1 && (y - sensed.y).abs() <= 1;
                assert_eq!(s.next_to_sensed(p), near, "({x}, {y})");
            }
        }
    }

    /// A noiseless lidar of 270 or 180 degrees with a beam a degree (its
    /// ends included) casts a subset of the full circle's 360 beams and
    /// tells the tracker the same spacing, one degree: the mover in front
    /// is tracked as the full circle tracks it, to rounding (a spacing of
    /// `fov / (beams + 1)` moves the track by 3e-4 m).
    #[test]
    fn a_lidar_short_of_the_full_circle_tracks_as_the_full_circle_with_its_spacing() {
        let quiet =
            "range = 6.0\nmodel = \"lidar\"\nnoise_rel = 0.0\nnoise_std = 0.0\nrange_max = 8.0";
        let (_, full) = twelve_calls(&room(quiet));
        assert_eq!(full.tracks.len(), 1, "{full:?}");
        let f = &full.tracks[0];
        for fov in [
            "fov_deg = 270.0\nbeams = 271",
            "fov_deg = 180.0\nbeams = 181",
        ] {
            let (_, part) = twelve_calls(&room(&format!("{quiet}\n{fov}")));
            assert_eq!(part.tracks.len(), 1, "{fov}: {part:?}");
            let t = &part.tracks[0];
            let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
            assert!(
                near(t.position[0], f.position[0])
                    && near(t.position[1], f.position[1])
                    && near(t.radius, f.radius)
                    && near(t.velocity[0], f.velocity[0])
                    && near(t.velocity[1], f.velocity[1]),
                "{fov}: {t:?} vs {f:?}"
            );
        }
    }

    /// Within the tolerance of the map's outside on every side of the map
    /// (10 x 6 cells of 0.5 m; 0.3 m is 0.6 cells), and not beyond it.
    #[test]
    fn near_blocked_counts_every_side_of_the_outside() {
        let s = half_metre_lidar(0.01);
        let at = |gx: f64, gy: f64| s.known.grid_to_world(gx, gy);
        for (near, far) in [
            ((0.5, 3.5), (0.7, 3.5)),
            ((9.5, 3.5), (9.3, 3.5)),
            ((3.5, 0.5), (3.5, 0.7)),
            ((3.5, 5.5), (3.5, 5.3)),
        ] {
            assert!(s.near_blocked(at(near.0, near.1), 0.3), "{near:?}");
            assert!(!s.near_blocked(at(far.0, far.1), 0.3), "{far:?}");
        }
    }

    /// The map's outside counts when it is closer than the tolerance, on
    /// every side alike: half a cell (0.25 m) from the edge is not within
    /// 0.25 m of it, and is within a nanometre more.
    #[test]
    fn the_outside_counts_only_closer_than_the_tolerance_on_every_side() {
        let s = half_metre_lidar(0.01);
        let at = |gx: f64, gy: f64| s.known.grid_to_world(gx, gy);
        for (gx, gy) in [(0.5, 3.5), (9.5, 3.5), (3.5, 0.5), (3.5, 5.5)] {
            assert!(!s.near_blocked(at(gx, gy), 0.25), "({gx}, {gy})");
            assert!(s.near_blocked(at(gx, gy), 0.25 + 1e-9), "({gx}, {gy})");
        }
    }

    /// A scan's points are recorded to the nearest millimetre.
    #[test]
    fn scan_points_round_to_the_millimetre() {
        assert_eq!(round3(1.23456), 1.235);
        assert_eq!(round3(12.0004), 12.0);
        assert_eq!(round3(-3.2104), -3.21);
        assert_eq!(round3(0.0), 0.0);
    }
}
