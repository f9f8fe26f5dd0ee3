//! The planners at real map sizes: prints the tables of `docs/performance.md`.
//!
//! ```text
//! cargo run --release --example scale -- [--sizes 32,128,256,512,1024,2048]
//!     [--planners astar,theta-star,any-angle,aco,iaco,pso] [--reps 3]
//!     [--kinds random,maze] [--movingai DIR] [--queries N] [--memory PLANNER,KIND,SIZE]
//!     [--graph auto|cells|field] [--no-grid] [--cpu]
//! ```
//!
//! * **random**: `W x W` with 20 % of the cells blocked (seeded), start (1, 1),
//!   goal (W-2, W-2), both kept free; **maze**: a perfect maze of one-cell
//!   corridors (seeded depth-first carving), start (1, 1), goal (W-2, W-2)
//!   (W odd: a size `W` is carved as `W - 1` plus a blocked border column).
//! * Each cell of a table is the median of `--reps` plans (seeds 1..=reps; one
//!   plan when it takes over 10 s) of
//!   the time inside `GlobalPlanner::plan`, and the length divided by the
//!   exact any-angle optimum's on the same query (Theta*'s when `any-angle`
//!   is not among the planners). `growth` is the least-squares slope of log time against
//!   log cells over the sizes of the row (time ~ cells^k).
//! * `--movingai DIR` runs every planner on the first `--queries` lines of
//!   each `*.map.scen` of DIR (default: `../shared/benchmarks/movingai-large`,
//!   skipped with a message when absent): worst and median time, worst ratio
//!   to the any-angle optimum and to the scenario's octile optimum.
//! * `--graph` sets the colonies' `[aco] graph` (default `auto`); `--no-grid`
//!   skips the generated maps; `--cpu` times the planning thread's CPU time
//!   instead of wall time (much less disturbed by the load of a shared
//!   machine).
//! * `--memory PLANNER,KIND,SIZE` plans once and prints the process's peak
//!   resident set (`VmHWM` of `/proc/self/status`) before and after, so the
//!   planner's share of the peak can be read off (Linux only).

use std::path::{Path, PathBuf};
use std::time::Instant;

use iaco_qdwa::global::registry::{PlannerParams, planner};
use iaco_qdwa::global::{ColonyGraph, GlobalPlanner, Plan, PlannerKind};
use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::read_scen;
use iaco_qdwa::io::{MapLoadOptions, load_map};

#[path = "../benches/support/scale_maps.rs"]
mod scale_maps;
use scale_maps::{maze_map, random_map};

/// A planner whose plan takes longer than this (ms) is run once per cell of
/// the table instead of `--reps` times.
const SLOW_MS: f64 = 10_000.0;

fn timed(p: &dyn GlobalPlanner, g: &Grid, s: Cell, t: Cell, seed: u64) -> (Plan, f64) {
    try_timed(p, g, s, t, seed).expect("plan")
}

/// Time in the thread's CPU time instead of wall time (`--cpu`).
static CPU_TIME: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The calling thread's CPU time, in ms.
fn thread_cpu_ms() -> f64 {
    cpu_time::ThreadTime::try_now()
        .map(|t| t.as_duration().as_secs_f64() * 1e3)
        .unwrap_or(f64::NAN)
}

