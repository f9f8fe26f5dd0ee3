//! Narrow passages on the route and the movers in them (beyond the paper;
//! the default navigator's layer, docs/navigator.md "Passages").
//!
//! A **passage** is a stretch of the route's smooth reference whose
//! clearance (to the robot's map, with its beliefs) is below two robot radii
//! plus [`PassageParams::margin`]: a door, an aisle, a corridor where a
//! mover the robot's size cannot pass beside the robot. Its **zone** is the
//! stretch extended by [`PassageParams::extension`] at both ends.
//!
//! Before the robot enters a passage whose entry is at most
//! [`PassageParams::lookahead`] ahead, the layer asks whether a sensed mover
//! is in the zone now, or will be while the robot crosses it: each mover is
//! predicted at its present velocity over the crossing window (what is
//! left to the zone's far end at [`PassageParams::crossing_speed`] times
//! the top speed). A mover in the zone moving away still counts: movers
//! turn back (patrols, random reversals). While the passage is occupied the
//! robot **holds**: its speed along the route is capped so that it stops at
//! the wait point, a robot radius and 0.1 m before the zone; a mover coming
//! out of the passage toward the waiting robot is left to the yielding rule
//! and the local planner, as any other. After [`PassageParams::max_wait`]
//! seconds of holding the layer asks the global planner for a route with
//! the passage closed, and takes it when it is at most
//! [`PassageParams::detour`] times what is left of the route in force.
//! Once the robot is inside a passage it is committed to it.

use serde::{Deserialize, Serialize};

use crate::grid::distance::DistanceField;
use crate::grid::{Grid, Point};
use crate::local::Reference;
use crate::model::SensedObstacle;

pub use crate::scenario::nav::PassageParams;

/// Spacing of the samples along the reference, metres.
const STEP: f64 = 0.1;
/// Time step of the movers' predictions, seconds.
const PREDICT_STEP: f64 = 0.2;
/// Longest crossing window predicted, seconds.
const MAX_WINDOW: f64 = 20.0;
/// Clearance kept between the robot disc and a mover beyond their radii
/// when the zone is checked, and between the waiting robot and the zone,
/// metres.
const GAP: f64 = 0.1;
/// Passages closer together than this along the route are one, metres.
const JOIN: f64 = 0.5;

/// A narrow stretch of the reference, by arc length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passage {
    /// Arc length where the stretch starts, metres.
    pub s_in: f64,
    /// Arc length where it ends, metres.
    pub s_out: f64,
}

/// The passages of `reference`: where the clearance in `field` is below
/// `2 radius + margin`, joined when less than 0.5 m apart.
pub fn find(
    reference: &Reference,
    field: &DistanceField,
    radius: f64,
    params: &PassageParams,
) -> Vec<Passage> {
    let mut out: Vec<Passage> = Vec::new();
    if reference.is_empty() {
        return out;
    }
    let narrow = 2.0 * radius + params.margin;
    let length = reference.length();
    let n = (length / STEP).ceil() as usize;
    let mut open: Option<f64> = None;
    for i in 0..=n {
        let s = (i as f64 * STEP).min(length);
        let tight = field.clearance_exact(reference.point_at(s)) < narrow;
        match (tight, open) {
            (true, None) => open = Some(s),
            (false, Some(s_in)) => {
                push(&mut out, s_in, s);
                open = None;
            }
            _ => {}
        }
    }
    if let Some(s_in) = open {
        push(&mut out, s_in, length);
    }
    out
}

fn push(out: &mut Vec<Passage>, s_in: f64, s_out: f64) {
    match out.last_mut() {
        Some(last) if s_in - last.s_out < JOIN => last.s_out = s_out,
        _ => out.push(Passage { s_in, s_out }),
    }
}

/// Why the robot holds: the passage and since when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// The passage held before.
    pub passage: Passage,
    /// Simulation time the hold began, seconds.
    pub since: f64,
    /// When a route round the passage was last sought (or the hold began).
    pub asked: f64,
    /// Holding or backing out.
    pub kind: WaitKind,
}

