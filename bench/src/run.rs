//! One bench run: every measurement in turn, then `bench.json`, `bench.md` and the payload
//! chart written atomically.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::output::{ensure_dir, write_atomic};
use cpsloop_runtime::placement::{PinSpec, Placement};
use cpsloop_runtime::transport::network::ZENOH_BUILT;

use crate::args::BenchArgs;
use crate::machine::{loadavg, machine};
use crate::report::{BenchReport, FrameSizes, LoopResult};
use crate::{binaries, lockstep, payload, real, realtime, recording, table, throughput, zenoh};

/// What every measurement of one bench run shares.
pub(crate) struct Ctx<'a> {
    pub(crate) args: &'a BenchArgs,
    /// The output folder, absolute.
    pub(crate) out: PathBuf,
    /// The `cpsloop` executable (the floors' `cpsloop bench-child`).
    pub(crate) exe: PathBuf,
    pub(crate) shutdown: Shutdown,
    /// This process's id (in the loop ids, so that two benches never share a service).
    pub(crate) pid: u32,
    /// Where polling loops run, and loops that wait on events.
    pub(crate) placement: Placement,
    pub(crate) placement_events: Placement,
}

impl<'a> Ctx<'a> {
    fn new(args: &'a BenchArgs) -> Result<Self> {
        Ok(Self {
            args,
            out: std::fs::canonicalize(&args.out)
                .with_context(|| format!("resolving {}", args.out.display()))?,
            exe: std::env::current_exe().context("locating the cpsloop executable")?,
            shutdown: Shutdown::install()?,
            pid: std::process::id(),
            placement: placement_of(&args.pin, WaitStrategy::Hybrid)?,
            placement_events: placement_of(&args.pin, WaitStrategy::Event)?,
        })
    }
}

/// The result of a measurement that failed: a result that says why.
pub(crate) fn or_failed(steps: u64, r: Result<LoopResult>) -> LoopResult {
    r.unwrap_or_else(|e| LoopResult::failed(steps, format!("{e:#}")))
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
    let ctx = Ctx::new(args)?;
    let mut report = measure(&ctx, load_before, progress)?;
    report.wall_s = started.elapsed().as_secs_f64();
    write_outputs(&ctx, &report)?;
    Ok(report)
}

/// Every measurement of the run, in the order they are announced.
fn measure(ctx: &Ctx, load_before: String, progress: &mut dyn FnMut(&str)) -> Result<BenchReport> {
    let args = ctx.args;
    let lockstep = lockstep::rows(ctx, progress);
    let zenoh = if ZENOH_BUILT {
        let (pin, out) = (&args.pin, &ctx.out);
        zenoh::rows(pin, out, ctx.pid, &args.strategies, &lockstep, progress)
    } else {
        progress("no Zenoh rows: this build has no `zenoh` feature");
        Vec::new()
    };
    let realtime = realtime::rows(ctx, progress);
    let throughput = if args.steps > 0 {
        progress("throughput: in-process sim");
        throughput::measure(args, &lockstep)?
    } else {
        None
    };
    let memory = real::memory_row(ctx, progress);
    let payload = payload::rows(ctx, progress);
    let recording = (!ctx.shutdown.requested() && args.steps > 0).then(|| {
        let id = format!("bench-{}-rec", ctx.pid);
        recording::measure(&args.pin, args.steps, &id, &ctx.out)
    });
    Ok(BenchReport {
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
        wall_s: 0.0,
    })
}

/// DIR/bench.json, DIR/bench.md and the payload chart of `report`.
fn write_outputs(ctx: &Ctx, report: &BenchReport) -> Result<()> {
    let json = serde_json::to_string_pretty(report).context("serialising bench.json")?;
    write_atomic(&ctx.out.join("bench.json"), format!("{json}\n").as_bytes())?;
    write_atomic(
        &ctx.out.join("bench.md"),
        (table::markdown(report)
            + &zenoh::markdown(&report.zenoh, &report.lockstep)
            + &recording::markdown(report.recording.as_ref()))
            .as_bytes(),
    )?;
    let m = &report.machine;
    let subtitle = format!(
        "{} ({} CPUs), {} wait, {} round trips per point, load {} → {}",
        m.cpu_model,
        m.cpus,
        ctx.args.payload_wait.name(),
        ctx.args.payload_steps,
        m.loadavg_before,
        m.loadavg_after
    );
    payload::chart::write(&report.payload, &subtitle, &ctx.out)?;
    Ok(())
}

/// Reads a saved bench.json (the baseline of `--check`).
pub fn load_report(path: &Path) -> Result<BenchReport> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{} is not a bench.json of cpsloop bench", path.display()))
}

/// The placement of `pin` on this process's CPUs (for the real loops and the floors).
fn placement_of(pin: &PinSpec, wait: WaitStrategy) -> Result<Placement> {
    Ok(cpsloop_runtime::placement::placement_here(
        pin,
        wait.uses_events(),
    )?)
}
