//! The ant colony planners (`aco`, `iaco`, `aco-elitist`) and greedy pruning,
//! checked against brute force: every segment of every path is tested with
//! `segment_meets_cell` against every blocked cell, the reference optimum is
//! a visibility-graph Dijkstra over cell centres.
//!
//! The `#[ignore]`d tests are the measurements behind the defaults of
//! `AcoParams` and the figures of docs/algorithms.md; rerun them with
//! `cargo test --test library aco:: -- --ignored --nocapture`.

use crate::support;

use std::path::Path;
use std::time::Instant;

use iaco_qdwa::global::aco_params::{AdaptiveDeposit, Heuristic, StuckRule};
use iaco_qdwa::global::{Aco, AcoElitist, AcoParams, GlobalPlanner, Iaco, Plan, prune};
use iaco_qdwa::grid::{Cell, Grid, line_of_sight, path_length};
use iaco_qdwa::io::movingai::{ScenEntry, read_map, read_scen};
use support::{data, segment_free};

fn random_map() -> (Grid, Vec<ScenEntry>) {
    let g = read_map(&data("random-32-32-20.map")).unwrap();
    let s = read_scen(&data("random-32-32-20-random-1.scen")).unwrap();
    (g, s)
}

fn planners(p: &AcoParams) -> Vec<Box<dyn GlobalPlanner>> {
    vec![
        Box::new(Aco::new(p.clone()).unwrap()),
        Box::new(AcoElitist::new(p.clone()).unwrap()),
        Box::new(Iaco::new(p.clone()).unwrap()),
    ]
}

fn assert_valid(g: &Grid, plan: &Plan, start: Cell, goal: Cell, who: &str) {
    assert!(plan.found, "{who}: no path {start} -> {goal}");
    assert_eq!(plan.path.first(), Some(&start), "{who}");
    assert_eq!(plan.path.last(), Some(&goal), "{who}");
    for w in plan.path.windows(2) {
        assert!(
            segment_free(g, w[0], w[1]),
            "{who}: {} -> {} not free",
            w[0],
            w[1]
        );
    }
    assert!(
        (plan.length - path_length(&plan.path)).abs() < 1e-9,
        "{who}"
    );
    let its = plan.iterations.unwrap();
    assert_eq!(plan.best_per_iteration.len(), its, "{who}");
    let c = plan.converged_at.unwrap();
    assert!((1..=its).contains(&c), "{who}");
    assert!(
        plan.explored.contains(&start) && plan.explored.contains(&goal),
        "{who}"
    );
}

/// Exact any-angle optimum between cell centres: Dijkstra on the visibility
/// graph of all free cells (O(n^2), fine for test maps).
struct Visibility {
    free: Vec<Cell>,
    index: Vec<usize>,
    sees: Vec<bool>,
}

impl Visibility {
    fn new(g: &Grid) -> Self {
        let free: Vec<Cell> = (0..g.width() * g.height())
            .map(|i| g.cell_of(i))
            .filter(|&c| g.is_free(c))
            .collect();
        let mut index = vec![usize::MAX; g.width() * g.height()];
        for (k, &c) in free.iter().enumerate() {
            index[g.index(c)] = k;
        }
        let n = free.len();
        let mut sees = vec![false; n * n];
        for a in 0..n {
            for b in a + 1..n {
                let v = line_of_sight(g, free[a], free[b]);
                sees[a * n + b] = v;
                sees[b * n + a] = v;
            }
        }
        Visibility { free, index, sees }
    }

    fn shortest(&self, g: &Grid, s: Cell, t: Cell) -> f64 {
        let n = self.free.len();
        let (s, t) = (self.index[g.index(s)], self.index[g.index(t)]);
        let mut dist = vec![f64::INFINITY; n];
        let mut done = vec![false; n];
        dist[s] = 0.0;
        for _ in 0..n {
            let mut u = usize::MAX;
            let mut best = f64::INFINITY;
            for v in 0..n {
                if !done[v] && dist[v] < best {
                    best = dist[v];
                    u = v;
                }
            }
            if u == usize::MAX || u == t {
                break;
            }
            done[u] = true;
            for v in 0..n {
                if !done[v] && self.sees[u * n + v] {
                    let d = best + self.free[u].distance(self.free[v]);
                    if d < dist[v] {
                        dist[v] = d;
                    }
                }
            }
        }
        dist[t]
    }
}

