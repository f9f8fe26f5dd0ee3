//! `experiment paper`: every table of the paper in one run: static global
//! planning (Tables 3-4, [`static_planning`]), DWA vs QDWA (Table 6,
//! [`local_planning`]), the hybrids on the dense dynamic map (Table 7,
//! [`dynamic`]) and the ablation (Table 8, [`ablation`]); and, beyond the
//! paper, Table 7 with the movers' phases drawn per run ([`phases`]).
//!
//! One `results.json` (experiment `paper`, all tables; series and figures
//! of each part under its prefix: `static/`, `local/`, `dynamic/`) and one
//! `report.md` that puts each table beside the paper's surviving numbers and
//! lists the claims that hold and those that do not.
//!
//! The dynamic and ablation parts share their State 1 runs: a run depends
//! only on its algorithm, scenario and seed, so `aco-dwa` and `iaco-qdwa` in
//! State 1 are run once and used in both tables (the numbers are those that
//! `experiment dynamic` and `experiment ablation` give on their own).
//!
//! `--runs N` sets every part's run count; without it each part uses the
//! paper's (50 for the static maps, 30 for the others). `Results::runs` is
//! the dynamic count.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Instant;

use serde_json::json;

use crate::error::Result;
use crate::experiment::Table;
use crate::experiment::dynamic::{self, ALGORITHMS};
use crate::experiment::{
    ExperimentConfig, ExperimentOutput, OutputFile, Results, ablation, local_planning, phases,
    static_planning,
};
use crate::pipeline::Combo;
use crate::scenario::Scenario;

/// Prefixes a sub-experiment's series keys and file names with `name/`.
fn absorb(
    name: &str,
    out: ExperimentOutput,
    series: &mut BTreeMap<String, serde_json::Value>,
    files: &mut Vec<OutputFile>,
) -> (Vec<crate::experiment::Table>, String) {
    for (k, v) in out.results.series {
        series.insert(format!("{name}/{k}"), v);
    }
    for f in out.files {
        files.push(OutputFile {
            name: format!("{name}/{}", f.name),
            contents: f.contents,
        });
    }
    (out.results.tables, out.markdown)
}

