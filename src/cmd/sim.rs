//! `cpsloop sim`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use cpsloop::cli::ScenarioArgs;
use cpsloop::sim::run_sim;

#[derive(Debug, Clone, Default, Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output folder for summary.json and trajectory.csv.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

pub fn run(args: SimArgs) -> Result<ExitCode> {
    let loaded = args.scenario.opts().load()?;
    let dir = args.out.unwrap_or_else(|| PathBuf::from("out/sim"));
    let summary = run_sim(&loaded, &dir)?;
    println!("{}", summary.human());
    println!("  wrote {}/summary.json and trajectory.csv", dir.display());
    if let Some(why) = &summary.failure {
        eprintln!("error: {why}");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