#[test]
fn paths_are_free_and_end_at_the_endpoints() {
    let (g, scen) = random_map();
    let p = AcoParams::default();
    for planner in planners(&p) {
        for (i, q) in scen.iter().take(6).enumerate() {
            let plan = planner.plan(&g, q.start, q.goal, 11 + i as u64).unwrap();
            assert_valid(&g, &plan, q.start, q.goal, planner.name());
            // Grid-walk planners move between neighbours; their length is at least octile.
            assert!(plan.length >= q.start.distance(q.goal) - 1e-9);
            if planner.name() != "iaco" {
                assert!(plan.length >= q.optimal - 1e-6, "{}", planner.name());
                for w in plan.path.windows(2) {
                    assert!(g.neighbours(w[0]).any(|(c, _)| c == w[1]));
                }
            }
        }
    }
}

#[test]
fn every_choice_gives_valid_paths() {
    let (g, scen) = random_map();
    let q = &scen[3];
    for heuristic in [Heuristic::StepDistance, Heuristic::GoalDistance] {
        for stuck in [StuckRule::Die, StuckRule::Backtrack] {
            for adaptive_deposit in [AdaptiveDeposit::Literal, AdaptiveDeposit::RankConsistent] {
                let p = AcoParams {
                    heuristic,
                    stuck,
                    adaptive_deposit,
                    ants: 20,
                    iterations: 20,
                    ..AcoParams::default()
                };
                for planner in planners(&p) {
                    let plan = planner.plan(&g, q.start, q.goal, 5).unwrap();
                    let who = format!(
                        "{} {heuristic:?} {stuck:?} {adaptive_deposit:?}",
                        planner.name()
                    );
                    if plan.found {
                        assert_valid(&g, &plan, q.start, q.goal, &who);
                    } else {
                        // Only the uninformed literal heuristic with dying ants may fail here.
                        assert_eq!(
                            (heuristic, stuck),
                            (Heuristic::StepDistance, StuckRule::Die),
                            "{who}"
                        );
                        assert!(plan.path.is_empty());
                    }
                }
            }
        }
    }
}

#[test]
fn same_seed_same_path() {
    let (g, scen) = random_map();
    let q = &scen[0];
    for planner in planners(&AcoParams::default()) {
        let a = planner.plan(&g, q.start, q.goal, 42).unwrap();
        let b = planner.plan(&g, q.start, q.goal, 42).unwrap();
        assert_eq!(a, b, "{}", planner.name());
    }
    // The colony is stochastic: over a few seeds the classic ACO does not
    // always return the same walk.
    let aco = Aco::default();
    let paths: Vec<Vec<Cell>> = (0..5)
        .map(|s| aco.plan(&g, q.start, q.goal, s).unwrap().path)
        .collect();
    assert!(paths.iter().any(|p| p != &paths[0]));
}

#[test]
fn unreachable_goal_is_not_found() {
    // The goal is walled in.
    let g = Grid::from_rows(&["........", "......#.", ".....#.#", "......#."]).unwrap();
    for planner in planners(&AcoParams::default()) {
        let plan = planner
            .plan(&g, Cell::new(0, 0), Cell::new(6, 2), 1)
            .unwrap();
        assert!(!plan.found, "{}", planner.name());
        assert!(plan.path.is_empty());
        assert_eq!(plan.iterations, Some(0));
    }
    // Start or goal on a wall is bad input, not a panic.
    let e = Iaco::default()
        .plan(&g, Cell::new(6, 1), Cell::new(0, 0), 1)
        .unwrap_err();
    assert_eq!(e.kind(), iaco_qdwa::ErrorKind::BadInput);
    let e = Aco::default()
        .plan(&g, Cell::new(0, 0), Cell::new(99, 0), 1)
        .unwrap_err();
    assert_eq!(e.field(), Some("goal"));
}

