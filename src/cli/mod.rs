//! Handlers of the subcommands, one file each.

pub mod convert;
pub mod plan;
pub mod scenarios;
