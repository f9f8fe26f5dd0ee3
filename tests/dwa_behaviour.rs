//! DWA's behaviour (Eq. 12-16) through its public API, each test put where a
//! wrong sign or a dropped term shows: the goal to the left, to the right,
//! straight ahead and behind; a sensed obstacle on the straight line to the
//! goal. The closed loops step the unicycle of Eq. 9-11 with the command
//! clamped to the dynamic window, as the simulator does.

use iaco_qdwa::grid::distance::DistanceField;
use iaco_qdwa::grid::{Grid, Point};
use iaco_qdwa::local::dwa::DynamicWindow;
use iaco_qdwa::local::{
    Dwa, DwaParams, Evaluation, LocalContext, LocalPlanner, RobotState, SensedObstacle,
};
use iaco_qdwa::scenario::RobotSpec;

const DT: f64 = 0.1;

fn open_map() -> Grid {
    let rows: Vec<String> = (0..20).map(|_| ".".repeat(20)).collect();
    Grid::from_rows(&rows).unwrap()
}

/// The robot at (10, 10) heading +x at 1 m/s.
fn moving() -> RobotState {
    RobotState {
        x: 10.0,
        y: 10.0,
        theta: 0.0,
        v: 1.0,
        omega: 0.0,
    }
}

/// The best sample of one DWA cycle towards `goal`.
fn best(state: RobotState, goal: Point, sensed: &[SensedObstacle]) -> (Evaluation, usize) {
    let g = open_map();
    let field = DistanceField::new(&g);
    let robot = RobotSpec::paper([state.x, state.y]);
    let ctx = LocalContext {
        state,
        local_goal: goal,
        final_goal: goal,
        grid: &g,
        field: &field,
        sensed,
        robot: &robot,
        dt: DT,
        t: 0.0,
    };
    let eval = Dwa::new(DwaParams::default()).evaluate(&ctx);
    let k = eval.best.expect("an admissible sample in open space");
    (eval, k)
}

#[test]
fn it_turns_towards_a_goal_to_either_side() {
    let (left, k) = best(moving(), Point::new(12.0, 16.0), &[]);
    let w_left = left.samples[k].omega;
    assert!(w_left > 0.0, "goal to the left: omega {w_left}");
    let (right, k) = best(moving(), Point::new(12.0, 4.0), &[]);
    let w_right = right.samples[k].omega;
    assert!(w_right < 0.0, "goal to the right: omega {w_right}");
    // Mirror images: the window is symmetric about omega = 0, so the
    // choices are too (to within one sampling step).
    let res = DwaParams::default().yaw_rate_resolution;
    assert!(
        (w_left + w_right).abs() <= res + 1e-9,
        "{w_left} vs {w_right}"
    );
    // The chosen sample faces the goal better than driving straight on at
    // the same speed.
    let chosen = left.samples[left.best.unwrap()];
    let straight = most_straight(&left, chosen.v);
    assert!(
        chosen.heading() > straight.heading(),
        "heading term {} chosen, {} straight",
        chosen.heading(),
        straight.heading()
    );
}

/// The sample at speed `v` with the smallest yaw rate (the window's yaw
/// rates need not include 0).
fn most_straight(eval: &Evaluation, v: f64) -> iaco_qdwa::local::Sample {
    *eval
        .samples
        .iter()
        .filter(|s| (s.v - v).abs() < 1e-9)
        .min_by(|a, b| a.omega.abs().total_cmp(&b.omega.abs()))
        .expect("a sample at that speed")
}

#[test]
fn it_goes_straight_and_fast_at_a_goal_ahead() {
    let (eval, k) = best(moving(), Point::new(18.0, 10.0), &[]);
    let s = eval.samples[k];
    let res = DwaParams::default().yaw_rate_resolution;
    assert!(s.omega.abs() <= res + 1e-9, "omega {}", s.omega);
    assert!(
        (s.v - eval.window.v_max).abs() < 1e-9,
        "v {} of {}",
        s.v,
        eval.window.v_max
    );
}

