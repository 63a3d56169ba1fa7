//! `cpsloop sim`: the three role runners in one process over in-memory queues
//! ([`InProcess`]): the same per-step code as the role processes, so the multi-process lockstep
//! loop reproduces it byte for byte.

use std::path::Path;

use anyhow::Result;
use cpsloop_common::metrics::RunMetrics;
use cpsloop_common::telemetry::TrajectoryRow;

use crate::load::Loaded;
use crate::output::{ensure_dir, TrajectoryWriter};
use crate::runtime::recorder::RowFn;
use crate::runtime::runner::memory::InProcess;
use crate::summary::Summary;

/// What a sim produced besides its rows.
#[derive(Debug, Clone)]
pub struct SimResult {
    pub metrics: RunMetrics,
    pub rejected_frames: u64,
    /// Attack-profile swaps (from the scenario's timeline).
    pub swaps: Vec<crate::summary::Swap>,
    /// Why the run failed (the plant stopped the loop on an error; the rows end there).
    pub failure: Option<String>,
}

/// Runs the loop in-process, handing each row to `sink`.
pub fn simulate(
    loaded: &Loaded,
    sink: impl FnMut(&TrajectoryRow) -> Result<()>,
) -> Result<SimResult> {
    let mut lp = InProcess::new(loaded, RowFn(sink))?;
    lp.run()?;
    let failure = lp.plant.failure().map(str::to_string);
    let counters = lp.recorder.counters();
    let swaps = std::mem::take(&mut lp.recorder.swaps.swaps);
    let (_, metrics, _) = lp.recorder.finish();
    Ok(SimResult {
        metrics: metrics.finish(),
        rejected_frames: counters.rejected_frames,
        swaps,
        failure,
    })
}

/// Runs a sim and writes DIR/trajectory.csv and DIR/summary.json.
pub fn run_sim(loaded: &Loaded, dir: &Path) -> Result<Summary> {
    let started = std::time::Instant::now();
    ensure_dir(dir)?;
    let mut writer =
        TrajectoryWriter::create(&dir.join("trajectory.csv"), loaded.scenario.plant.order)?;
    let res = simulate(loaded, |row| writer.write(row))?;
    let sha = writer.finish()?;
    let mut summary = Summary::new("sim", &loaded.scenario, &loaded.profile.name, &res.metrics);
    summary.rejected_frames = res.rejected_frames;
    summary.swaps = res.swaps.clone();
    summary.complete = res.failure.is_none();
    summary.failure = res.failure.clone();
    summary.trajectory_sha256 = Some(sha);
    summary.wall_s = started.elapsed().as_secs_f64();
    summary.write(dir)?;
    Ok(summary)
}
