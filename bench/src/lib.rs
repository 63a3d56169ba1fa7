//! `cpsloop bench`: the real three-process loop against its transport floor, measured side by
//! side in one run.
//!
//! Per wait strategy (lockstep): the real loop (`launcher::run`), the bare 4-hop loop over
//! iceoryx2 through three `cpsloop bench-child` processes ([`floor`]), and the same loop over
//! Unix datagram sockets ([`uds`]). Then the realtime loop over a grid of rates × loads ×
//! wait strategies, each run beside the wake-up floor measured during it ([`wakeup`]), `sim`
//! throughput against lockstep throughput, the memory of one loop ([`memory`]), and the
//! payload sweep ([`payload`]: the bare loop with frames of 64 B to 1 MiB, iceoryx2 against a
//! Unix stream).
//! Writes DIR/bench.json, DIR/bench.md and (with a sweep) DIR/bench.png atomically;
//! [`check`] compares a run with a saved bench.json.

pub mod binaries;
pub mod check;
pub mod children;
pub mod floor;
pub mod hops;
pub mod memory;
pub mod payload;
pub mod poll;
pub mod real;
pub mod recording;
pub mod report;
pub mod table;
pub mod uds;
pub mod wakeup;
pub mod zenoh;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_common::naming::validate_loop_id;

use children::FloorSpec;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::output::{ensure_dir, write_atomic};
use cpsloop_runtime::placement::{PinSpec, Placement};
use cpsloop_runtime::transport::network::ZENOH_BUILT;
use report::{
    ratio, BenchReport, ChildReport, FrameSizes, LoopResult, Machine, RealtimeRow, StrategyRow,
    Throughput,
};

/// Options of `cpsloop bench`.
#[derive(Debug, Clone)]
pub struct BenchArgs {
    /// Output folder for bench.json, bench.md and the runs' own outputs.
    pub out: PathBuf,
    /// Lockstep steps per measurement (the default scenario's 40000; 0: skip the lockstep
    /// rows, the loop over Zenoh, the throughput and the recording's cost).
    pub steps: u64,
    /// Wait strategies to measure in lockstep.
    pub strategies: Vec<WaitStrategy>,
    /// Step cap for pure spin (three spinning processes on two cores cost ~4 ms per hop).
    pub spin_steps: u64,
    /// Wait strategies of the realtime loop.
    pub realtime_strategies: Vec<WaitStrategy>,
    /// Steps of each realtime row (0: skip them).
    pub realtime_steps: u64,
    /// Step rates of the realtime rows, Hz.
    pub realtime_rates: Vec<f64>,
    /// Hog threads beside the realtime loop, one row per count (0: none).
    pub realtime_loads: Vec<usize>,
    /// The realtime roles' and the floor's SCHED_FIFO priority (None: FIFO at 49 where
    /// allowed, else SCHED_OTHER; 0: SCHED_OTHER), as `run --rt-priority`.
    pub rt_priority: Option<u8>,
    /// Repetitions of the timed in-process sim.
    pub sim_repeats: u32,
    /// Steps of the lockstep run watched for memory (0: skip).
    pub memory_steps: u64,
    /// Frame sizes of the payload sweep, bytes (empty: skip it).
    pub payload: Vec<usize>,
    /// Round trips per size and transport of the payload sweep.
    pub payload_steps: u64,
    /// Wait strategy of the payload sweep.
    pub payload_wait: WaitStrategy,
    /// Where the loops' processes run (the real loops and the floors alike).
    pub pin: PinSpec,
}

impl BenchArgs {
    /// How many measurements [`run`] starts (each announced once through its `progress`):
    /// four per lockstep strategy (with the loop over Zenoh, [`zenoh`]) and the sim's
    /// throughput (unless `steps` is 0), one per realtime row (rate × load × strategy),
    /// memory, two per payload size.
    pub fn measurements(&self) -> u64 {
        let lockstep = if self.steps > 0 {
            4 * self.strategies.len() + 1
        } else {
            0
        };
        let realtime = if self.realtime_steps > 0 {
            self.realtime_grid().len()
        } else {
            0
        };
        let sweep = if self.payload_steps > 0 {
            2 * self.payload.len()
        } else {
            0
        };
        (lockstep + realtime + usize::from(self.memory_steps > 0) + sweep) as u64
    }