/// What the robot did for a passage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaitKind {
    /// Held before the passage.
    Hold,
    /// Backed out of it, a mover coming toward it inside.
    BackOut,
}

/// A hold or a back-out as it ran (`passage_waits` in `run.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PassageWait {
    /// Holding before the passage or backing out of it.
    pub kind: WaitKind,
    /// Simulation time the hold began, seconds.
    pub t: f64,
    /// Seconds it lasted.
    pub duration: f64,
    /// The passage's entry and exit on the route, world metres.
    pub entry: [f64; 2],
    /// See `entry`.
    pub exit: [f64; 2],
    /// Whether a route round the passage was taken to end it.
    pub detour: bool,
}

/// The passage layer's state in an episode: the passages of the route in
/// force, the hold running and the holds run.
#[derive(Debug, Clone, Default)]
pub struct Passages {
    params: PassageParams,
    passages: Vec<Passage>,
    hold: Option<Hold>,
    /// The holds run so far.
    pub waits: Vec<PassageWait>,
}

/// What the robot sees of its route this cycle.
#[derive(Debug, Clone, Copy)]
pub struct View<'a> {
    /// The route's smooth reference.
    pub reference: &'a Reference,
    /// The robot's arc length on it.
    pub s: f64,
    /// The robot's radius and top speed.
    pub radius: f64,
    /// See `radius`.
    pub max_speed: f64,
    /// Its braking deceleration, m/s^2.
    pub brake: f64,
    /// The sensing range in effect, metres.
    pub range: f64,
    /// Simulation time, seconds.
    pub t: f64,
}

impl Passages {
    /// The layer at the start of an episode.
    pub fn new(params: PassageParams) -> Self {
        Passages {
            params,
            ..Passages::default()
        }
    }

    /// Takes the passages of a new route (ending a hold, if one runs).
    pub fn set_route(
        &mut self,
        reference: &Reference,
        field: &DistanceField,
        radius: f64,
        t: f64,
        detour: bool,
    ) {
        self.end_hold(reference, t, detour);
        self.passages = find(reference, field, radius, &self.params);
    }

    /// The passages of the route in force.
    pub fn passages(&self) -> &[Passage] {
        &self.passages
    }

    /// The hold running, if any.
    pub fn hold(&self) -> Option<Hold> {
        self.hold
    }

    fn end_hold(&mut self, reference: &Reference, t: f64, detour: bool) {
        if let Some(h) = self.hold.take() {
            let (a, b) = (
                reference.point_at(h.passage.s_in),
                reference.point_at(h.passage.s_out),
            );
            self.waits.push(PassageWait {
                kind: h.kind,
                t: h.since,
                duration: t - h.since,
                entry: [a.x, a.y],
                exit: [b.x, b.y],
                detour,
            });
        }
    }

    /// The speed cap of this cycle, m/s, when the robot holds before an
    /// occupied passage (`None`: no cap). `movers` are the sensed obstacles
    /// (the robot's map's beliefs excluded).
    pub fn cap(&mut self, view: View, movers: &[SensedObstacle]) -> Option<f64> {
        let reach = self.params.lookahead.min(view.range);
        let ext = self.params.extension;
        if self.hold.is_some_and(|h| h.kind == WaitKind::BackOut) {
            self.end_hold(view.reference, view.t, false);
        }
        // The next passage whose entry the robot has not reached.
        let next = self
            .passages
            .iter()
            .copied()
            .find(|p| p.s_out + ext > view.s && view.s < p.s_in - view.radius);
        let held = next.filter(|p| p.s_in - view.s <= reach && self.occupied(*p, view, movers));
        match (held, self.hold) {
            (Some(p), Some(h)) if h.passage == p => {}
            (Some(p), _) => {
                self.end_hold(view.reference, view.t, false);
                self.hold = Some(Hold {
                    passage: p,
                    since: view.t,
                    asked: view.t,
                    kind: WaitKind::Hold,
                });
            }
            (None, Some(_)) => self.end_hold(view.reference, view.t, false),
            (None, None) => {}
        }
        let p = held?;
        let room = (self.wait_point(p, view.radius) - view.s).max(0.0);
        Some((2.0 * view.brake * room).sqrt())
    }

