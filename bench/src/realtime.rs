//! The realtime rows: the real loop in realtime mode over the grid of rates × loads × wait
//! strategies, each recorded into its `latency.csv`, and beside each the wake-up floor
//! ([`crate::wakeup`]) measured in this process while the loop steps.

use std::cell::Cell;
use std::path::Path;
use std::sync::mpsc;
use std::thread::JoinHandle;

use anyhow::{Context, Result};
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::launcher::{self, RunArgs, RunOutcome};
use cpsloop_runtime::load::Loaded;
use cpsloop_runtime::placement::PinSpec;
use cpsloop_runtime::proc::Mode;
use cpsloop_runtime::rt::cpu::CpuUse;
use cpsloop_runtime::rt::sched::RtRequest;
use cpsloop_runtime::tap::Tap;

use crate::real::run_args;
use crate::report::{FloorRow, RealtimeRow};
use crate::run::Ctx;

/// One realtime row of the bench's grid.
#[derive(Debug, Clone)]
pub(crate) struct RealtimeSpec<'a> {
    pub(crate) pin: &'a PinSpec,
    pub(crate) wait: WaitStrategy,
    pub(crate) steps: u64,
    /// Steps per second (the sample period is its inverse).
    pub(crate) rate_hz: f64,
    /// Hog threads the launcher runs beside the loop.
    pub(crate) load: usize,
    /// The roles' (and the floor's) SCHED_FIFO priority, as `run --rt-priority`.
    pub(crate) rt_priority: Option<u8>,
    pub(crate) loop_id: &'a str,
    pub(crate) out: &'a Path,
}

/// Every row of the grid, until termination is requested (none with 0 realtime steps).
pub(crate) fn rows(ctx: &Ctx, progress: &mut dyn FnMut(&str)) -> Vec<RealtimeRow> {
    let mut rows = Vec::new();
    for (rate, load, w) in ctx.args.realtime_grid() {
        if ctx.shutdown.requested() || ctx.args.realtime_steps == 0 {
            break;
        }
        rows.push(row(ctx, rate, load, w, progress));
    }
    rows
}

/// One realtime row: the loop at `rate` Hz beside `load` hogs, and its floor (a failure is a
/// row that says so).
fn row(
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
    realtime(&RealtimeSpec {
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

/// The loop in realtime mode at `spec.rate_hz` under `spec.load` hogs, its per-step
/// latencies in `out/latency.csv`, and beside it the wake-up floor
/// ([`crate::wakeup::measure`]) on a thread of this process, from the loop's first recorded
/// step for the steps still to come. A run that fails is a row that says why.
pub(crate) fn realtime(spec: &RealtimeSpec) -> RealtimeRow {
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
    let floor = start_floor(spec.rate_hz, rt, started);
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
    match join_floor(floor) {
        Ok(f) => row.floor = Some(f),
        Err(why) => row.floor_failure = Some(why),
    }
    match run {
        Ok(o) => with_outcome(row, o),
        Err(e) => RealtimeRow {
            failure: Some(format!("{e:#}")),
            ..row
        },
    }
}

/// What the floor's thread returns: None when the loop never stepped.
type FloorThread = std::io::Result<JoinHandle<Option<Result<FloorRow>>>>;

/// The wake-up floor's thread: it measures once told how many periods are to come.
fn start_floor(rate: f64, rt: RtRequest, started: mpsc::Receiver<u64>) -> FloorThread {
    std::thread::Builder::new()
        .name("bench-floor".into())
        .spawn(move || {
            let periods = started.recv().ok()?;
            Some(crate::wakeup::measure(rate, periods, rt))
        })
}

/// The floor's row, or why there is none.
fn join_floor(floor: FloorThread) -> Result<FloorRow, String> {
    match floor {
        Ok(t) => match t.join() {
            Ok(Some(Ok(f))) => Ok(f),
            Ok(Some(Err(e))) => Err(format!("{e:#}")),
            Ok(None) => Err("the loop never stepped".into()),
            Err(_) => Err("the floor's thread panicked".into()),
        },
        Err(e) => Err(format!("starting the floor's thread: {e}")),
    }
}

/// `row` with what the run's summary says.
fn with_outcome(row: RealtimeRow, o: RunOutcome) -> RealtimeRow {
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
