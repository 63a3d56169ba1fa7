//! `cpsloop sim`: the three role runners in one process over in-memory queues
//! ([`InProcess`]): the same per-step code as the role processes, so the multi-process lockstep
//! loop reproduces it byte for byte.

use std::path::Path;

use anyhow::Result;
use cpsloop_common::metrics::RunMetrics;
use cpsloop_common::telemetry::TrajectoryRow;

use crate::output::ensure_dir;
use crate::recorder::RowFn;
use crate::runner::memory::InProcess;
use crate::summary::Summary;
use crate::traj_opts::TrajectoryOpts;
use crate::Loaded;

/// What a sim produced besides its rows.
#[derive(Debug, Clone)]
pub struct SimResult {
    /// The run's metrics.
    pub metrics: RunMetrics,
    /// Frames the plant and the controller refused (summary.json's `rejected_frames`).
    pub(crate) rejected_frames: u64,
    /// Attack-profile swaps (from the scenario's timeline).
    pub swaps: Vec<crate::summary::Swap>,
    /// Why the run failed (the plant stopped the loop on an error, or it was interrupted;
    /// the rows end there).
    pub failure: Option<String>,
}

/// How a caller watches and stops a sim: `stop` is asked between steps and returns why to
/// stop (e.g. "SIGINT (Ctrl-C)"); `progress` gets the rows recorded so far, every
/// [`PROGRESS_EVERY`] steps.
pub struct SimControl<'a> {
    /// Asked between steps: `Some(why)` stops the sim.
    pub stop: &'a dyn Fn() -> Option<&'static str>,
    /// Gets the number of rows recorded so far.
    pub progress: &'a dyn Fn(u64),
}

/// A second consumer of a sim's joined telemetry (a recording), see [`run_sim_tapped`].
pub type SimTap = Option<Box<dyn crate::tap::Tap>>;

/// Steps between two calls of [`SimControl::progress`].
pub const PROGRESS_EVERY: u64 = 4096;

impl SimControl<'static> {
    /// Runs to the end, unwatched.
    pub fn none() -> Self {
        Self {
            stop: &|| None,
            progress: &|_| {},
        }
    }
}

/// Runs the loop in-process, handing each row to `sink`.
pub fn simulate(
    loaded: &Loaded,
    sink: impl FnMut(&TrajectoryRow) -> Result<()>,
) -> Result<SimResult> {
    simulate_with(loaded, sink, &SimControl::none())
}

/// [`simulate`], watched and stoppable by `ctl`.
pub fn simulate_with(
    loaded: &Loaded,
    sink: impl FnMut(&TrajectoryRow) -> Result<()>,
    ctl: &SimControl,
) -> Result<SimResult> {
    simulate_tapped(loaded, sink, ctl, None)
}

/// [`simulate_with`], the joined telemetry also handed to `tap`.
pub fn simulate_tapped(
    loaded: &Loaded,
    sink: impl FnMut(&TrajectoryRow) -> Result<()>,
    ctl: &SimControl,
    tap: SimTap,
) -> Result<SimResult> {
    let mut lp = InProcess::new(loaded, RowFn(sink))?;
    if let Some(tap) = tap {
        lp.recorder.set_tap(tap);
    }
    let mut interrupted = None;
    let mut rounds = 0u64;
    while lp.round()? {
        rounds += 1;
        if rounds % PROGRESS_EVERY == 0 {
            (ctl.progress)(lp.recorder.rows);
        }
        if let Some(cause) = (ctl.stop)() {
            interrupted = Some(format!(
                "interrupted by {cause} at step {}",
                lp.recorder.rows
            ));
            break;
        }
    }
    let failure = interrupted.or_else(|| lp.plant.failure().map(str::to_string));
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

/// Runs a sim and writes DIR/trajectory.csv (as `traj` asks), DIR/summary.json and
/// DIR/scenario.toml. An interrupted sim writes what it has, with `"complete": false`.
pub fn run_sim(
    loaded: &Loaded,
    dir: &Path,
    traj: &TrajectoryOpts,
    ctl: &SimControl,
) -> Result<Summary> {
    run_sim_tapped(loaded, dir, traj, ctl, None)
}

/// [`run_sim`], the joined telemetry also handed to `tap`.
pub fn run_sim_tapped(
    loaded: &Loaded,
    dir: &Path,
    traj: &TrajectoryOpts,
    ctl: &SimControl,
    tap: SimTap,
) -> Result<Summary> {
    let started = std::time::Instant::now();
    ensure_dir(dir)?;
    crate::scenario_file::write_scenario(loaded, dir)?;
    let n = loaded.scenario.plant.order;
    traj.warn_if_large(loaded.scenario.steps, n);
    loaded.warn_windows_in_past();
    let mut writer = traj.writer(dir, n)?;
    let res = simulate_tapped(
        loaded,
        |row| writer.as_mut().map_or(Ok(()), |w| w.write(row)),
        ctl,
        tap,
    )?;
    let sha = writer.map(|w| w.finish()).transpose()?;
    let mut summary = Summary::new("sim", &loaded.scenario, &loaded.profile.name, &res.metrics);
    summary.rejected_frames = res.rejected_frames;
    summary.swaps = res.swaps.clone();
    summary.complete = res.failure.is_none();
    summary.failure = res.failure.clone();
    summary.trajectory_sha256 = sha;
    summary.decimate = traj.decimate;
    summary.wall_s = started.elapsed().as_secs_f64();
    summary.write(dir)?;
    Ok(summary)
}