    /// The realtime rows in the order they run: (rate, load, strategy), strategies innermost.
    pub fn realtime_grid(&self) -> Vec<(f64, usize, WaitStrategy)> {
        let mut grid = Vec::new();
        for &rate in &self.realtime_rates {
            for &load in &self.realtime_loads {
                for &w in &self.realtime_strategies {
                    grid.push((rate, load, w));
                }
            }
        }
        grid
    }
}

impl Default for BenchArgs {
    fn default() -> Self {
        Self {
            out: PathBuf::from("out/bench"),
            steps: 40_000,
            strategies: vec![
                WaitStrategy::Event,
                WaitStrategy::Spin,
                WaitStrategy::Hybrid,
            ],
            spin_steps: 2000,
            realtime_strategies: vec![cpsloop_runtime::proc::DEFAULT_REALTIME_WAIT],
            realtime_steps: 3000,
            realtime_rates: vec![1000.0, 2000.0, 5000.0],
            realtime_loads: vec![0, 2],
            rt_priority: None,
            sim_repeats: 3,
            memory_steps: 5000,
            payload: vec![64, 1 << 10, 16 << 10, 256 << 10, 1 << 20],
            payload_steps: 2000,
            payload_wait: cpsloop_runtime::proc::DEFAULT_WAIT,
            pin: PinSpec::Auto,
        }
    }
}

/// The transport of a floor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    Iceoryx2,
    Uds,
}

impl Transport {
    pub fn name(self) -> &'static str {
        match self {
            Self::Iceoryx2 => "iceoryx2",
            Self::Uds => "uds",
        }
    }
}

/// A role of the floor loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Plant,
    Attacker,
    Controller,
}

impl Role {
    pub const ALL: [Role; 3] = [Role::Plant, Role::Attacker, Role::Controller];

    /// The loop's role of the same name.
    pub fn role_name(self) -> cpsloop_runtime::RoleName {
        match self {
            Self::Plant => cpsloop_runtime::RoleName::Plant,
            Self::Attacker => cpsloop_runtime::RoleName::Attacker,
            Self::Controller => cpsloop_runtime::RoleName::Controller,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Plant => "plant",
            Self::Attacker => "attacker",
            Self::Controller => "controller",
        }
    }
}

/// Options of one floor process (`cpsloop bench-child`, spawned by the bench).
#[derive(Debug, Clone)]
pub struct BenchChildArgs {
    pub transport: Transport,
    pub role: Role,
    pub loop_id: String,
    pub wait: WaitStrategy,
    pub steps: u64,
    /// Longest wait for one frame, seconds.
    pub timeout: f64,
    /// Socket folder (uds).
    pub sockets: Option<PathBuf>,
    /// Where to write this process's report (JSON).
    pub report: PathBuf,
    /// Frames padded to this many bytes (the payload sweep).
    pub payload: Option<usize>,
    /// The CPU this process runs on (None: unpinned).
    pub cpu: Option<usize>,
}

