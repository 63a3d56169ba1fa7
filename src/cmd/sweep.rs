//! `cpsloop sweep` (being built).

use std::process::ExitCode;

use anyhow::{bail, Result};
use clap::Args;

#[derive(Debug, Clone, Args)]
pub struct SweepArgs {}

pub fn run(_args: SweepArgs) -> Result<ExitCode> {
    bail!("cpsloop sweep is not implemented yet")
}
