//! QDWA (Section 3.2): the planner's commands stay in DWA's window and are
//! admissible, frozen mode does not learn, learning mode follows Eq. 23, a
//! saved table gives the same decisions.

use iaco_qdwa::grid::distance::DistanceField;
use iaco_qdwa::grid::{Grid, Point};
use iaco_qdwa::local::qdwa::{Mode, QdwaPlanner};
use iaco_qdwa::local::qdwa_params::Coupling;
use iaco_qdwa::local::qtable::QTable;
use iaco_qdwa::local::{
    Dwa, DwaParams, LocalContext, LocalPlanner, QdwaParams, RobotState, SensedObstacle,
};
use iaco_qdwa::rng::rng_from_seed;
use iaco_qdwa::scenario::RobotSpec;
use rand::RngExt;

fn robot() -> RobotSpec {
    RobotSpec::paper([2.0, 2.0])
}

fn grid() -> Grid {
    let mut rows: Vec<String> = (0..20).map(|_| ".".repeat(20)).collect();
    rows[8] = "........####........".to_string();
    Grid::from_rows(&rows).unwrap()
}

fn planner(params: QdwaParams, mode: Mode, seed: u64) -> QdwaPlanner {
    let table = QdwaPlanner::initial_table(&params, &robot()).unwrap();
    QdwaPlanner::new(Dwa::new(DwaParams::default()), params, table, mode, seed).unwrap()
}

/// Random contexts: positions, headings, speeds and a few sensed obstacles.
fn random_state(rng: &mut iaco_qdwa::rng::ProjectRng) -> (RobotState, Vec<SensedObstacle>) {
    let r = robot();
    let state = RobotState {
        x: rng.random_range(1.0..19.0),
        y: rng.random_range(1.0..19.0),
        theta: rng.random_range(-3.2..3.2),
        v: rng.random_range(0.0..r.max_speed),
        omega: rng.random_range(-r.max_yaw_rate..r.max_yaw_rate),
    };
    let n = rng.random_range(0..4);
    let sensed = (0..n)
        .map(|_| SensedObstacle {
            position: Point::new(
                state.x + rng.random_range(-2.5..2.5),
                state.y + rng.random_range(-2.5..2.5),
            ),
            radius: 0.5,
            velocity: Point::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)),
        })
        .collect();
    (state, sensed)
}