#[test]
fn ants_that_never_arrive_end_as_no_path() {
    // A long dead-end corridor off a big room, literal heuristic, dying ants
    // and a tiny budget: the goal is reachable but no ant gets there.
    let mut rows = vec!["#".repeat(40); 3];
    rows[1] = format!("{}{}", ".".repeat(39), "#");
    let g = Grid::from_rows(&rows).unwrap();
    let p = AcoParams {
        heuristic: Heuristic::StepDistance,
        stuck: StuckRule::Die,
        step_budget: 1.0,
        ants: 5,
        iterations: 5,
        ..AcoParams::default()
    };
    // Budget 1 x 120 cells is enough for the 38-step corridor, so it is found...
    let plan = Aco::new(p.clone())
        .unwrap()
        .plan(&g, Cell::new(0, 1), Cell::new(38, 1), 2)
        .unwrap();
    assert!(plan.found);
    assert!((plan.length - 38.0).abs() < 1e-9);
    // ...and on an open 60 x 60 room the literal heuristic with dying ants may
    // miss the far corner, but the run ends with consistent bookkeeping.
    let g = Grid::new(60, 60).unwrap();
    let plan = Aco::new(p)
        .unwrap()
        .plan(&g, Cell::new(0, 0), Cell::new(59, 59), 2)
        .unwrap();
    assert_eq!(plan.found, !plan.path.is_empty());
    assert_eq!(plan.best_per_iteration.len(), 5);
    if !plan.found {
        assert!(plan.best_per_iteration.iter().all(|l| l.is_infinite()));
        assert_eq!(plan.converged_at, None);
    }
}

#[test]
fn bad_parameters_are_rejected() {
    for (f, field) in [
        (
            Box::new(|p: &mut AcoParams| p.ants = 0) as Box<dyn Fn(&mut AcoParams)>,
            "ants",
        ),
        (Box::new(|p: &mut AcoParams| p.rho = f64::NAN), "rho"),
        (Box::new(|p: &mut AcoParams| p.alpha = f64::NAN), "alpha"),
        (Box::new(|p: &mut AcoParams| p.q = -1.0), "q"),
        (
            Box::new(|p: &mut AcoParams| p.tau_min = f64::NAN),
            "tau_min",
        ),
    ] {
        let mut p = AcoParams::default();
        f(&mut p);
        assert_eq!(p.validate().unwrap_err().field(), Some(field));
        assert!(Aco::new(p.clone()).is_err());
        assert!(Iaco::new(p.clone()).is_err());
        assert!(AcoElitist::new(p).is_err());
    }
}

#[test]
fn extreme_feedback_keeps_iaco_finite() {
    let (g, scen) = random_map();
    let q = &scen[0];
    let p = AcoParams {
        phi: 1e6,
        q: 1e-9,
        iterations: 30,
        ..AcoParams::default()
    };
    let plan = Iaco::new(p).unwrap().plan(&g, q.start, q.goal, 9).unwrap();
    assert_valid(&g, &plan, q.start, q.goal, "iaco phi=1e6");
    assert!(plan.length.is_finite());
}

#[test]
fn pruning_keeps_endpoints_and_never_lengthens() {
    let (g, scen) = random_map();
    for (i, q) in scen.iter().take(10).enumerate() {
        let raw = Aco::default().plan(&g, q.start, q.goal, i as u64).unwrap();
        let pruned = prune::greedy_los(&g, &raw.path);
        assert_eq!(pruned.first(), raw.path.first());
        assert_eq!(pruned.last(), raw.path.last());
        assert!(path_length(&pruned) <= raw.length + 1e-9);
        for w in pruned.windows(2) {
            assert!(segment_free(&g, w[0], w[1]));
        }
        // Farthest-in-sight: no kept node sees a node beyond its successor.
        for k in 0..pruned.len().saturating_sub(2) {
            let at = raw.path.iter().position(|&c| c == pruned[k]).unwrap();
            let nx = raw.path.iter().position(|&c| c == pruned[k + 1]).unwrap();
            for later in &raw.path[nx + 1..] {
                assert!(!line_of_sight(&g, raw.path[at], *later));
            }
        }
    }
}

