//! The end of a run: stop the roles, record what is still queued, and write summary.json.

use std::time::Instant;

use anyhow::Result;

use super::launch::Launch;
use super::supervisor::STOP_GRACE;
use super::writer::DeferredRows;
use super::{RunArgs, RunOutcome};
use crate::ipc::cleanup::remove_dead_nodes;
use crate::proc::Mode;
use crate::recorder::{self, stats, Recorder};
use crate::rt::cpu::CpuMark;
use crate::rt::load::Load;
use crate::summary::{LostFrames, Outage, Summary};

/// What the supervision of a run leaves for its summary.
pub(super) struct Ended<'a> {
    pub outages: Vec<Outage>,
    pub started: Instant,
    /// The CPU clocks when the run started, and the hogs of `--load` (their CPU is not the
    /// loop's).
    pub cpu: CpuMark,
    pub load: &'a Load,
    /// The policy each process's step thread got (`plant=fifo:49,…,launcher=other`).
    pub scheduling: Option<String>,
}

/// Stops and reaps the roles, drains the telemetry left, and writes the summary. A lockstep
/// run that otherwise ended well fails if any step has no row.
pub(super) fn finish(
    mut l: Launch,
    args: &RunArgs,
    mut failure: Option<String>,
    ended: Ended,
) -> Result<RunOutcome> {
    let Ended {
        outages,
        started,
        cpu,
        load,
        scheduling,
    } = ended;
    l.children.stop_all(STOP_GRACE);
    // Whatever is still queued belongs to the outputs.
    l.ports.drain(&mut l.rec)?;
    let mut rec = l.rec;
    drop((l.ports, l.node));
    let removed = remove_dead_nodes(Some(&l.loop_id))?;
    if !removed.is_empty() {
        tracing::info!(?removed, "removed stale resources of crashed roles");
    }
    if failure.is_none() {
        rec.close_tail();
        failure = missing_failure(args.mode, &rec.missing);
    }
    let mut summary = summarize(args, &l.loaded, rec, &failure, &l.dir);
    // An output that could not be written (a full disk) fails the run.
    failure.clone_from(&summary.failure);
    // The attacker's own log of its hot swaps says at which step each took effect.
    match crate::swap::log::read(&l.dir.join("swaps.jsonl")) {
        Ok(logged) => {
            let applied: Vec<(u32, u64)> = logged.iter().map(|s| (s.index, s.step)).collect();
            crate::swaps::applied_steps(&mut summary.swaps, &applied, l.loaded.scenario.dt)
        }
        Err(e) => tracing::warn!("summary.swaps from the telemetry only: {e:#}"),
    }
    summary.outages = outages;
    summary.wall_s = started.elapsed().as_secs_f64();
    summary.wait = Some(l.placement.describe_waits(l.wait));
    summary.loop_id = Some(l.loop_id.clone());
    summary.pin = Some(args.pin.to_string());
    summary.placement = Some(l.placement.describe());
    summary.telemetry_batch = Some(crate::proc::telemetry_batch(
        args.mode,
        args.telemetry_batch,
        l.loaded.scenario.dt,
    ));
    summary.scheduling = scheduling;
    // The roles are reaped by now (stop_all), so their CPU is in the children's clock.
    summary.cpu = Some(cpu.since(load.cpu_time()));
    if args.load > 0 {
        summary.load = Some(args.load);
    }
    summary.recorder_nice = Some(args.recorder_nice);
    summary.netns = l.netns.describe();
    summary.write(&l.dir)?;
    // The roles are reaped; the token files and the loop's lock go with the rest of `l`.
    Ok(RunOutcome { summary, failure })
}

/// The summary of the recorded run (its trajectory written to the end).
fn summarize(
    args: &RunArgs,
    loaded: &crate::load::Loaded,
    mut rec: Recorder<DeferredRows>,
    failure: &Option<String>,
    dir: &std::path::Path,
) -> Summary {
    let counters = rec.counters();
    let [plant, attacker, controller, commands] = rec.lost_by_receiver();
    let by_link = LostFrames::from_gaps(plant, attacker, controller, commands);
    let dropped_on_purpose = rec.dropped_on_purpose();
    let forged = rec.forged();
    let missing = std::mem::take(&mut rec.missing);
    let swaps = std::mem::take(&mut rec.swaps.swaps);
    let (rows, metrics, latency) = rec.finish();
    let sha = rows.finish();
    let m = metrics.finish();
    let mut summary = Summary::new(args.mode.name(), &loaded.scenario, &loaded.profile.name, &m);
    summary.complete = failure.is_none();
    summary.failure = failure.clone();
    let sha = sha.unwrap_or_else(|e| {
        summary.output_failed(&dir.join("trajectory.csv"), &e);
        None
    });
    // Realtime runs skip samples by design (deadline misses, outages); only lockstep has a
    // frame-per-step protocol in which a step without its row is a lost frame.
    summary.lost_frames = match args.mode {
        Mode::Lockstep => counters.lost_frames + missing.steps,
        Mode::Realtime => by_link.total(),
    };
    summary.missing_steps = Some(missing.steps);
    summary.missing_ranges = missing.ranges;
    summary.rejected_frames = counters.rejected_frames;
    summary.deadline_misses = (args.mode == Mode::Realtime).then_some(counters.deadline_misses);
    summary.late_frames = (args.mode == Mode::Realtime).then_some(counters.late_frames);
    summary.late_commands = (args.mode == Mode::Realtime).then_some(counters.late_commands);
    summary.lost_by_channel = (args.mode == Mode::Realtime).then_some(by_link);
    summary.fault_dropped = (!args.transport.faults.is_empty()).then_some(dropped_on_purpose);
    summary.forged_frames = args
        .transport
        .any_on_zenoh(&crate::transport::opts::DATA_CHANNELS)
        .then_some(forged);
    let loop_rt = stats(&latency.loop_rt);
    summary.latency_covers = Some(latency_covers(args.mode, loop_rt.count));
    summary.latency_ns = Some(loop_rt);
    summary.hops_ns = Some(latency.hops_ns());
    summary.swaps = swaps;
    summary.trajectory_sha256 = sha;
    summary.decimate = args.trajectory.decimate;
    summary
}

/// Why a lockstep run that otherwise ended well still failed: steps without a row.
fn missing_failure(mode: Mode, missing: &recorder::MissingSteps) -> Option<String> {
    (mode == Mode::Lockstep && missing.steps > 0).then(|| {
        format!(
            "{} steps have no row in trajectory.csv (their telemetry was lost; first gaps {:?})",
            missing.steps, missing.ranges
        )
    })
}

/// Which samples the latency histograms hold: a sample counts when the controller's answer
/// to it reached the plant (in realtime the controller answers only on ETM events, the
/// attacker forwarding the held command in between).
fn latency_covers(mode: Mode, count: u64) -> String {
    match mode {
        Mode::Lockstep => format!("{count} steps: every step the controller answered"),
        Mode::Realtime => format!(
            "{count} samples: those the controller answered with an ETM event before the \
             deadline (on the others the attacker forwards the held command)"
        ),
    }
}