/// Body of `cpsloop bench-child`: runs one floor role, then reports its peak RSS (and, for the
/// plant, the latency).
pub fn child(args: &BenchChildArgs) -> Result<()> {
    validate_loop_id(&args.loop_id)?;
    if let Some(cpu) = args.cpu {
        cpsloop_runtime::placement::pin_this_thread(cpu)
            .with_context(|| format!("--cpu {cpu}: pinning the floor's {}", args.role.name()))?;
    }
    let shutdown = Shutdown::install()?;
    let timeout = Duration::from_secs_f64(args.timeout.clamp(0.001, 3600.0));
    let outcome = match (args.payload, args.transport) {
        (Some(bytes), transport) => payload::run_role(
            transport,
            args.role,
            &args.loop_id,
            args.sockets.as_deref(),
            args.wait,
            args.steps,
            bytes,
            timeout,
            shutdown,
        )?,
        (None, Transport::Iceoryx2) => floor::run_role(
            args.role,
            &args.loop_id,
            args.wait,
            args.steps,
            timeout,
            shutdown,
        )?,
        (None, Transport::Uds) => {
            let dir = args
                .sockets
                .as_deref()
                .context("--sockets DIR is required with --transport uds")?;
            uds::run_role(args.role, dir, args.wait, args.steps, timeout, shutdown)?
        }
    };
    let report = ChildReport {
        role: args.role.name().into(),
        vm_hwm_kib: memory::status_kib(None, "VmHWM")?,
        latency: outcome.as_ref().map(|o| o.latency),
        hops: outcome.as_ref().map(|o| o.hops),
        wall_s: outcome.as_ref().map(|o| o.wall_s),
    };
    let json = serde_json::to_string_pretty(&report).context("serialising the child report")?;
    write_atomic(&args.report, json.as_bytes())
}

fn first_line_with(path: &str, key: &str) -> String {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|t| t.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn machine(loadavg_before: String) -> Machine {
    Machine {
        cpu_model: first_line_with("/proc/cpuinfo", "model name"),
        cpus: std::thread::available_parallelism().map_or(0, |n| n.get()),
        kernel: std::fs::read_to_string("/proc/sys/kernel/osrelease")
            .map(|s| format!("Linux {}", s.trim()))
            .unwrap_or_else(|_| "unknown".into()),
        loadavg_before,
        loadavg_after: loadavg(),
    }
}

fn or_failed(steps: u64, r: Result<LoopResult>) -> LoopResult {
    r.unwrap_or_else(|e| LoopResult::failed(steps, format!("{e:#}")))
}

fn p50(r: &LoopResult) -> Option<u64> {
    r.latency.map(|s| s.p50)
}

fn p99(r: &LoopResult) -> Option<u64> {
    r.latency.map(|s| s.p99)
}

/// What every measurement of one bench run shares.
struct Ctx<'a> {
    args: &'a BenchArgs,
    out: PathBuf,
    exe: PathBuf,
    shutdown: Shutdown,
    pid: u32,
    /// Where polling loops run, and loops that wait on events.
    placement: Placement,
    placement_events: Placement,
}

