//! Fuzz target `qtable`; the checks are in `checks.rs` (`checks::qtable`).
#![no_main]

#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::qtable(data));
