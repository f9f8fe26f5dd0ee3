//! `iaco-qdwa navigate`: the JSON contract of docs/design.md, `--out`, exit statuses.

use crate::support;

use support::bin;

#[test]
fn json_has_the_design_fields_and_out_writes_run_json() {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-nav-{}", std::process::id()));
    let out = bin()
        .args([
            "navigate",
            "tests/data/sim/crossing.toml",
            "--global",
            "straight",
        ])
        .args(["--local", "dwa", "--seed", "4", "--json", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "scenario",
        "global",
        "local",
        "seed",
        "outcome",
        "time_to_goal_s",
        "path_length_m",
        "global_path_length_m",
        "compute_ms",
        "steps",
        "global_path",
        "trace",
        "obstacles",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["outcome"], "success");
    assert_eq!(v["seed"], 4);
    let t = &v["trace"];
    let n = t["t"].as_array().unwrap().len();
    assert_eq!(v["steps"].as_u64().unwrap() as usize, n - 1);
    for key in ["x", "y", "theta", "v", "omega", "mode"] {
        assert_eq!(t[key].as_array().unwrap().len(), n, "{key}");
    }
    assert!(t["mode"].as_array().unwrap().iter().any(|m| m == "avoid"));
    let o = &v["obstacles"][0];
    assert_eq!(o["x"].as_array().unwrap().len(), n);
    assert_eq!(o["radius"], 0.5);
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(saved["trace"], v["trace"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_2_with_one_message() {
    for args in [
        vec!["navigate", "no-such-scenario"],
        vec![
            "navigate",
            "tests/data/sim/open.toml",
            "--local",
            "teleport",
        ],
        vec![
            "navigate",
            "tests/data/sim/open.toml",
            "--global",
            "dijkstra",
        ],
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("iaco-qdwa: error: "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn collision_is_a_result_not_a_failure() {
    let out = bin()
        .args([
            "navigate",
            "tests/data/sim/collide.toml",
            "--global",
            "straight",
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "collision");
    assert!(v["time_to_goal_s"].is_null());
}

/// With a named planner the record's `seed` is the `--seed` given (which
/// reproduces the run, not a stream derived from it) and it carries the
/// planner's own path; `collision` is absent unless the run collided.
#[test]
fn the_record_names_the_given_seed_and_the_planners_own_path() {
    let run = |seed: &str| -> serde_json::Value {
        let out = bin()
            .args(["navigate", "static-simple", "--global", "iaco", "--json"])
            .args(["--seed", seed])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let v = run("3");
    assert_eq!(v["seed"], 3);
    assert!(v.get("collision").is_none(), "{}", v["outcome"]);
    let plan = v["plan_path"].as_array().unwrap();
    assert!(plan.len() >= 2);
    let length: f64 = plan
        .windows(2)
        .map(|w| {
            let (a, b) = (&w[0], &w[1]);
            (a[0].as_f64().unwrap() - b[0].as_f64().unwrap())
                .hypot(a[1].as_f64().unwrap() - b[1].as_f64().unwrap())
        })
        .sum();
    assert!((length - v["plan_length_m"].as_f64().unwrap()).abs() < 1e-9);
    // Run again with the reported seed: the same run.
    let again = run(&v["seed"].to_string());
    assert_eq!(again["trace"], v["trace"]);
}

/// No path is a failed run, as for `plan` (exit 1), its record still
/// printed; a route narrower than the robot is called so in the summary.
#[test]
fn no_path_exits_1_and_a_too_narrow_route_is_named() {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-nopath-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("walled.toml");
    std::fs::write(
        &file,
        "[map]\nrows = [\"..#..\", \"..#..\", \"..#..\"]\n[robot]\nstart = [0.5, 0.5]\n\
         [goal]\nposition = [4.5, 2.5]\n",
    )
    .unwrap();
    let out = bin()
        .args(["navigate", "--global", "astar", "--json"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "no_path");
    let _ = std::fs::remove_dir_all(&dir);

    let out = bin().args(["navigate", "static-complex"]).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("not more than the robot radius 0.5 m: the disc cannot follow this route"),
        "{text}"
    );
    let out = bin().args(["navigate", "static-simple"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text
        .lines()
        .find(|l| l.contains("route clearance"))
        .unwrap();
    assert!(!line.contains("cannot"), "{line}");
}

#[test]
fn the_summary_reports_the_known_future_yardstick() {
    let line = |scenario: &str| -> String {
        let out = bin()
            .args(["navigate", scenario, "--global", "astar", "--local", "dwa"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        let text = String::from_utf8(out.stdout).unwrap();
        text.lines()
            .find(|l| l.trim_start().starts_with("known future"))
            .unwrap_or_else(|| panic!("no yardstick line in:\n{text}"))
            .to_string()
    };
    // State 2 can be driven knowing the movers' futures; the centred State 1
    // cannot (tests/yardstick.rs), whatever the planner of this route.
    let two = line("dynamic-state2");
    let secs: f64 = two
        .split_whitespace()
        .nth(2)
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{two}"));
    assert!(secs > 30.0 && secs <= 45.0, "{two}");
    assert!(line("dynamic-state1-centred").contains("none"));
}

/// `--avoid yield` (beyond the paper) keeps to the route and yields by
/// speed: on `dynamic-state2` as written it reaches the goal, with avoid
/// steps (a mover was sensed), sooner than Algorithm 1's DWA, which leaves
/// the route to avoid; a bad value exits with status 2 naming the flag.
#[test]
fn avoid_yield_reaches_the_goal_on_state_2_and_bad_values_exit_2() {
    let run = |avoid: &str| -> serde_json::Value {
        let out = bin()
            .args(["navigate", "dynamic-state2", "--preset", "paper"])
            .args(["--local", "dwa", "--avoid", avoid, "--json"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let v = run("yield");
    assert_eq!(v["outcome"], "success");
    assert_eq!(v["avoid"], "yield");
    let modes = v["trace"]["mode"].as_array().unwrap();
    assert!(modes.iter().any(|m| m == "avoid"));
    let local = run("local");
    assert_eq!(local["avoid"], "local");
    let (t_yield, t_local) = (
        v["time_to_goal_s"].as_f64().unwrap(),
        local["time_to_goal_s"].as_f64().unwrap_or(f64::INFINITY),
    );
    assert!(t_yield < t_local, "{t_yield} vs {t_local}");
    let out = bin()
        .args(["navigate", "dynamic-state2", "--avoid", "swerve"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--avoid") && err.contains("yield"), "{err}");
}

/// `--replan blocked` plans round the unknown blocks of
/// `dynamic-unknown-static`: the record lists the routes planned again, the
/// figure draws them, and a bad value exits 2.
#[test]
fn replan_blocked_routes_round_unknown_blocks_and_the_figure_draws_the_new_routes() {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-nav-replan-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = bin()
        .args(["navigate", "dynamic-unknown-static", "--preset", "paper"])
        .args(["--global", "astar", "--local", "dwa", "--replan", "blocked"])
        .args(["--json", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "success");
    let replans = v["replans"].as_array().expect("replans");
    assert!(!replans.is_empty());
    for r in replans {
        assert!(r["t"].as_f64().is_some() && r["step"].as_u64().is_some());
        assert!(r["path"].as_array().unwrap().len() >= 2);
    }
    let svg = std::fs::read_to_string(dir.join("map.svg")).unwrap();
    assert!(svg.contains("route planned again at"), "legend");
    // Planning once, the record has no `replans` and the run fails.
    let once = bin()
        .args(["navigate", "dynamic-unknown-static", "--preset", "paper"])
        .args(["--global", "astar", "--local", "dwa", "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&once.stdout).unwrap();
    assert!(v.get("replans").is_none());
    assert_ne!(v["outcome"], "success");
    let out = bin()
        .args(["navigate", "dynamic-unknown-static", "--replan", "often"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--replan") && err.contains("blocked"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A Q-table trained with other bins is used as it is, with a note naming
/// the axis that differs from the scenario's; one of the scenario's gets none.
#[test]
fn a_q_table_of_another_state_space_is_noted() {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-qnote-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let train = |out: &str, extra: &[&str]| {
        let o = bin()
            .args(["train", "local-20x20", "--episodes", "1", "--out"])
            .arg(dir.join(out))
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    train("own.bin", &[]);
    train("other.bin", &["--set", "qdwa.bins=[4, 15, 8, 5, 5]"]);
    let navigate = |table: &str| {
        let o = bin()
            .args(["navigate", "local-20x20", "--local", "qdwa", "--qtable"])
            .arg(dir.join(table))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stderr).unwrap()
    };
    assert_eq!(navigate("own.bin"), "");
    let note = navigate("other.bin");
    assert!(
        note.contains("the Q-table's state space is not the scenario's; the table's is used: goal distance 4 bins over [0, 8] (scenario: 8 over [0, 8])"),
        "{note}"
    );
    assert!(
        !note.contains("omega"),
        "only the axis that differs: {note}"
    );
}

/// The demo says which `navigate` command is the same run, and it is: the
/// records agree in everything but the compute time.
#[test]
fn the_demo_is_the_navigate_run_it_names() {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-demo-same-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let demo = bin().current_dir(&dir).output().unwrap();
    assert!(
        demo.status.success(),
        "{}",
        String::from_utf8_lossy(&demo.stderr)
    );
    let text = String::from_utf8(demo.stdout).unwrap();
    let command = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("the same runs: iaco-qdwa "))
        .and_then(|l| l.split(';').next())
        .unwrap_or_else(|| panic!("no 'the same runs' line in {text}"));
    let nav = bin()
        .args(command.split_whitespace())
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        nav.status.success(),
        "{}",
        String::from_utf8_lossy(&nav.stderr)
    );
    let strip = |bytes: &[u8]| {
        let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        v.as_object_mut().unwrap().remove("compute_ms");
        v
    };
    let recorded = std::fs::read(dir.join("out/run.json")).unwrap();
    assert_eq!(strip(&recorded), strip(&nav.stdout));
}

/// A map too large for an SVG figure (more than a million rectangles of
/// blocked cells): `navigate --out` says so before the run and writes the
/// rest, `plan --out x.svg` refuses before planning.
#[test]
fn a_map_too_large_for_svg_gets_its_png_only() {
    let dir = std::env::temp_dir().join(format!("iaco-qdwa-bigsvg-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let side = 1500;
    let mut rows: Vec<String> = (0..4).map(|_| ".".repeat(side)).collect();
    for y in 4..side {
        rows.push(
            (0..side)
                .map(|x| if (x + y) % 2 == 0 { '@' } else { '.' })
                .collect(),
        );
    }
    let toml = format!(
        "name = \"big\"\n[map]\nrows = [\n{}\n]\n[robot]\nstart = [0.5, 1499.5]\n[goal]\nposition = [4.5, 1499.5]\n",
        rows.iter()
            .map(|r| format!("\"{r}\""))
            .collect::<Vec<_>>()
            .join(",\n")
    );
    let scenario = dir.join("big.toml");
    std::fs::write(&scenario, toml).unwrap();
    let o = bin()
        .arg("navigate")
        .arg(&scenario)
        // DWA: QDWA's training on 2.25 million cells takes 14 s, the run 2 s.
        .args(["--global", "straight", "--local", "dwa", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("no map.svg: the map's cells need 1122000 rectangles"),
        "{err}"
    );
    for f in ["run.json", "map.png", "speed.svg", "replay.html"] {
        assert!(dir.join("out").join(f).is_file(), "{f}");
    }
    assert!(!dir.join("out/map.svg").exists());
    let map = dir.join("big.map");
    std::fs::write(
        &map,
        format!(
            "type octile\nheight {side}\nwidth {side}\nmap\n{}\n",
            rows.join("\n")
        ),
    )
    .unwrap();
    let o = bin()
        .args(["plan", "--map"])
        .arg(&map)
        .args([
            "--planner",
            "astar",
            "--start",
            "0,0",
            "--goal",
            "3,0",
            "--out",
        ])
        .arg(dir.join("plan.svg"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--out: the map's cells need 1122000 rectangles"),
        "{err}"
    );
    assert!(o.stdout.is_empty(), "refused before planning");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `navigate --global straight --local qdwa` trains QDWA before the run as
/// `experiment local` does (the run seed for the training, the measured
/// episode's seed after it), so `--seed derive_seed(base, i)` replays run `i`
/// of Table 6; `--train-episodes 0` learns online only.
#[test]
fn straight_qdwa_trains_before_the_run_as_experiment_local_does() {
    let navigate = |episodes: &str| {
        let out = bin()
            .args([
                "navigate",
                "local-20x20",
                "--preset",
                "paper",
                "--global",
                "straight",
                "--local",
                "qdwa",
            ])
            .args(["--seed", "9", "--train-episodes", episodes, "--json"])
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let trained = navigate("2");
    let scenario = iaco_qdwa::scenario::load("local-20x20").unwrap();
    let want = iaco_qdwa::experiment::local_planning::run_qdwa(&scenario, 9, 2).unwrap();
    assert_eq!(want.training.len(), 2);
    let xs: Vec<f64> = trained["trace"]["x"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(xs, want.episode.trace.x);
    assert_eq!(trained["outcome"], want.episode.outcome.name());
    // The record names the seed given, which replays the run.
    assert_eq!(trained["seed"], 9);
    let online = navigate("0");
    assert_ne!(online["trace"]["x"], trained["trace"]["x"]);
}