/// Demotes every markdown heading by one level.
fn demote(md: &str) -> String {
    md.lines()
        .map(|l| {
            if l.starts_with('#') {
                format!("#{l}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// Runs the protocol (see the module documentation).
pub fn run(cfg: &ExperimentConfig) -> Result<ExperimentOutput> {
    let clock = Instant::now();
    let mut series = BTreeMap::new();
    let mut files = Vec::new();
    let mut tables = Vec::new();
    let mut parts = Vec::new();
    let mut timings = Vec::new();

    let t = Instant::now();
    let (tb, md) = absorb(
        "static",
        static_planning::run(cfg)?,
        &mut series,
        &mut files,
    );
    timings.push(("static", t.elapsed().as_secs_f64()));
    tables.extend(tb);
    parts.push(md);

    let t = Instant::now();
    let (tb, md) = absorb("local", local_planning::run(cfg)?, &mut series, &mut files);
    timings.push(("local", t.elapsed().as_secs_f64()));
    tables.extend(tb);
    parts.push(md);

    // Dynamic (both states) and ablation (State 1) in one batch of runs.
    let t = Instant::now();
    let runs = dynamic::run_count(cfg)?;
    let scenarios = dynamic::load_states(cfg)?;
    let mut pairs: Vec<(&Scenario, Combo)> = Vec::new();
    for sc in &scenarios {
        let combos: Vec<Combo> = if sc.name == ablation::SCENARIO {
            let mut v = ALGORITHMS.to_vec();
            v.extend(
                ablation::VARIANTS
                    .iter()
                    .filter(|c| !ALGORITHMS.contains(c)),
            );
            v
        } else {
            ALGORITHMS.to_vec()
        };
        pairs.extend(combos.into_iter().map(|c| (sc, c)));
    }
    let blocks = dynamic::run_blocks(cfg, &pairs, runs)?;
    let yield_blocks = dynamic::run_yield_blocks(cfg, &scenarios, runs, None, &[])?;
    let dynamic_blocks: Vec<dynamic::Block> = blocks
        .iter()
        .filter(|b| ALGORITHMS.contains(&b.combo))
        .cloned()
        .collect();
    let mut dynamic_out = dynamic::output(cfg, runs, &scenarios, &dynamic_blocks, &yield_blocks)?;
    dynamic::append_fig8a(cfg, runs, &mut dynamic_out)?;
    let (tb, md) = absorb("dynamic", dynamic_out, &mut series, &mut files);
    tables.extend(tb);
    parts.push(md);
    let state1 = scenarios
        .iter()
        .find(|s| s.name == ablation::SCENARIO)
        .unwrap_or(&scenarios[0]);
    let (t8, md8, fails8) = ablation_part(state1, &blocks, runs);
    series.insert("ablation/failures".to_string(), fails8);
    tables.push(t8);
    parts.push(md8);
    timings.push(("dynamic + ablation", t.elapsed().as_secs_f64()));

    // Beyond the paper: Table 7 with the movers' phases drawn per run (QDWA's
    // tables are those trained above: same scenarios, combinations and seed).
    let t = Instant::now();
    let (tb, md) = absorb(
        "phases",
        phases::run_reusing(cfg, &blocks, &yield_blocks)?,
        &mut series,
        &mut files,
    );
    timings.push((
        "dynamic-phases (beyond the paper)",
        t.elapsed().as_secs_f64(),
    ));
    tables.extend(tb);
    parts.push(md);

    let mut md = summary(cfg, &tables, &timings, clock.elapsed().as_secs_f64());
    for p in parts {
        md.push_str(&demote(&p));
        md.push('\n');
    }
    Ok(ExperimentOutput {
        results: Results::new("paper", cfg, runs, tables, series),
        markdown: md,
        files,
    })
}
/// The ablation part (Table 8) from the State 1 runs of the dynamic part:
/// its table, its report section and its failures (for the series).
fn ablation_part(
    state1: &Scenario,
    blocks: &[dynamic::Block],
    runs: usize,
) -> (Table, String, serde_json::Value) {
    let (t8, fails8) = ablation::table(state1, blocks);
    let ablation_blocks: Vec<dynamic::Block> = blocks
        .iter()
        .filter(|b| b.scenario == ablation::SCENARIO && ablation::VARIANTS.contains(&b.combo))
        .cloned()
        .collect();
    let mut md8 = format!(
        "# Experiment `ablation` (Section 5.4, Table 8)\n\nScenario `{}`, {runs} runs per variant, the protocol and the State 1 runs of the dynamic part.\n\n",
        ablation::SCENARIO
    );
    md8.push_str(&dynamic::report_body(
        std::slice::from_ref(&t8),
        &fails8,
        &ablation_blocks,
    ));
    (t8, md8, json!(fails8))
}

/// The report's head: the claims of the paper checked (every table's
/// notes), the wall time of the parts and the figures.
fn summary(
    cfg: &ExperimentConfig,
    tables: &[Table],
    timings: &[(&str, f64)],
    total: f64,
) -> String {
    let mut md = format!(
        "# Experiment `paper`: every table of the paper\n\nBase seed {}, {} worker thread(s). \
         Each part below puts our numbers beside the paper's surviving ones; the claims it checks are \
         collected here first.\n\n## Claims of the paper, checked\n\n",
        cfg.seed, cfg.jobs
    );
    for t in tables {
        if t.notes.is_empty() {
            continue;
        }
        let _ = writeln!(md, "**{}** (`{}`)\n", t.title, t.id);
        for n in &t.notes {
            let _ = writeln!(md, "- {n}");
        }
        md.push('\n');
    }
    md.push_str("## Wall time of the parts (this run)\n\n");
    for (name, s) in timings {
        let _ = writeln!(md, "- {name}: {s:.1} s");
    }
    let _ = writeln!(md, "- total: {:.1} s\n", total);
    md.push_str(
        "Figures: `static/` (convergence curves, paths), `local/figure7.csv`, `dynamic/fig9-*.svg` \
         (trajectories of run 0; run files beside them, `iaco-qdwa render FILE.json --out X.html` replays one).\n\n",
    );
    md
}
