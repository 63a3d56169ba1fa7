//! `cpsloop report`: figures from a run's folder.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use cpsloop_lab::report::{render, BaselineSource, ReportOptions};

#[derive(Debug, Clone, Args)]
pub struct ReportArgs {
    /// Run folder holding trajectory.csv and summary.json (from `sim` or `run`), or a
    /// recording (`--record FILE.mcap`).
    #[arg(value_name = "DIR|FILE.mcap")]
    pub dir: PathBuf,
    /// Folder of a non-resilient baseline run for Fig. 7 (default: simulate it in-process
    /// with the run's scenario and `--controller baseline`).
    #[arg(long, value_name = "DIR2", conflicts_with = "no_baseline")]
    pub baseline: Option<PathBuf>,
    /// The run's scenario file for the simulated baseline (default: DIR/scenario.toml, which
    /// `sim` and `run` write; needed only for older run folders without one).
    #[arg(long, value_name = "FILE", value_parser = crate::cli::parse_scenario_path)]
    pub scenario: Option<PathBuf>,
    /// Skip Fig. 7.
    #[arg(long)]
    pub no_baseline: bool,
    /// Output folder for the images (default: DIR/figures; for FILE.mcap, FILE-figures beside
    /// it).
    #[arg(long, value_name = "FIGDIR")]
    pub out: Option<PathBuf>,
    /// Image width in pixels.
    #[arg(long, default_value_t = cpsloop_lab::report::DEFAULT_SIZE.0)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = cpsloop_lab::report::DEFAULT_SIZE.1)]
    pub height: u32,
}

pub fn run(args: ReportArgs) -> Result<ExitCode> {
    if args.dir.is_file() {
        return from_recording(args);
    }
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("figures"));
    draw(&args, &args.dir, &out)
}

/// The figures of a recording: drawn from the run folder it holds.
fn from_recording(args: ReportArgs) -> Result<ExitCode> {
    let rec = cpsloop_record::Recording::read(&args.dir, false)?;
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args.dir.file_stem().unwrap_or_default().to_string_lossy();
        args.dir.with_file_name(format!("{stem}-figures"))
    });
    let dir = super::replay::scratch_dir()?;
    let drawn =
        cpsloop_record::export::run_folder(&rec, &dir).and_then(|()| draw(&args, &dir, &out));
    let _ = std::fs::remove_dir_all(&dir);
    drawn
}

fn draw(args: &ReportArgs, dir: &Path, out: &Path) -> Result<ExitCode> {
    let baseline = match (args.baseline.clone(), args.no_baseline) {
        (_, true) => BaselineSource::Skip,
        (Some(d), false) => BaselineSource::Dir(d),
        (None, false) => BaselineSource::Simulate {
            scenario: args.scenario.clone(),
        },
    };
    let opts = ReportOptions {
        size: (args.width, args.height),
        baseline,
    };
    let files = render(dir, out, &opts)?;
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
