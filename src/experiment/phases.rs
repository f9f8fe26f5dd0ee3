//! `experiment dynamic-phases`, beyond the paper: Table 7 with the movers'
//! phases drawn at random.
//!
//! Under the paper's protocol ("identical conditions but with different
//! random seeds", Section 5.3) the movers start from the same place in every
//! run, so on our map each DWA row is thirty copies of one episode: the
//! seeds reach only the global planners, whose paths the corridor refinement
//! turns into one route (`docs/experiments.md`). Whether a robot gets across
//! a mover's lane then depends on when it arrives, which is fixed. Here run
//! `i` of every algorithm starts each patrolling mover at a point and
//! direction of its patrol drawn uniformly from the stream
//! `derive_seed(derive_seed(seed, i), PHASE_STREAM)` (the same draw for every
//! algorithm in run `i`: a paired comparison), so the success rate measures
//! how a combination copes with the movers' timing rather than with one
//! arrival time. Everything else is Table 7's protocol: the same states,
//! algorithms, run seeds and QDWA training (once per state, on the scenario
//! as written).

use rand::RngExt;

use crate::error::Result;
use crate::experiment::dynamic::{self, Block, run_blocks_with};
use crate::experiment::{ExperimentConfig, ExperimentOutput, derive_seed};
use crate::grid::Point;
use crate::model::obstacle::{Motion, Obstacle};
use crate::nav::Navigator;
use crate::rng::stream_rng;
use crate::scenario::Scenario;

pub use crate::rng::PHASE_STREAM;

/// `scenario` with every patrolling mover started at a uniformly drawn
/// point of its patrol, going either way (a patrol `a <-> b` started at `p`
/// toward `b` is the closed loop `p -> b -> a -> p`). Other obstacles are
/// unchanged.
pub fn with_random_phases(scenario: &Scenario, seed: u64) -> Scenario {
    let mut out = scenario.clone();
    for (k, o) in out.obstacles.iter_mut().enumerate() {
        let Motion::Patrol { a, b, .. } = o.motion else {
            continue;
        };
        let mut rng = stream_rng(seed, k as u64);
        let u = rng.random::<f64>() * 2.0 * a.distance(b);
        *o = at_phase(o, u);
    }
    out
}

/// `obstacle` started `u` metres along its closed patrol `a -> b -> a`
/// (`0 <= u <= 2 |ab|`; `u = 0` is the patrol as written) instead of at
/// `a`: a patrol started at `p` on its way to `b` is the loop
/// `p -> b -> a -> p`, on its way back to `a` the loop `p -> a -> b -> p`.
/// Obstacles that do not patrol, or patrol a zero length or at zero
/// speed, are returned unchanged.
pub fn at_phase(obstacle: &Obstacle, u: f64) -> Obstacle {
    let mut o = obstacle.clone();
    let Motion::Patrol { a, b, speed } = o.motion else {
        return o;
    };
    let len = a.distance(b);
    if len <= 0.0 || speed <= 0.0 {
        return o;
    }
    let lerp =
        |p: Point, q: Point, t: f64| Point::new(p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t);
    let (start, points) = if u <= len {
        let p = lerp(a, b, u / len);
        (p, vec![p, b, a])
    } else {
        let p = lerp(b, a, (u - len) / len);
        (p, vec![p, a, b])
    };
    o.position = start;
    o.motion = Motion::Loop { points, speed };
    o
}

/// The seed of run `i`'s mover phases under base seed `seed`:
/// `derive_seed(derive_seed(seed, i), PHASE_STREAM)`.
pub fn phase_seed(seed: u64, i: u64) -> u64 {
    derive_seed(derive_seed(seed, i), PHASE_STREAM)
}

/// Run `i`'s world under `cfg`: the block's scenario with its movers'
/// phases drawn from [`phase_seed`].
fn world_of(cfg: &ExperimentConfig) -> impl Fn(&Scenario, usize) -> Scenario + Sync + '_ {
    move |sc: &Scenario, i: usize| with_random_phases(sc, phase_seed(cfg.seed, i as u64))
}

/// Runs the protocol (see the module documentation).
pub fn run(cfg: &ExperimentConfig) -> Result<ExperimentOutput> {
    run_reusing(cfg, &[], &[])
}

