//! Option groups that `cpsloop run`, `sim`, `bench` and the roles share: realtime scheduling and
//! load, the recording, the trajectory written, the telemetry batch.

use std::path::PathBuf;

use clap::Args;
use cpsloop_common::frames::TELEMETRY_BATCH;

/// How a realtime loop is scheduled, and the load beside it (`run`, `bench`).
#[derive(Debug, Clone, Default, Args)]
pub struct RealtimeArgs {
    /// Realtime: the roles' step threads run SCHED_FIFO at priority N (1 to 98), or
    /// SCHED_OTHER with 0. Default: FIFO at 49 where the process may use it (root,
    /// CAP_SYS_NICE or RLIMIT_RTPRIO), else SCHED_OTHER with one warning.
    #[arg(long, value_name = "0..98", value_parser = clap::value_parser!(u8).range(0..=98))]
    pub rt_priority: Option<u8>,
    /// Start N CPU-bound threads at normal priority beside the loop for its duration (what a
    /// build or a notebook does to a shared machine), so "under load" is reproducible.
    #[arg(long, value_name = "N", default_value_t = 0,
          value_parser = clap::value_parser!(u16).range(0..=256))]
    pub load: u16,
}

/// Whether `sim` and `run` record the loop (an MCAP file; `run` also writes `latency.csv`).
#[derive(Debug, Clone, Default, Args)]
pub struct RecordArgs {
    /// Record every frame, the telemetry, the profile swaps, the scenario and the build into
    /// this MCAP file (JSON messages; Foxglove opens it). `run` also writes latency.csv
    /// (step, hop, ns) beside its trajectory.
    #[arg(long, value_name = "FILE.mcap", value_parser = parse_mcap_path)]
    pub record: Option<PathBuf>,
}

/// `--record FILE`: a file name ending in `.mcap`.
pub fn parse_mcap_path(arg: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(arg);
    match p.extension() {
        Some(e) if e == "mcap" && p.file_stem().is_some() => Ok(p),
        _ => Err(format!(
            "`{arg}`: a file name ending in .mcap (e.g. run.mcap)"
        )),
    }
}

/// How much of the trajectory `sim` and `run` write.
#[derive(Debug, Clone, Args)]
pub struct TrajectoryArgs {
    /// Do not write trajectory.csv (summary.json only; its trajectory_sha256 is null).
    #[arg(long, conflicts_with = "decimate")]
    pub no_trajectory: bool,
    /// Write only the rows of steps that are multiples of N (the SHA-256 in summary.json is
    /// over the file as written; the metrics still use every step).
    #[arg(long, value_name = "N", default_value_t = 1,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub decimate: u64,
}

impl Default for TrajectoryArgs {
    fn default() -> Self {
        Self {
            no_trajectory: false,
            decimate: 1,
        }
    }
}

impl From<TrajectoryArgs> for cpsloop_runtime::traj_opts::TrajectoryOpts {
    fn from(a: TrajectoryArgs) -> Self {
        Self {
            no_trajectory: a.no_trajectory,
            decimate: a.decimate,
        }
    }
}

/// How many telemetry frames a role sends at once (`run` and the roles).
#[derive(Debug, Clone, Default, Args)]
pub struct TelemetryBatchArg {
    /// Telemetry frames per send, 1 to 16 (default: 16 in lockstep, 1 in realtime, whose
    /// launcher watches every frame). Fewer sends take less of the loop's CPU.
    #[arg(long, value_name = "N", value_parser = parse_telemetry_batch)]
    pub telemetry_batch: Option<usize>,
}

/// `--telemetry-batch N`: 1 to [`TELEMETRY_BATCH`].
fn parse_telemetry_batch(arg: &str) -> Result<usize, String> {
    match arg.parse::<usize>() {
        Ok(n) if (1..=TELEMETRY_BATCH).contains(&n) => Ok(n),
        _ => Err(format!(
            "`{arg}`: a whole number of frames from 1 to {TELEMETRY_BATCH}"
        )),
    }
}
