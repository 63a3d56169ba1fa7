//! `cpsloop sim`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use cpsloop::cli::{ScenarioArgs, TrajectoryArgs};
use cpsloop::ipc::shutdown::Shutdown;
use cpsloop::sim::{run_sim, SimControl};
use cpsloop::traj_opts::TrajectoryOpts;

#[derive(Debug, Clone, Default, Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output folder for summary.json, trajectory.csv and scenario.toml.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub trajectory: TrajectoryArgs,
}

pub fn run(args: SimArgs) -> Result<ExitCode> {
    let loaded = args.scenario.opts().load()?;
    let dir = args.out.unwrap_or_else(|| PathBuf::from("out/sim"));
    // Ctrl-C stops the loop between two steps; what ran is written, marked incomplete.
    let shutdown = Shutdown::install()?;
    let bar = cpsloop::progress::bar(loaded.scenario.steps, "steps");
    let summary = run_sim(
        &loaded,
        &dir,
        &TrajectoryOpts::from(args.trajectory.clone()),
        &SimControl {
            stop: &|| shutdown.cause(),
            progress: &|rows| bar.set_position(rows),
        },
    );
    bar.finish_and_clear();
    let summary = summary?;
    println!("{}", summary.human());
    println!("  {}", summary.written(&dir));
    if let Some(why) = &summary.failure {
        eprintln!("error: {why}");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
