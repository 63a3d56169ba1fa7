//! What `cpsloop bench` measures, as written to `bench.json` (and read back from the floor
//! children's own small reports).

use serde::{Deserialize, Serialize};

use cpsloop_runtime::summary::{HopsNs, LatencyStats};

/// Latency statistics in nanoseconds (count, p50, p90, p99, p99.9, max): the summary's type.
pub type Stats = LatencyStats;

/// The four hops of one loop iteration: the summary's type.
pub type Hops = HopsNs;

/// What one floor child reports when it exits.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ChildReport {
    pub role: String,
    /// Peak resident set (VmHWM) of the child, KiB.
    pub vm_hwm_kib: u64,
    /// Plant only: loop round trip and hops over all steps, and the stepping wall time.
    pub latency: Option<Stats>,
    pub hops: Option<Hops>,
    pub wall_s: Option<f64>,
}

/// One measured loop: the real one, or a floor over iceoryx2 or Unix datagram sockets.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct LoopResult {
    pub steps: u64,
    pub latency: Option<Stats>,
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
    pub strategy: String,
    /// Steps actually asked for (pure spin is capped).
    pub steps: u64,
    pub capped: bool,
    #[serde(rename = "loop")]
    pub real_loop: LoopResult,
    pub floor_iceoryx2: LoopResult,
    pub floor_uds: LoopResult,
    pub loop_over_floor_p50: Option<f64>,
    pub loop_over_floor_p99: Option<f64>,
    pub uds_over_iceoryx2_p50: Option<f64>,
    pub uds_over_iceoryx2_p99: Option<f64>,
}

/// The realtime loop at one rate and load, beside the wake-up floor measured during it.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct RealtimeRow {
    pub strategy: String,
    /// Sample period, seconds (1 / `rate_hz`).
    pub dt: f64,
    pub steps: u64,
    pub steps_run: u64,
    pub complete: bool,
    pub diverged: bool,
    pub deadline_misses: Option<u64>,
    pub lost_frames: u64,
    pub rejected_frames: u64,
    pub latency: Option<Stats>,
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
    pub p99_ns: u64,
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

/// In-process sim against the three-process lockstep loop.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Throughput {
    pub sim_steps: u64,
    /// Wall time of `sim::simulate` on the default scenario, each repetition.
    pub sim_wall_s: Vec<f64>,
    /// Steps per second of the best repetition.
    pub sim_steps_per_s: f64,
    pub lockstep_strategy: String,
    pub lockstep_steps: u64,
    pub lockstep_wall_s: f64,
    pub lockstep_steps_per_s: f64,
}

/// Shared memory of one loop: the /dev/shm files its processes map.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ShmFootprint {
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
    pub strategy: String,
    pub roles_vm_hwm_kib: Vec<(String, u64)>,
    pub shm: ShmFootprint,
    /// The bench process itself (it runs the launcher in-process, so this is an upper bound of
    /// the launcher's peak).
    pub bench_process_vm_hwm_kib: u64,
}

/// The machine and its load while measuring.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Machine {
    pub cpu_model: String,
    pub cpus: usize,
    pub kernel: String,
    pub loadavg_before: String,
    pub loadavg_after: String,
}

/// Sizes of the real frames each hop carries.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrameSizes {
    pub sensor: usize,
    pub command: usize,
    pub actuator: usize,
}

/// The whole `bench.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BenchReport {
    pub machine: Machine,
    pub frame_bytes: FrameSizes,
    pub steps: u64,
    pub spin_steps: u64,
    pub lockstep: Vec<StrategyRow>,
    pub realtime: Vec<RealtimeRow>,
    pub throughput: Option<Throughput>,
    pub memory: Option<Memory>,
    /// The payload sweep (empty when skipped; absent from reports older than the sweep).
    #[serde(default)]
    pub payload: Vec<PayloadRow>,
    /// The loop over Zenoh beside each lockstep row (absent from reports before it).
    #[serde(default)]
    pub zenoh: Vec<super::zenoh::ZenohRow>,
    /// The loop without and with an MCAP recording (absent from older reports).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recording: Option<super::recording::RecordingCost>,
    /// `--pin` as given and the CPU of each process, for the real loops and the floors alike
    /// (empty in reports older than pinning).
    #[serde(default)]
    pub pin: String,
    #[serde(default)]
    pub placement: String,
    /// The placement of the event-waiting loops.
    #[serde(default)]
    pub placement_events: String,
    /// The built binaries' sizes on disk (absent from older reports).
    #[serde(default)]
    pub binaries: Vec<super::binaries::BinarySize>,
    /// Whether this build has the Zenoh transport (`zenoh` feature; absent: it had).
    #[serde(default = "built_with_zenoh")]
    pub zenoh_built: bool,
    pub wall_s: f64,
}

fn built_with_zenoh() -> bool {
    true
}

/// One frame size of the payload sweep: the bare 4-hop loop with every frame `bytes` long,
/// over iceoryx2 (zero-copy) and a Unix stream socket.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PayloadRow {
    pub bytes: usize,
    pub strategy: String,
    pub steps: u64,
    pub iceoryx2: LoopResult,
    pub uds: LoopResult,
    /// UDS p50 / iceoryx2 p50 (how many times faster zero-copy is).
    pub uds_over_iceoryx2_p50: Option<f64>,
    pub uds_over_iceoryx2_p99: Option<f64>,
}

/// a / b of two p-values, when both exist and b > 0.
pub fn ratio(a: Option<u64>, b: Option<u64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0 => Some(a as f64 / b as f64),
        _ => None,
    }
}

/// Reports for the tests of the modules that render and compare them.
#[cfg(test)]
pub mod fixture {
    use super::*;

    /// A loop result with these p50, p99 (ns) over 10 steps.
    pub fn at(p50: u64, p99: u64) -> LoopResult {
        LoopResult {
            steps: 10,
            latency: Some(Stats {
                count: 10,
                p50,
                p90: p50,
                p99,
                p999: p99,
                max: p99,
            }),
            ..Default::default()
        }
    }

    /// One lockstep strategy's row (ratios left out).
    pub fn strategy(
        name: &str,
        capped: bool,
        real_loop: LoopResult,
        floor_iceoryx2: LoopResult,
        floor_uds: LoopResult,
    ) -> StrategyRow {
        StrategyRow {
            strategy: name.into(),
            steps: 10,
            capped,
            real_loop,
            floor_iceoryx2,
            floor_uds,
            loop_over_floor_p50: None,
            loop_over_floor_p99: None,
            uds_over_iceoryx2_p50: None,
            uds_over_iceoryx2_p99: None,
        }
    }

    /// A report of these rows on a made-up 2-CPU machine.
    pub fn report(lockstep: Vec<StrategyRow>, payload: Vec<PayloadRow>) -> BenchReport {
        BenchReport {
            machine: Machine {
                cpu_model: "cpu".into(),
                cpus: 2,
                kernel: "Linux".into(),
                loadavg_before: "0.1 0.2 0.3".into(),
                loadavg_after: "0.1 0.2 0.3".into(),
            },
            frame_bytes: FrameSizes {
                sensor: 144,
                command: 72,
                actuator: 80,
            },
            steps: 10,
            spin_steps: 5,
            lockstep,
            realtime: Vec::new(),
            throughput: None,
            memory: None,
            payload,
            zenoh: Vec::new(),
            recording: None,
            pin: "auto".into(),
            placement: "plant=0,attacker=1,controller=0,launcher=0".into(),
            placement_events: "plant=0,attacker=0,controller=0,launcher=1".into(),
            binaries: Vec::new(),
            zenoh_built: true,
            wall_s: 1.0,
        }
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