/// Runs every measurement, writes DIR/bench.json and DIR/bench.md, returns the report.
/// `progress` receives one line per measurement as it starts ([`BenchArgs::measurements`] in
/// all when nothing fails or is interrupted).
pub fn run(args: &BenchArgs, progress: &mut dyn FnMut(&str)) -> Result<BenchReport> {
    if args.payload_wait == WaitStrategy::Event && args.payload_steps > 0 {
        anyhow::bail!(
            "--payload-wait event: the payload sweep's transports have no event wake-up; \
             use hybrid or spin"
        );
    }
    let started = Instant::now();
    let load_before = loadavg();
    ensure_dir(&args.out)?;
    let ctx = Ctx {
        args,
        out: std::fs::canonicalize(&args.out)
            .with_context(|| format!("resolving {}", args.out.display()))?,
        exe: std::env::current_exe().context("locating the cpsloop executable")?,
        shutdown: Shutdown::install()?,
        pid: std::process::id(),
        placement: placement_of(&args.pin, WaitStrategy::Hybrid)?,
        placement_events: placement_of(&args.pin, WaitStrategy::Event)?,
    };
    let mut lockstep = Vec::new();
    for &w in &args.strategies {
        if ctx.shutdown.requested() || args.steps == 0 {
            break;
        }
        lockstep.push(lockstep_row(&ctx, w, progress));
    }
    let zenoh = if ZENOH_BUILT {
        zenoh::rows(
            &args.pin,
            &ctx.out,
            ctx.pid,
            &args.strategies,
            &lockstep,
            progress,
        )
    } else {
        progress("no Zenoh rows: this build has no `zenoh` feature");
        Vec::new()
    };
    let mut realtime = Vec::new();
    for (rate, load, w) in args.realtime_grid() {
        if ctx.shutdown.requested() || args.realtime_steps == 0 {
            break;
        }
        realtime.push(realtime_row(&ctx, rate, load, w, progress));
    }
    let throughput = if args.steps > 0 {
        progress("throughput: in-process sim");
        throughput(args, &lockstep)?
    } else {
        None
    };
    let memory = memory_row(&ctx, progress);
    let payload = payload_rows(&ctx, progress);
    let recording = (!ctx.shutdown.requested() && args.steps > 0).then(|| {
        let id = format!("bench-{}-rec", ctx.pid);
        recording::measure(&args.pin, args.steps, &id, &ctx.out)
    });
    let report = BenchReport {
        machine: machine(load_before),
        frame_bytes: FrameSizes {
            sensor: std::mem::size_of::<SensorFrame>(),
            command: std::mem::size_of::<CommandFrame>(),
            actuator: std::mem::size_of::<ActuatorFrame>(),
        },
        steps: args.steps,
        spin_steps: args.spin_steps,
        lockstep,
        realtime,
        throughput,
        memory,
        payload,
        zenoh,
        recording,
        pin: args.pin.to_string(),
        placement: ctx.placement.describe(),
        placement_events: ctx.placement_events.describe(),
        binaries: std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(binaries::sizes))
            .unwrap_or_default(),
        zenoh_built: ZENOH_BUILT,
        wall_s: started.elapsed().as_secs_f64(),
    };
    let json = serde_json::to_string_pretty(&report).context("serialising bench.json")?;
    write_atomic(&ctx.out.join("bench.json"), format!("{json}\n").as_bytes())?;
    write_atomic(
        &ctx.out.join("bench.md"),
        (table::markdown(&report)
            + &zenoh::markdown(&report.zenoh, &report.lockstep)
            + &recording::markdown(report.recording.as_ref()))
            .as_bytes(),
    )?;
    let m = &report.machine;
    let subtitle = format!(
        "{} ({} CPUs), {} wait, {} round trips per point, load {} → {}",
        m.cpu_model,
        m.cpus,
        args.payload_wait.name(),
        args.payload_steps,
        m.loadavg_before,
        m.loadavg_after
    );
    payload::chart::write(&report.payload, &subtitle, &ctx.out)?;
    Ok(report)
}

/// Reads a saved bench.json (the baseline of `--check`).
pub fn load_report(path: &std::path::Path) -> Result<BenchReport> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{} is not a bench.json of cpsloop bench", path.display()))
}

/// The payload sweep: every size over both transports (empty when skipped or interrupted).
fn payload_rows(ctx: &Ctx, progress: &mut dyn FnMut(&str)) -> Vec<report::PayloadRow> {
    let args = ctx.args;
    if args.payload_steps == 0 {
        return Vec::new();
    }
    let sweep = payload::Sweep {
        exe: &ctx.exe,
        out: &ctx.out,
        pid: ctx.pid,
        wait: args.payload_wait,
        steps: args.payload_steps,
        timeout: cpsloop_runtime::DEFAULT_TIMEOUT_S,
        placement: ctx.placement,
    };
    let mut rows = Vec::new();
    for &bytes in &args.payload {
        if ctx.shutdown.requested() {
            break;
        }
        let name = payload::frame::size_name(bytes);
        progress(&format!("payload {name}: iceoryx2 floor"));
        let iox = payload::measure(&sweep, Transport::Iceoryx2, bytes, &ctx.shutdown);
        progress(&format!("payload {name}: Unix stream floor"));
        let uds = payload::measure(&sweep, Transport::Uds, bytes, &ctx.shutdown);
        rows.push(payload::row(&sweep, bytes, iox, uds));
    }
    rows
}

