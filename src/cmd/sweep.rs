//! `cpsloop sweep`: run a grid in-process and write DIR/sweep.md and DIR/sweep.csv.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Result;
use clap::Args;
use cpsloop::load::ScenarioOpts;
use cpsloop::output::{ensure_dir, write_atomic};
use cpsloop::sweep::{csv, markdown, parse_etms, parse_seeds, run_grid, split_list, Grid};
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// ETM strategies, comma-separated (switching,relative,fixed,time); default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub etm: Option<String>,
    /// Attack profiles (built-in names or files), comma-separated; default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub attack: Option<String>,
    /// Controller presets (paper,tuned), comma-separated; default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub preset: Option<String>,
    /// Seeds, comma-separated; default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub seeds: Option<String>,
    /// Scenario file (TOML) merged over the built-in paper example.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Number of sample steps of every run.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Sample period in seconds.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Parallel runs (default: the number of CPUs).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder for sweep.md and sweep.csv.
    #[arg(long, value_name = "DIR", default_value = "out/sweep")]
    pub out: PathBuf,
}

pub fn run(args: SweepArgs) -> Result<ExitCode> {
    let list = |v: &Option<String>, name| v.as_deref().map(|l| split_list(name, l)).transpose();
    let grid = Grid {
        presets: list(&args.preset, "preset")?.unwrap_or_default(),
        attacks: list(&args.attack, "attack")?.unwrap_or_default(),
        etms: args
            .etm
            .as_deref()
            .map(parse_etms)
            .transpose()?
            .unwrap_or_default(),
        seeds: args
            .seeds
            .as_deref()
            .map(parse_seeds)
            .transpose()?
            .unwrap_or_default(),
    };
    let base = ScenarioOpts {
        scenario: args.scenario,
        steps: args.steps,
        dt: args.dt,
        ..ScenarioOpts::default()
    };
    let points = grid.points();
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(points.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {elapsed} (eta {eta}) {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b.enable_steady_tick(Duration::from_millis(200));
        b
    } else {
        ProgressBar::hidden()
    };
    let started = std::time::Instant::now();
    let rows = run_grid(&points, &base, jobs, &|row| {
        bar.set_message(format!(
            "{} {} {} seed {}",
            row.preset, row.attack, row.etm, row.seed
        ));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let rows = rows?;
    ensure_dir(&args.out)?;
    let md = markdown(&rows);
    write_atomic(&args.out.join("sweep.md"), md.as_bytes())?;
    write_atomic(&args.out.join("sweep.csv"), csv(&rows).as_bytes())?;
    print!("{md}");
    println!(
        "{} runs on {jobs} threads in {:.1} s; wrote {}/sweep.md and sweep.csv",
        rows.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
