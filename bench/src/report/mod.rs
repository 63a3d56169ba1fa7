//! What `cpsloop bench` measures, as written to `bench.json` (and read back from the floor
//! children's own small reports).

use serde::{Deserialize, Serialize};

use cpsloop_runtime::summary::{HopsNs, LatencyStats};

#[cfg(test)]
pub(crate) mod fixture;
mod realtime;

pub use realtime::{FloorRow, RealtimeRow};

pub use crate::binaries::BinarySize;
pub use crate::recording::RecordingCost;
pub use crate::zenoh::ZenohRow;

/// Latency statistics in nanoseconds (count, p50, p90, p99, p99.9, max): the summary's type.
pub type Stats = LatencyStats;

/// The four hops of one loop iteration: the summary's type.
pub type Hops = HopsNs;

/// What one floor child reports when it exits.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(crate) struct ChildReport {
    /// The floor role the child ran.
    pub(crate) role: String,
    /// Peak resident set (VmHWM) of the child, KiB.
    pub(crate) vm_hwm_kib: u64,
    /// Plant only: the round trip over all steps.
    pub(crate) latency: Option<Stats>,
    /// Plant only: the four hops over all steps.
    pub(crate) hops: Option<Hops>,
    /// Plant only: the stepping wall time, seconds.
    pub(crate) wall_s: Option<f64>,
}

/// One measured loop: the real one, or a floor over iceoryx2 or Unix datagram sockets.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct LoopResult {
    /// Steps asked for (the real loop: steps run).
    pub steps: u64,
    /// Round trip plant → plant over every step, ns (None: the run failed).
    pub latency: Option<Stats>,
    /// The four hops over every step, ns.
    pub hops: Option<Hops>,
    /// Wall time: for the real loop the launcher's (spawn + connect + steps + outputs), for a
    /// floor the plant's stepping loop only.
    pub wall_s: f64,
    /// Peak RSS of each process (KiB), where known.
    pub vm_hwm_kib: Vec<(String, u64)>,
    /// Why there is no latency (the run failed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

impl LoopResult {
    /// A run of `steps` steps that failed, and why.
    pub fn failed(steps: u64, why: String) -> Self {
        Self {
            steps,
            failure: Some(why),
            ..Default::default()
        }
    }
}

/// The three lockstep measurements of one wait strategy and their ratios (p50 and p99).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StrategyRow {
    /// The wait strategy (`event`, `spin`, `hybrid`).
    pub strategy: String,
    /// Steps actually asked for (pure spin is capped).
    pub steps: u64,
    /// Whether the steps were capped (`--spin-steps`).
    pub capped: bool,
    /// The real loop (`launcher::run`: three role processes and the recorder).
    #[serde(rename = "loop")]
    pub real_loop: LoopResult,
    /// The iceoryx2 floor: the same role processes with roles that do no work.
    pub floor_iceoryx2: LoopResult,
    /// The same floor over Unix datagram sockets.
    pub floor_uds: LoopResult,
    /// Real loop p50 / iceoryx2 floor p50: what the roles' compute and telemetry cost.
    pub loop_over_floor_p50: Option<f64>,
    /// Real loop p99 / iceoryx2 floor p99.
    pub loop_over_floor_p99: Option<f64>,
    /// UDS floor p50 / iceoryx2 floor p50.
    pub uds_over_iceoryx2_p50: Option<f64>,
    /// UDS floor p99 / iceoryx2 floor p99.
    pub uds_over_iceoryx2_p99: Option<f64>,
}

/// In-process sim against the three-process lockstep loop.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Throughput {
    /// Steps of each sim run.
    pub sim_steps: u64,
    /// Wall time of `sim::simulate` on the default scenario, each repetition.
    pub sim_wall_s: Vec<f64>,
    /// Steps per second of the best repetition.
    pub sim_steps_per_s: f64,
    /// The wait strategy of the lockstep run compared.
    pub lockstep_strategy: String,
    /// Steps of that run.
    pub lockstep_steps: u64,
    /// Its wall time (spawn + connect + steps + outputs), seconds.
    pub lockstep_wall_s: f64,
    /// Its steps per second.
    pub lockstep_steps_per_s: f64,
}

/// Shared memory of one loop: the /dev/shm files its processes map.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ShmFootprint {
    /// Files in /dev/shm the loop's processes map.
    pub files: usize,
    /// Sum of the files' sizes.
    pub apparent_bytes: u64,
    /// Sum of the pages actually allocated (tmpfs allocates a page when it is first touched).
    pub allocated_bytes: u64,
}

