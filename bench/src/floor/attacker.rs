//! The floor's attacker: the lockstep protocol of the real attacker's runner (a true-state
//! frame, then the command answering it, both sequence-checked and stamped; the stop frame
//! forwarded) with no attack: the state goes on unchanged and the command with no injection.

use cpsloop_runtime::runner::waits;
use std::time::Duration;

use anyhow::{anyhow, bail, Result};
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame, ACTUATOR_EVENT, FLAG_STOP};
use cpsloop_runtime::ipc::clock::now_ns;
use cpsloop_runtime::runner::{Poll, Step};
use cpsloop_runtime::transport::{FrameRx, FrameTx};

/// Where the attacker is.
enum Phase {
    /// The next true-state frame.
    Sensor,
    /// The command answering sample `seq`.
    Command {
        seq: u64,
    },
    Done,
}

/// The floor's attacker over its four channels (true state in, attacked state out, command
/// in, actuator out).
pub(crate) struct FloorAttacker<SR, ST, CR, AT> {
    sensor_true: SR,
    sensor_attacked: ST,
    command: CR,
    actuator: AT,
    expected: u64,
    phase: Phase,
}

impl<SR, ST, CR, AT> FloorAttacker<SR, ST, CR, AT>
where
    SR: FrameRx<SensorFrame>,
    ST: FrameTx<SensorFrame>,
    CR: FrameRx<CommandFrame>,
    AT: FrameTx<ActuatorFrame>,
{
    /// An attacker that forwards everything unchanged.
    pub(crate) fn new(sensor_true: SR, sensor_attacked: ST, command: CR, actuator: AT) -> Self {
        Self {
            sensor_true,
            sensor_attacked,
            command,
            actuator,
            expected: 0,
            phase: Phase::Sensor,
        }
    }

    fn on_sensor(&mut self) -> Result<Poll> {
        let Some(mut f) = self.sensor_true.try_recv()? else {
            return Ok(Poll::Pending(waits::TRUE_STATE));
        };
        if f.flags & FLAG_STOP != 0 {
            self.phase = Phase::Done;
            self.sensor_attacked.send(&f)?;
            return Ok(Poll::Done);
        }
        if f.seq != self.expected {
            bail!(
                "true-state frame out of sequence: expected {}, got {}",
                self.expected,
                f.seq
            );
        }
        self.expected = f.seq.saturating_add(1);
        f.stamps.attacker_sensor = now_ns();
        self.sensor_attacked.send(&f)?;
        self.phase = Phase::Command { seq: f.seq };
        Ok(Poll::Progress)
    }

    fn on_command(&mut self, seq: u64) -> Result<Poll> {
        let Some(c) = self.command.try_recv()? else {
            return Ok(Poll::Pending(waits::COMMAND));
        };
        if c.seq != seq {
            bail!("command out of sequence: expected {seq}, got {}", c.seq);
        }
        let mut stamps = c.stamps;
        stamps.attacker_actuator = now_ns();
        self.actuator.send(&ActuatorFrame {
            seq: c.seq,
            step: c.step,
            v: c.v,
            rho_u: 0.0,
            event: if c.event != 0 { ACTUATOR_EVENT } else { 0 },
            _pad: 0,
            stamps,
        })?;
        self.phase = Phase::Sensor;
        Ok(Poll::Progress)
    }
}

impl<SR, ST, CR, AT> Step for FloorAttacker<SR, ST, CR, AT>
where
    SR: FrameRx<SensorFrame>,
    ST: FrameTx<SensorFrame>,
    CR: FrameRx<CommandFrame>,
    AT: FrameTx<ActuatorFrame>,
{
    fn poll(&mut self) -> Result<Poll> {
        match self.phase {
            Phase::Done => Ok(Poll::Done),
            Phase::Sensor => self.on_sensor(),
            Phase::Command { seq } => self.on_command(seq),
        }
    }

    fn block(&self, port: usize, slice: Duration) -> Result<bool> {
        match port {
            0 => self.sensor_true.block(slice),
            _ => self.command.block(slice),
        }
    }

    fn interrupted(&mut self) -> anyhow::Error {
        anyhow!("termination requested")
    }

    fn whereabouts(&self) -> String {
        match self.phase {
            Phase::Command { seq } => format!("floor attacker at step {seq}"),
            _ => format!("floor attacker after step {}", self.expected),
        }
    }
}
