//! `experiment benchmark`: combinations on a suite of generated worlds
//! (docs/worlds.md), and `experiment merge`, which combines the outputs of
//! `--shard K/N` runs into the unsharded result.
//!
//! Every world is labelled first ([`crate::worlds::oracle::label`]), then
//! every (world, combination) pair runs once through the entry point of
//! `experiment compare` ([`super::dynamic::run_blocks_with`]) with seed
//! `derive_seed(seed, 0)`, QDWA's table trained once per world and
//! combination from `derive_seed(seed, TRAINING_RUN)`. A run reduces to an
//! [`EpisodeRecord`], a world to a [`WorldRecord`]; the tables, paired
//! comparisons, report and figures are built from those records only
//! ([`aggregate`]), so the records of the shards, merged, give the
//! unsharded result (its `*_ms` timings aside).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::json;

use super::compare::{Paired, mcnemar_exact, paired_markdown};
use super::dynamic::run_blocks_with;
use super::{ExperimentConfig, ExperimentOutput, OutputFile, Results, Row, Summary, Table};
use super::{fmt_num, run_trials, table_markdown, wilson95};
use crate::combos::{Combo, classify};
use crate::error::{Error, Result};
use crate::grid::distance::DistanceField;
use crate::nav::{AvoidPolicy, Episode, NavParams, Navigator, Replan};
use crate::scenario::Scenario;
use crate::sim::Outcome;
use crate::worlds::oracle::{Labels, label};
use crate::worlds::suite::{self, Suite};
use crate::worlds::{Family, World};

/// What a benchmark runs: the command line's options.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchSpec {
    /// The suite's name.
    pub suite: String,
    /// Only this family, if given.
    pub family: Option<Family>,
    /// Only the first `limit` worlds of each family, if given.
    pub limit: Option<usize>,
    /// `(K, N)`: only the worlds whose position `j` in the selection has
    /// `j mod N = K - 1`.
    pub shard: Option<(usize, usize)>,
    /// The combinations, in row order.
    pub algorithms: Vec<Combo>,
    /// The navigator's avoid branch.
    pub avoid: AvoidPolicy,
    /// When the navigator plans again.
    pub replan: Replan,
}

/// What a benchmark's output says it ran (`series["benchmark/spec"]`):
/// shards of one benchmark agree on everything but `shard`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchMeta {
    /// The suite.
    pub suite: String,
    /// The base seed.
    pub seed: u64,
    /// The family selected, if one.
    pub family: Option<String>,
    /// The per-family limit, if one.
    pub limit: Option<usize>,
    /// The combinations.
    pub algorithms: Vec<String>,
    /// The avoid branch.
    pub avoid: String,
    /// The replanning policy.
    pub replan: String,
    /// The `--set` overrides.
    pub overrides: Vec<String>,
    /// Worlds in the whole selection (every shard together).
    pub worlds: usize,
    /// The digest of the selection's generated files.
    pub digest: String,
    /// `[K, N]` for a shard.
    pub shard: Option<[usize; 2]>,
}

/// One world's labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldRecord {
    /// Position in the selection.
    pub order: usize,
    /// The world's name.
    pub world: String,
    /// Its family.
    pub family: String,
    /// Its labels.
    pub labels: Labels,
    /// Wall-clock milliseconds of its labelling.
    pub label_ms: f64,
}

/// One run of one combination on one world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// The world's position in the selection.
    pub order: usize,
    /// The world.
    pub world: String,
    /// The combination.
    pub algorithm: String,
    /// `success`, `collision`, `timeout` or `no_path`.
    pub outcome: String,
    /// Why it failed ([`crate::combos::FailureCause`]), if it did.
    pub cause: Option<String>,
    /// Time to goal, seconds (success only).
    pub time_to_goal_s: Option<f64>,
    /// Distance driven, metres.
    pub path_length_m: f64,
    /// The least distance from the robot disc to any obstacle (blocked
    /// cell, map edge or obstacle disc) over the run, metres (0 at contact).
    pub min_distance_m: f64,
    /// Mean absolute jerk of the linear speed, m/s^3.
    pub mean_abs_jerk: f64,
    /// Wall-clock milliseconds of planning and control.
    pub compute_ms: f64,
    /// Wall-clock milliseconds of QDWA's training on the world (0 for DWA).
    pub train_ms: f64,
}