    /// Whether the robot should back out of the passage it is in: a mover
    /// in the zone ahead of it comes toward it. Starts (or goes on with) a
    /// back-out record when it should.
    /// A robot that cannot reverse stands where it is instead, recorded as
    /// a hold.
    pub fn back_out(&mut self, view: View, movers: &[SensedObstacle], can_reverse: bool) -> bool {
        let ext = self.params.extension;
        // In the passage, or backing out of it and not yet at its wait point.
        let backing = self
            .hold
            .filter(|h| h.kind == WaitKind::BackOut)
            .map(|h| h.passage);
        let inside = self.passages.iter().copied().find(|p| {
            let from = match backing {
                Some(b) if b == *p => self.wait_point(*p, view.radius),
                _ => p.s_in - view.radius,
            };
            view.s >= from && view.s <= p.s_out
        });
        let Some(p) = inside else {
            if self.hold.is_some_and(|h| h.kind == WaitKind::BackOut) {
                self.end_hold(view.reference, view.t, false);
            }
            return false;
        };
        let here = view.reference.point_at(view.s);
        let hi = p.s_out + ext;
        let n = ((hi - view.s) / STEP).ceil().max(1.0) as usize;
        let ahead: Vec<Point> = (1..=n)
            .map(|i| {
                view.reference
                    .point_at(view.s + (hi - view.s) * i as f64 / n as f64)
            })
            .collect();
        let coming = movers.iter().any(|o| {
            let need = view.radius + o.radius + GAP;
            let closing = (o.position.x - here.x) * o.velocity.x
                + (o.position.y - here.y) * o.velocity.y
                < 0.0;
            closing && ahead.iter().any(|c| c.distance(o.position) < need)
        });
        match (coming, self.hold) {
            (true, Some(h)) if h.passage == p && view.s >= p.s_in - view.radius => {}
            (true, Some(h)) if h.kind == WaitKind::BackOut && h.passage == p => {}
            (true, _) => {
                self.end_hold(view.reference, view.t, false);
                self.hold = Some(Hold {
                    passage: p,
                    since: view.t,
                    asked: view.t,
                    kind: if can_reverse {
                        WaitKind::BackOut
                    } else {
                        WaitKind::Hold
                    },
                });
            }
            (false, Some(h)) if h.kind == WaitKind::BackOut => {
                self.end_hold(view.reference, view.t, false)
            }
            _ => {}
        }
        coming
    }

    /// Where the robot waits before `p`: a robot radius and [`GAP`] before
    /// its zone, arc length.
    fn wait_point(&self, p: Passage, radius: f64) -> f64 {
        p.s_in - self.params.extension - radius - GAP
    }

    /// Whether a mover is in `p`'s zone now or will be while the robot
    /// crosses it from where it is.
    fn occupied(&self, p: Passage, view: View, movers: &[SensedObstacle]) -> bool {
        let ext = self.params.extension;
        let (lo, hi) = ((p.s_in - ext).max(0.0), p.s_out + ext);
        let speed = (self.params.crossing_speed * view.max_speed).max(1e-3);
        let window = ((hi - view.s) / speed).min(MAX_WINDOW);
        let samples: Vec<Point> = {
            let n = ((hi - lo) / STEP).ceil().max(1.0) as usize;
            (0..=n)
                .map(|i| {
                    view.reference
                        .point_at(lo + (hi - lo) * i as f64 / n as f64)
                })
                .collect()
        };
        let steps = (window / PREDICT_STEP).ceil() as usize;
        movers.iter().any(|o| {
            let need = view.radius + o.radius + GAP;
            (0..=steps).any(|k| {
                let t = k as f64 * PREDICT_STEP;
                let q = Point::new(
                    o.position.x + o.velocity.x * t,
                    o.position.y + o.velocity.y * t,
                );
                samples.iter().any(|c| c.distance(q) < need)
            })
        })
    }

