//! The recording a launcher makes of the loop it runs (`run --record`, `run --latency-csv`,
//! bench's recorded and realtime rounds): an MCAP file and/or the run folder's `latency.csv`.

use std::path::Path;

use anyhow::{Context, Result};
use cpsloop_runtime::launcher::{self, RunArgs, RunOutcome};
use cpsloop_runtime::load::Loaded;
use cpsloop_runtime::tap::Tap;

use super::info::{wall_offset, RunInfo};
use super::latency_csv;
use super::profiles::ProfileTexts;
use super::sink::{Outputs, Recording};

/// Starts recording the run of `args` (started by `command`) whose folder is `dir`: into
/// `mcap` when given and, with `latency_csv`, into `dir/latency.csv`. The tap goes to the
/// launcher; finish the recording after the run.
pub fn start(
    command: &'static str,
    args: &RunArgs,
    loaded: &Loaded,
    dir: &Path,
    mcap: Option<&Path>,
    latency_csv: bool,
) -> Result<(Recording, Box<dyn Tap>)> {
    let info = RunInfo::new(
        command,
        args.mode.name(),
        args.loop_id.clone(),
        loaded,
        ProfileTexts::of(loaded, Some(dir.join("swaps.jsonl"))),
        wall_offset(),
    )?;
    let outputs = Outputs {
        mcap: mcap.map(Path::to_path_buf),
        latency_csv: latency_csv.then(|| dir.join(latency_csv::FILE)),
        writer_nice: args.recorder_nice,
    };
    Recording::start(outputs, info)
}

/// `launcher::run` of `args` recorded as [`start`] records it (no progress shown); the
/// recording is finished with the run's `summary.json` when the run has ended.
pub fn run(
    command: &'static str,
    args: &RunArgs,
    mcap: Option<&Path>,
    latency_csv: bool,
) -> Result<RunOutcome> {
    let mut recording = None;
    let mut folder = None;
    let outcome = {
        let mut make = |loaded: &Loaded, dir: &Path| -> Result<Box<dyn Tap>> {
            let (r, tap) = start(command, args, loaded, dir, mcap, latency_csv)?;
            recording = Some(r);
            folder = Some(dir.to_path_buf());
            Ok(tap)
        };
        launcher::run_tapped(args, &|_, _| {}, Some(&mut make))?
    };
    if let (Some(r), Some(dir)) = (recording, folder) {
        let summary = std::fs::read_to_string(dir.join("summary.json")).ok();
        r.finish(summary).context("finishing the recording")?;
    }
    Ok(outcome)
}
