//! Fuzz target `movingai_scen`; the checks are in `checks.rs` (`checks::movingai_scen`).
#![no_main]

#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::movingai_scen(data));
