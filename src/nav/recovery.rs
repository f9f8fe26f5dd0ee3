//! Recoveries, a layer of the navigator's cycle outside the local planners
//! (docs/navigator.md, "Recoveries"): when the robot makes no progress
//! along its route for [`RecoveryParams::window`] seconds, the cycle runs,
//! in order, **replan** (a new route from where the robot is, on its map),
//! **back up** (straight back, when the space behind is clear), **rotate**
//! in place toward the local goal, and **wait**. Every step is bounded in
//! time, the sequence runs at most [`RecoveryParams::max_sequences`] times
//! an episode, and each step is recorded ([`RecoveryEvent`], `recoveries`
//! in `run.json`) and drawn on the map figure and the replay.
//!
//! Progress is what is left of the route: the distance from the robot to
//! its local goal plus the route beyond it. The monitor keeps the least
//! value seen; when it has not fallen by [`RecoveryParams::progress`] metres
//! within the window, a sequence starts. A robot circling in front of an
//! obstacle, or stopped in front of one, makes none.

use serde::{Deserialize, Serialize};

pub use crate::scenario::nav::{MAX_SEQUENCES, RecoveryParams};

/// A step of a recovery sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecoveryStep {
    /// Plan the route again from the robot's position.
    Replan,
    /// Drive straight back.
    BackUp,
    /// Turn in place toward the local goal.
    Rotate,
    /// Stand still.
    Wait,
}

impl RecoveryStep {
    /// The name in `run.json`: `replan`, `back_up`, `rotate`, `wait`.
    pub fn name(self) -> &'static str {
        match self {
            RecoveryStep::Replan => "replan",
            RecoveryStep::BackUp => "back_up",
            RecoveryStep::Rotate => "rotate",
            RecoveryStep::Wait => "wait",
        }
    }

    fn next(self) -> Option<RecoveryStep> {
        match self {
            RecoveryStep::Replan => Some(RecoveryStep::BackUp),
            RecoveryStep::BackUp => Some(RecoveryStep::Rotate),
            RecoveryStep::Rotate => Some(RecoveryStep::Wait),
            RecoveryStep::Wait => None,
        }
    }
}

/// A recovery step as it ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecoveryEvent {
    /// The step.
    pub kind: RecoveryStep,
    /// Simulation time it started, seconds.
    pub t: f64,
    /// The trace step it started at.
    pub step: usize,
    /// Seconds it lasted (0 for a replan, or a step skipped: backing up
    /// with no clear space behind).
    pub duration: f64,
}

/// The recovery layer's state in an episode.
#[derive(Debug, Clone)]
pub struct Recovery {
    params: RecoveryParams,
    /// Least route left seen, and when.
    best: (f64, f64),
    /// The step running, when it started, and whether it was cut short.
    active: Option<(RecoveryStep, f64, bool)>,
    sequences: usize,
    /// The steps run so far.
    pub events: Vec<RecoveryEvent>,
}

impl Recovery {
    /// The layer at the start of an episode.
    pub fn new(params: RecoveryParams) -> Self {
        Recovery {
            params,
            best: (f64::INFINITY, 0.0),
            active: None,
            sequences: 0,
            events: Vec::new(),
        }
    }

    /// The step to run at time `t` (step `k` of the trace) with `left`
    /// metres of route left, or `None` when the cycle runs as usual.
    pub fn step(&mut self, t: f64, k: usize, left: f64) -> Option<RecoveryStep> {
        if let Some((s, since, cut)) = self.active {
            let limit = match s {
                RecoveryStep::Replan => 0.0,
                RecoveryStep::BackUp => self.params.backup_time,
                RecoveryStep::Rotate => self.params.rotate_time,
                RecoveryStep::Wait => self.params.wait_time,
            };
            if !cut && t - since < limit - 1e-9 {
                return Some(s);
            }
            if !cut {
                self.finish(t);
            }
            match s.next() {
                Some(n) => return Some(self.start(n, t, k)),
                None => {
                    self.active = None;
                    self.best = (left, t);
                    return None;
                }
            }
        }
        if left < self.best.0 - self.params.progress {
            self.best = (left, t);
            return None;
        }
        if t - self.best.1 >= self.params.window && self.sequences < self.params.max_sequences {
            self.sequences += 1;
            return Some(self.start(RecoveryStep::Replan, t, k));
        }
        None
    }

    /// The robot waits on purpose at `t` with `left` metres of route left
    /// (before an occupied passage): no lack of progress is counted.
    pub fn rest(&mut self, t: f64, left: f64) {
        if self.active.is_none() {
            self.best = (left, t);
        }
    }

    /// Ends the running step now (a back-up with no clear space behind, a
    /// rotation that faces the goal).
    pub fn cut(&mut self, t: f64) {
        if let Some((s, since, false)) = self.active {
            self.finish(t);
            self.active = Some((s, since, true));
        }
    }

    /// The events of the episode that ended at `t` (a step still running
    /// lasted until then).
    pub fn close(mut self, t: f64) -> Vec<RecoveryEvent> {
        if let Some((_, _, false)) = self.active {
            self.finish(t);
        }
        self.events
    }

    fn start(&mut self, s: RecoveryStep, t: f64, k: usize) -> RecoveryStep {
        self.active = Some((s, t, false));
        self.events.push(RecoveryEvent {
            kind: s,
            t,
            step: k,
            duration: 0.0,
        });
        s
    }

    fn finish(&mut self, t: f64) {
        if let Some(e) = self.events.last_mut()
            && e.kind != RecoveryStep::Replan
        {
            e.duration = (t - e.t).max(0.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on() -> RecoveryParams {
        RecoveryParams {
            enabled: true,
            ..RecoveryParams::default()
        }
    }

    #[test]
    fn no_progress_runs_the_four_steps_in_order_each_bounded() {
        let mut r = Recovery::new(on());
        let dt = 0.1;
        let mut seen = Vec::new();
        for k in 0..400 {
            let t = k as f64 * dt;
            if let Some(s) = r.step(t, k, 10.0)
                && seen.last() != Some(&s)
            {
                seen.push(s);
            }
            if r.sequences == 1 && r.active.is_none() {
                break;
            }
        }
        use RecoveryStep::*;
        assert_eq!(seen, vec![Replan, BackUp, Rotate, Wait]);
        let d: Vec<f64> = r.events.iter().map(|e| e.duration).collect();
        assert_eq!(r.events[0].t, 8.0);
        assert!(
            (d[1] - 1.5).abs() < 1e-6 && (d[2] - 3.0).abs() < 1e-6,
            "{d:?}"
        );
    }

    #[test]
    fn progress_starts_none_and_the_sequences_are_bounded() {
        let mut r = Recovery::new(on());
        // Steady progress: no recovery in 100 s.
        for k in 0..1000 {
            assert_eq!(r.step(k as f64 * 0.1, k, 100.0 - k as f64 * 0.05), None);
        }
        // Stuck for ever: at most max_sequences sequences.
        let mut r = Recovery::new(on());
        for k in 0..20_000 {
            r.step(k as f64 * 0.1, k, 5.0);
        }
        let replans = r
            .events
            .iter()
            .filter(|e| e.kind == RecoveryStep::Replan)
            .count();
        assert_eq!(replans, 4);
    }
}
