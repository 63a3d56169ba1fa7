//! The options of `cpsloop bench` and of its hidden floor processes (`cpsloop bench-child`).

use std::path::PathBuf;

use clap::Args;
use cpsloop_runtime::placement::PinSpec;

use cpsloop_bench::{self as bench, Role, Transport};
use cpsloop_cli::{mirror_enum, WaitArg};
use cpsloop_runtime::DEFAULT_TIMEOUT_S;

mirror_enum!(TransportArg => Transport { Iceoryx2, Uds });

mirror_enum!(RoleArg => Role { Plant, Attacker, Controller });

// Options of `cpsloop bench`.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Output folder for bench.json, bench.md and the runs' own outputs.
    #[arg(long, value_name = "DIR", default_value = "out/bench")]
    pub out: PathBuf,
    /// Lockstep steps per measurement (the default scenario's 40000; 0: skip the lockstep
    /// rows, the loop over Zenoh, the sim's throughput and the recording's cost).
    #[arg(long, default_value_t = 40_000)]
    pub steps: u64,
    /// Wait strategies to measure in lockstep.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "event,spin,hybrid"
    )]
    pub strategies: Vec<WaitArg>,
    /// Step cap for pure spin (three spinning processes on two cores cost ~4 ms per hop).
    #[arg(long, default_value_t = 2000)]
    pub spin_steps: u64,
    /// Wait strategies of the realtime rows.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "event")]
    pub realtime_strategies: Vec<WaitArg>,
    /// Steps of each realtime row (0: skip the realtime rows).
    #[arg(long, default_value_t = 3000)]
    pub realtime_steps: u64,
    /// Step rates of the realtime rows, Hz: one row per rate × load × strategy, each beside
    /// the wake-up floor (`cpsloop rtcheck`) measured during it at the same rate and policy.
    #[arg(
        long,
        value_name = "HZ,...",
        value_delimiter = ',',
        value_parser = parse_rate,
        default_value = "1000,2000,5000"
    )]
    pub realtime_rates: Vec<f64>,
    /// CPU-bound hog threads beside the realtime loop (as `run --load`), one row per count
    /// (`--load` is the same option).
    #[arg(
        long,
        visible_alias = "load",
        value_name = "N,...",
        value_delimiter = ',',
        value_parser = clap::value_parser!(u16).range(0..=256),
        default_value = "0,2"
    )]
    pub realtime_loads: Vec<u16>,
    /// The realtime roles' and the floor's SCHED_FIFO priority (1 to 98; 0: SCHED_OTHER), as
    /// `run --rt-priority`. Default: FIFO at 49 where allowed, else SCHED_OTHER.
    #[arg(long, value_name = "0..98", value_parser = clap::value_parser!(u8).range(0..=98))]
    pub rt_priority: Option<u8>,
    /// Repetitions of the timed in-process sim.
    #[arg(long, default_value_t = 3)]
    pub sim_repeats: u32,
    /// Steps of the lockstep run watched for memory (0: skip).
    #[arg(long, default_value_t = 5000)]
    pub memory_steps: u64,
    /// Frame sizes of the payload sweep (bytes, or with K = 1024, M = 1048576): the bare
    /// 4-hop loop with every frame this long, iceoryx2 zero-copy against a Unix stream socket.
    #[arg(
        long,
        value_name = "SIZES",
        value_delimiter = ',',
        value_parser = bench::parse_frame_size,
        default_value = "64,1K,16K,256K,1M"
    )]
    pub payload: Vec<usize>,
    /// Round trips per size and transport of the payload sweep (0: skip the sweep).
    #[arg(long, default_value_t = 2000)]
    pub payload_steps: u64,
    /// Wait strategy of the payload sweep (hybrid or spin: its transports have no event
    /// wake-up).
    #[arg(long, value_enum, default_value = "hybrid")]
    pub payload_wait: WaitArg,
    /// Where the loops' processes run, the real loops and the floors alike (see `cpsloop run
    /// --help`): auto, none, or process=CPU pairs.
    #[arg(long, default_value = "auto", value_name = "auto|none|LIST")]
    pub pin: PinSpec,
    /// Compare this run with a saved bench.json: p50 ratios against the same run's floors;
    /// exits with status 1 when one grew beyond --tolerance.
    #[arg(long, value_name = "FILE")]
    pub check: Option<PathBuf>,
    /// How much a ratio may grow before --check calls it a regression, percent.
    #[arg(long, value_name = "PERCENT", default_value = "25", value_parser = parse_percent)]
    pub tolerance: f64,
}