/// The least distance from the robot disc to any obstacle along `e`.
fn min_distance(sc: &Scenario, e: &Episode) -> f64 {
    let field = DistanceField::new(&sc.truth);
    let r = sc.spec.robot.radius;
    let tr = &e.trace;
    let mut best = f64::INFINITY;
    for k in 0..tr.len() {
        let p = crate::grid::Point::new(tr.x[k], tr.y[k]);
        best = best.min(field.clearance_exact(p) - r);
        for o in &tr.obstacles {
            if let (Some(&x), Some(&y)) = (o.x.get(k), o.y.get(k)) {
                best = best.min(p.distance(crate::grid::Point::new(x, y)) - r - o.radius);
            }
        }
    }
    if best.is_finite() { best.max(0.0) } else { 0.0 }
}

/// The mean absolute jerk of the linear speed along `e`, m/s^3.
fn mean_abs_jerk(e: &Episode) -> f64 {
    let (v, dt) = (&e.trace.v, e.trace.dt);
    if v.len() < 3 || dt <= 0.0 {
        return 0.0;
    }
    let jerks: Vec<f64> = v
        .windows(3)
        .map(|w| ((w[2] - w[1]) - (w[1] - w[0])).abs() / (dt * dt))
        .collect();
    jerks.iter().sum::<f64>() / jerks.len() as f64
}

/// The worlds of a spec's selection, in order, checked.
pub fn selection(spec: &BenchSpec) -> Result<(Suite, Vec<World>)> {
    let s = suite::suite(&spec.suite)?;
    if spec.limit == Some(0) {
        return Err(Error::out_of_range_count(
            "--limit",
            0,
            "an integer of at least 1",
        ));
    }
    if let Some((k, n)) = spec.shard
        && !(n >= 1 && (1..=n).contains(&k))
    {
        return Err(
            Error::bad_input(format!("shard {k}/{n}, expected K/N with 1 <= K <= N"))
                .with_field("--shard"),
        );
    }
    let worlds = suite::worlds(&s, spec.family, spec.limit)?;
    if worlds.is_empty() {
        return Err(
            Error::bad_input(format!("suite {} has no worlds of the selection", s.name))
                .with_field("--family"),
        );
    }
    Ok((s, worlds))
}