#[test]
fn iaco_beats_aco_on_turns_and_convergence() {
    let (g, scen) = random_map();
    let p = AcoParams::default();
    let (aco, iaco) = (Aco::new(p.clone()).unwrap(), Iaco::new(p).unwrap());
    let (mut ta, mut ti, mut ca, mut ci, mut la, mut li) = (0, 0, 0, 0, 0.0, 0.0);
    for (i, q) in scen.iter().skip(100).take(12).enumerate() {
        let a = aco.plan(&g, q.start, q.goal, i as u64).unwrap();
        let b = iaco.plan(&g, q.start, q.goal, i as u64).unwrap();
        ta += a.turns;
        ti += b.turns;
        ca += a.converged_at.unwrap();
        ci += b.converged_at.unwrap();
        la += a.length;
        li += b.length;
    }
    assert!(ti < ta, "turns iaco {ti} aco {ta}");
    assert!(ci < ca, "convergence iaco {ci} aco {ca}");
    assert!(li < la, "length iaco {li} aco {la}");
}

/// A map with queries (start, goal, any-angle optimum).
type QuerySet = (Grid, Vec<(Cell, Cell, f64)>);

/// One configuration measured on a set of queries: mean length ratio to the
/// any-angle optimum, success rate, mean convergence iteration, mean time.
struct Measure {
    ratio: f64,
    success: f64,
    converged: f64,
    turns: f64,
    ms: f64,
}

fn measure(planner: &dyn GlobalPlanner, maps: &[QuerySet], seeds: u64) -> Measure {
    let (mut ratio, mut ok, mut conv, mut turns, mut ms, mut n) =
        (0.0, 0usize, 0.0, 0.0, 0.0, 0usize);
    for (g, queries) in maps {
        for &(s, t, opt) in queries {
            for seed in 0..seeds {
                let t0 = Instant::now();
                let plan = planner.plan(g, s, t, seed).unwrap();
                ms += t0.elapsed().as_secs_f64() * 1e3;
                n += 1;
                if plan.found {
                    ok += 1;
                    ratio += plan.length / opt;
                    conv += plan.converged_at.unwrap_or(0) as f64;
                    turns += plan.turns as f64;
                }
            }
        }
    }
    let k = ok.max(1) as f64;
    Measure {
        ratio: ratio / k,
        success: ok as f64 / n as f64,
        converged: conv / k,
        turns: turns / k,
        ms: ms / n as f64,
    }
}

/// The tuning set: queries the experiments never report (random-32-32-20
/// lines 51-100 and arena.map buckets 6-12, one query each), with their
/// any-angle optimum.
fn tuning_set() -> Vec<QuerySet> {
    let (g, scen) = random_map();
    let vis = Visibility::new(&g);
    let qs = scen[50..100]
        .iter()
        .map(|q| (q.start, q.goal, vis.shortest(&g, q.start, q.goal)))
        .collect();
    let arena = read_map(&data("arena.map")).unwrap();
    let ascen = read_scen(&data("arena.map.scen")).unwrap();
    let avis = Visibility::new(&arena);
    let aq = ascen
        .iter()
        .filter(|q| q.bucket >= 6)
        .step_by(10)
        .map(|q| (q.start, q.goal, avis.shortest(&arena, q.start, q.goal)))
        .collect();
    vec![(g, qs), (arena, aq)]
}

