//! probe
use iaco_qdwa::experiment::local_planning::{run_dwa, run_qdwa};
fn main() {
    let sc = iaco_qdwa::scenario::load("local-20x20").unwrap();
    let which = std::env::args().nth(1).unwrap_or_default();
    let d = if which == "q" { run_qdwa(&sc, 1, 1).unwrap() } else { run_dwa(&sc, 1).unwrap() };
    let tr = &d.episode.trace;
    let n = tr.len();
    for k in (0..n).step_by(3) {
        let (x, y) = (tr.x[k], tr.y[k]);
        let mut best = (f64::INFINITY, 0);
        for (i, o) in sc.obstacles.iter().enumerate() {
            let dd = ((o.position.x - x).powi(2) + (o.position.y - y).powi(2)).sqrt() - o.radius - 0.5;
            if dd < best.0 { best = (dd, i); }
        }
        println!("{:.1} x {:.3} y {:.3} th {:.3} v {:.3} w {:.3} {:?} clear {:.3} obs {}", tr.t[k], x, y, tr.theta[k], tr.v[k], tr.omega[k], tr.mode[k], best.0, best.1);
    }
}
