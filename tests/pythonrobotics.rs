//! PythonRobotics' default DWA world (tests/data/pythonrobotics/dwa_default.json,
//! taken from its source): the embedded scenario `pythonrobotics-dwa` is that
//! world, and the default navigator, with no option, reaches its goal within
//! 1.2 x PythonRobotics' own simulated time and path (issue target).

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_iaco-qdwa"))
}

fn reference() -> serde_json::Value {
    let text = std::fs::read_to_string("tests/data/pythonrobotics/dwa_default.json").unwrap();
    serde_json::from_str(&text).unwrap()
}

fn scenario() -> toml::Value {
    let out = bin()
        .args(["scenarios", "--show", "pythonrobotics-dwa"])
        .output()
        .unwrap();
    assert!(out.status.success());
    toml::from_str(&String::from_utf8(out.stdout).unwrap()).unwrap()
}

fn f(v: &toml::Value, path: &[&str]) -> f64 {
    let mut v = v;
    for k in path {
        v = &v[*k];
    }
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .unwrap()
}

#[test]
fn the_embedded_scenario_is_pythonroboticss_world() {
    let r = reference();
    let c = &r["config"];
    let s = scenario();
    let num = |k: &str| c[k].as_f64().unwrap();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(f(&s, &["robot", "max_speed"]), num("max_speed")));
    assert!(close(f(&s, &["robot", "min_speed"]), num("min_speed")));
    assert!(close(f(&s, &["robot", "max_accel"]), num("max_accel")));
    assert!(close(
        f(&s, &["robot", "max_yaw_rate"]),
        num("max_yaw_rate_deg").to_radians()
    ));
    assert!(close(
        f(&s, &["robot", "max_yaw_accel"]),
        num("max_delta_yaw_rate_deg").to_radians()
    ));
    assert!(close(f(&s, &["robot", "radius"]), num("robot_radius")));
    assert!(close(f(&s, &["robot", "heading"]), num("start_yaw")));
    assert!(close(f(&s, &["sim", "dt"]), num("dt")));
    assert!(close(f(&s, &["dwa", "predict_time"]), num("predict_time")));
    assert!(close(f(&s, &["dwa", "v_resolution"]), num("v_resolution")));
    assert!(close(
        f(&s, &["dwa", "yaw_rate_resolution"]),
        num("yaw_rate_resolution_deg").to_radians()
    ));
    assert!(close(
        f(&s, &["dwa", "heading_weight"]),
        num("to_goal_cost_gain")
    ));
    assert!(close(
        f(&s, &["dwa", "velocity_weight"]),
        num("speed_cost_gain")
    ));
    assert!(close(
        f(&s, &["dwa", "clearance_weight"]),
        num("obstacle_cost_gain")
    ));
    let goal = s["goal"]["position"].as_array().unwrap();
    assert_eq!(goal[0].as_float(), c["goal"][0].as_f64());
    assert_eq!(goal[1].as_float(), c["goal"][1].as_f64());
    let obstacles = s["obstacles"].as_array().unwrap();
    let ob = c["ob"].as_array().unwrap();
    assert_eq!(obstacles.len(), ob.len());
    for (o, p) in obstacles.iter().zip(ob) {
        let pos = o["position"].as_array().unwrap();
        assert_eq!(pos[0].as_float(), p[0].as_f64());
        assert_eq!(pos[1].as_float(), p[1].as_f64());
        assert_eq!(o["radius"].as_float(), Some(0.0));
    }
}

#[test]
fn the_default_navigator_reaches_the_goal_within_1_2_times_pythonroboticss_figures() {
    let r = reference();
    let time = r["measured"]["time_s"].as_f64().unwrap();
    let path = r["measured"]["path_length_m"].as_f64().unwrap();
    let out = bin()
        .args(["navigate", "pythonrobotics-dwa", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "success", "{}", v["outcome"]);
    let t = v["time_to_goal_s"].as_f64().unwrap();
    let l = v["path_length_m"].as_f64().unwrap();
    assert!(
        t <= 1.2 * time,
        "time to goal {t} s, PythonRobotics {time} s"
    );
    assert!(l <= 1.2 * path, "path {l} m, PythonRobotics {path} m");
}
