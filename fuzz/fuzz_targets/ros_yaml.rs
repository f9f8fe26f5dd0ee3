//! Fuzz target `ros_yaml`; the checks are in `checks.rs` (`checks::ros_yaml`).
#![no_main]

#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::ros_yaml(data));
