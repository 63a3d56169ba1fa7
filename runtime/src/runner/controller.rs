//! The controller's runner: on each attacked-state frame, one controller step; publishes the
//! command (every step in lockstep, ETM events only in realtime) and its telemetry.

use std::time::Duration;

use anyhow::{anyhow, Result};
use cpsloop_common::frames::{
    CommandFrame, ControllerTelemetry, SensorFrame, FLAG_STOP, FLAG_STOP_DIVERGED, FLAG_STOP_FAILED,
};
use cpsloop_common::scenario::Scenario;

use super::{check_seq, Poll, Step, Wait};
use crate::role::ControllerRole;
use crate::transport::{FrameRx, FrameTx};
use crate::{Mode, RoleName};

/// The controller role over the attacked-state channel `R`, the command channel `C` and
/// telemetry `T`.
pub struct ControllerRunner<R, C, T> {
    pub role: ControllerRole,
    attacked: R,
    command: C,
    telemetry: T,
    mode: Mode,
    n: usize,
    now: fn() -> u64,
    expected: u64,
    /// Realtime: an attacked-state frame has come (gaps after it are lost frames).
    joined: bool,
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
            expected: 0,
            joined: false,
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
            return Ok(Poll::Pending(Wait::Frame {
                port: 0,
                what: "attacked-state frames from the attacker",
                peer: RoleName::Attacker,
            }));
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
        check_seq(self.mode, "attacked-state frame", self.expected, f.seq)?;
        if self.mode == Mode::Realtime {
            if self.joined {
                self.t.lost_frames += f.seq.saturating_sub(self.expected);
            }
            self.joined = true;
        }
        let Some(next) = f.seq.checked_add(1) else {
            anyhow::bail!(
                "attacked-state frame with sequence number {}: no frame can follow it; stopping",
                f.seq
            );
        };
        self.expected = next;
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
        format!("controller after step {}", self.expected)
    }
}
