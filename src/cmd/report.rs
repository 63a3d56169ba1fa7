//! `cpsloop report`: figures from a run's folder.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use cpsloop::report::{render, BaselineSource, ReportOptions};

#[derive(Debug, Clone, Args)]
pub struct ReportArgs {
    /// Run folder holding trajectory.csv and summary.json (from `sim` or `run`).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Folder of a non-resilient baseline run for Fig. 7 (default: simulate it in-process
    /// with the run's scenario and `--controller baseline`).
    #[arg(long, value_name = "DIR2", conflicts_with = "no_baseline")]
    pub baseline: Option<PathBuf>,
    /// The run's scenario file for the simulated baseline (default: DIR/scenario.toml, which
    /// `sim` and `run` write; needed only for older run folders without one).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Skip Fig. 7.
    #[arg(long)]
    pub no_baseline: bool,
    /// Output folder for the images (default: DIR/figures).
    #[arg(long, value_name = "FIGDIR")]
    pub out: Option<PathBuf>,
    /// Image width in pixels.
    #[arg(long, default_value_t = cpsloop::report::DEFAULT_SIZE.0)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = cpsloop::report::DEFAULT_SIZE.1)]
    pub height: u32,
}

pub fn run(args: ReportArgs) -> Result<ExitCode> {
    let out = args.out.unwrap_or_else(|| args.dir.join("figures"));
    let baseline = match (args.baseline, args.no_baseline) {
        (_, true) => BaselineSource::Skip,
        (Some(d), false) => BaselineSource::Dir(d),
        (None, false) => BaselineSource::Simulate {
            scenario: args.scenario,
        },
    };
    let opts = ReportOptions {
        size: (args.width, args.height),
        baseline,
    };
    let files = render(&args.dir, &out, &opts)?;
    println!(
        "wrote {} images ({}×{}) to {}",
        files.len(),
        args.width,
        args.height,
        out.display()
    );
    for f in &files {
        println!("  {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}