/// Steps `dwa` from `state` towards `goal` until within 0.5 m or `steps`;
/// returns the states visited.
fn drive(
    mut state: RobotState,
    goal: Point,
    sensed: &[SensedObstacle],
    steps: usize,
) -> Vec<RobotState> {
    let g = open_map();
    let field = DistanceField::new(&g);
    let robot = RobotSpec::paper([state.x, state.y]);
    let mut dwa = Dwa::new(DwaParams::default());
    dwa.begin_episode(0);
    let mut visited = vec![state];
    for k in 0..steps {
        let ctx = LocalContext {
            state,
            local_goal: goal,
            final_goal: goal,
            grid: &g,
            field: &field,
            sensed,
            robot: &robot,
            dt: DT,
            t: k as f64 * DT,
        };
        let command = dwa.control(&ctx);
        let window = DynamicWindow::of(&robot, state.v, state.omega, DT);
        assert!(window.contains(command.0, command.1), "{command:?}");
        let (v, omega) = window.clamp(command.0, command.1);
        state = RobotState {
            x: state.x + v * state.theta.cos() * DT,
            y: state.y + v * state.theta.sin() * DT,
            theta: state.theta + omega * DT,
            v,
            omega,
        };
        visited.push(state);
        if state.position().distance(goal) < 0.5 {
            break;
        }
    }
    visited
}

#[test]
fn it_turns_round_to_a_goal_behind() {
    let start = RobotState { v: 0.0, ..moving() };
    let goal = Point::new(5.0, 10.0);
    let (eval, k) = best(start, goal, &[]);
    // Facing away, the best sample turns as hard as the window allows.
    let s = eval.samples[k];
    let w_max = eval.window.omega_max.max(-eval.window.omega_min);
    assert!(
        (s.omega.abs() - w_max).abs() < 1e-9,
        "omega {} of {w_max}",
        s.omega
    );
    let path = drive(start, goal, &[], 300);
    let end = path.last().unwrap();
    assert!(
        end.position().distance(goal) < 0.5,
        "ended at ({:.2}, {:.2}) after {} steps",
        end.x,
        end.y,
        path.len() - 1
    );
}

#[test]
fn it_drives_past_an_obstacle_on_the_line_to_the_goal() {
    let start = RobotState {
        x: 3.0,
        v: 0.0,
        ..moving()
    };
    let goal = Point::new(17.0, 10.0);
    let rock = SensedObstacle {
        position: Point::new(8.0, 10.0),
        radius: 0.5,
        velocity: Point::new(0.0, 0.0),
    };
    let path = drive(start, goal, &[rock], 400);
    let end = path.last().unwrap();
    assert!(
        end.position().distance(goal) < 0.5,
        "ended at ({:.2}, {:.2})",
        end.x,
        end.y
    );
    // Never closer than the two radii (0.5 + 0.5), and it went round: the
    // straight line would pass through the obstacle's centre.
    let closest = path
        .iter()
        .map(|s| s.position().distance(rock.position))
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 1.0, "closest approach {closest}");
    let aside = path.iter().map(|s| (s.y - 10.0).abs()).fold(0.0, f64::max);
    assert!(aside > 0.5, "largest offset {aside}");
    // The same drive without the obstacle stays on the line.
    let free = drive(start, goal, &[], 400);
    let aside = free.iter().map(|s| (s.y - 10.0).abs()).fold(0.0, f64::max);
    assert!(aside < 0.05, "offset without an obstacle {aside}");
}

/// The first cycle already steers away from an obstacle 3 m dead ahead:
/// the chosen sample keeps more clearance than going straight on at the
/// same speed (Eq. 15's clearance term), where without the obstacle it goes
/// straight.
#[test]
fn a_sensed_obstacle_ahead_is_steered_round_from_the_first_cycle() {
    let rock = SensedObstacle {
        position: Point::new(13.0, 10.0),
        radius: 0.5,
        velocity: Point::new(0.0, 0.0),
    };
    let (eval, k) = best(moving(), Point::new(18.0, 10.0), &[rock]);
    let chosen = eval.samples[k];
    let straight = most_straight(&eval, chosen.v);
    assert!(
        chosen.omega.abs() > straight.omega.abs() + 0.02,
        "straight into it: omega {}",
        chosen.omega
    );
    assert!(
        chosen.clearance() > straight.clearance(),
        "clearance {} chosen, {} straight",
        chosen.clearance(),
        straight.clearance()
    );
}
