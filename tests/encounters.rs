//! The rule that sets the sensing range R_s of the dense dynamic scenarios
//! (`dynamic-state1`, `dynamic-state2`, `dynamic-unknown-static`;
//! `docs/scenarios.md`, "Sensing range"): the smallest whole number of metres
//! at which the paper's robot (radius 0.5 m, v_max 2 m/s, omega_max pi/4,
//! a_max 0.3 m/s^2, the default tracker with its sensing speed limit, DWA with
//! its defaults) gets past a 0.5 m/s mover of radius 0.5 m in open space in
//! every one of 13 encounters: head-on, the mover's line 0 to 0.9 m off the
//! robot's, and crossing the robot's line from 6 start points. The encounters
//! are not any reported scenario; the rule was applied once.

use iaco_qdwa::combos::{LocalKind, local_planner};
use iaco_qdwa::nav::{Navigator, StraightLine};
use iaco_qdwa::scenario::{Scenario, parse_scenario};
use iaco_qdwa::sim::Outcome;

/// An open 24 x 20 m world, start (2, 10), goal (22, 10), with one mover.
fn world(range: f64, mover: &str) -> Scenario {
    let rows = vec![format!("\"{}\"", ".".repeat(24)); 20].join(", ");
    let text = format!(
        "name = \"encounter\"\n[map]\nrows = [{rows}]\n[robot]\nstart = [2.0, 10.0]\n\
         [goal]\nposition = [22.0, 10.0]\n[sensing]\nrange = {range}\n[sim]\ntime_limit = 60.0\n\
         [[obstacles]]\n{mover}radius = 0.5\nspeed = 0.5\n"
    );
    parse_scenario(
        &text,
        std::path::Path::new("encounter.toml"),
        std::path::Path::new("."),
        "encounter",
    )
    .expect("the encounter loads")
}

/// The 13 encounters.
fn encounters(range: f64) -> Vec<(String, Scenario)> {
    let mut out = Vec::new();
    for off in [0.0, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9] {
        let y = 10.0 + off;
        out.push((
            format!("head-on, {off} m off"),
            world(
                range,
                &format!("position = [22.0, {y}]\npatrol = [2.0, {y}]\n"),
            ),
        ));
    }
    for y0 in [4.0, 6.0, 8.0, 10.0, 12.0, 14.0] {
        out.push((
            format!("crossing from y = {y0}"),
            world(
                range,
                &format!("position = [12.0, {y0}]\npatrol = [12.0, 16.0]\n"),
            ),
        ));
    }
    out
}

/// The outcome of DWA driving the straight line through one encounter.
fn outcome(sc: &Scenario) -> Outcome {
    let local = local_planner(LocalKind::Dwa, sc, None, 0).expect("dwa");
    Navigator::default()
        .run(sc, Box::new(StraightLine), local, 0)
        .expect("runs")
        .outcome
}

#[test]
fn four_metres_is_the_smallest_sensing_range_that_passes_every_encounter() {
    // At 4 m every encounter succeeds.
    for (name, sc) in encounters(4.0) {
        assert_eq!(outcome(&sc), Outcome::Success, "R_s 4 m, {name}");
    }
    // At 3 m a head-on mover is met: it closes at up to 1.5 m/s and the robot
    // cannot get 1 m aside in the 1.3 s it has.
    let failed: Vec<String> = encounters(3.0)
        .into_iter()
        .filter(|(_, sc)| outcome(sc) != Outcome::Success)
        .map(|(name, _)| name)
        .collect();
    assert!(
        failed.iter().any(|n| n == "head-on, 0 m off"),
        "R_s 3 m failures: {failed:?}"
    );
    // The dense dynamic scenarios use the rule: their range is the smallest
    // whole number of metres measured above (4 m passes, 3 m does not), so
    // a scenario whose range drifts from it, either way, fails here.
    for name in ["dynamic-state1", "dynamic-state2", "dynamic-unknown-static"] {
        let sc = iaco_qdwa::scenario::load(name).expect("embedded");
        assert_eq!(
            sc.spec.sensing.range, 4.0,
            "{name}: R_s is not the smallest range passing every encounter"
        );
    }
}

/// The yielding navigator (beyond the paper) with its default fallback
/// gets past all 13 encounters too: it brakes for the crossing movers and
/// leaves a head-on mover to DWA, since braking cannot get out of its way.
/// Always braking (`fallback = "brake"`) meets every head-on mover.
#[test]
fn the_yielding_navigator_passes_every_encounter_and_only_braking_does_not() {
    use iaco_qdwa::local::yielding::{Fallback, YieldParams};
    use iaco_qdwa::nav::{AvoidPolicy, NavParams};
    let run = |sc: &Scenario, fallback| {
        let nav = Navigator::new(NavParams {
            avoid: AvoidPolicy::Yield,
            yielding: YieldParams {
                fallback,
                ..YieldParams::default()
            },
            ..NavParams::default()
        })
        .expect("valid");
        let local = local_planner(LocalKind::Dwa, sc, None, 0).expect("dwa");
        nav.run(sc, Box::new(StraightLine), local, 0)
            .expect("runs")
            .outcome
    };
    for (name, sc) in encounters(4.0) {
        assert_eq!(run(&sc, Fallback::Auto), Outcome::Success, "{name}");
        let braking = run(&sc, Fallback::Brake);
        if name.starts_with("head-on") {
            assert_eq!(braking, Outcome::Collision, "{name}");
        } else {
            assert_eq!(braking, Outcome::Success, "{name}");
        }
    }
}
