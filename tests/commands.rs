//! The integration tests that run the `iaco-qdwa` binary (its commands,
//! output files, messages and exit codes), one module per file of `tests/`.
//! `cargo test --test commands render::` runs one module's tests.
//!
//! The integration tests are three crates (Cargo.toml's `[[test]]`
//! entries, `autotests = false`): this one, `library` (the library's API)
//! and `digests` (the regression digests). Each crate links the library
//! once; `library::every_test_file_is_in_a_test_crate` checks that every
//! file here is a module of one of them.

mod support;

/// The sample run of the render and browser tests.
#[path = "support/render_sample.rs"]
mod render_sample;

mod benchmark;
mod browser;
mod cli_navigate;
mod collision;
mod experiments;
mod navigator;
mod output_dir;
mod overrides;
mod params;
mod perception;
mod plan_cli;
mod pso_limit;
mod pythonrobotics;
mod render;
mod scenarios;
mod stdout;
mod worlds;
