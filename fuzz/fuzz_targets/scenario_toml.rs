//! Fuzz target `scenario_toml`; the checks are in `checks.rs` (`checks::scenario_toml`).
#![no_main]

#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::scenario_toml(data));
