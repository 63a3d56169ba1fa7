//! `cpsloop sim`.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::cli::{RecordArgs, ScenarioArgs, TrajectoryArgs};
use anyhow::Result;
use clap::Args;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::sim::{run_sim_tapped, SimControl};
use cpsloop_runtime::traj_opts::TrajectoryOpts;

#[derive(Debug, Clone, Default, Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output folder for summary.json, trajectory.csv and scenario.toml.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub trajectory: TrajectoryArgs,
    #[command(flatten)]
    pub recording: RecordArgs,
}

pub fn run(args: SimArgs) -> Result<ExitCode> {
    if let Some(path) = &args.recording.record {
        super::record::check_record_path(path)?;
    }
    let loaded = args.scenario.opts().load()?;
    let dir = args.out.unwrap_or_else(|| PathBuf::from("out/sim"));
    // Ctrl-C stops the loop between two steps; what ran is written, marked incomplete.
    let shutdown = Shutdown::install()?;
    let (recording, tap) = match &args.recording.record {
        Some(path) => {
            let (r, tap) = super::record::start_sim(&loaded, path)?;
            (Some(r), Some(tap))
        }
        None => (None, None),
    };
    let bar = cpsloop_lab::progress::bar(loaded.scenario.steps, "steps");
    let summary = run_sim_tapped(
        &loaded,
        &dir,
        &TrajectoryOpts::from(args.trajectory.clone()),
        &SimControl {
            stop: &|| shutdown.cause(),
            progress: &|rows| bar.set_position(rows),
        },
        tap,
    );
    bar.finish_and_clear();
    let summary = summary?;
    println!("{}", summary.human());
    println!("  {}", summary.written(&dir));
    if let Some(r) = recording {
        super::record::finish(r, &dir)?;
    }
    if let Some(why) = &summary.failure {
        eprintln!("error: {why}");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
