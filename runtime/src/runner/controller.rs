//! The controller's runner: on each attacked-state frame, one controller step; publishes the
//! command (every step in lockstep, ETM events only in realtime) and its telemetry.

use super::waits;
use std::time::Duration;

use anyhow::{anyhow, Result};
use cpsloop_common::frames::{
    CommandFrame, ControllerTelemetry, SensorFrame, FLAG_STOP, FLAG_STOP_DIVERGED, FLAG_STOP_FAILED,
};
use cpsloop_common::scenario::Scenario;

use super::sequence::Sequence;
use super::{Poll, Step};
use crate::role::ControllerRole;
use crate::transport::{FrameRx, FrameTx};
use crate::Mode;

/// The controller role over the attacked-state channel `R`, the command channel `C` and
/// telemetry `T`.
pub struct ControllerRunner<R, C, T> {
    /// The controller's role (the paper's scheme or a baseline).
    pub role: ControllerRole,
    attacked: R,
    command: C,
    telemetry: T,
    mode: Mode,
    n: usize,
    now: fn() -> u64,
    /// The attacked-state frames' sequence numbers.
    seq: Sequence,
    /// The run's last step (a stop frame there is the planned end).
    steps: u64,
    done: bool,
    /// A stop frame that was not the planned end, a divergence or a plant failure.
    unexpected_stop: Option<String>,
    /// Commands sent so far (each frame carries the count before it).
    sent: u32,
    t: ControllerTelemetry,
}

impl<R, C, T> ControllerRunner<R, C, T>
where
    R: FrameRx<SensorFrame>,
    C: FrameTx<CommandFrame>,
    T: FrameTx<ControllerTelemetry>,
{
    /// The controller of scenario `s` over its attacked-state, command and telemetry
    /// channels; `now` stamps the hops.
    pub fn new(
        s: &Scenario,
        mode: Mode,
        (attacked, command, telemetry): (R, C, T),
        now: fn() -> u64,
    ) -> Result<Self> {
        Ok(Self {
            role: ControllerRole::new(s)?,
            attacked,
            command,
            telemetry,
            mode,
            n: s.plant.order,
            now,
            seq: Sequence::new("attacked-state frame", mode),
            steps: s.steps,
            done: false,
            unexpected_stop: None,
            sent: 0,
            t: ControllerTelemetry::default(),
        })
    }
}

impl<R, C, T> ControllerRunner<R, C, T> {
    /// A stop frame that ended this controller although it was neither the run's last step,
    /// a divergence nor a plant failure (an interrupted plant, or a forged frame): its
    /// description. The process decides whether its own termination explains it.
    pub fn unexpected_stop(&self) -> Option<&str> {
        self.unexpected_stop.as_deref()
    }
}

impl<R, C, T> Step for ControllerRunner<R, C, T>
where
    R: FrameRx<SensorFrame>,
    C: FrameTx<CommandFrame>,
    T: FrameTx<ControllerTelemetry>,
{
    fn poll(&mut self) -> Result<Poll> {
        if self.done {
            return Ok(Poll::Done);
        }
        let Some(f) = self.attacked.try_recv()? else {
            return Ok(Poll::Pending(waits::ATTACKED_STATE));
        };
        if f.flags & FLAG_STOP != 0 {
            self.done = true;
            if f.step != self.steps && f.flags & (FLAG_STOP_DIVERGED | FLAG_STOP_FAILED) == 0 {
                self.unexpected_stop = Some(format!(
                    "a stop frame (flags {:#x}) at step {} came from the attacker \
                     (sensor/attacked), before the run's last step {}",
                    f.flags, f.step, self.steps
                ));
            }
            self.telemetry.flush()?;
            return Ok(Poll::Done);
        }
        // Lockstep: a gap breaks the one-frame-per-step protocol (the launcher reports the
        // failure). Realtime: the frames of a gap are lost (the plant counts the periods
        // missed); a gap right before the stop frame is not counted, no telemetry follows it.
        self.t.lost_frames += self.seq.gap(f.seq);
        self.seq.accept(f.seq)?;
        let mut stamps = f.stamps;
        stamps.controller_recv = (self.now)();
        let rec = self.role.on_attacked(f.step, &f.x[..self.n]);
        stamps.controller_send = 0;
        if self.mode == Mode::Lockstep || rec.event != 0 {
            stamps.controller_send = (self.now)();
            self.command.send(&ControllerRole::command_frame(
                f.seq, &rec, stamps, self.sent,
            ))?;
            self.sent = self.sent.wrapping_add(1);
        }
        self.t.recv = stamps.controller_recv;
        self.t.sent = stamps.controller_send;
        self.t.record = rec;
        self.t.rejected_frames = self.role.rejected_frames;
        self.t.fault_dropped = self.command.dropped_on_purpose();
        self.t.forged_frames = self.attacked.forged();
        self.telemetry.send(&self.t)?;
        Ok(Poll::Progress)
    }

    fn block(&self, _port: usize, slice: Duration) -> Result<bool> {
        self.attacked.block(slice)
    }

    fn interrupted(&mut self) -> anyhow::Error {
        anyhow!("termination requested")
    }

    fn whereabouts(&self) -> String {
        format!("controller after step {}", self.seq.expected())
    }
}
