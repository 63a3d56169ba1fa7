//! The floor's controller: the lockstep protocol of the real controller's runner (each
//! attacked-state frame sequence-checked and answered by a command, stamped on arrival and on
//! sending; the stop frame ends it) with no controller step: every command is zero.

use cpsloop_runtime::runner::waits;
use std::time::Duration;

use anyhow::{anyhow, bail, Result};
use cpsloop_common::frames::{CommandFrame, SensorFrame, FLAG_STOP};
use cpsloop_runtime::ipc::clock::now_ns;
use cpsloop_runtime::runner::{Poll, Step};
use cpsloop_runtime::transport::{FrameRx, FrameTx};

/// The floor's controller over the attacked-state channel `R` and the command channel `C`.
pub(crate) struct FloorController<R, C> {
    attacked: R,
    command: C,
    expected: u64,
    /// Commands sent so far (each frame carries the count before it, as the real one's).
    sent: u32,
    done: bool,
}

impl<R: FrameRx<SensorFrame>, C: FrameTx<CommandFrame>> FloorController<R, C> {
    /// A controller that answers every sample with v = 0.
    pub(crate) fn new(attacked: R, command: C) -> Self {
        Self {
            attacked,
            command,
            expected: 0,
            sent: 0,
            done: false,
        }
    }
}

impl<R: FrameRx<SensorFrame>, C: FrameTx<CommandFrame>> Step for FloorController<R, C> {
    fn poll(&mut self) -> Result<Poll> {
        if self.done {
            return Ok(Poll::Done);
        }
        let Some(f) = self.attacked.try_recv()? else {
            return Ok(Poll::Pending(waits::ATTACKED_STATE));
        };
        if f.flags & FLAG_STOP != 0 {
            self.done = true;
            return Ok(Poll::Done);
        }
        if f.seq != self.expected {
            bail!(
                "attacked-state frame out of sequence: expected {}, got {}",
                self.expected,
                f.seq
            );
        }
        self.expected = f.seq.saturating_add(1);
        let mut stamps = f.stamps;
        stamps.controller_recv = now_ns();
        stamps.controller_send = now_ns();
        self.command.send(&CommandFrame {
            seq: f.seq,
            step: f.step,
            v: 0.0,
            event: 1,
            number: self.sent,
            stamps,
        })?;
        self.sent = self.sent.wrapping_add(1);
        Ok(Poll::Progress)
    }

    fn block(&self, _port: usize, slice: Duration) -> Result<bool> {
        self.attacked.block(slice)
    }

    fn interrupted(&mut self) -> anyhow::Error {
        anyhow!("termination requested")
    }

    fn whereabouts(&self) -> String {
        format!("floor controller after step {}", self.expected)
    }
}