#[test]
fn commands_lie_in_the_window_and_are_admissible_when_one_exists() {
    let g = grid();
    let field = DistanceField::new(&g);
    let r = robot();
    let dwa = Dwa::new(DwaParams::default());
    let mut rng = rng_from_seed(11);
    for coupling in [Coupling::Projected, Coupling::Gated, Coupling::Scored] {
        // epsilon 1: every action is random, so every action gets exercised.
        let params = QdwaParams {
            coupling,
            epsilon: 1.0,
            epsilon_min: 1.0,
            epsilon_max: 1.0,
            ..QdwaParams::default()
        };
        let mut q = planner(params, Mode::Learning, 5);
        let mut checked = 0;
        for _ in 0..300 {
            let (state, sensed) = random_state(&mut rng);
            let ctx = LocalContext {
                state,
                local_goal: Point::new(18.0, 18.0),
                final_goal: Point::new(18.0, 18.0),
                grid: &g,
                field: &field,
                sensed: &sensed,
                robot: &r,
                dt: 0.1,
                t: 0.0,
            };
            let (v, w) = q.control(&ctx);
            let eval = dwa.evaluate(&ctx);
            assert!(
                eval.window.contains(v, w),
                "{coupling:?}: {v} {w} not in {:?}",
                eval.window
            );
            if eval.best.is_some() {
                let s = eval
                    .samples
                    .iter()
                    .find(|s| s.v == v && s.omega == w)
                    .expect("the command is one of DWA's samples");
                assert!(
                    s.admissible,
                    "{coupling:?}: executed an inadmissible sample"
                );
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked}");
    }
}

/// A tiny unicycle loop (Eq. 9-11) for planner-level tests.
fn drive(q: &mut QdwaPlanner, steps: usize, sensed: &[SensedObstacle]) -> RobotState {
    let g = Grid::from_rows(&vec![".".repeat(20); 20]).unwrap();
    let field = DistanceField::new(&g);
    let r = robot();
    let goal = Point::new(17.0, 10.0);
    let mut state = RobotState {
        x: 3.0,
        y: 10.0,
        theta: 1.0,
        v: 0.0,
        omega: 0.0,
    };
    q.begin_episode(0);
    for k in 0..steps {
        let ctx = |s: RobotState| LocalContext {
            state: s,
            local_goal: goal,
            final_goal: goal,
            grid: &g,
            field: &field,
            sensed,
            robot: &r,
            dt: 0.1,
            t: k as f64 * 0.1,
        };
        let before = ctx(state);
        let (v, w) = q.control(&before);
        let mut next = state;
        next.x += v * state.theta.cos() * 0.1;
        next.y += v * state.theta.sin() * 0.1;
        next.theta += w * 0.1;
        next.v = v;
        next.omega = w;
        q.observe(&before, (v, w), &ctx(next));
        state = next;
        if Point::new(state.x, state.y).distance(goal) < 0.5 {
            break;
        }
    }
    state
}

#[test]
fn untrained_frozen_qdwa_drives_to_its_goal_and_does_not_learn() {
    let mut q = planner(QdwaParams::default(), Mode::Frozen, 1);
    let before = q.table().clone();
    let end = drive(&mut q, 400, &[]);
    assert!(
        Point::new(end.x, end.y).distance(Point::new(17.0, 10.0)) < 0.5,
        "{end:?}"
    );
    assert_eq!(q.table(), &before, "frozen mode must not update");
    assert_eq!(q.stats().updates, 0);
    assert_eq!(q.stats().explored, 0);
}

#[test]
fn learning_mode_updates_and_adapts_epsilon() {
    let mut q = planner(QdwaParams::default(), Mode::Learning, 1);
    let before = q.table().clone();
    drive(&mut q, 50, &[]);
    assert_ne!(q.table(), &before);
    assert_eq!(q.stats().updates, 50);
    // No obstacle sensed: epsilon falls to its floor.
    assert_eq!(q.epsilon(), QdwaParams::default().epsilon_min);
    let far = [SensedObstacle {
        position: Point::new(10.0, 2.0),
        radius: 0.5,
        velocity: Point::default(),
    }];
    drive(&mut q, 20, &far);
    assert_eq!(q.epsilon(), QdwaParams::default().epsilon_max);
}

#[test]
fn runs_are_deterministic_in_the_seed() {
    let run = |seed| {
        let mut q = planner(QdwaParams::default(), Mode::Learning, seed);
        let s = drive(&mut q, 120, &[]);
        (s.x, s.y, q.table().clone())
    };
    assert_eq!(run(3), run(3));
}

#[test]
fn a_saved_table_gives_the_same_decisions() {
    let mut q = planner(QdwaParams::default(), Mode::Learning, 9);
    drive(&mut q, 150, &[]);
    let table = q.table().clone();
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-qt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.qtable");
    table.save(&path).unwrap();
    let loaded = QTable::load(&path).unwrap();
    assert_eq!(loaded, table);
    let mk = |t: QTable| {
        QdwaPlanner::new(
            Dwa::new(DwaParams::default()),
            QdwaParams::default(),
            t,
            Mode::Frozen,
            0,
        )
        .unwrap()
    };
    let (mut a, mut b) = (mk(table), mk(loaded));
    let (ea, eb) = (drive(&mut a, 200, &[]), drive(&mut b, 200, &[]));
    assert_eq!(ea, eb);
    // Corrupt and truncated files are bad input.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = QTable::load(&path).unwrap_err();
    assert_eq!(e.kind(), iaco_qdwa::ErrorKind::BadInput);
    assert!(e.to_string().contains("t.qtable"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn training_twice_with_one_seed_gives_the_same_table() {
    use iaco_qdwa::experiment::training::train;
    use iaco_qdwa::nav::Navigator;
    use iaco_qdwa::nav::StraightLine;
    let mut sc = iaco_qdwa::scenario::load("local-20x20").unwrap();
    sc.spec.qdwa.max_steps = 120;
    let nav = Navigator::default();
    let a = train(&sc, &StraightLine, &nav, None, 3, 17).unwrap();
    let b = train(&sc, &StraightLine, &nav, None, 3, 17).unwrap();
    assert_eq!(a.table, b.table);
    assert_eq!(a.episodes, b.episodes);
    assert_eq!(a.episodes.len(), 3);
    assert!(a.episodes.iter().all(|e| e.steps <= 120));
    let fresh = QdwaPlanner::initial_table(&sc.spec.qdwa, &sc.spec.robot).unwrap();
    assert_ne!(a.table, fresh, "training must change the table");
    let c = train(&sc, &StraightLine, &nav, None, 3, 18).unwrap();
    assert_ne!(a.table, c.table, "another seed explores differently");
}

#[test]
fn train_cli_writes_a_loadable_table_and_rejects_bad_input() {
    let exe = env!("CARGO_BIN_EXE_iaco-qdwa");
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-train-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scen = dir.join("short.toml");
    let text = iaco_qdwa::scenario::embedded::get("local-20x20")
        .unwrap()
        .toml
        .replace("time_limit = 60.0", "time_limit = 8.0");
    std::fs::write(&scen, text).unwrap();
    let out = dir.join("q.qtable");
    let run = |args: &[&str]| std::process::Command::new(exe).args(args).output().unwrap();
    let ok = run(&[
        "train",
        scen.to_str().unwrap(),
        "--episodes",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--global",
        "straight",
    ]);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("moving-average reward"));
    let t = QTable::load(&out).unwrap();
    assert_eq!(t.provenance.episodes, 2);
    let bad = run(&[
        "train",
        scen.to_str().unwrap(),
        "--episodes",
        "0",
        "--out",
        "x.qt",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--episodes"));
    let missing = run(&["train", "no-such.toml", "--episodes", "1", "--out", "x.qt"]);
    assert_eq!(missing.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `train` learns on the route `navigate` tracks: its table is the one a
/// run of `astar-qdwa` with the same seed learns before its measured episode
/// (the planner's path refined and pruned, the training stream's seed).
#[test]
fn train_cli_learns_on_the_route_navigate_tracks() {
    use iaco_qdwa::combos::{Combo, LocalKind, RefineParams, train_combo};
    use iaco_qdwa::global::PlannerKind;
    use iaco_qdwa::nav::Navigator;
    let exe = env!("CARGO_BIN_EXE_iaco-qdwa");
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-train-route-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("q.qtable");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "train",
            "dynamic-state1",
            "--episodes",
            "2",
            "--seed",
            "3",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        std::process::Command::new(exe)
            .args(&args)
            .output()
            .unwrap()
    };
    let ok = run(&[]);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let written = QTable::load(&out).unwrap();
    let scenario = iaco_qdwa::scenario::load("dynamic-state1").unwrap();
    let learnt = train_combo(
        &scenario,
        Combo::new(PlannerKind::Astar, LocalKind::Qdwa),
        3,
        2,
        &Navigator::default(),
        &RefineParams::default(),
    )
    .unwrap()
    .unwrap();
    assert_eq!(written, learnt.table);
    // The yielding navigator trains otherwise (its yielding steps are not
    // QDWA's), and a bad policy is refused before anything is written.
    std::fs::remove_file(&out).unwrap();
    let yielding = run(&["--avoid", "yield"]);
    assert_eq!(yielding.status.code(), Some(0));
    assert_ne!(QTable::load(&out).unwrap(), written);
    std::fs::remove_file(&out).unwrap();
    for bad in [["--avoid", "dodge"], ["--replan", "always"]] {
        let refused = run(&bad);
        assert_eq!(refused.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&refused.stderr).contains(bad[0]));
        assert!(!out.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
