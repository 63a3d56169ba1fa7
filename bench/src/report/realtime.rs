//! The realtime rows of `bench.json`: the loop at one rate and load, and the wake-up floor
//! measured beside it.

use serde::{Deserialize, Serialize};

use super::Stats;

/// The realtime loop at one rate and load, beside the wake-up floor measured during it.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct RealtimeRow {
    /// The wait strategy.
    pub strategy: String,
    /// Sample period, seconds (1 / `rate_hz`).
    pub dt: f64,
    /// Steps asked for.
    pub steps: u64,
    /// Steps the loop ran.
    pub steps_run: u64,
    /// Whether the run reached its last step.
    pub complete: bool,
    /// Whether the state left the divergence bound.
    pub diverged: bool,
    /// Sample periods that ended before the plant had its actuator frame.
    pub deadline_misses: Option<u64>,
    /// Frames that never arrived.
    pub lost_frames: u64,
    /// Frames the roles refused (held the last input).
    pub rejected_frames: u64,
    /// Round trip of the answered samples, ns.
    pub latency: Option<Stats>,
    /// Why the run failed, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// Steps per second (0 in reports older than the grid: read `dt`).
    #[serde(default)]
    pub rate_hz: f64,
    /// CPU-bound hog threads the launcher ran beside the loop (`--load`).
    #[serde(default)]
    pub load: usize,
    /// The policy each process's step thread got (`plant=fifo:49,…,launcher=other`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scheduling: Option<String>,
    /// Steps without a row in trajectory.csv (their telemetry was lost).
    #[serde(default)]
    pub missing_steps: u64,
    /// The loop's CPU (roles + launcher, the hogs left out) per second of wall, percent of
    /// one core; the floor's probe threads, which share the launcher's process, are taken
    /// off too (their CPU is `floor.cpu_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu_percent: Option<f64>,
    /// The wake-up floor of this run (None: not measured, see `floor_failure`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<FloorRow>,
    /// Why there is no floor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor_failure: Option<String>,
}

impl RealtimeRow {
    /// The name of the row's folder under the bench's output (`realtime-event-1000hz-load0`).
    pub fn dir_name(strategy: &str, rate_hz: f64, load: usize) -> String {
        format!("realtime-{strategy}-{rate_hz}hz-load{load}")
    }
}

/// The wake-up floor beside a realtime run (`cpsloop rtcheck` during the run, in the bench
/// process): threads at the loop's rate and policy sleeping to the end of each period.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FloorRow {
    /// Wake-ups later than `period − work`: periods the loop could not have met.
    pub over_budget: u64,
    /// Periods of all probe threads.
    pub periods: u64,
    /// Lateness of the wake-ups, ns.
    pub p50_ns: u64,
    /// p99 lateness of the wake-ups, ns.
    pub p99_ns: u64,
    /// Largest lateness of a wake-up, ns.
    pub max_ns: u64,
    /// The policy the probe threads got (`fifo:49`, `other`).
    pub scheduling: String,
    /// Probe threads (one per CPU, each pinned to it).
    #[serde(default)]
    pub threads: usize,
    /// The step path a wake-up had to leave room for, ns.
    #[serde(default)]
    pub work_ns: u64,
    /// CPU time of the probe (its threads and the bench's sampler of them), seconds.
    #[serde(default)]
    pub cpu_s: f64,
}