/// Parses `K/N`.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        Error::bad_input(format!(
            "shard {s:?}, expected K/N with 1 <= K <= N (such as 1/4)"
        ))
        .with_field("--shard")
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// Runs the benchmark of `spec` under `cfg` (module docs).
pub fn run(cfg: &ExperimentConfig, spec: &BenchSpec) -> Result<ExperimentOutput> {
    let (_, worlds) = selection(spec)?;
    let meta = BenchMeta {
        suite: spec.suite.clone(),
        seed: cfg.seed,
        family: spec.family.map(|f| f.name().to_string()),
        limit: spec.limit,
        algorithms: spec.algorithms.iter().map(Combo::name).collect(),
        avoid: spec.avoid.name().to_string(),
        replan: spec.replan.name().to_string(),
        overrides: cfg.override_texts(),
        worlds: worlds.len(),
        digest: format!("{:016x}", crate::worlds::digest(&worlds)),
        shard: spec.shard.map(|(k, n)| [k, n]),
    };
    let mine: Vec<(usize, &World)> = worlds
        .iter()
        .enumerate()
        .filter(|(j, _)| spec.shard.is_none_or(|(k, n)| j % n == k - 1))
        .collect();
    let mut scenarios = Vec::with_capacity(mine.len());
    for (_, w) in &mine {
        let mut sc = w.scenario()?;
        crate::scenario::overrides::apply(&mut sc, &cfg.overrides)?;
        scenarios.push(sc);
    }
    let labels = run_trials(scenarios.len(), cfg.jobs, cfg.progress(), |i| {
        let clock = Instant::now();
        label(&scenarios[i]).map(|l| (l, clock.elapsed().as_secs_f64() * 1e3))
    });
    let mut world_records = Vec::with_capacity(mine.len());
    for ((j, w), l) in mine.iter().zip(labels) {
        let (labels, label_ms) = l?;
        world_records.push(WorldRecord {
            order: *j,
            world: w.name.clone(),
            family: w.family.name().to_string(),
            labels,
            label_ms,
        });
    }
    let nav = Navigator {
        params: NavParams {
            avoid: spec.avoid,
            replan: spec.replan,
            ..NavParams::default()
        },
    };
    let pairs: Vec<(&Scenario, Combo)> = scenarios
        .iter()
        .flat_map(|s| spec.algorithms.iter().map(move |&c| (s, c)))
        .collect();
    let blocks = run_blocks_with(cfg, &pairs, 1, None, &[], &nav)?;
    let mut episodes = Vec::with_capacity(blocks.len());
    for (p, (b, (sc, _))) in blocks.iter().zip(&pairs).enumerate() {
        let order = mine[p / spec.algorithms.len()].0;
        for run in &b.runs {
            let e = &run.episode;
            episodes.push(EpisodeRecord {
                order,
                world: sc.name.clone(),
                algorithm: b.combo.name(),
                outcome: e.outcome.name().to_string(),
                cause: classify(sc, e).map(|c| c.name().to_string()),
                time_to_goal_s: e.metrics.time_to_goal_s,
                path_length_m: e.metrics.path_length_m,
                min_distance_m: min_distance(sc, e),
                mean_abs_jerk: mean_abs_jerk(e),
                compute_ms: e.metrics.compute_ms,
                train_ms: b.training.as_ref().map_or(0.0, |t| t.train_ms),
            });
        }
    }
    aggregate(&meta, world_records, episodes)
}

/// The records of a benchmark's output, read back from its results.
pub fn records(results: &Results) -> Result<(BenchMeta, Vec<WorldRecord>, Vec<EpisodeRecord>)> {
    let get = |key: &str| {
        results.series.get(key).ok_or_else(|| {
            Error::bad_input(format!(
                "results.json of experiment {:?} has no series {key:?}, expected the output of experiment benchmark",
                results.experiment
            ))
        })
    };
    let parse = |key: &str| -> Result<serde_json::Value> { get(key).cloned() };
    let err = |key: &str, e: serde_json::Error| {
        Error::bad_input(format!("series {key:?} of results.json: {e}"))
    };
    let meta: BenchMeta =
        serde_json::from_value(parse("benchmark/spec")?).map_err(|e| err("benchmark/spec", e))?;
    let worlds: Vec<WorldRecord> = serde_json::from_value(parse("benchmark/worlds")?)
        .map_err(|e| err("benchmark/worlds", e))?;
    let episodes: Vec<EpisodeRecord> = serde_json::from_value(parse("benchmark/episodes")?)
        .map_err(|e| err("benchmark/episodes", e))?;
    Ok((meta, worlds, episodes))
}