    /// When the hold has lasted [`PassageParams::max_wait`], the map with
    /// the held passage closed (the cells under its samples blocked) for a
    /// route round it; `None` otherwise.
    pub fn closed_map(&self, grid: &Grid, reference: &Reference, t: f64) -> Option<Grid> {
        let h = self.hold.filter(|h| h.kind == WaitKind::Hold)?;
        if t - h.asked < self.params.max_wait {
            return None;
        }
        let mut closed = grid.clone();
        let n = ((h.passage.s_out - h.passage.s_in) / STEP).ceil().max(1.0) as usize;
        for i in 0..=n {
            let s = h.passage.s_in + (h.passage.s_out - h.passage.s_in) * i as f64 / n as f64;
            if let Some(c) = grid.world_to_cell(reference.point_at(s)) {
                closed.set_blocked(c, true);
            }
        }
        Some(closed)
    }

    /// A route round the held passage was sought: the hold's clock starts
    /// again (the next search after another `max_wait`).
    pub fn sought(&mut self, t: f64) {
        if let Some(h) = self.hold.as_mut() {
            h.asked = t;
        }
    }

    /// The detour's length limit for `left` metres of route left.
    pub fn detour_limit(&self, left: f64) -> f64 {
        self.params.detour * left
    }

    /// The holds of the episode that ended at `t`.
    pub fn close(mut self, reference: &Reference, t: f64) -> Vec<PassageWait> {
        self.end_hold(reference, t, false);
        self.waits
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;
    use crate::local::reference::ReferenceSpec;
    use crate::model::RobotSpec;

    /// A 20 x 9 map (1 m cells) with a corridor one cell wide through a
    /// wall from x = 8 to x = 12 at y = 4.5, and a straight reference along
    /// it from x = 1.5 to x = 18.5.
    fn corridor() -> (Grid, DistanceField, Reference, RobotSpec) {
        let rows: Vec<String> = (0..9)
            .map(|r| {
                (0..20)
                    .map(|c| {
                        let wall = (8..12).contains(&c) && r != 4;
                        if wall { '#' } else { '.' }
                    })
                    .collect()
            })
            .collect();
        let grid = Grid::from_rows(&rows).unwrap();
        let field = DistanceField::new(&grid);
        let mut robot = RobotSpec::paper([1.5, 4.5]);
        robot.radius = 0.3;
        let path = [Point::new(1.5, 4.5), Point::new(18.5, 4.5)];
        let spec = ReferenceSpec {
            cruise: 1.0,
            arc_margin: 0.1,
            goal_speed: 0.3,
        };
        let reference = Reference::new(&path, &field, &robot, spec);
        (grid, field, reference, robot)
    }

    fn mover(x: f64, vx: f64) -> SensedObstacle {
        SensedObstacle {
            position: Point::new(x, 4.5),
            radius: 0.3,
            velocity: Point::new(vx, 0.0),
        }
    }

    fn view(reference: &Reference, s: f64) -> View<'_> {
        View {
            reference,
            s,
            radius: 0.3,
            max_speed: 1.0,
            brake: 0.25,
            range: 8.0,
            t: 0.0,
        }
    }

    /// The corridor is the one passage, from where its clearance falls below
    /// 2 r + margin = 0.75 m (0.5 m before the wall's face, at the corner's
    /// distance) to as far past its end.
    #[test]
    fn the_corridor_is_found_and_the_open_field_is_not() {
        let (_, field, reference, robot) = corridor();
        let params = PassageParams::default();
        let found = find(&reference, &field, robot.radius, &params);
        assert_eq!(found.len(), 1, "{found:?}");
        // The reference starts at x = 1.5; the wall's faces are x = 8, 12.
        let (x_in, x_out) = (1.5 + found[0].s_in, 1.5 + found[0].s_out);
        assert!((7.3..8.0).contains(&x_in), "entry at x {x_in}");
        assert!((12.0..12.7).contains(&x_out), "exit at x {x_out}");
        let open = Grid::new(20, 9).unwrap();
        let open_field = DistanceField::new(&open);
        assert!(find(&reference, &open_field, robot.radius, &params).is_empty());
    }

