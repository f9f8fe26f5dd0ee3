//! Handlers of the subcommands, one file each.

pub mod convert;
pub mod demo;
pub mod experiment;
pub mod navigate;
pub mod plan;
pub mod render;
pub mod scenarios;
pub mod train;
