//! Fuzz target `run_json`; the checks are in `checks.rs` (`checks::run_json`).
#![no_main]

#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::run_json(data));