/// [`run`], reusing the QDWA trainings of `trained` and `trained_yield`
/// (blocks of Table 7 run with the same config, with the default and the
/// yielding navigator: the same tables) instead of training again.
pub fn run_reusing(
    cfg: &ExperimentConfig,
    trained: &[Block],
    trained_yield: &[Block],
) -> Result<ExperimentOutput> {
    let runs = dynamic::run_count(cfg)?;
    let scenarios = dynamic::load_states(cfg)?;
    let pairs = dynamic::table7_pairs(&scenarios);
    let world = world_of(cfg);
    let blocks = run_blocks_with(
        cfg,
        &pairs,
        runs,
        Some(&world),
        trained,
        &Navigator::default(),
    )?;
    let yield_blocks =
        dynamic::run_yield_blocks(cfg, &scenarios, runs, Some(&world), trained_yield)?;
    output(cfg, runs, &scenarios, &blocks, &yield_blocks)
}

/// The tables and the report of the protocol from its blocks.
pub fn output(
    cfg: &ExperimentConfig,
    runs: usize,
    scenarios: &[Scenario],
    blocks: &[Block],
    yield_blocks: &[Block],
) -> Result<ExperimentOutput> {
    // Each failed run is classified on its own world.
    let (tables, all_fails) =
        dynamic::state_tables(scenarios, blocks, Some(&world_of(cfg)), |name| {
            let (id, title) = dynamic::state_label(name);
            (
                format!("table7-phases-{id}"),
                format!("Beyond the paper: Table 7 with random mover phases, {title}"),
            )
        });
    let mut md = format!(
        "# Experiment `dynamic-phases`: Table 7 with random mover phases (beyond the paper)\n\n\
         {}, {runs} runs per algorithm and state, base seed {}. \
         Run i of every algorithm uses seed derive_seed(seed, i) and starts each mover at a point and direction of its patrol \
         drawn from derive_seed(derive_seed(seed, i), PHASE_STREAM): the same draw for every algorithm in run i. \
         QDWA's table is trained once per state on the scenario as written. Success: goal without collision within {} s.\n\n",
        dynamic::states_text(scenarios),
        cfg.seed,
        dynamic::time_limit_text(scenarios)
    );
    md.push_str(&dynamic::report_body(&tables, &all_fails, blocks));
    let yielding = dynamic::yield_states(scenarios);
    let (ytables, yfails) = dynamic::state_tables(
        &yielding,
        yield_blocks,
        Some(&world_of(cfg)),
        |name| {
            let (id, title) = dynamic::state_label(name);
            (
                format!("table7-phases-yield-{id}"),
                format!(
                    "Beyond the paper: Table 7 with random mover phases and the yielding navigator, {title}"
                ),
            )
        },
    );
    let mut out = dynamic::state_output(
        "dynamic-phases",
        cfg,
        runs,
        tables,
        &all_fails,
        md,
        Vec::new(),
    );
    dynamic::append_yield(&mut out, ytables, &yfails, yield_blocks, "");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_phase_keeps_the_patrol_and_varies_with_the_seed() {
        let sc = crate::scenario::load("dynamic-state1").unwrap();
        let a = with_random_phases(&sc, 1);
        let b = with_random_phases(&sc, 2);
        assert_ne!(a.obstacles[0].position, b.obstacles[0].position);
        for (o, v) in sc.obstacles.iter().zip(&a.obstacles) {
            let Motion::Patrol {
                a: pa,
                b: pb,
                speed,
            } = o.motion.clone()
            else {
                panic!("the state's movers patrol");
            };
            let len = pa.distance(pb);
            // Every position over two periods lies on the patrol segment and
            // the speed is the patrol's.
            let period = 2.0 * len / speed;
            for k in 0..200 {
                let t = period * k as f64 / 100.0;
                let p = v.position_at(t);
                let off = (p.distance(pa) + p.distance(pb)) - len;
                assert!(off.abs() < 1e-9, "{p:?} off the patrol");
                let q = v.position_at(t + 0.01);
                assert!(
                    (p.distance(q) - speed * 0.01).abs() < 1e-6
                        || p.distance(pa) < 0.01
                        || p.distance(pb) < 0.01
                );
            }
            assert!(v.position_at(0.0).distance(v.position) < 1e-12);
            // Periodic with the patrol's period.
            assert!(v.position_at(period).distance(v.position) < 1e-9);
        }
        // Deterministic.
        assert_eq!(
            with_random_phases(&sc, 7).obstacles[1].position,
            with_random_phases(&sc, 7).obstacles[1].position
        );
    }
}
