//! The real loop under measurement: `launcher::run` (three role processes plus the in-process
//! recorder) in lockstep or realtime, and the in-process `sim` for throughput.

use std::cell::Cell;
use std::path::Path;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use cpsloop_runtime::rt::cpu::CpuUse;
use cpsloop_runtime::rt::sched::RtRequest;

use super::memory::{status_kib, Sampler};
use super::report::{LoopResult, Memory, RealtimeRow};
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::launcher::{self, RunArgs, RunOutcome};
use cpsloop_runtime::load::{Loaded, ScenarioOpts};
use cpsloop_runtime::placement::PinSpec;
use cpsloop_runtime::proc::Mode;
use cpsloop_runtime::tap::Tap;

/// `RunArgs` of `cpsloop run --mode MODE --wait WAIT --loop ID --steps N [--dt DT] --out DIR`.
fn run_args(
    pin: &PinSpec,
    mode: Mode,
    wait: WaitStrategy,
    steps: u64,
    dt: Option<f64>,
    loop_id: &str,
    out: &Path,
) -> RunArgs {
    RunArgs {
        scenario: ScenarioOpts {
            steps: Some(steps),
            dt,
            ..ScenarioOpts::default()
        },
        mode,
        wait: Some(wait),
        loop_id: Some(loop_id.to_string()),
        out: Some(out.to_path_buf()),
        pin: pin.clone(),
        ..RunArgs::default()
    }
}

fn launch(args: &RunArgs) -> Result<RunOutcome> {
    launcher::run(args).with_context(|| {
        format!(
            "running the loop {} ({} / {})",
            args.loop_id.as_deref().unwrap_or("?"),
            args.mode.name(),
            args.wait.map_or("default", |w| w.name())
        )
    })
}

/// The three-process loop in lockstep.
pub fn lockstep(
    pin: &PinSpec,
    wait: WaitStrategy,
    steps: u64,
    loop_id: &str,
    out: &Path,
) -> Result<LoopResult> {
    let o = launch(&run_args(
        pin,
        Mode::Lockstep,
        wait,
        steps,
        None,
        loop_id,
        out,
    ))?;
    let s = &o.summary;
    Ok(LoopResult {
        steps: s.metrics.steps_run,
        latency: s.latency_ns,
        hops: s.hops_ns,
        wall_s: s.wall_s,
        vm_hwm_kib: Vec::new(),
        failure: o.failure,
    })
}

/// One realtime row of the bench's grid.
#[derive(Debug, Clone)]
pub struct RealtimeSpec<'a> {
    pub pin: &'a PinSpec,
    pub wait: WaitStrategy,
    pub steps: u64,
    /// Steps per second (the sample period is its inverse).
    pub rate_hz: f64,
    /// Hog threads the launcher runs beside the loop.
    pub load: usize,
    /// The roles' (and the floor's) SCHED_FIFO priority, as `run --rt-priority`.
    pub rt_priority: Option<u8>,
    pub loop_id: &'a str,
    pub out: &'a Path,
}

/// The loop in realtime mode at `spec.rate_hz` under `spec.load` hogs, its per-step
/// latencies in `out/latency.csv`, and beside it the wake-up floor
/// ([`super::wakeup::measure`]) on a thread of this process, from the loop's first recorded
/// step for the steps still to come. A run that fails is a row that says why.
pub fn realtime(spec: &RealtimeSpec) -> RealtimeRow {
    let dt = 1.0 / spec.rate_hz;
    let mut row = RealtimeRow {
        strategy: spec.wait.name().into(),
        dt,
        steps: spec.steps,
        rate_hz: spec.rate_hz,
        load: spec.load,
        ..RealtimeRow::default()
    };
    let rt = match RtRequest::from_option(spec.rt_priority) {
        Ok(rt) => rt,
        Err(e) => {
            row.failure = Some(e.to_string());
            return row;
        }
    };
    let mut args = run_args(
        spec.pin,
        Mode::Realtime,
        spec.wait,
        spec.steps,
        Some(dt),
        spec.loop_id,
        spec.out,
    );
    args.load = spec.load;
    args.rt_priority = spec.rt_priority;
    // The floor starts once the launcher has recorded a step (every role is stepping), for
    // the steps still to come: it covers the loop's steps, not its start-up.
    let (go, started) = mpsc::channel::<u64>();
    let rate = spec.rate_hz;
    let floor = std::thread::Builder::new()
        .name("bench-floor".into())
        .spawn(move || {
            let periods = started.recv().ok()?;
            Some(super::wakeup::measure(rate, periods, rt))
        });
    let go = Cell::new(Some(go));
    let progress = |rows: u64, steps: u64| {
        if rows > 0 {
            if let Some(go) = go.take() {
                let _ = go.send(steps.saturating_sub(rows).max(1));
            }
        }
    };
    let run = recorded(&args, &progress).with_context(|| {
        format!(
            "running the realtime loop {} ({})",
            spec.loop_id, row.strategy
        )
    });
    // A loop that never stepped releases the floor unmeasured.
    drop(go.take());
    match floor {
        Ok(t) => match t.join() {
            Ok(Some(Ok(f))) => row.floor = Some(f),
            Ok(Some(Err(e))) => row.floor_failure = Some(format!("{e:#}")),
            Ok(None) => row.floor_failure = Some("the loop never stepped".into()),
            Err(_) => row.floor_failure = Some("the floor's thread panicked".into()),
        },
        Err(e) => row.floor_failure = Some(format!("starting the floor's thread: {e}")),
    }
    let o = match run {
        Ok(o) => o,
        Err(e) => {
            row.failure = Some(format!("{e:#}"));
            return row;
        }
    };
    let s = o.summary;
    let floor_cpu = row.floor.as_ref().map_or(0.0, |f| f.cpu_s);
    RealtimeRow {
        steps_run: s.metrics.steps_run,
        complete: s.complete,
        diverged: s.metrics.diverged,
        deadline_misses: s.deadline_misses,
        lost_frames: s.lost_frames,
        rejected_frames: s.rejected_frames,
        latency: s.latency_ns,
        failure: o.failure,
        scheduling: s.scheduling,
        missing_steps: s.missing_steps.unwrap_or(0),
        cpu_percent: s.cpu.map(|c| loop_cpu_percent(&c, floor_cpu)),
        ..row
    }
}