    /// A mover in the corridor holds the robot, whichever way it moves; one
    /// beyond the zone moving away does not; one coming toward the zone
    /// within the crossing window does. The cap stops the robot at the
    /// wait point.
    #[test]
    fn an_occupied_passage_holds_the_robot_before_its_wait_point() {
        let (_, field, reference, robot) = corridor();
        let params = PassageParams {
            enabled: true,
            ..PassageParams::default()
        };
        let mut layer = Passages::new(params.clone());
        layer.set_route(&reference, &field, robot.radius, 0.0, false);
        let p = layer.passages()[0];
        let s = p.s_in - 2.5;
        for m in [mover(10.0, 0.5), mover(10.0, -0.5), mover(15.0, -0.5)] {
            let cap = layer.cap(view(&reference, s), &[m]).expect("held");
            let wait = p.s_in - params.extension - 0.3 - GAP;
            assert!((cap - (2.0 * 0.25 * (wait - s)).sqrt()).abs() < 1e-9);
            assert!(layer.hold().is_some());
        }
        assert_eq!(layer.cap(view(&reference, s), &[mover(14.0, 0.5)]), None);
        assert_eq!(layer.cap(view(&reference, s), &[]), None);
        // Past the wait point the cap is 0.
        let s = p.s_in - 0.35;
        assert_eq!(
            layer.cap(view(&reference, s), &[mover(10.0, 0.5)]),
            Some(0.0)
        );
        // The holds ended are recorded with the passage's ends.
        let waits = layer.close(&reference, 1.0);
        assert!(!waits.is_empty());
        assert!(waits.iter().all(|w| w.kind == WaitKind::Hold));
    }

    /// Inside the corridor, a mover ahead coming toward the robot backs it
    /// out (recorded as a back-out when the robot can reverse, a hold when
    /// it cannot); one moving away does not.
    #[test]
    fn a_mover_coming_head_on_inside_backs_the_robot_out() {
        let (_, field, reference, robot) = corridor();
        let mut layer = Passages::new(PassageParams::default());
        layer.set_route(&reference, &field, robot.radius, 0.0, false);
        let p = layer.passages()[0];
        let s = p.s_in + 1.0;
        assert!(!layer.back_out(view(&reference, s), &[mover(11.5, 0.5)], true));
        assert!(layer.back_out(view(&reference, s), &[mover(11.5, -0.5)], true));
        assert_eq!(layer.hold().unwrap().kind, WaitKind::BackOut);
        // Backing goes on to the wait point, then ends.
        let wait = p.s_in - 0.5 - 0.3 - GAP;
        assert!(layer.back_out(view(&reference, wait + 0.05), &[mover(11.5, -0.5)], true));
        assert!(!layer.back_out(view(&reference, wait - 0.05), &[mover(11.5, -0.5)], true));
        let mut stuck = Passages::new(PassageParams::default());
        stuck.set_route(&reference, &field, robot.radius, 0.0, false);
        assert!(stuck.back_out(view(&reference, s), &[mover(11.5, -0.5)], false));
        assert_eq!(stuck.hold().unwrap().kind, WaitKind::Hold);
    }

    /// After `max_wait` of holding the map with the passage closed is
    /// offered: the corridor's cells blocked, nothing else.
    #[test]
    fn a_long_hold_offers_the_map_with_the_passage_closed() {
        let (grid, field, reference, robot) = corridor();
        let mut layer = Passages::new(PassageParams::default());
        layer.set_route(&reference, &field, robot.radius, 0.0, false);
        let s = layer.passages()[0].s_in - 2.5;
        layer.cap(view(&reference, s), &[mover(10.0, 0.5)]).unwrap();
        assert!(layer.closed_map(&grid, &reference, 7.9).is_none());
        let closed = layer.closed_map(&grid, &reference, 8.0).expect("closed");
        let newly: Vec<Cell> = (0..20)
            .flat_map(|x| (0..9).map(move |y| Cell::new(x, y)))
            .filter(|&c| grid.is_free(c) && !closed.is_free(c))
            .collect();
        assert!(newly.iter().any(|c| (8..12).contains(&c.x) && c.y == 4));
        assert!(newly.iter().all(|c| c.y == 4), "{newly:?}");
        layer.sought(8.0);
        assert!(layer.closed_map(&grid, &reference, 15.9).is_none());
    }
}
