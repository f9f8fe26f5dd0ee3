//! Episodic online training of QDWA (Section 3.2.5).
//!
//! The global path is planned once; each episode restarts the simulator at the
//! scenario's start with its obstacles at t = 0 and runs the navigator
//! (Algorithm 1) with a learning [`QdwaPlanner`] that keeps its table across
//! episodes. An episode ends at the goal, on collision, or after the step
//! budget (`[qdwa] max_steps`, default the scenario's `time_limit / dt`).
//! Per episode the total reward (the sum of Eq. 22 over its updates) and the
//! moving average over `average_window` episodes are recorded. Training stops
//! when the average has settled (see [`settled`]) or after `episodes`.
//!
//! Episode `e` runs with seed `derive_seed(seed, e)`; the initial table is a
//! pure function of the parameters, so training is deterministic in the seed.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::global::{GlobalPlanner, Plan};
use crate::grid::Point;
use crate::local::qdwa::{Mode, QdwaPlanner};
use crate::local::qtable::QTable;
use crate::local::{Dwa, QdwaParams};
use crate::nav::{Navigator, PlannedRoute, Replanner};
use crate::rng::derive_seed;
use crate::scenario::Scenario;

pub use crate::local::qdwa_params::MAX_EPISODES;

/// One training episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeRecord {
    /// 1-based episode number.
    pub episode: usize,
    /// Sum of the rewards of its updates (Eq. 22).
    pub total_reward: f64,
    /// Moving average of `total_reward` over the last `average_window` episodes.
    pub moving_average: f64,
    /// `success`, `collision`, `timeout` or `no_path`.
    pub outcome: String,
    /// Simulation steps.
    pub steps: usize,
    /// Steps QDWA was in control.
    pub qdwa_steps: usize,
    /// Time to goal, seconds (successful episodes).
    pub time_to_goal_s: Option<f64>,
}

/// The result of a training run.
#[derive(Debug, Clone)]
pub struct Training {
    /// The learned table.
    pub table: QTable,
    /// Every episode.
    pub episodes: Vec<EpisodeRecord>,
    /// The episode at which the moving average settled, if it did.
    pub settled_at: Option<usize>,
}

impl Training {
    /// A few lines for the terminal: episodes, settling, rewards, outcomes.
    pub fn summary(&self) -> String {
        let n = self.episodes.len();
        let succ = self
            .episodes
            .iter()
            .filter(|e| e.outcome == "success")
            .count();
        let first = self.episodes.first().map_or(0.0, |e| e.moving_average);
        let last = self.episodes.last().map_or(0.0, |e| e.moving_average);
        let mut out = format!(
            "episodes: {n}; {}\nsuccesses: {succ}/{n}\nmoving-average reward: first {first:.3}, last {last:.3}\n",
            match self.settled_at {
                Some(e) => format!("moving average settled at episode {e}"),
                None => "moving average did not settle (stopped at --episodes)".to_string(),
            }
        );
        out.push_str("episode  total_reward  moving_avg  outcome   steps\n");
        let stride = (n / 10).max(1);
        for (i, e) in self.episodes.iter().enumerate() {
            if i % stride == 0 || i + 1 == n {
                out.push_str(&format!(
                    "{:>7}  {:>12.3}  {:>10.3}  {:<9} {}\n",
                    e.episode, e.total_reward, e.moving_average, e.outcome, e.steps
                ));
            }
        }
        out
    }
}

/// The settling criterion: after at least `2 window` episodes, the moving
/// average `MA` has moved by at most `tolerance x max(|MA|, 1)` over the last
/// `window` episodes. `averages[i]` is the moving average after episode `i + 1`.
pub fn settled(averages: &[f64], window: usize, tolerance: f64) -> bool {
    let n = averages.len();
    if window == 0 || n < 2 * window {
        return false;
    }
    let now = averages[n - 1];
    let then = averages[n - 1 - window];
    (now - then).abs() <= tolerance * now.abs().max(1.0)
}

