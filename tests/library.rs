//! The integration tests of the library's API (planners, local planners,
//! the simulator, parsers, invariants), one module per file of `tests/`.
//! `cargo test --test library aco::` runs one module's tests; the test
//! crates are listed in `commands.rs`.

mod support;

/// The fuzz targets' checks, shared with the replays (`formats`, `fuzz_regressions`).
#[allow(dead_code)]
#[path = "../fuzz/fuzz_targets/checks.rs"]
mod checks;
/// The size tables' maps of `benches/` (`colony_digest`, `field_graph`).
#[path = "../benches/support/scale_maps.rs"]
mod scale_maps;

mod aco;
mod any_angle_sweep;
mod colony_digest;
mod determinism;
mod dwa_behaviour;
mod encounters;
mod exact_planners;
mod field_graph;
mod formats;
mod fuzz_regressions;
mod geometry;
mod hybrid;
mod invariants;
mod limits;
mod pso;
mod qdwa;
mod sim;
mod yardstick;

/// Every `.rs` file of `tests/` (the support files aside) is a module of
/// one of the three test crates, so `cargo test` compiles and runs it
/// (Cargo.toml turns the automatic discovery of test crates off).
#[test]
fn every_test_file_is_in_a_test_crate() {
    use std::collections::BTreeSet;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let roots = ["commands", "library", "digests"];
    let manifest = std::fs::read_to_string(dir.join("../Cargo.toml")).expect("Cargo.toml");
    for r in roots {
        assert!(
            manifest.contains(&format!("path = \"tests/{r}.rs\"")),
            "Cargo.toml has no [[test]] for tests/{r}.rs"
        );
    }
    let mut declared = BTreeSet::new();
    for r in roots {
        let text = std::fs::read_to_string(dir.join(format!("{r}.rs"))).expect("test crate root");
        for line in text.lines() {
            if let Some(m) = line.strip_prefix("mod ").and_then(|m| m.strip_suffix(';')) {
                declared.insert(m.to_string());
            }
        }
    }
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("tests/") {
        let path = entry.expect("a directory entry").path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if path.extension().is_some_and(|e| e == "rs")
            && !roots.contains(&stem)
            && !declared.contains(stem)
        {
            missing.push(stem.to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "tests/{{{}}}.rs: not a module of tests/commands.rs, tests/library.rs or tests/digests.rs",
        missing.join(",")
    );
}