/// Peak RSS of the real roles and the floors' children, and the loop's shared memory.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Memory {
    /// How the role processes were measured.
    pub method: String,
    /// The wait strategy of the run watched.
    pub strategy: String,
    /// Peak RSS (VmHWM) of each role process, KiB.
    pub roles_vm_hwm_kib: Vec<(String, u64)>,
    /// The /dev/shm files the loop maps.
    pub shm: ShmFootprint,
    /// The bench process itself (it runs the launcher in-process, so this is an upper bound of
    /// the launcher's peak).
    pub bench_process_vm_hwm_kib: u64,
}

/// The machine and its load while measuring.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Machine {
    /// The CPU model (/proc/cpuinfo).
    pub cpu_model: String,
    /// CPUs this process may run on.
    pub cpus: usize,
    /// The kernel release.
    pub kernel: String,
    /// Load average (1, 5, 15 min) before the run.
    pub loadavg_before: String,
    /// Load average after it.
    pub loadavg_after: String,
}

/// Sizes of the real frames each hop carries.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrameSizes {
    /// Sensor frame (plant → attacker → controller), bytes.
    pub sensor: usize,
    /// Command frame (controller → attacker), bytes.
    pub command: usize,
    /// Actuator frame (attacker → plant), bytes.
    pub actuator: usize,
}

/// The whole `bench.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BenchReport {
    /// The machine and its load.
    pub machine: Machine,
    /// The frames' sizes.
    pub frame_bytes: FrameSizes,
    /// Lockstep steps per measurement (`--steps`).
    pub steps: u64,
    /// The step cap of pure spin (`--spin-steps`).
    pub spin_steps: u64,
    /// One row per lockstep wait strategy.
    pub lockstep: Vec<StrategyRow>,
    /// One row per realtime rate × load × strategy.
    pub realtime: Vec<RealtimeRow>,
    /// The in-process sim against the lockstep loop.
    pub throughput: Option<Throughput>,
    /// The memory of one loop.
    pub memory: Option<Memory>,
    /// The payload sweep (empty when skipped; absent from reports older than the sweep).
    #[serde(default)]
    pub payload: Vec<PayloadRow>,
    /// The loop over Zenoh beside each lockstep row (absent from reports before it).
    #[serde(default)]
    pub zenoh: Vec<ZenohRow>,
    /// The loop without and with an MCAP recording (absent from older reports).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recording: Option<RecordingCost>,
    /// `--pin` as given and the CPU of each process, for the real loops and the floors alike
    /// (empty in reports older than pinning).
    #[serde(default)]
    pub pin: String,
    /// The CPU of each process of the loops that poll.
    #[serde(default)]
    pub placement: String,
    /// The placement of the event-waiting loops.
    #[serde(default)]
    pub placement_events: String,
    /// The built binaries' sizes on disk (absent from older reports).
    #[serde(default)]
    pub binaries: Vec<BinarySize>,
    /// Whether this build has the Zenoh transport (`zenoh` feature; absent: it had).
    #[serde(default = "built_with_zenoh")]
    pub zenoh_built: bool,
    /// Wall time of the whole bench, seconds.
    pub wall_s: f64,
}

fn built_with_zenoh() -> bool {
    true
}

/// One frame size of the payload sweep: the bare 4-hop loop with every frame `bytes` long,
/// over iceoryx2 (zero-copy) and a Unix stream socket.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PayloadRow {
    /// Every frame's length.
    pub bytes: usize,
    /// The wait strategy of the sweep.
    pub strategy: String,
    /// Round trips per transport.
    pub steps: u64,
    /// Over iceoryx2, zero-copy.
    pub iceoryx2: LoopResult,
    /// Over a Unix stream socket.
    pub uds: LoopResult,
    /// UDS p50 / iceoryx2 p50 (how many times faster zero-copy is).
    pub uds_over_iceoryx2_p50: Option<f64>,
    /// UDS p99 / iceoryx2 p99.
    pub uds_over_iceoryx2_p99: Option<f64>,
}

/// a / b of two p-values, when both exist and b > 0.
pub(crate) fn ratio(a: Option<u64>, b: Option<u64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0 => Some(a as f64 / b as f64),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_need_both_values_and_a_positive_divisor() {
        assert_eq!(ratio(Some(30), Some(10)), Some(3.0));
        assert_eq!(ratio(Some(30), Some(0)), None);
        assert_eq!(ratio(None, Some(10)), None);
    }
}
