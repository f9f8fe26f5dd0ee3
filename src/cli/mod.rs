//! Handlers of the subcommands, one file each.

pub mod convert;
pub mod navigate;
pub mod plan;
pub mod render;
pub mod scenarios;
pub mod train;