/// Merges the outputs of the shards of one benchmark (their results, with
/// the directory each came from for messages) into the unsharded output.
/// Shards of different benchmarks (suite, seed, selection, combinations,
/// options), a shard given twice, a missing one or an unsharded output are
/// bad input.
pub fn merge(parts: &[(String, Results)]) -> Result<ExperimentOutput> {
    let mut first: Option<(String, BenchMeta)> = None;
    let mut worlds = Vec::new();
    let mut episodes = Vec::new();
    let mut seen = BTreeMap::new();
    for (dir, results) in parts {
        let (meta, w, e) = records(results).map_err(|e| e.with_file(dir))?;
        let Some([k, n]) = meta.shard else {
            return Err(Error::bad_input(
                "not the output of a shard (--shard K/N), expected one per shard",
            )
            .with_file(dir));
        };
        let key = BenchMeta {
            shard: None,
            ..meta.clone()
        };
        match &first {
            None => first = Some((dir.clone(), key)),
            Some((d0, m0)) if *m0 != key => {
                return Err(Error::bad_input(format!(
                    "a shard of another benchmark than {d0}: {}, expected the same suite, seed, selection, combinations and options",
                    differences(m0, &key)
                ))
                .with_file(dir));
            }
            Some(_) => {}
        }
        if let Some(prev) = seen.insert(k, (n, dir.clone())) {
            return Err(Error::bad_input(format!(
                "shard {k} is given twice ({} and {dir}), expected each shard once",
                prev.1
            ))
            .with_file(dir));
        }
        if seen.values().any(|(m, _)| *m != n) {
            return Err(Error::bad_input(format!(
                "shard {k}/{n} among shards of another count, expected every shard of one N"
            ))
            .with_file(dir));
        }
        worlds.extend(w);
        episodes.extend(e);
    }
    let Some((_, meta)) = first else {
        return Err(Error::bad_input(
            "nothing to merge, expected shard directories",
        ));
    };
    let n = seen.values().next().map_or(0, |(n, _)| *n);
    let missing: Vec<String> = (1..=n)
        .filter(|k| !seen.contains_key(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(Error::bad_input(format!(
            "shard(s) {} missing, expected all {n}",
            missing.join(", ")
        )));
    }
    worlds.sort_by_key(|w| w.order);
    let orders: Vec<usize> = worlds.iter().map(|w| w.order).collect();
    if orders != (0..meta.worlds).collect::<Vec<_>>() {
        return Err(Error::bad_input(format!(
            "the shards hold {} world(s), expected each of the {} of the selection once",
            orders.len(),
            meta.worlds
        )));
    }
    let rank: BTreeMap<&str, usize> = meta
        .algorithms
        .iter()
        .enumerate()
        .map(|(i, a)| (a.as_str(), i))
        .collect();
    episodes.sort_by_key(|e| (e.order, rank.get(e.algorithm.as_str()).copied()));
    aggregate(&meta, worlds, episodes)
}

/// The fields in which two benchmarks differ, in words.
fn differences(a: &BenchMeta, b: &BenchMeta) -> String {
    let mut out = Vec::new();
    if a.suite != b.suite {
        out.push(format!("suite {} against {}", a.suite, b.suite));
    }
    if a.seed != b.seed {
        out.push(format!("seed {} against {}", a.seed, b.seed));
    }
    if a.family != b.family || a.limit != b.limit || a.worlds != b.worlds || a.digest != b.digest {
        out.push("another selection of worlds (--family, --limit)".to_string());
    }
    if a.algorithms != b.algorithms {
        out.push(format!(
            "combinations {} against {}",
            a.algorithms.join(","),
            b.algorithms.join(",")
        ));
    }
    if a.avoid != b.avoid || a.replan != b.replan || a.overrides != b.overrides {
        out.push("other navigator options (--avoid, --replan, --set)".to_string());
    }
    out.join("; ")
}

/// A percentage with its Wilson 95% interval, as a metric summary.
fn pct(k: usize, n: usize) -> Option<Summary> {
    if n == 0 {
        return None;
    }
    let rate = k as f64 / n as f64;
    let [lo, hi] = wilson95(k, n);
    Some(Summary {
        mean: 100.0 * rate,
        std: 100.0 * (rate * (1.0 - rate)).sqrt(),
        ci95: [100.0 * lo, 100.0 * hi],
        median: 100.0 * rate,
        n,
    })
}

/// The metrics of the tables, in column order.
pub const METRICS: [&str; 11] = [
    "success_pct",
    "success_winnable_pct",
    "collision_pct",
    "timeout_pct",
    "time_to_goal_s",
    "path_length_m",
    "min_distance_m",
    "mean_abs_jerk",
    "time_over_oracle",
    "barn_score",
    "compute_ms",
];

/// The BARN score of a run: success x t_opt / clip(t, 2 t_opt, 8 t_opt).
pub fn barn_score(success: bool, t: Option<f64>, t_opt: f64) -> f64 {
    match (success, t) {
        (true, Some(t)) if t_opt > 0.0 => t_opt / t.clamp(2.0 * t_opt, 8.0 * t_opt),
        (true, Some(_)) => 0.5,
        _ => 0.0,
    }
}

/// The row of one combination over `worlds`.
fn row(alg: &str, worlds: &[&WorldRecord], eps: &[&EpisodeRecord]) -> (Row, [usize; 6]) {
    let label_of = |e: &EpisodeRecord| {
        worlds
            .iter()
            .find(|w| w.order == e.order)
            .map(|w| &w.labels)
    };
    let mine: Vec<&&EpisodeRecord> = eps.iter().filter(|e| e.algorithm == alg).collect();
    let ok = |e: &EpisodeRecord| e.outcome == Outcome::Success.name();
    let n = mine.len();
    let count = |o: &str| mine.iter().filter(|e| e.outcome == o).count();
    let (succ, coll, tout, nopath) = (
        count("success"),
        count("collision"),
        count("timeout"),
        count("no_path"),
    );
    let winnable: Vec<&&&EpisodeRecord> = mine
        .iter()
        .filter(|e| label_of(e).is_some_and(|l| l.oracle_s.is_some()))
        .collect();
    let win_ok = winnable.iter().filter(|e| ok(e)).count();
    let succ_eps: Vec<&&&EpisodeRecord> = mine.iter().filter(|e| ok(e)).collect();
    let over: Vec<f64> = succ_eps
        .iter()
        .filter_map(|e| {
            let o = label_of(e)?.oracle_s?;
            Some(e.time_to_goal_s? / o).filter(|_| o > 0.0)
        })
        .collect();
    let barn: Vec<f64> = winnable
        .iter()
        .filter_map(|e| {
            let o = label_of(e)?.oracle_s?;
            Some(barn_score(ok(e), e.time_to_goal_s, o))
        })
        .collect();
    let metrics: Vec<(&str, Vec<f64>)> = vec![
        (
            "time_to_goal_s",
            succ_eps.iter().filter_map(|e| e.time_to_goal_s).collect(),
        ),
        (
            "path_length_m",
            succ_eps.iter().map(|e| e.path_length_m).collect(),
        ),
        (
            "min_distance_m",
            mine.iter().map(|e| e.min_distance_m).collect(),
        ),
        (
            "mean_abs_jerk",
            mine.iter().map(|e| e.mean_abs_jerk).collect(),
        ),
        ("time_over_oracle", over),
        ("barn_score", barn),
        ("compute_ms", mine.iter().map(|e| e.compute_ms).collect()),
        (
            "train_ms",
            mine.iter()
                .map(|e| e.train_ms)
                .filter(|&t| t > 0.0)
                .collect(),
        ),
    ];
    let mut r = Row::new(alg, n, succ, &metrics);
    for (name, s) in [
        ("success_pct", pct(succ, n)),
        ("success_winnable_pct", pct(win_ok, winnable.len())),
        ("collision_pct", pct(coll, n)),
        ("timeout_pct", pct(tout, n)),
    ] {
        if let Some(s) = s {
            r.metrics.insert(name.to_string(), s);
        }
    }
    (r, [succ, coll, tout, nopath, winnable.len(), win_ok])
}

/// The paired comparisons of every two combinations over `eps`.
fn pairs(group: &str, algs: &[String], eps: &[&EpisodeRecord]) -> Vec<Paired> {
    let mut by: BTreeMap<(&str, usize), &EpisodeRecord> = BTreeMap::new();
    for e in eps {
        by.insert((e.algorithm.as_str(), e.order), e);
    }
    let orders: Vec<usize> = {
        let mut o: Vec<usize> = eps.iter().map(|e| e.order).collect();
        o.sort_unstable();
        o.dedup();
        o
    };
    let mut out = Vec::new();
    for (i, a) in algs.iter().enumerate() {
        for b in &algs[i + 1..] {
            let (mut both, mut only_a, mut only_b, mut neither) = (0, 0, 0, 0);
            let mut diffs = Vec::new();
            for o in &orders {
                let (Some(ea), Some(eb)) = (by.get(&(a.as_str(), *o)), by.get(&(b.as_str(), *o)))
                else {
                    continue;
                };
                match (ea.outcome == "success", eb.outcome == "success") {
                    (true, true) => {
                        both += 1;
                        if let (Some(ta), Some(tb)) = (ea.time_to_goal_s, eb.time_to_goal_s) {
                            diffs.push(ta - tb);
                        }
                    }
                    (true, false) => only_a += 1,
                    (false, true) => only_b += 1,
                    (false, false) => neither += 1,
                }
            }
            out.push(Paired {
                scenario: group.to_string(),
                a: a.clone(),
                b: b.clone(),
                both,
                only_a,
                only_b,
                neither,
                mcnemar_p: mcnemar_exact(only_a, only_b),
                time_to_goal_diff_s: super::summarize(&diffs),
            });
        }
    }
    out
}

/// The output of a benchmark from its records (module docs).
pub fn aggregate(
    meta: &BenchMeta,
    worlds: Vec<WorldRecord>,
    episodes: Vec<EpisodeRecord>,
) -> Result<ExperimentOutput> {
    let mut families: Vec<String> = Vec::new();
    for w in &worlds {
        if !families.contains(&w.family) {
            families.push(w.family.clone());
        }
    }
    let mut groups: Vec<(String, Vec<&WorldRecord>)> = families
        .iter()
        .map(|f| {
            (
                f.clone(),
                worlds.iter().filter(|w| w.family == *f).collect(),
            )
        })
        .collect();
    if families.len() > 1 {
        groups.push(("all".to_string(), worlds.iter().collect()));
    }
    let mut tables = Vec::new();
    let mut outcomes = BTreeMap::new();
    let mut paired_all = Vec::new();
    let mut md = header(meta, &worlds, &episodes);
    let mut files = Vec::new();
    for (group, ws) in &groups {
        let orders: Vec<usize> = ws.iter().map(|w| w.order).collect();
        let eps: Vec<&EpisodeRecord> = episodes
            .iter()
            .filter(|e| orders.binary_search(&e.order).is_ok())
            .collect();
        let mut rows = Vec::new();
        let mut counts = BTreeMap::new();
        for alg in &meta.algorithms {
            let (r, c) = row(alg, ws, &eps);
            rows.push(r);
            counts.insert(
                alg.clone(),
                json!({"success": c[0], "collision": c[1], "timeout": c[2], "no_path": c[3],
                       "winnable": c[4], "winnable_success": c[5],
                       "collision_ci95": wilson95(c[1], ws.len()), "timeout_ci95": wilson95(c[2], ws.len()),
                       "winnable_success_ci95": wilson95(c[5], c[4])}),
            );
        }
        let winnable = ws.iter().filter(|w| w.labels.oracle_s.is_some()).count();
        let table = Table {
            id: format!("benchmark-{group}"),
            title: format!("Suite `{}`, family `{group}`", meta.suite),
            scenario: format!(
                "{} worlds of family {group} ({winnable} winnable by the oracle)",
                ws.len()
            ),
            rows,
            notes: Vec::new(),
        };
        md.push_str(&table_markdown(&table, &METRICS));
        md.push_str(&outcome_markdown(&counts, ws.len()));
        let ps = pairs(group, &meta.algorithms, &eps);
        md.push_str(&paired_markdown(&ps));
        files.push(OutputFile {
            name: format!("bars/{}-success_pct.svg", table.id),
            contents: crate::render::render_bars(
                &table,
                "success_pct",
                crate::render::Format::Svg,
            )?,
        });
        outcomes.insert(group.clone(), json!(counts));
        paired_all.extend(ps);
        tables.push(table);
    }
    files.push(OutputFile {
        name: "scatter-time-vs-oracle.svg".to_string(),
        contents: scatter(meta, &worlds, &episodes).into_bytes(),
    });
    let mut series = BTreeMap::new();
    series.insert("benchmark/spec".to_string(), json!(meta));
    series.insert("benchmark/worlds".to_string(), json!(worlds));
    series.insert("benchmark/episodes".to_string(), json!(episodes));
    series.insert("benchmark/outcomes".to_string(), json!(outcomes));
    series.insert("benchmark/paired".to_string(), json!(paired_all));
    series.insert(
        "benchmark/timing".to_string(),
        json!({
            "label_total_ms": worlds.iter().map(|w| w.label_ms).sum::<f64>(),
            "episode_total_ms": episodes.iter().map(|e| e.compute_ms).sum::<f64>(),
            "train_total_ms": train_total(&episodes),
        }),
    );
    Ok(ExperimentOutput {
        results: Results {
            experiment: "benchmark".to_string(),
            seed: meta.seed,
            runs: 1,
            tables,
            series,
            overrides: meta.overrides.clone(),
        },
        markdown: md,
        files,
    })
}

/// QDWA's training time, once per (world, combination).
fn train_total(eps: &[EpisodeRecord]) -> f64 {
    eps.iter().map(|e| e.train_ms).sum()
}

fn header(meta: &BenchMeta, worlds: &[WorldRecord], eps: &[EpisodeRecord]) -> String {
    let mut md = format!(
        "# Experiment `benchmark`: suite `{}`\n\n\
         {} world(s){}{}, digest {}; combinations {}; avoid branch `{}`, replanning `{}`; base seed {}. \
         Every combination runs once per world with seed derive_seed(seed, 0) through the entry point of `experiment compare` (QDWA's table trained once per world and combination). \
         Success: goal without collision within the world's time limit. Rates with Wilson 95% intervals (percent); times and lengths over successful runs; \
         `time_over_oracle` is the time to goal over the oracle's best time; `barn_score` = success x t_opt / clip(t, 2 t_opt, 8 t_opt) over the winnable worlds, t_opt the oracle's time.\n\n",
        meta.suite,
        meta.worlds,
        meta.family
            .as_ref()
            .map_or(String::new(), |f| format!(" of family {f}")),
        meta.limit
            .map_or(String::new(), |l| format!(", the first {l} of each family")),
        meta.digest,
        meta.algorithms
            .iter()
            .map(|a| format!("`{a}`"))
            .collect::<Vec<_>>()
            .join(", "),
        meta.avoid,
        meta.replan,
        meta.seed
    );
    if let Some([k, n]) = meta.shard {
        let _ = writeln!(
            md,
            "This is shard {k}/{n} ({} world(s)); `iaco-qdwa experiment merge` combines the shards.\n",
            worlds.len()
        );
    }
    md.push_str("## Labels\n\n| family | worlds | drivable | winnable (oracle) | oracle time (s), mean | yardstick along the route (s), mean, where one | labelling (ms), mean |\n|---|---|---|---|---|---|---|\n");
    let mut families: Vec<&str> = Vec::new();
    for w in worlds {
        if !families.contains(&w.family.as_str()) {
            families.push(&w.family);
        }
    }
    for f in families {
        let ws: Vec<&WorldRecord> = worlds.iter().filter(|w| w.family == f).collect();
        let mean = |v: Vec<f64>| {
            if v.is_empty() {
                "-".to_string()
            } else {
                fmt_num(v.iter().sum::<f64>() / v.len() as f64)
            }
        };
        let oracle: Vec<f64> = ws.iter().filter_map(|w| w.labels.oracle_s).collect();
        let yard: Vec<f64> = ws.iter().filter_map(|w| w.labels.yardstick_s).collect();
        let _ = writeln!(
            md,
            "| {f} | {} | {} | {} | {} | {} (n = {}) | {} |",
            ws.len(),
            ws.iter().filter(|w| w.labels.drivable).count(),
            oracle.len(),
            mean(oracle.clone()),
            mean(yard.clone()),
            yard.len(),
            mean(ws.iter().map(|w| w.label_ms).collect())
        );
    }
    let _ = writeln!(
        md,
        "\n{} run(s) in all.\n\n## Results per family\n",
        eps.len()
    );
    md
}

fn outcome_markdown(counts: &BTreeMap<String, serde_json::Value>, n: usize) -> String {
    let mut md = format!(
        "Outcomes over the {n} worlds (counts): \n\n| algorithm | success | collision | timeout | no path | success over winnable |\n|---|---|---|---|---|---|\n"
    );
    for (alg, c) in counts {
        let _ = writeln!(
            md,
            "| `{alg}` | {} | {} | {} | {} | {} / {} |",
            c["success"],
            c["collision"],
            c["timeout"],
            c["no_path"],
            c["winnable_success"],
            c["winnable"]
        );
    }
    md.push('\n');
    md
}

/// An SVG scatter of every successful run's time to goal against its
/// world's oracle time, one colour per combination, with the line y = x.
fn scatter(meta: &BenchMeta, worlds: &[WorldRecord], eps: &[EpisodeRecord]) -> String {
    let oracle: BTreeMap<usize, f64> = worlds
        .iter()
        .filter_map(|w| w.labels.oracle_s.map(|t| (w.order, t)))
        .collect();
    let points: Vec<(usize, f64, f64)> = eps
        .iter()
        .filter_map(|e| {
            let o = *oracle.get(&e.order)?;
            let t = e.time_to_goal_s?;
            let a = meta.algorithms.iter().position(|x| *x == e.algorithm)?;
            Some((a, o, t))
        })
        .collect();
    let top = points
        .iter()
        .map(|p| p.1.max(p.2))
        .fold(10.0f64, f64::max)
        .ceil();
    let (w, h, m) = (640.0, 520.0, 60.0);
    let sx = |v: f64| m + v / top * (w - 2.0 * m);
    let sy = |v: f64| h - m - v / top * (h - 2.0 * m);
    let colours = [
        "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
    ];
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">Suite {}: time to goal against the oracle's time ({} successful runs)</text>\n",
        w / 2.0,
        meta.suite,
        points.len()
    );
    let _ = writeln!(
        s,
        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#888\" stroke-dasharray=\"4 4\"/>",
        sx(0.0),
        sy(0.0),
        sx(top),
        sy(0.0),
        sx(0.0),
        sy(0.0),
        sx(0.0),
        sy(top),
        sx(0.0),
        sy(0.0),
        sx(top),
        sy(top)
    );
    let step = crate::render::map::nice_step(top, 5.0);
    let mut v = 0.0;
    while v <= top + 1e-9 {
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{v}</text>\n<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{v}</text>",
            sx(v),
            sy(0.0) + 16.0,
            sx(0.0) - 6.0,
            sy(v) + 4.0
        );
        v += step;
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">oracle's best time (s)</text>\n<text x=\"16\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">time to goal (s)</text>",
        w / 2.0,
        h - 20.0,
        h / 2.0,
        h / 2.0
    );
    for (a, o, t) in &points {
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{}\" fill-opacity=\"0.6\"/>",
            sx(*o),
            sy(*t),
            colours[a % colours.len()]
        );
    }
    for (i, alg) in meta.algorithms.iter().enumerate() {
        let _ = writeln!(
            s,
            "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{}\"/><text x=\"{}\" y=\"{}\">{alg}</text>",
            m + 20.0,
            m + 10.0 + 18.0 * i as f64,
            colours[i % colours.len()],
            m + 30.0,
            m + 14.0 + 18.0 * i as f64
        );
    }
    s.push_str("</svg>\n");
    s
}
