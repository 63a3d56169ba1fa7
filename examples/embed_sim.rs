//! Runs the default scenario in-process from Rust code, without the command line: load the
//! scenario, run the loop, print its summary and the SHA-256 of its trajectory.
//!
//! ```sh
//! cargo run --release --example embed_sim [OUT_DIR]    # default OUT_DIR: out/embed_sim
//! ```

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::sim::{run_sim, SimControl};
use cpsloop_runtime::summary::Summary;
use cpsloop_runtime::traj_opts::TrajectoryOpts;

/// Loads the default scenario (every option left at its default), runs it in one process and
/// writes `dir/trajectory.csv` and `dir/summary.json`.
pub fn embed_sim(dir: &Path) -> Result<Summary> {
    let loaded = ScenarioOpts::default()
        .load()
        .context("loading the default scenario")?;
    run_sim(
        &loaded,
        dir,
        &TrajectoryOpts::default(),
        &SimControl::none(),
    )
    .context("running the loop in-process")
}

#[allow(dead_code)] // the tests include this file for `embed_sim` alone
fn main() -> Result<()> {
    let dir = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("out/embed_sim"), PathBuf::from);
    let summary = embed_sim(&dir)?;
    println!("{}", summary.human());
    println!(
        "trajectory_sha256 = {}",
        summary.trajectory_sha256.as_deref().unwrap_or("-")
    );
    Ok(())
}
