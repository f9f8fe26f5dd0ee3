//! Fuzz target `movingai_map`; the checks are in `checks.rs` (`checks::movingai_map`).
#![no_main]

#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::movingai_map(data));