/// The loop's share of one core: the summary's, less the floor's `floor_cpu_s` (its threads
/// ran in the launcher's process).
fn loop_cpu_percent(c: &CpuUse, floor_cpu_s: f64) -> f64 {
    if c.wall_s > 0.0 {
        (c.percent_of_one_core - 100.0 * floor_cpu_s / c.wall_s).max(0.0)
    } else {
        c.percent_of_one_core
    }
}

/// `launcher::run` of `args` recorded into `latency.csv` (as `run --latency-csv`), telling
/// `progress` the rows recorded and the steps planned as they come.
fn recorded(args: &RunArgs, progress: &dyn Fn(u64, u64)) -> Result<RunOutcome> {
    let mut recording = None;
    let mut folder = None;
    let outcome = {
        let mut make = |loaded: &Loaded, dir: &Path| -> Result<Box<dyn Tap>> {
            let (r, tap) = cpsloop_record::launched::start("bench", args, loaded, dir, None, true)?;
            recording = Some(r);
            folder = Some(dir.to_path_buf());
            Ok(tap)
        };
        launcher::run_tapped(args, progress, Some(&mut make))?
    };
    if let (Some(r), Some(dir)) = (recording, folder) {
        let summary = std::fs::read_to_string(dir.join("summary.json")).ok();
        r.finish(summary).context("finishing the recording")?;
    }
    Ok(outcome)
}

/// A lockstep run watched from /proc: peak RSS of each role and the shm files the loop maps.
pub fn memory(
    pin: &PinSpec,
    wait: WaitStrategy,
    steps: u64,
    loop_id: &str,
    out: &Path,
) -> Result<Memory> {
    let sampler = Sampler::start(loop_id, 3, Duration::from_millis(20));
    let run = launch(&run_args(
        pin,
        Mode::Lockstep,
        wait,
        steps,
        None,
        loop_id,
        out,
    ));
    let seen = sampler.finish()?;
    let o = run?;
    if let Some(f) = o.failure {
        anyhow::bail!("the memory run failed: {f}");
    }
    Ok(Memory {
        method: "polling /proc/<pid>/status (VmHWM) and /proc/<pid>/maps of the processes with \
                 `--loop <id>` on their command line every 20 ms during a lockstep run; shm = \
                 the /dev/shm files mapped by the roles or the launcher"
            .into(),
        strategy: wait.name().into(),
        roles_vm_hwm_kib: seen
            .vm_hwm_kib
            .iter()
            .map(|(r, k)| (r.clone(), *k))
            .collect(),
        shm: seen.footprint(),
        bench_process_vm_hwm_kib: status_kib(None, "VmHWM").unwrap_or_default(),
    })
}

/// Wall time of `sim::simulate` (no outputs) on the default scenario; (steps run, seconds).
pub fn sim_once() -> Result<(u64, f64)> {
    let loaded = ScenarioOpts::default().load()?;
    let started = Instant::now();
    let res = cpsloop_runtime::sim::simulate(&loaded, |_| Ok(()))?;
    Ok((res.metrics.steps_run, started.elapsed().as_secs_f64()))
}
