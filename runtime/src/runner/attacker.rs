//! The attacker's runner, in the loop path: sensor channel plant → controller (x → x̌) and
//! actuator channel controller → plant (v, plus the injection ϱ_u).
//! Lockstep: one sensor frame, then the command answering it. Realtime: forwards every
//! sensor frame at once with the held command, and each ETM event when it arrives.
//! Between two steps (sensor frame k received, not yet processed) it answers hot-swap
//! requests ([`SwapRequests`]).

use super::waits;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Result};
use cpsloop_common::frames::{
    ActuatorFrame, AttackerTelemetry, CommandFrame, Forward, HopStamps, SensorFrame, FLAG_STOP,
};
use cpsloop_common::MAX_ORDER;

use super::command_gaps::CommandGaps;
use super::late::LateTelemetry;
use super::sequence::{check_seq, Sequence};
use super::{Poll, Step, Wait};
use crate::role::AttackerRole;
use crate::transport::{FrameRx, FrameTx};
use crate::Mode;

/// Where profile-swap requests come from (polled once per step, between two steps).
pub trait SwapRequests {
    /// Applies the swap requests that have come since the last call to `role`.
    fn poll(&mut self, role: &mut AttackerRole) -> Result<()>;
}

/// No swaps but the scenario's timeline (in-process, the bench).
pub struct NoSwaps;

impl SwapRequests for NoSwaps {
    fn poll(&mut self, _role: &mut AttackerRole) -> Result<()> {
        Ok(())
    }
}

/// The channels of the attacker.
pub struct AttackerPorts<SR, ST, CR, AT, T> {
    /// x from the plant.
    pub sensor_true: SR,
    /// x̌ = x + ϱ_x to the controller.
    pub sensor_attacked: ST,
    /// v from the controller.
    pub command: CR,
    /// v and the injection ϱ_u to the plant.
    pub actuator: AT,
    /// The attacker's telemetry.
    pub telemetry: T,
}

enum Phase {
    /// The next true-state frame.
    Sensor,
    /// Lockstep: the command answering sample `seq` (x̌ = `xa`).
    Command {
        seq: u64,
        xa: [f64; MAX_ORDER],
    },
    /// Realtime: an ETM event answering sample `seq` until `until` or the next sample.
    Event {
        xa: [f64; MAX_ORDER],
        until: Instant,
    },
    Done,
}

/// The attacker role over its four channels and telemetry, with swap requests from `W`.
pub struct AttackerRunner<SR, ST, CR, AT, T, W> {
    /// The attacker's role: the attack profile in force and its timeline.
    pub role: AttackerRole,
    ports: AttackerPorts<SR, ST, CR, AT, T>,
    swaps: W,
    mode: Mode,
    dt: f64,
    now: fn() -> u64,
    /// The true-state frames' sequence numbers (realtime: the steps before a restarted
    /// attacker joined are not lost frames).
    seq: Sequence,
    /// Realtime: commands that answered a sample before the one in progress.
    late_commands: u64,
    /// Realtime: an actuator frame has woken the plant (the first one must).
    woke_plant: bool,
    /// The gaps in the commands' `number`s (lost commands).
    commands: CommandGaps,
    /// Realtime: the command forwarded at every sample until the next one comes (the last
    /// finite one: a non-finite command is forwarded once, as it came, never held).
    held_v: f64,
    /// Realtime: non-finite commands not held (the last finite one was held instead).
    non_finite_commands: u64,
    phase: Phase,
    t: AttackerTelemetry,
    /// The telemetry of step k goes out right after the attacked frame of step k + 1, off the
    /// loop's critical path.
    pending: LateTelemetry<AttackerTelemetry>,
}

