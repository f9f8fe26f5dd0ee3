//! probe
use iaco_qdwa::experiment::local_planning::{run_dwa, run_qdwa};
fn main() {
    let mut sc = iaco_qdwa::scenario::load("local-20x20").unwrap();
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let extra = a.get(2).cloned().unwrap_or_default();
    sc.spec.qdwa = toml::from_str(&extra.replace(';', "\n")).unwrap();
    if a.len() > 3 {
        let d = run_dwa(&sc, 1).unwrap();
        println!(
            "dwa {:?} {:?} len {:.2} compute {:.1}ms steps {}",
            d.episode.outcome,
            d.episode.metrics.time_to_goal_s,
            d.episode.metrics.path_length_m,
            d.episode.metrics.compute_ms,
            d.episode.metrics.steps
        );
    }
    let t = std::time::Instant::now();
    let q = run_qdwa(&sc, 1, n).unwrap();
    let succ = q.training.iter().filter(|r| r.outcome == "success").count();
    let last10 = q
        .training
        .iter()
        .rev()
        .take(10)
        .filter(|r| r.outcome == "success")
        .count();
    for r in &q.training {
        if r.outcome == "success" {
            print!("{}:{:.1} ", r.episode, r.time_to_goal_s.unwrap());
        }
    }
    println!();
    let tr = &q.episode.trace;
    let n = tr.len();
    for k in (0..n).step_by(40) {
        print!("({:.1},{:.1},{:.2}) ", tr.x[k], tr.y[k], tr.v[k]);
    }
    println!();
    println!(
        "qdwa {:?} {:?} len {:.2} compute {:.1}ms steps {} wall {:?} settled {:?} train succ {succ}/{} last10 {last10}",
        q.episode.outcome,
        q.episode.metrics.time_to_goal_s,
        q.episode.metrics.path_length_m,
        q.episode.metrics.compute_ms,
        q.episode.metrics.steps,
        t.elapsed(),
        q.settled_at,
        q.training.len()
    );
}
#[allow(dead_code)]
fn unused() {}
