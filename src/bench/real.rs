//! The real loop under measurement: `launcher::run` (three role processes plus the in-process
//! recorder) in lockstep or realtime, and the in-process `sim` for throughput.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

use super::memory::{status_kib, Sampler};
use super::report::{LoopResult, Memory, RealtimeRow};
use crate::ipc::WaitStrategy;
use crate::launcher::{self, RunArgs, RunOutcome};
use crate::load::ScenarioOpts;
use crate::placement::PinSpec;
use crate::proc::Mode;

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

/// The loop in realtime mode at sample period `dt`, its per-step latencies in
/// `out/latency.csv`.
pub fn realtime(
    pin: &PinSpec,
    wait: WaitStrategy,
    steps: u64,
    dt: f64,
    loop_id: &str,
    out: &Path,
) -> Result<RealtimeRow> {
    let args = run_args(pin, Mode::Realtime, wait, steps, Some(dt), loop_id, out);
    // Its per-step latencies go to `out/latency.csv` (as `run --latency-csv`).
    let o = crate::record::launched::run("bench", &args, None, true)
        .with_context(|| format!("running the realtime loop {loop_id} ({})", wait.name()))?;
    let s = o.summary;
    Ok(RealtimeRow {
        strategy: wait.name().into(),
        dt,
        steps,
        steps_run: s.metrics.steps_run,
        complete: s.complete,
        diverged: s.metrics.diverged,
        deadline_misses: s.deadline_misses,
        lost_frames: s.lost_frames,
        rejected_frames: s.rejected_frames,
        latency: s.latency_ns,
        failure: o.failure,
    })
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
    let res = crate::sim::simulate(&loaded, |_| Ok(()))?;
    Ok((res.metrics.steps_run, started.elapsed().as_secs_f64()))
}