impl<SR, ST, CR, AT, T, W> AttackerRunner<SR, ST, CR, AT, T, W>
where
    SR: FrameRx<SensorFrame>,
    ST: FrameTx<SensorFrame>,
    CR: FrameRx<CommandFrame>,
    AT: FrameTx<ActuatorFrame>,
    T: FrameTx<AttackerTelemetry>,
    W: SwapRequests,
{
    /// The attacker `role` at sample period `dt` over `ports`, with swap requests from
    /// `swaps`; `now` stamps the hops.
    pub fn new(
        role: AttackerRole,
        dt: f64,
        mode: Mode,
        ports: AttackerPorts<SR, ST, CR, AT, T>,
        swaps: W,
        now: fn() -> u64,
    ) -> Self {
        Self {
            role,
            ports,
            swaps,
            mode,
            dt,
            now,
            seq: Sequence::new("true-state frame", mode),
            late_commands: 0,
            woke_plant: false,
            commands: CommandGaps::default(),
            held_v: 0.0,
            non_finite_commands: 0,
            phase: Phase::Sensor,
            t: AttackerTelemetry::default(),
            pending: LateTelemetry::new(),
        }
    }

    /// Counts the commands missing before `c` ([`CommandGaps`]: wrapped, reordered,
    /// duplicated and forged numbers never inflate the count past the samples sent).
    fn command_arrived(&mut self, c: &CommandFrame) {
        self.commands.arrived(c.number, c.seq, self.seq.expected());
        self.t.lost_commands = self.commands.lost();
    }

    /// Realtime: `v` becomes the held command if it is finite; a non-finite one is counted
    /// and the last finite command stays held (the plant would refuse it at every sample).
    fn hold(&mut self, v: f64) {
        if v.is_finite() {
            self.held_v = v;
            return;
        }
        if self.non_finite_commands == 0 {
            tracing::warn!(
                v,
                held = self.held_v,
                "non-finite command not held; holding the last finite one"
            );
        }
        self.non_finite_commands += 1;
    }

    /// Realtime: the non-finite commands that were not held (the last finite one stayed).
    pub fn non_finite_commands(&self) -> u64 {
        self.non_finite_commands
    }

    /// The attacked-state and actuator frames its senders dropped on purpose so far.
    fn dropped_on_purpose(&self) -> (u64, u64) {
        (
            self.ports.sensor_attacked.dropped_on_purpose(),
            self.ports.actuator.dropped_on_purpose(),
        )
    }

    /// Sends the pending telemetry, with the frames dropped on purpose, and those its
    /// receivers dropped as forged (true state, commands), until now.
    fn flush(&mut self) -> Result<()> {
        let dropped = self.dropped_on_purpose();
        let forged = (self.ports.sensor_true.forged(), self.ports.command.forged());
        self.pending.send(&self.ports.telemetry, |p| {
            (p.fault_dropped_sensor, p.fault_dropped_actuator) = dropped;
            (p.forged_sensor, p.forged_commands) = forged;
        })
    }

    /// The actuator frame of `out` on its way to the plant; its record is this step's, and
    /// the telemetry keeps the frame (`command_recv`: when its command arrived, 0 for the held
    /// one).
    #[allow(clippy::too_many_arguments)]
    fn forward(
        &mut self,
        xa: [f64; MAX_ORDER],
        v: f64,
        seq: u64,
        step: u64,
        event: bool,
        stamps: HopStamps,
        command_recv: u64,
    ) -> Result<()> {
        let out = self.role.on_command(xa, v);
        let frame = out.frame(seq, step, event, stamps, (self.now)());
        if self.mode == Mode::Realtime && !event && self.woke_plant {
            // The held command: the plant takes it at its sample deadline, not woken for it
            // (one wake-up a period fewer); an event, and the first frame (the plant waits
            // for it to start its clock), wake it.
            self.ports.actuator.send_quiet(&frame)?;
        } else {
            self.ports.actuator.send(&frame)?;
            self.woke_plant = true;
        }
        self.t.record = out.record;
        self.t.push_forward(Forward {
            seq,
            v: frame.v,
            rho_u: frame.rho_u,
            command_recv,
            sent: frame.stamps.attacker_actuator,
            flags: frame.event,
            _pad: 0,
        });
        Ok(())
    }

    /// Realtime: commands that came after their sample's period (sample `seq` or a later one
    /// was in progress); those that came within a period were forwarded, and reach the plant
    /// late (its `late_frames`).
    pub fn late_commands(&self) -> u64 {
        self.late_commands
    }

    fn on_sensor(&mut self) -> Result<Poll> {
        let Some(f) = self.ports.sensor_true.try_recv()? else {
            return Ok(Poll::Pending(waits::TRUE_STATE));
        };
        let recv = (self.now)();
        // Realtime: the stop frame carries the step after the last sample, so a loss at the
        // end counts too.
        self.t.lost_frames += self.seq.gap(f.seq);
        if f.flags & FLAG_STOP != 0 {
            self.phase = Phase::Done;
            if let Some(p) = self.pending.held_mut() {
                p.lost_frames = self.t.lost_frames;
            }
            self.ports.sensor_attacked.send(&f)?;
            self.flush()?;
            self.ports.telemetry.flush()?;
            return Ok(Poll::Done);
        }
        // Lockstep: a gap breaks the one-frame-per-step protocol. Realtime has no per-step
        // delivery guarantee (a restarted attacker joins at whatever step the plant is at); its
        // misses are the plant's deadline misses.
        self.seq.accept(f.seq)?;
        self.swaps.poll(&mut self.role)?;
        let out = self.role.attack_frame(&f, (self.now)());
        self.t.profile_name = self.role.profile_name();
        let sender = self.role.sender();
        self.t.sender = [(sender >> 64) as u64, sender as u64];
        self.ports.sensor_attacked.send(&out)?;
        self.flush()?;
        self.t.sensor_recv = recv;
        self.t.sensor_stamps = out.stamps;
        self.t.forward_count = 0;
        match self.mode {
            Mode::Lockstep => {
                self.phase = Phase::Command {
                    seq: f.seq,
                    xa: out.x,
                }
            }
            Mode::Realtime => {
                // Commands that arrived since the last sample (ETM events) update the held v.
                while let Some(c) = self.ports.command.try_recv()? {
                    self.command_arrived(&c);
                    self.late_commands += u64::from(c.seq < f.seq);
                    self.t.late_commands = self.late_commands;
                    self.hold(c.v);
                }
                self.forward(out.x, self.held_v, f.seq, f.step, false, out.stamps, 0)?;
                self.phase = Phase::Event {
                    xa: out.x,
                    until: Instant::now() + Duration::from_secs_f64(self.dt * 0.8),
                };
            }
        }
        Ok(Poll::Progress)
    }
}