/// A step rate in Hz: above 0 and at most the wake-up probe's highest.
fn parse_rate(text: &str) -> Result<f64, String> {
    let max = cpsloop_runtime::rt::probe::MAX_RATE_HZ;
    match text.trim().parse::<f64>() {
        Ok(r) if r.is_finite() && r > 0.0 && r <= max => Ok(r),
        _ => Err(format!(
            "{text}: not a step rate; use a number of Hz above 0 and at most {max}, e.g. 1000"
        )),
    }
}

/// A tolerance in percent, as a fraction.
fn parse_percent(text: &str) -> Result<f64, String> {
    match text.trim().trim_end_matches('%').parse::<f64>() {
        Ok(p) if (0.0..=1000.0).contains(&p) => Ok(p / 100.0),
        _ => Err(format!(
            "{text}: not a tolerance; use a percentage from 0 to 1000, e.g. 25"
        )),
    }
}

impl From<&BenchArgs> for bench::BenchArgs {
    fn from(a: &BenchArgs) -> Self {
        let a = a.clone();
        // --check and --tolerance are the command's (src/cmd/bench.rs), not the run's.
        Self {
            out: a.out,
            steps: a.steps,
            strategies: a.strategies.into_iter().map(Into::into).collect(),
            spin_steps: a.spin_steps,
            realtime_strategies: a.realtime_strategies.into_iter().map(Into::into).collect(),
            realtime_steps: a.realtime_steps,
            realtime_rates: a.realtime_rates,
            realtime_loads: a.realtime_loads.into_iter().map(usize::from).collect(),
            rt_priority: a.rt_priority,
            sim_repeats: a.sim_repeats,
            memory_steps: a.memory_steps,
            payload: a.payload,
            payload_steps: a.payload_steps,
            payload_wait: a.payload_wait.into(),
            pin: a.pin.clone(),
        }
    }
}

// Options of one floor process (`cpsloop bench-child`, spawned by the bench).
#[derive(Debug, Clone, Args)]
pub struct BenchChildArgs {
    #[arg(long, value_enum)]
    pub transport: TransportArg,
    #[arg(long, value_enum)]
    pub role: RoleArg,
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: String,
    #[arg(long, value_enum)]
    pub wait: WaitArg,
    #[arg(long)]
    pub steps: u64,
    /// Longest wait for one frame, seconds.
    #[arg(long, default_value_t = DEFAULT_TIMEOUT_S)]
    pub timeout: f64,
    /// Socket folder (uds).
    #[arg(long, value_name = "DIR")]
    pub sockets: Option<PathBuf>,
    /// Where to write this process's report (JSON).
    #[arg(long, value_name = "FILE")]
    pub report: PathBuf,
    /// Frames padded to this many bytes (the payload sweep).
    #[arg(long, value_name = "BYTES", value_parser = bench::parse_frame_size)]
    pub payload: Option<usize>,
    /// The CPU this process runs on.
    #[arg(long, value_name = "CPU")]
    pub cpu: Option<usize>,
}

impl From<BenchChildArgs> for bench::BenchChildArgs {
    fn from(a: BenchChildArgs) -> Self {
        Self {
            transport: a.transport.into(),
            role: a.role.into(),
            loop_id: a.loop_id,
            wait: a.wait.into(),
            steps: a.steps,
            timeout: a.timeout,
            sockets: a.sockets,
            report: a.report,
            payload: a.payload,
            cpu: a.cpu,
        }
    }
}
