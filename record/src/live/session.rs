//! One recording of a running loop: drains the three telemetry subscribers into the same
//! join and writer that `run --record` uses (so `report` and `replay` read the file alike),
//! counts what each channel delivered ([`super::gaps`]), and stops at the loop's end, on a
//! signal, after a duration, or when the loop is gone.

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Result;
use cpsloop_common::frames::{
    AttackerTelemetry, ControllerTelemetry, PlantTelemetry, TelemetryBatch, TELEMETRY_LAST,
};
use cpsloop_common::metrics::MetricsAccumulator;
use cpsloop_common::telemetry::TrajectoryRow;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::load::Loaded;
use cpsloop_runtime::priority::DEFAULT_RECORDER_NICE;
use cpsloop_runtime::recorder::{Recorder, Rows};
use cpsloop_runtime::tap::Tap;
use cpsloop_runtime::Mode;

use super::attach::Attached;
use super::gaps::{missed, ChannelSeen, LoopSeen, Stop};
use super::summary::summarize;
use crate::info::{wall_offset, RunInfo};
use crate::profiles::ProfileTexts;
use crate::sink::{Recording, Written};
use crate::Outputs;

/// Pause between two drains that found nothing.
const IDLE: Duration = Duration::from_micros(200);
/// How often an idle recorder checks that the loop's processes are still alive.
const ALIVE_CHECK: Duration = Duration::from_millis(200);
/// After the plant's final frame, how long to wait for the other roles' last steps.
const TAIL: Duration = Duration::from_secs(1);

/// When a recording stops, besides the loop's end.
#[derive(Clone)]
pub struct StopWhen {
    /// SIGINT or SIGTERM stops the recording.
    pub shutdown: Shutdown,
    /// Stop after this long (`--duration`); None: at the loop's end.
    pub duration: Option<Duration>,
    /// Set by the role process a recorder thread runs in, when the role ended.
    pub role_ended: Option<Arc<AtomicBool>>,
}

/// What a recording wrote and saw.
pub struct Recorded {
    /// What was written.
    pub written: Written,
    /// What the recorder saw of the loop, and what it missed.
    pub seen: LoopSeen,
}

/// No trajectory rows: the recording is the tap.
struct NoRows;

impl Rows for NoRows {
    fn push(&mut self, _: &TrajectoryRow) -> Result<()> {
        Ok(())
    }
}

/// Hands each joined step on (to the recording and any live view) and counts it.
struct Counting {
    inner: Box<dyn Tap>,
    live: Option<Box<dyn Tap>>,
    joined: Rc<RefCell<ChannelSeen>>,
}

impl Tap for Counting {
    fn step(&mut self, p: &PlantTelemetry, a: &AttackerTelemetry, c: &ControllerTelemetry) {
        self.joined.borrow_mut().observe(p.record.step);
        self.inner.step(p, a, c);
        if let Some(live) = self.live.as_mut() {
            live.step(p, a, c);
        }
    }

    fn last(&mut self, p: &PlantTelemetry) {
        self.inner.last(p);
        if let Some(live) = self.live.as_mut() {
            live.last(p);
        }
    }
}

/// Per-channel counts of what the subscribers delivered.
#[derive(Default)]
struct Channels {
    plant: ChannelSeen,
    attacker: ChannelSeen,
    controller: ChannelSeen,
    /// Steps the loop ran (from the plant's final frame).
    ran: Option<u64>,
    final_frame: Option<PlantTelemetry>,
}

/// Moves every queued frame into `rec`, counting steps; true when any arrived.
fn drain(att: &Attached, rec: &mut Recorder<NoRows>, ch: &mut Channels) -> Result<bool> {
    att.drain_swaps()?;
    let mut any = false;
    while let Some(b) = att.plant.try_recv()? {
        for t in b.items() {
            if t.flags & TELEMETRY_LAST != 0 {
                // Held back until the other roles' last steps are joined (it ends the file).
                ch.ran = Some(t.record.step);
                ch.final_frame = Some(*t);
                continue;
            }
            ch.plant.observe(t.record.step);
            rec.push_plant(*t);
        }
        any = true;
    }
    while let Some(b) = att.attacker.try_recv()? {
        b.items().iter().for_each(|t| {
            ch.attacker.observe(t.record.step);
            rec.push_attacker(*t);
        });
        any = true;
    }
    while let Some(b) = att.controller.try_recv()? {
        b.items().iter().for_each(|t| {
            ch.controller.observe(t.record.step);
            rec.push_controller(*t);
        });
        any = true;
    }
    rec.join()?;
    Ok(any)
}

