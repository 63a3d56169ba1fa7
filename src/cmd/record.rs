//! Starting and finishing the recording of `sim --record` and `run --record`.

use std::path::Path;

use anyhow::{Context, Result};
use cpsloop::launcher::RunArgs;
use cpsloop::load::Loaded;
use cpsloop::record::info::{wall_offset, RunInfo};
use cpsloop::record::latency_csv;
use cpsloop::record::profiles::ProfileTexts;
use cpsloop::record::sink::Recording;
use cpsloop::record::Outputs;
use cpsloop::runtime::tap::Tap;

/// The recording of a sim into `path` (no latency: the in-process loop has no transport).
pub fn start_sim(loaded: &Loaded, path: &Path) -> Result<(Recording, Box<dyn Tap>)> {
    let info = RunInfo::new(
        "sim",
        "lockstep",
        None,
        loaded,
        ProfileTexts::of(loaded, None),
        wall_offset(),
    )?;
    let outputs = Outputs {
        mcap: Some(path.to_path_buf()),
        latency_csv: None,
    };
    Recording::start(outputs, info).with_context(|| format!("--record {}", path.display()))
}

/// The recording of a `run` into `path`, and `latency.csv` in its folder `dir`.
pub fn start_run(
    args: &RunArgs,
    loaded: &Loaded,
    dir: &Path,
    path: &Path,
) -> Result<(Recording, Box<dyn Tap>)> {
    let info = RunInfo::new(
        "run",
        args.mode.name(),
        args.loop_id.clone(),
        loaded,
        ProfileTexts::of(loaded, Some(dir.join("swaps.jsonl"))),
        wall_offset(),
    )?;
    let outputs = Outputs {
        mcap: Some(path.to_path_buf()),
        latency_csv: Some(dir.join(latency_csv::FILE)),
    };
    Recording::start(outputs, info).with_context(|| format!("--record {}", path.display()))
}

/// Finishes a recording with the run's summary (DIR/summary.json) and says what it wrote.
pub fn finish(r: Recording, dir: &Path) -> Result<()> {
    let summary = std::fs::read_to_string(dir.join("summary.json")).ok();
    let written = r.finish(summary).context("finishing the recording")?;
    if let Some((path, bytes)) = &written.mcap {
        println!(
            "  recorded {} messages into {} ({:.1} MB)",
            written.messages,
            path.display(),
            *bytes as f64 / 1e6
        );
    }
    if let Some(p) = &written.latency_csv {
        println!("  per-step latency: {}", p.display());
    }
    Ok(())
}
