//! Tracks against the truth: what `navigate` reports as `perception`.
//!
//! At every recorded step each confirmed track is matched to the nearest
//! unknown circle (centre to centre, within [`MATCH_M`]); the matches give
//! the position and velocity RMSE. A track matched to none is a false
//! track. A mover (an unknown circle that moves at some time) whose
//! boundary is within [`NEAR_M`] of the robot centre and that no
//! confirmed track matches is untracked; the longest such stretch is
//! reported (occlusion included: a mover behind a wall counts).

use serde::{Deserialize, Serialize};

use crate::grid::Point;
use crate::scenario::Scenario;
use crate::sim::Trace;

use super::tracking::TrackEstimate;

/// A track matches a circle whose centre is this close, metres.
pub const MATCH_M: f64 = 1.0;
/// A mover this close (boundary to robot centre) must be tracked, metres.
pub const NEAR_M: f64 = 2.0;

/// One step of the perception record: the confirmed tracks the navigator
/// saw at `t`, and the scan's points when a scan was taken then.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PerceptionStep {
    /// Time, seconds.
    pub t: f64,
    /// The confirmed tracks, predicted to `t`.
    pub tracks: Vec<TrackEstimate>,
    /// The returns of the scan taken at `t` (world metres, 3 decimals), empty
    /// when no scan was due.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scan: Vec<[f64; 2]>,
}

/// The figures of an episode's tracking.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PerceptionMetrics {
    /// Position RMSE over matched confirmed tracks, metres (null without matches).
    pub position_rmse_m: Option<f64>,
    /// Velocity RMSE over matched confirmed tracks, m/s (null without matches).
    pub velocity_rmse_mps: Option<f64>,
    /// The longest time a mover within 2 m of the robot stayed untracked, seconds.
    pub max_untracked_s: f64,
    /// Matched (track, step) pairs.
    pub matches: usize,
    /// Confirmed (track, step) pairs matched to no circle.
    pub false_tracks: usize,
    /// Scans taken.
    pub scans: usize,
}

/// An episode's perception as `navigate --json` and `run.json` record it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptionRun {
    /// The sensor model, `"lidar"`.
    pub model: String,
    /// The preset the lidar started from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// The lidar's parameters.
    pub lidar: super::LidarParams,
    /// The tracking figures.
    pub metrics: PerceptionMetrics,
    /// The tracks (and scans) at every decision.
    pub steps: Vec<PerceptionStep>,
}

impl PerceptionRun {
    /// The record of an episode on `scenario`, its `trace` and the
    /// sensor's `steps`; `None` for the exact sensor.
    pub fn of(scenario: &Scenario, trace: &Trace, steps: &[PerceptionStep]) -> Option<Self> {
        let lidar = super::LidarParams::from_spec(&scenario.spec.sensing).ok()??;
        Some(PerceptionRun {
            model: "lidar".to_string(),
            preset: lidar.preset.map(|p| p.name().to_string()),
            lidar,
            metrics: evaluate(scenario, trace, steps),
            steps: steps.to_vec(),
        })
    }
}

/// The metrics of `steps` for `scenario`'s circles along `trace`.
pub fn evaluate(scenario: &Scenario, trace: &Trace, steps: &[PerceptionStep]) -> PerceptionMetrics {
    let dt = trace.dt;
    let mut m = PerceptionMetrics {
        scans: steps.iter().filter(|s| !s.scan.is_empty()).count(),
        ..PerceptionMetrics::default()
    };
    let (mut se_p, mut se_v) = (0.0, 0.0);
    let movers: Vec<usize> = (0..scenario.obstacles.len())
        .filter(|&i| !scenario.obstacles[i].is_static())
        .collect();
    let mut untracked_since: Vec<Option<f64>> = vec![None; scenario.obstacles.len()];
    let mut last_t = None;
    for s in steps {
        if last_t.is_some_and(|l: f64| s.t <= l) {
            // The closing sense repeats the last step's time.
            continue;
        }
        last_t = Some(s.t);
        let centres: Vec<Point> = scenario
            .obstacles
            .iter()
            .map(|o| o.position_at(s.t))
            .collect();
        let mut matched = vec![false; centres.len()];
        for tr in &s.tracks {
            let p = Point::new(tr.position[0], tr.position[1]);
            let best = centres
                .iter()
                .enumerate()
                .map(|(i, c)| (i, c.distance(p)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match best {
                Some((i, d)) if d <= MATCH_M => {
                    matched[i] = true;
                    let v = scenario.obstacles[i].velocity_at(s.t);
                    se_p += d * d;
                    se_v += (tr.velocity[0] - v.x).powi(2) + (tr.velocity[1] - v.y).powi(2);
                    m.matches += 1;
                }
                _ => m.false_tracks += 1,
            }
        }
        let k = ((s.t / dt).round() as usize).min(trace.len().saturating_sub(1));
        let Some((&x, &y)) = trace.x.get(k).zip(trace.y.get(k)) else {
            continue;
        };
        let robot = Point::new(x, y);
        for &i in &movers {
            let near = centres[i].distance(robot) - scenario.obstacles[i].radius <= NEAR_M;
            if near && !matched[i] {
                // Each untracked step stands for the step that ends at the next.
                let since = *untracked_since[i].get_or_insert(s.t);
                m.max_untracked_s = m.max_untracked_s.max(s.t + dt - since);
            } else {
                untracked_since[i] = None;
            }
        }
    }
    if m.matches > 0 {
        m.position_rmse_m = Some((se_p / m.matches as f64).sqrt());
        m.velocity_rmse_mps = Some((se_v / m.matches as f64).sqrt());
    }
    m
}

/// The summary line of `navigate` for a lidar run, its `trace` and the
/// sensor's `steps` (empty for the exact sensor).
pub fn summary_line(scenario: &Scenario, trace: &Trace, steps: &[PerceptionStep]) -> String {
    let Some(run) = PerceptionRun::of(scenario, trace, steps) else {
        return String::new();
    };
    let m = run.metrics;
    let f = |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |v| format!("{v:.3} {unit}"));
    format!(
        "  perception      lidar {}: position RMSE {}, velocity RMSE {}, a mover within {NEAR_M} m untracked at most {:.1} s ({} scans, {} false track-steps)\n",
        run.preset.as_deref().unwrap_or("custom"),
        f(m.position_rmse_m, "m"),
        f(m.velocity_rmse_mps, "m/s"),
        m.max_untracked_s,
        m.scans,
        m.false_tracks
    )
}
