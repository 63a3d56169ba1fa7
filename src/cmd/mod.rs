//! Subcommands of `cpsloop`.

mod ablate;
mod attack;
mod basin;
mod bench;
mod claims;
mod clean;
mod keygen;
mod record;
mod replay;
mod report;
mod resilience;
mod rtcheck;
mod run;
mod search;
mod sim;
mod sweep;

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};
use cpsloop_runtime::RoleName;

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
    /// Run the loop as three processes over iceoryx2 (what `cargo run --release` does).
    Run(run::RunCmd),
    /// Run the plant role alone (what `run` spawns).
    Plant(crate::cli::RoleCli),
    /// Run the attacker role alone (what `run` spawns).
    Attacker(crate::cli::RoleCli),
    /// Run the controller role alone (what `run` spawns).
    Controller(crate::cli::RoleCli),
    /// Record a running loop into an MCAP file, as an extra subscriber of its telemetry
    /// (like `ros2 bag record`); missed steps are counted and reported.
    Record(record::RecordLoopArgs),
    /// Draw the paper's figures (PNG and SVG) from a run's outputs or a recording.
    Report(report::ReportArgs),
    /// Feed a recording's inputs of one role into a fresh instance of it and compare every
    /// output with the recording.
    Replay(replay::ReplayArgs),
    /// Run a grid of scenarios in-process and tabulate their metrics.
    Sweep(sweep::SweepArgs),
    /// A preset against another, restoring one departing parameter at a time, on an
    /// ensemble of starts.
    Ablate(ablate::AblateArgs),
    /// Tune a preset's parameters on an ensemble of starts x(0) (random search, then local
    /// refinement).
    Search(search::SearchArgs),
    /// Basin-of-attraction maps over x(0) = (x1, x2): heatmaps, CSV and statistics.
    Basin(basin::BasinArgs),
    /// Sweep attack families in magnitude × controller × preset over ensembles of x(0).
    Resilience(resilience::ResilienceArgs),
    /// Measure loop latency against the transport floor and a socket baseline.
    Bench(bench::BenchArgs),
    /// One process of the bench's transport floor (spawned by `cpsloop bench`).
    #[command(hide = true)]
    BenchChild(bench::BenchChildArgs),
    /// Measure this machine's wake-up floor: a cyclictest-like probe at the loop's policy and
    /// priority, optionally beside a CPU load.
    Rtcheck(rtcheck::RtcheckArgs),
    /// Remove the stale iceoryx2 resources that crashed runs left behind.
    Clean(clean::CleanArgs),
    /// Write a fresh key file (mode 0600) for the frame tags of roles started by hand on
    /// several hosts (`--key-file PATH` on each).
    Keygen(keygen::KeygenArgs),
    /// The docs' numbers: render them from docs/claims.toml, check them (rerunning their
    /// commands), update the claims file from fresh runs.
    Claims {
        #[command(subcommand)]
        action: claims::ClaimsAction,
    },
    /// Attack profiles: list the built-ins, show one as TOML, check a profile file, set one
    /// in a running loop (hot swap).
    Attack {
        #[command(subcommand)]
        action: attack::AttackAction,
    },
}

impl Cli {
    /// Commands that only compute and print (no iceoryx2 ports of a running loop).
    pub fn prints_only(&self) -> bool {
        matches!(
            self.command,
            Some(
                Command::Sim(_)
                    | Command::Attack { .. }
                    | Command::Report(_)
                    | Command::Replay(_)
                    | Command::Sweep(_)
                    | Command::Search(_)
                    | Command::Ablate(_)
                    | Command::Basin(_)
                    | Command::Resilience(_)
                    | Command::Clean(_)
                    | Command::Keygen(_)
                    | Command::Rtcheck(_)
            )
        )
    }
}

impl Cli {
    /// A role subcommand not spawned by `cpsloop run` (no launcher pid in its environment).
    pub fn started_by_hand(&self) -> bool {
        matches!(
            self.command,
            Some(Command::Plant(_) | Command::Attacker(_) | Command::Controller(_))
        ) && cpsloop_runtime::logging::role_started_by_hand()
    }
}

pub fn dispatch(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        None => run::run(&cpsloop_runtime::launcher::RunArgs::default()),
        Some(Command::Run(a)) => run::run_cli(a),
        Some(Command::Plant(a)) => role(RoleName::Plant, a),
        Some(Command::Attacker(a)) => role(RoleName::Attacker, a),
        Some(Command::Controller(a)) => role(RoleName::Controller, a),
        Some(Command::Sim(a)) => sim::run(a),
        Some(Command::Record(a)) => record::record_loop(a),
        Some(Command::Report(a)) => report::run(a),
        Some(Command::Replay(a)) => replay::run(a),
        Some(Command::Sweep(a)) => sweep::run(a),
        Some(Command::Search(a)) => search::run(a),
        Some(Command::Ablate(a)) => ablate::run(a),
        Some(Command::Basin(a)) => basin::run(a),
        Some(Command::Resilience(a)) => resilience::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::BenchChild(a)) => bench::child(a),
        Some(Command::Rtcheck(a)) => rtcheck::run(a),
        Some(Command::Clean(a)) => clean::run(a),
        Some(Command::Keygen(a)) => keygen::run(a),
        Some(Command::Claims { action }) => claims::run(action),
        Some(Command::Attack { action }) => attack::run(action),
    }
}

/// `cpsloop <role>`: as the role binaries (with its own recorder under `--record FILE.mcap`).
fn role(role: RoleName, a: crate::cli::RoleCli) -> Result<ExitCode> {
    match a.record {
        Some(Some(_)) => Ok(crate::cli::role_main(role, a)),
        _ => run::role(role, &a.into()),
    }
}