/// One wait strategy in lockstep: the real loop, then the iceoryx2 and UDS floors.
fn lockstep_row(ctx: &Ctx, w: WaitStrategy, progress: &mut dyn FnMut(&str)) -> StrategyRow {
    let args = ctx.args;
    let capped = w == WaitStrategy::Spin && args.steps > args.spin_steps;
    let steps = if capped { args.spin_steps } else { args.steps };
    let (name, pid) = (w.name(), ctx.pid);
    progress(&format!("lockstep {name}: real loop, {steps} steps"));
    let real_loop = or_failed(
        steps,
        real::lockstep(
            &args.pin,
            w,
            steps,
            &format!("bench-{pid}-{name}"),
            &ctx.out.join(format!("loop-{name}")),
        ),
    );
    let floor = |transport, loop_id: String, dir: &str, sockets| FloorSpec {
        exe: &ctx.exe,
        transport,
        wait: w,
        steps,
        loop_id,
        dir: ctx.out.join(dir),
        sockets,
        timeout: cpsloop_runtime::DEFAULT_TIMEOUT_S,
        payload: None,
        placement: if w.uses_events() {
            ctx.placement_events
        } else {
            ctx.placement
        },
    };
    progress(&format!("lockstep {name}: iceoryx2 floor"));
    let spec = floor(
        Transport::Iceoryx2,
        format!("bench-{pid}-floor-{name}"),
        &format!("floor-iceoryx2-{name}"),
        None,
    );
    let floor_iceoryx2 = or_failed(steps, children::run_floor(&spec, &ctx.shutdown));
    progress(&format!("lockstep {name}: Unix datagram floor"));
    let sockets = std::env::temp_dir().join(format!("cpsloop-bench-{pid}-{name}"));
    let spec = floor(
        Transport::Uds,
        format!("bench-{pid}-uds-{name}"),
        &format!("floor-uds-{name}"),
        Some(sockets.clone()),
    );
    let floor_uds = or_failed(
        steps,
        ensure_dir(&sockets).and_then(|()| children::run_floor(&spec, &ctx.shutdown)),
    );
    let _ = std::fs::remove_dir_all(&sockets);
    StrategyRow {
        strategy: name.into(),
        steps,
        capped,
        loop_over_floor_p50: ratio(p50(&real_loop), p50(&floor_iceoryx2)),
        loop_over_floor_p99: ratio(p99(&real_loop), p99(&floor_iceoryx2)),
        uds_over_iceoryx2_p50: ratio(p50(&floor_uds), p50(&floor_iceoryx2)),
        uds_over_iceoryx2_p99: ratio(p99(&floor_uds), p99(&floor_iceoryx2)),
        real_loop,
        floor_iceoryx2,
        floor_uds,
    }
}

/// One realtime row: the loop at `rate` Hz beside `load` hogs, and its floor (a failure is a
/// row that says so).
fn realtime_row(
    ctx: &Ctx,
    rate: f64,
    load: usize,
    w: WaitStrategy,
    progress: &mut dyn FnMut(&str),
) -> RealtimeRow {
    let args = ctx.args;
    let name = w.name();
    progress(&format!(
        "realtime {name}: {} steps at {rate} Hz, load {load}, with its wake-up floor",
        args.realtime_steps
    ));
    // Integral rates name the loop by their number; others by their period in ns.
    let tag = if rate.fract() == 0.0 && rate < 1e9 {
        format!("{rate}")
    } else {
        format!("{}ns", (1e9 / rate).round())
    };
    real::realtime(&real::RealtimeSpec {
        pin: &args.pin,
        wait: w,
        steps: args.realtime_steps,
        rate_hz: rate,
        load,
        rt_priority: args.rt_priority,
        loop_id: &format!("bench-{}-rt-{name}-{tag}-l{load}", ctx.pid),
        out: &ctx.out.join(RealtimeRow::dir_name(name, rate, load)),
    })
}

/// The roles' memory over a lockstep run, read from /proc (None when skipped or failed).
fn memory_row(ctx: &Ctx, progress: &mut dyn FnMut(&str)) -> Option<report::Memory> {
    if ctx.args.memory_steps == 0 || ctx.shutdown.requested() {
        return None;
    }
    progress("memory: watching a lockstep run from /proc");
    match real::memory(
        &ctx.args.pin,
        cpsloop_runtime::proc::DEFAULT_WAIT,
        ctx.args.memory_steps,
        &format!("bench-{}-mem", ctx.pid),
        &ctx.out.join("memory"),
    ) {
        Ok(m) => Some(m),
        Err(e) => {
            tracing::warn!("memory measurement failed: {e:#}");
            None
        }
    }
}

