//! Command handlers of the binary, one file per subcommand.

pub mod scenarios;