/// Trains QDWA on `scenario` (its `[qdwa]` and `[dwa]` sections), starting
/// from `initial` or the biased table, for at most `episodes` episodes.
pub fn train(
    scenario: &Scenario,
    global: &dyn GlobalPlanner,
    navigator: &Navigator,
    initial: Option<QTable>,
    episodes: usize,
    seed: u64,
) -> Result<Training> {
    if episodes == 0 || episodes > MAX_EPISODES {
        return Err(Error::out_of_range_count(
            "episodes",
            episodes as u64,
            &format!("[1, {MAX_EPISODES}]"),
        ));
    }
    let (plan, path, global_ms) = navigator.plan(scenario, global, seed)?;
    if path.len() < 2 {
        return Err(Error::failed(format!(
            "{}: the global planner found no path from start to goal; nothing to train on",
            scenario.name
        )));
    }
    let replanner = navigator.replanner(global);
    train_on_path(
        scenario,
        (global.name(), &plan, &path, global_ms),
        navigator,
        initial,
        episodes,
        seed,
        Some(&replanner),
    )
}

/// [`train`] on a global path planned beforehand: `planned` is the planner's
/// name, its plan, the world waypoints the robot tracks and the planning time.
/// Under [`crate::nav::Replan::Blocked`] each episode plans again with
/// `replanner` when sensed cells block its route.
pub fn train_on_path(
    scenario: &Scenario,
    planned: (&str, &Plan, &[Point], f64),
    navigator: &Navigator,
    initial: Option<QTable>,
    episodes: usize,
    seed: u64,
    replanner: Option<&Replanner>,
) -> Result<Training> {
    let (global_name, plan, path, global_ms) = planned;
    if episodes == 0 || episodes > MAX_EPISODES {
        return Err(Error::out_of_range_count(
            "episodes",
            episodes as u64,
            &format!("[1, {MAX_EPISODES}]"),
        ));
    }
    if path.len() < 2 {
        return Err(Error::failed(format!(
            "{}: no global path from start to goal; nothing to train on",
            scenario.name
        )));
    }
    let params: &QdwaParams = &scenario.spec.qdwa;
    params.validate().map_err(|e| e.in_section("qdwa"))?;
    let mut scenario = scenario.clone();
    if params.max_steps > 0 {
        scenario.spec.sim.time_limit = params.max_steps as f64 * scenario.spec.sim.dt;
    }
    let table = match initial {
        Some(t) => t,
        None => QdwaPlanner::initial_table(params, &scenario.spec.robot)?,
    };
    let dwa = Dwa::new(scenario.spec.dwa.clone());
    let mut planner = QdwaPlanner::new(dwa, params.clone(), table, Mode::Learning, seed)?;
    let mut records: Vec<EpisodeRecord> = Vec::new();
    let mut averages = Vec::new();
    let mut settled_at = None;
    for e in 0..episodes {
        let route = PlannedRoute {
            global: global_name,
            plan: plan.clone(),
            path: path.to_vec(),
            global_ms,
        };
        let ep = navigator.run_planned_with(
            &scenario,
            route,
            &mut planner,
            derive_seed(seed, e as u64),
            replanner,
        );
        let total = planner.stats().total_reward;
        let w = params.average_window.min(records.len() + 1);
        let recent: f64 = records
            .iter()
            .rev()
            .take(w - 1)
            .map(|r| r.total_reward)
            .sum::<f64>()
            + total;
        let ma = recent / w as f64;
        averages.push(ma);
        records.push(EpisodeRecord {
            episode: e + 1,
            total_reward: total,
            moving_average: ma,
            outcome: ep.outcome.name().to_string(),
            steps: ep.metrics.steps,
            qdwa_steps: ep.metrics.avoid_steps,
            time_to_goal_s: ep.metrics.time_to_goal_s,
        });
        if settled(&averages, params.average_window, params.settle_tolerance) {
            settled_at = Some(e + 1);
            break;
        }
    }
    let mut table = planner.into_table();
    table.provenance.scenario = scenario.name.clone();
    table.provenance.episodes = records.len();
    table.provenance.seed = seed;
    Ok(Training {
        table,
        episodes: records,
        settled_at,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_needs_two_windows_and_a_flat_average() {
        let flat = vec![10.0; 20];
        assert!(settled(&flat, 10, 0.05));
        assert!(!settled(&flat[..19], 10, 0.05));
        let rising: Vec<f64> = (0..20).map(|i| i as f64).collect();
        assert!(!settled(&rising, 10, 0.05));
        let small: Vec<f64> = (0..20).map(|i| 0.001 * i as f64).collect();
        assert!(settled(&small, 10, 0.05));
    }
}