impl<SR, ST, CR, AT, T, W> Step for AttackerRunner<SR, ST, CR, AT, T, W>
where
    SR: FrameRx<SensorFrame>,
    ST: FrameTx<SensorFrame>,
    CR: FrameRx<CommandFrame>,
    AT: FrameTx<ActuatorFrame>,
    T: FrameTx<AttackerTelemetry>,
    W: SwapRequests,
{
    fn poll(&mut self) -> Result<Poll> {
        match self.phase {
            Phase::Done => Ok(Poll::Done),
            Phase::Sensor => self.on_sensor(),
            Phase::Command { seq, xa } => {
                let Some(c) = self.ports.command.try_recv()? else {
                    return Ok(Poll::Pending(waits::COMMAND));
                };
                let recv = (self.now)();
                self.command_arrived(&c);
                check_seq(self.mode, "command", seq, c.seq)?;
                self.forward(xa, c.v, c.seq, c.step, c.event != 0, c.stamps, recv)?;
                self.pending.hold(self.t);
                self.phase = Phase::Sensor;
                Ok(Poll::Progress)
            }
            Phase::Event { xa, until } => {
                // Forward an event answering this sample if it comes within the period.
                if let Some(c) = self.ports.command.try_recv()? {
                    let recv = (self.now)();
                    self.command_arrived(&c);
                    self.late_commands += u64::from(c.seq.saturating_add(1) < self.seq.expected());
                    self.t.late_commands = self.late_commands;
                    self.hold(c.v);
                    self.forward(xa, c.v, c.seq, c.step, true, c.stamps, recv)?;
                } else if Instant::now() < until && !self.ports.sensor_true.has_pending()? {
                    return Ok(Poll::Pending(Wait::Deadline {
                        port: 1,
                        deadline: until,
                    }));
                }
                self.pending.hold(self.t);
                self.phase = Phase::Sensor;
                Ok(Poll::Progress)
            }
        }
    }

    fn block(&self, port: usize, slice: Duration) -> Result<bool> {
        match port {
            0 => self.ports.sensor_true.block(slice),
            _ => self.ports.command.block(slice),
        }
    }

    fn interrupted(&mut self) -> anyhow::Error {
        anyhow!("termination requested")
    }

    fn whereabouts(&self) -> String {
        match self.phase {
            Phase::Command { seq, .. } => format!("attacker at step {seq}"),
            _ => format!("attacker after step {}", self.seq.expected()),
        }
    }
}