#[test]
#[ignore = "measurement: cargo test --test library aco:: -- --ignored --nocapture"]
fn measure_choices() {
    let set = tuning_set();
    let base = AcoParams::default();
    let mut runs: Vec<(&str, String, Box<dyn GlobalPlanner>)> = Vec::new();
    // Eq. 2 and the stuck rule, on classic ACO.
    for heuristic in [Heuristic::StepDistance, Heuristic::GoalDistance] {
        for stuck in [StuckRule::Die, StuckRule::Backtrack] {
            let p = AcoParams {
                heuristic,
                stuck,
                ..base.clone()
            };
            runs.push((
                "aco",
                format!("{heuristic:?}, {stuck:?}"),
                Box::new(Aco::new(p).unwrap()),
            ));
        }
    }
    // The stuck rule and Eq. 6's reading, on IACO, over phi.
    for stuck in [StuckRule::Die, StuckRule::Backtrack] {
        let p = AcoParams {
            stuck,
            ..base.clone()
        };
        runs.push((
            "iaco",
            format!("{stuck:?}"),
            Box::new(Iaco::new(p).unwrap()),
        ));
    }
    for phi in [0.0, 0.02, 0.05, 0.1] {
        for adaptive_deposit in [AdaptiveDeposit::Literal, AdaptiveDeposit::RankConsistent] {
            let p = AcoParams {
                phi,
                adaptive_deposit,
                ..base.clone()
            };
            runs.push((
                "iaco",
                format!("phi = {phi}, {adaptive_deposit:?}"),
                Box::new(Iaco::new(p).unwrap()),
            ));
        }
    }
    for prune_candidates in [0, 1, 3, 10] {
        let p = AcoParams {
            prune_candidates,
            ..base.clone()
        };
        runs.push((
            "iaco",
            format!("prune_candidates = {prune_candidates}"),
            Box::new(Iaco::new(p).unwrap()),
        ));
    }
    runs.push((
        "aco-elitist",
        "defaults".into(),
        Box::new(AcoElitist::new(base.clone()).unwrap()),
    ));
    println!("{base:?}");
    println!(
        "| planner | setting | length / any-angle | success | converged_at | turns | ms (test profile) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (name, setting, planner) in runs {
        let m = measure(planner.as_ref(), &set, 4);
        println!(
            "| {name} | {setting} | {:.4} | {:.3} | {:.1} | {:.2} | {:.1} |",
            m.ratio, m.success, m.converged, m.turns, m.ms
        );
        assert!(m.success > 0.9, "{name} {setting}");
    }
}

#[test]
#[ignore = "measurement: cargo test --test library aco:: -- --ignored --nocapture"]
fn measure_quality_on_random_map() {
    // The quality target: iaco within 2 % of the any-angle optimum on the first
    // 50 queries of random-32-32-20-random-1.scen.
    let (g, scen) = random_map();
    let vis = Visibility::new(&g);
    let qs: Vec<(Cell, Cell, f64)> = scen[..50]
        .iter()
        .map(|q| (q.start, q.goal, vis.shortest(&g, q.start, q.goal)))
        .collect();
    let set = vec![(g, qs)];
    for planner in planners(&AcoParams::default()) {
        let m = measure(planner.as_ref(), &set, 3);
        println!(
            "{}: length / any-angle {:.4}, success {:.3}, converged_at {:.1}, turns {:.2}, {:.2} ms",
            planner.name(),
            m.ratio,
            m.success,
            m.converged,
            m.turns,
            m.ms
        );
        // Every query of a connected benchmark map is solved; IACO meets
        // the target.
        assert_eq!(m.success, 1.0, "{}", planner.name());
        if planner.name() == "iaco" {
            assert!(m.ratio <= 1.02, "iaco: {:.4} of the optimum", m.ratio);
        }
    }
}

fn experiment_config(runs: usize, jobs: usize) -> iaco_qdwa::experiment::ExperimentConfig {
    iaco_qdwa::experiment::ExperimentConfig {
        runs: Some(runs),
        seed: 7,
        jobs,
        progress: None,
        overrides: Vec::new(),
        compare: Default::default(),
    }
}

