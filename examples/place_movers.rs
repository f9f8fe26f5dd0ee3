//! Applies the mover placement rule of `docs/scenarios.md` to the centred
//! dense-map layouts and prints, per mover, the candidates tried and the
//! chosen patrol, then the chosen layout's yardstick with all movers at the
//! written phases. `cargo run --release --example place_movers [NAME...]`
//! (default: `dynamic-state1-centred dynamic-state2-centred`; 3.5 min for
//! the two on the shared 2-core machine).

use iaco_qdwa::combos::known_future_time;
use iaco_qdwa::experiment::placement::{PlacementRule, place_movers};
use iaco_qdwa::nav::Navigator;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut names: Vec<String> = std::env::args().skip(1).collect();
    if names.is_empty() {
        names = vec![
            "dynamic-state1-centred".into(),
            "dynamic-state2-centred".into(),
        ];
    }
    for name in &names {
        let sc = iaco_qdwa::scenario::load(name)?;
        let placed = place_movers(&sc, &PlacementRule::default())?;
        println!(
            "{name}: yardstick without movers {:.1} s, budget per mover {:.2} s",
            placed.empty_time, placed.budget
        );
        for m in &placed.movers {
            let tried: Vec<String> = m
                .tried
                .iter()
                .map(|(s, t)| match t {
                    Some(t) => format!("{s:+.2} m: {t:.1} s"),
                    None => format!("{s:+.2} m: over"),
                })
                .collect();
            println!("  mover {}: tried {}", m.index, tried.join(", "));
            println!(
                "  mover {}: given ({:.2}, {:.2}) -> ({:.2}, {:.2}); chosen position = [{}, {}], patrol = [{}, {}] ({}, worst {})",
                m.index,
                m.given.0.x,
                m.given.0.y,
                m.given.1.x,
                m.given.1.y,
                m.chosen.0.x,
                m.chosen.0.y,
                m.chosen.1.x,
                m.chosen.1.y,
                if m.admissible {
                    "admissible"
                } else {
                    "NOT admissible"
                },
                m.worst_time
                    .map_or("none".to_string(), |t| format!("{t:.1} s"))
            );
        }
        let all = known_future_time(&placed.scenario, &placed.route, &Navigator::default())?;
        println!(
            "  all movers, written phases: {}",
            all.map_or("none".to_string(), |t| format!("{t:.1} s"))
        );
    }
    Ok(())
}
