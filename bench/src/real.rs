//! The real loop under measurement: `launcher::run` (three role processes plus the in-process
//! recorder) in lockstep, for its latency and, watched from /proc, for its memory.

use std::path::Path;
use std::time::Duration;

use anyhow::{Context, Result};

use crate::memory::{status_kib, Sampler};
use crate::report::{LoopResult, Memory};
use crate::run::Ctx;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::launcher::{self, RunArgs, RunOutcome};
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::placement::PinSpec;
use cpsloop_runtime::proc::Mode;

/// `RunArgs` of `cpsloop run --mode MODE --wait WAIT --loop ID --steps N [--dt DT] --out DIR`.
pub(crate) fn run_args(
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
pub(crate) fn lockstep(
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

/// A lockstep run watched from /proc: peak RSS of each role and the shm files the loop maps.
fn memory(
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

/// The roles' memory over a lockstep run, read from /proc (None when skipped or failed).
pub(crate) fn memory_row(ctx: &Ctx, progress: &mut dyn FnMut(&str)) -> Option<Memory> {
    if ctx.args.memory_steps == 0 || ctx.shutdown.requested() {
        return None;
    }
    progress("memory: watching a lockstep run from /proc");
    match memory(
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