/// Sim steps/s (best of the repetitions) against the default strategy's lockstep run.
fn throughput(args: &BenchArgs, lockstep: &[StrategyRow]) -> Result<Option<Throughput>> {
    let default = cpsloop_runtime::proc::DEFAULT_WAIT.name();
    let Some(row) = lockstep
        .iter()
        .find(|r| r.strategy == default && r.real_loop.failure.is_none())
        .or_else(|| lockstep.iter().find(|r| r.real_loop.failure.is_none()))
    else {
        return Ok(None);
    };
    let mut walls = Vec::new();
    let mut sim_steps = 0;
    for _ in 0..args.sim_repeats.max(1) {
        let (steps, wall) = real::sim_once()?;
        sim_steps = steps;
        walls.push(wall);
    }
    let best = walls.iter().copied().fold(f64::INFINITY, f64::min);
    let l = &row.real_loop;
    Ok(Some(Throughput {
        sim_steps,
        sim_wall_s: walls,
        sim_steps_per_s: sim_steps as f64 / best.max(1e-12),
        lockstep_strategy: row.strategy.clone(),
        lockstep_steps: l.steps,
        lockstep_wall_s: l.wall_s,
        lockstep_steps_per_s: l.steps as f64 / l.wall_s.max(1e-12),
    }))
}

/// Runs the three roles of a floor in threads (controller, attacker, then plant), checks that
/// only the plant reports, and returns what it measured.
#[cfg(test)]
pub(crate) fn roles_in_threads<F>(run: F) -> hops::PlantOutcome
where
    F: Fn(Role) -> Result<Option<hops::PlantOutcome>> + Clone + Send + 'static,
{
    let spawn = |role: Role| {
        let run = run.clone();
        std::thread::spawn(move || run(role))
    };
    let threads = [Role::Controller, Role::Attacker, Role::Plant].map(spawn);
    let mut plant = None;
    for (role, t) in [Role::Controller, Role::Attacker, Role::Plant]
        .into_iter()
        .zip(threads)
    {
        let out = t
            .join()
            .expect("role thread")
            .unwrap_or_else(|e| panic!("{}: {e:#}", role.name()));
        assert_eq!(out.is_some(), role == Role::Plant, "{}", role.name());
        plant = plant.or(out);
    }
    plant.expect("the plant's outcome")
}

/// The placement of `pin` on this process's CPUs (for the real loops and the floors).
fn placement_of(pin: &PinSpec, wait: WaitStrategy) -> Result<Placement> {
    Ok(cpsloop_runtime::placement::placement_here(
        pin,
        wait.uses_events(),
    )?)
}

#[cfg(test)]
mod tests {
    use super::BenchArgs;
    use cpsloop_runtime::ipc::WaitStrategy;

    #[test]
    fn the_default_bench_announces_every_measurement_it_counts() {
        // 3 lockstep strategies × 4, 3 rates × 2 loads × 1 realtime strategy, throughput,
        // memory, 5 payload sizes × 2.
        let default = BenchArgs::default();
        assert_eq!(default.realtime_grid().len(), 6);
        assert_eq!(default.measurements(), 30);
        let quick = BenchArgs {
            realtime_steps: 0,
            memory_steps: 0,
            payload_steps: 0,
            ..BenchArgs::default()
        };
        assert_eq!(quick.measurements(), 13);
        // Only the realtime grid: 2 rates × 3 loads × 2 strategies.
        let realtime_only = BenchArgs {
            steps: 0,
            memory_steps: 0,
            payload_steps: 0,
            realtime_rates: vec![1000.0, 4000.0],
            realtime_loads: vec![0, 1, 2],
            realtime_strategies: vec![WaitStrategy::Event, WaitStrategy::Hybrid],
            ..BenchArgs::default()
        };
        assert_eq!(realtime_only.measurements(), 12);
        let first = realtime_only.realtime_grid()[0];
        assert_eq!(first, (1000.0, 0, WaitStrategy::Event));
    }
}