/// Records loop `att` into `out` until it ends or `when` stops it, every joined step also
/// handed to `live` (a live view) when given.
pub fn record(
    att: &Attached,
    loaded: &Loaded,
    mode: Mode,
    out: PathBuf,
    when: &StopWhen,
    live: Option<Box<dyn Tap>>,
) -> Result<Recorded> {
    let s = &loaded.scenario;
    let info = RunInfo::new(
        "record",
        mode.name(),
        Some(att.loop_id.clone()),
        loaded,
        ProfileTexts::of(loaded, None).with_announced(att.announced.clone()),
        wall_offset(),
    )?;
    let outputs = Outputs {
        mcap: Some(out),
        latency_csv: None,
        writer_nice: DEFAULT_RECORDER_NICE,
    };
    let (recording, tap) = Recording::start(outputs, info)?;
    let joined = Rc::new(RefCell::new(ChannelSeen::default()));
    let metrics = MetricsAccumulator::new(s.plant.order, s.dt, s.steps, s.divergence_bound);
    let mut rec = Recorder::new(NoRows, metrics);
    rec.set_tap(Box::new(Counting {
        inner: tap,
        live,
        joined: joined.clone(),
    }));
    let mut ch = Channels::default();
    let stop = run_until_stopped(att, &mut rec, &mut ch, when)?;
    if let Some(last) = ch.final_frame.take() {
        rec.push_plant(last);
    }
    let seen = LoopSeen {
        loop_id: att.loop_id.clone(),
        stop,
        recorded: joined.borrow().clone(),
        missed: missed(&joined.borrow(), s.steps, ch.ran),
        plant: ch.plant,
        attacker: ch.attacker,
        controller: ch.controller,
    };
    let summary = summarize(loaded, mode, rec, &seen)?;
    let written = recording.finish_with(Some(summary), super::metadata(&seen)?)?;
    Ok(Recorded { written, seen })
}

/// Drains until the loop ends (its last step joined) or a stop condition holds.
fn run_until_stopped(
    att: &Attached,
    rec: &mut Recorder<NoRows>,
    ch: &mut Channels,
    when: &StopWhen,
) -> Result<Stop> {
    let started = Instant::now();
    let mut had_publishers = false;
    let mut ended_at: Option<Instant> = None;
    let mut role_ended_at: Option<Instant> = None;
    let mut last_alive_check = Instant::now();
    loop {
        let any = drain(att, rec, ch)?;
        if let Some(ran) = ch.ran {
            let at = *ended_at.get_or_insert_with(Instant::now);
            let done = |c: &ChannelSeen| c.last.is_some_and(|l| l + 1 >= ran);
            let joined_last =
                ran == 0 || (done(&ch.plant) && done(&ch.attacker) && done(&ch.controller));
            if joined_last || at.elapsed() > TAIL {
                return Ok(Stop::LoopEnded);
            }
        }
        if when.shutdown.requested() {
            return Ok(Stop::Signal);
        }
        if when.duration.is_some_and(|d| started.elapsed() >= d) {
            return Ok(Stop::Duration);
        }
        if any {
            // Frames came, so the loop's publishers were there (perhaps gone by now).
            had_publishers = true;
            continue;
        }
        if when
            .role_ended
            .as_ref()
            .is_some_and(|e| e.load(Ordering::Acquire))
        {
            // The peers' last telemetry may still be on its way: wait for it a little.
            if role_ended_at.get_or_insert_with(Instant::now).elapsed() > TAIL {
                return Ok(Stop::RoleEnded);
            }
        }
        let publishers = att.publishers();
        had_publishers |= publishers > 0;
        // A role's own recorder stops with its role; `record --loop` found the loop alive
        // when it attached, so a loop without a live process has ended.
        let gone = if when.role_ended.is_none() && last_alive_check.elapsed() >= ALIVE_CHECK {
            last_alive_check = Instant::now();
            !att.loop_alive()?
        } else {
            false
        };
        if ((had_publishers && publishers == 0) || gone) && !drain(att, rec, ch)? {
            return Ok(Stop::LoopGone);
        }
        std::thread::sleep(IDLE);
    }
}