/// A timed plan, or the planner's refusal (PSO over `PSO_MAX_CELLS`).
fn try_timed(
    p: &dyn GlobalPlanner,
    g: &Grid,
    s: Cell,
    t: Cell,
    seed: u64,
) -> Result<(Plan, f64), iaco_qdwa::Error> {
    if CPU_TIME.load(std::sync::atomic::Ordering::Relaxed) {
        let c0 = thread_cpu_ms();
        let plan = p.plan(g, s, t, seed)?;
        return Ok((plan, thread_cpu_ms() - c0));
    }
    let t0 = Instant::now();
    let plan = p.plan(g, s, t, seed)?;
    Ok((plan, t0.elapsed().as_secs_f64() * 1e3))
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Least-squares slope of ln(time) against ln(cells).
fn growth(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.1 > 0.0 && p.1.is_finite())
        .map(|&(c, t)| (c.ln(), t.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

fn vm_hwm_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

struct Args {
    sizes: Vec<usize>,
    planners: Vec<PlannerKind>,
    kinds: Vec<String>,
    reps: u64,
    movingai: Option<PathBuf>,
    queries: usize,
    memory: Option<(PlannerKind, String, usize)>,
    graph: ColonyGraph,
}

fn parse_args() -> Args {
    let mut a = Args {
        sizes: vec![32, 128, 256, 512],
        planners: PlannerKind::ALL
            .into_iter()
            .filter(|k| *k != PlannerKind::AcoElitist)
            .collect(),
        kinds: vec!["random".into(), "maze".into()],
        reps: 3,
        movingai: None,
        queries: 40,
        memory: None,
        graph: ColonyGraph::Auto,
    };
    let mut it = std::env::args().skip(1);
    let mut movingai_flag = false;
    while let Some(flag) = it.next() {
        let mut val = || it.next().unwrap_or_else(|| panic!("{flag} needs a value"));
        match flag.as_str() {
            "--sizes" => a.sizes = val().split(',').map(|s| s.parse().expect("size")).collect(),
            "--planners" => {
                a.planners = val()
                    .split(',')
                    .map(|s| s.parse().expect("planner"))
                    .collect()
            }
            "--kinds" => a.kinds = val().split(',').map(String::from).collect(),
            "--reps" => a.reps = val().parse().expect("reps"),
            "--movingai" => {
                movingai_flag = true;
                a.movingai = Some(PathBuf::from(val()));
            }
            "--queries" => a.queries = val().parse().expect("queries"),
            "--memory" => {
                let v = val();
                let p: Vec<&str> = v.split(',').collect();
                a.memory = Some((
                    p[0].parse().expect("planner"),
                    p[1].to_string(),
                    p[2].parse().expect("size"),
                ));
            }
            "--no-grid" => a.sizes.clear(),
            "--cpu" => CPU_TIME.store(true, std::sync::atomic::Ordering::Relaxed),
            "--graph" => {
                a.graph = toml::Value::String(val())
                    .try_into()
                    .expect("--graph auto, cells or field")
            }
            other => panic!("unknown flag {other}"),
        }
    }
    if !movingai_flag {
        let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/benchmarks/movingai-large");
        a.movingai = Some(d);
    }
    a
}

fn map_of(kind: &str, w: usize) -> Grid {
    match kind {
        "random" => random_map(w, 20, 2026),
        "maze" => maze_map(w, 2026),
        other => panic!("unknown map kind {other}"),
    }
}

fn main() {
    let args = parse_args();
    let mut params = PlannerParams::default();
    params.aco.graph = args.graph;
    if let Some((kind, map, w)) = &args.memory {
        let g = map_of(map, *w);
        let before = vm_hwm_kb();
        let p = planner(*kind, &params).expect("planner");
        let s = Cell::new(1, 1);
        let t = Cell::new(*w as i32 - 2, *w as i32 - 2);
        let (plan, ms) = match try_timed(p.as_ref(), &g, s, t, 1) {
            Ok(r) => r,
            Err(e) => {
                println!("memory {kind} {map} {w}: refused: {e}");
                return;
            }
        };
        let after = vm_hwm_kb();
        println!(
            "memory {kind} {map} {w}: found {} length {:.3} time {ms:.1} ms; peak RSS {} kB before the plan, {} kB after",
            plan.found,
            plan.length,
            before.unwrap_or(0),
            after.unwrap_or(0)
        );
        return;
    }
    for kind in &args.kinds {
        if args.sizes.is_empty() {
            break;
        }
        println!("\n### {kind} maps (median of {} plans)\n", args.reps);
        let header: Vec<String> = args.sizes.iter().map(|w| format!("{w}")).collect();
        let reference = if args.planners.contains(&PlannerKind::AnyAngle) {
            "any-angle"
        } else {
            "theta-star"
        };
        println!(
            "| planner | {} | growth k | length / {reference} at {} |",
            header.join(" | "),
            args.sizes.last().unwrap()
        );
        println!("|---|{}---|---|", "---|".repeat(args.sizes.len()));
        let maps: Vec<Grid> = args.sizes.iter().map(|&w| map_of(kind, w)).collect();
        // The exact optimum of every size first (when asked for).
        let mut optimum = vec![f64::NAN; maps.len()];
        let mut rows: Vec<(PlannerKind, Vec<f64>, Vec<f64>)> = Vec::new();
        for &pk in &args.planners {
            let p = planner(pk, &params).expect("planner");
            let mut times = Vec::new();
            let mut lengths = Vec::new();
            for (g, &w) in maps.iter().zip(&args.sizes) {
                let s = Cell::new(1, 1);
                let t = Cell::new(w as i32 - 2, w as i32 - 2);
                let mut ts = Vec::new();
                let mut ls = Vec::new();
                for seed in 1..=args.reps {
                    let Ok((plan, ms)) = try_timed(p.as_ref(), g, s, t, seed) else {
                        eprintln!("  {kind} {w} {pk}: refused (map too large)");
                        ts.push(f64::NAN);
                        ls.push(f64::NAN);
                        break;
                    };
                    ts.push(ms);
                    ls.push(if plan.found { plan.length } else { f64::NAN });
                    eprintln!(
                        "  {kind} {w} {pk} seed {seed}: {ms:.1} ms, length {:.3}",
                        plan.length
                    );
                    if ms > SLOW_MS {
                        break;
                    }
                }
                times.push(median(&mut ts));
                lengths.push(median(&mut ls));
            }
            if pk == PlannerKind::AnyAngle
                || (pk == PlannerKind::ThetaStar && !args.planners.contains(&PlannerKind::AnyAngle))
            {
                optimum.clone_from(&lengths);
            }
            rows.push((pk, times, lengths));
        }
        for (pk, times, lengths) in &rows {
            let cells: Vec<(f64, f64)> = args
                .sizes
                .iter()
                .zip(times)
                .map(|(&w, &t)| ((w * w) as f64, t))
                .collect();
            let cols: Vec<String> = times.iter().map(|t| fmt_ms(*t)).collect();
            let last = lengths.len() - 1;
            println!(
                "| {pk} | {} | {:.2} | {:.3} |",
                cols.join(" | "),
                growth(&cells),
                lengths[last] / optimum[last]
            );
        }
    }
    if let Some(dir) = &args.movingai {
        movingai(dir, &args, &params);
    }
}

fn fmt_ms(ms: f64) -> String {
    if ms.is_nan() {
        "refused".to_string()
    } else if ms >= 1000.0 {
        format!("{:.2} s", ms / 1000.0)
    } else if ms >= 10.0 {
        format!("{ms:.0} ms")
    } else {
        format!("{ms:.2} ms")
    }
}

fn movingai(dir: &Path, args: &Args, params: &PlannerParams) {
    let Ok(read) = std::fs::read_dir(dir) else {
        println!(
            "\n(no MovingAI maps: {} is not readable; skipped)",
            dir.display()
        );
        return;
    };
    let mut scens: Vec<PathBuf> = read
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".map.scen"))
        .collect();
    scens.sort();
    println!(
        "\n### MovingAI large maps (first {} queries of each)\n",
        args.queries
    );
    println!(
        "| map | planner | median time | worst time | worst length / any-angle | worst length / octile optimum |"
    );
    println!("|---|---|---|---|---|---|");
    for scen in scens {
        let map = PathBuf::from(scen.to_string_lossy().trim_end_matches(".scen").to_string());
        let grid = load_map(&map, &MapLoadOptions::default()).expect("map");
        let entries = read_scen(&scen).expect("scen");
        let entries: Vec<_> = entries.into_iter().take(args.queries).collect();
        let name = map.file_name().unwrap().to_string_lossy().to_string();
        let mut optimum = vec![f64::NAN; entries.len()];
        let mut planners = args.planners.clone();
        // The any-angle optimum first: the others are compared with it.
        planners.sort_by_key(|k| *k != PlannerKind::AnyAngle);
        for pk in planners {
            let p = planner(pk, params).expect("planner");
            let mut ts = Vec::new();
            let (mut worst_aa, mut worst_oct) = (0.0f64, 0.0f64);
            for (qi, e) in entries.iter().enumerate() {
                let (plan, ms) = timed(p.as_ref(), &grid, e.start, e.goal, 1);
                ts.push(ms);
                let len = if plan.found {
                    plan.length
                } else {
                    f64::INFINITY
                };
                if pk == PlannerKind::AnyAngle {
                    optimum[qi] = len;
                }
                worst_aa = worst_aa.max(len / optimum[qi]);
                worst_oct = worst_oct.max(len / e.optimal);
            }
            let worst_t = ts.iter().cloned().fold(0.0, f64::max);
            println!(
                "| {name} | {pk} | {} | {} | {:.3} | {:.3} |",
                fmt_ms(median(&mut ts)),
                fmt_ms(worst_t),
                worst_aa,
                worst_oct
            );
        }
    }
}
