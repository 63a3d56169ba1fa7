//! Subcommands of `cpsloop`.

mod attack;
mod sim;

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// Event-triggered adaptive finite-time control of a switched cyber-physical system under
/// deception attacks (the paper's scheme), as an in-process simulation or three processes.
#[derive(Debug, Parser)]
#[command(name = "cpsloop", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the loop in one process (the reference trajectory).
    Sim(sim::SimArgs),
    /// Attack profiles: list the built-ins, show one as TOML.
    Attack {
        #[command(subcommand)]
        action: attack::AttackAction,
    },
}

pub fn dispatch(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        None => sim::run(sim::SimArgs::default()),
        Some(Command::Sim(a)) => sim::run(a),
        Some(Command::Attack { action }) => attack::run(action),
    }
}
