//! The command line of the `cpsloop` command: the options it shares with the role binaries
//! (from the `cpsloop-cli` crate) and those of `cpsloop bench`, each converted into the
//! library's plain option types.

pub mod bench;

pub use bench::{BenchArgs, BenchChildArgs};
pub use cpsloop_cli::*;
