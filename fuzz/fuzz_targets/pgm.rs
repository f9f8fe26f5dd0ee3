//! Fuzz target `pgm`; the checks are in `checks.rs` (`checks::pgm`).
#![no_main]

#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::pgm(data));