#[test]
fn static_experiment_tables() {
    // That the numbers do not depend on `--jobs` is checked byte for byte by
    // tests/determinism.rs; here one run (on two threads) is checked for shape.
    use iaco_qdwa::experiment::static_planning;
    let a = static_planning::run(&experiment_config(3, 2)).unwrap();
    let r = &a.results;
    assert_eq!(r.experiment, "static");
    assert_eq!(r.runs, 3);
    assert_eq!(r.tables.len(), 2);
    for ta in &r.tables {
        let names: Vec<&str> = ta.rows.iter().map(|r| r.algorithm.as_str()).collect();
        assert_eq!(
            names,
            [
                "aco",
                "aco-elitist",
                "iaco",
                "astar",
                "theta-star",
                "any-angle"
            ]
        );
        for ra in &ta.rows {
            assert_eq!(ra.success_rate, 1.0, "{} on {}", ra.algorithm, ta.scenario);
        }
        let opt = ta.rows[5].metrics["length"].mean;
        for row in &ta.rows {
            assert!(
                row.metrics["length"].mean >= opt - 1e-9,
                "{}",
                row.algorithm
            );
        }
        let iaco = &ta.rows[2];
        assert!(iaco.paper.contains_key("turns") && iaco.paper.contains_key("time_ms"));
        assert!(
            r.series
                .contains_key(&format!("{}-convergence", ta.scenario))
        );
        assert!(!ta.notes.is_empty());
    }
    assert_eq!(r.tables[0].rows[0].paper["length"], 36.382);
    assert!(a.markdown.contains("Table 3") && a.markdown.contains("Table 4"));
    assert_eq!(a.files.len(), 4);
    assert!(a.files.iter().all(|f| f.contents.starts_with(b"<svg")));
    let e = static_planning::run(&experiment_config(0, 1)).unwrap_err();
    assert_eq!(e.field(), Some("runs"));
}

#[test]
#[ignore = "the full Section 5.1 run: cargo test --release --test library aco::static_experiment_full -- --ignored --nocapture"]
fn static_experiment_full() {
    use iaco_qdwa::experiment::{static_planning, write_output};
    let cfg = iaco_qdwa::experiment::ExperimentConfig {
        runs: None,
        seed: 1,
        jobs: 1,
        progress: None,
        overrides: Vec::new(),
        compare: Default::default(),
    };
    let out = static_planning::run(&cfg).unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/static-experiment");
    write_output(&dir, &out).unwrap();
    println!("{}", out.markdown);
}

#[test]
fn iaco_is_near_the_any_angle_optimum_on_the_paper_maps() {
    use iaco_qdwa::global::PlannerKind;
    use iaco_qdwa::global::registry::exact_planner;
    for name in ["static-simple", "static-complex"] {
        let sc = iaco_qdwa::scenario::load(name).unwrap();
        let (s, t) = (sc.start_cell().unwrap(), sc.goal_cell().unwrap());
        let g = &sc.known;
        let opt = exact_planner(PlannerKind::AnyAngle)
            .unwrap()
            .plan(g, s, t, 0)
            .unwrap();
        // The project's any-angle planner agrees with the brute-force visibility graph.
        assert!((opt.length - Visibility::new(g).shortest(g, s, t)).abs() < 1e-9);
        let (mut li, mut ti, mut ta) = (0.0, 0, 0);
        for seed in 0..5 {
            let p = Iaco::default().plan(g, s, t, seed).unwrap();
            assert_valid(g, &p, s, t, name);
            li += p.length / 5.0;
            ti += p.turns;
            ta += Aco::default().plan(g, s, t, seed).unwrap().turns;
        }
        assert!(
            li <= 1.02 * opt.length,
            "{name}: iaco {li} vs optimum {}",
            opt.length
        );
        assert!(ti < ta, "{name}: turns iaco {ti} aco {ta}");
    }
}
