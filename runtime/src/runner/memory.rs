//! The loop in one process: the three role runners over in-memory queues, polled in turn on
//! one thread, their telemetry joined by the launcher's [`Recorder`]. This is `sim`.

use anyhow::{bail, Result};
use cpsloop_common::frames::{
    ActuatorFrame, AttackerTelemetry, CommandFrame, ControllerTelemetry, PlantTelemetry,
    SensorFrame,
};
use cpsloop_common::metrics::MetricsAccumulator;

use super::attacker::AttackerPorts;
use super::{AttackerRunner, ControllerRunner, NoSwaps, PlantRunner, Poll, Step};
use crate::recorder::{Recorder, Rows};
use crate::role::AttackerRole;
use crate::transport::memory::Queue;
use crate::transport::{FrameRx, FrameTx};
use crate::Loaded;
use crate::Mode;

type Q<T> = Queue<T>;

/// In-process hop stamps: none (they measure transport latency, there is no transport).
fn no_clock() -> u64 {
    0
}

/// The loop's four hops (sensor true, sensor attacked, command, actuator) as channels of one
/// process: in-memory queues ([`Memory`], what `sim` uses) or any other transport whose both
/// ends live in this thread (e.g. Unix datagram socket pairs).
pub trait Hops {
    /// Sending end of a sensor channel (x or x̌).
    type SensorTx: FrameTx<SensorFrame>;
    /// Receiving end of a sensor channel.
    type SensorRx: FrameRx<SensorFrame>;
    /// Sending end of the command channel (v).
    type CommandTx: FrameTx<CommandFrame>;
    /// Receiving end of the command channel.
    type CommandRx: FrameRx<CommandFrame>;
    /// Sending end of the actuator channel (v + ϱ_u).
    type ActuatorTx: FrameTx<ActuatorFrame>;
    /// Receiving end of the actuator channel.
    type ActuatorRx: FrameRx<ActuatorFrame>;
    /// A new sensor channel (true or attacked state).
    fn sensor(&mut self) -> Result<(Self::SensorTx, Self::SensorRx)>;
    /// A new command channel.
    fn command(&mut self) -> Result<(Self::CommandTx, Self::CommandRx)>;
    /// A new actuator channel.
    fn actuator(&mut self) -> Result<(Self::ActuatorTx, Self::ActuatorRx)>;
}

/// In-memory queues: `sim`.
pub struct Memory;

impl Hops for Memory {
    type SensorTx = Q<SensorFrame>;
    type SensorRx = Q<SensorFrame>;
    type CommandTx = Q<CommandFrame>;
    type CommandRx = Q<CommandFrame>;
    type ActuatorTx = Q<ActuatorFrame>;
    type ActuatorRx = Q<ActuatorFrame>;
    fn sensor(&mut self) -> Result<(Q<SensorFrame>, Q<SensorFrame>)> {
        Ok(queue())
    }
    fn command(&mut self) -> Result<(Q<CommandFrame>, Q<CommandFrame>)> {
        Ok(queue())
    }
    fn actuator(&mut self) -> Result<(Q<ActuatorFrame>, Q<ActuatorFrame>)> {
        Ok(queue())
    }
}

fn queue<T>() -> (Q<T>, Q<T>) {
    let q = Q::default();
    (q.clone(), q)
}

/// The three runners of one loop, their channels and the recorder of their telemetry.
pub struct InProcess<S, H: Hops = Memory> {
    /// The plant's runner.
    pub plant: PlantRunner<H::SensorTx, H::ActuatorRx, Q<PlantTelemetry>>,
    /// The attacker's runner (no swaps but the scenario's timeline).
    #[allow(clippy::type_complexity)]
    pub attacker: AttackerRunner<
        H::SensorRx,
        H::SensorTx,
        H::CommandRx,
        H::ActuatorTx,
        Q<AttackerTelemetry>,
        NoSwaps,
    >,
    /// The controller's runner.
    pub controller: ControllerRunner<H::SensorRx, H::CommandTx, Q<ControllerTelemetry>>,
    telemetry: (
        Q<PlantTelemetry>,
        Q<AttackerTelemetry>,
        Q<ControllerTelemetry>,
    ),
    /// The join of the three roles' telemetry into trajectory rows, written to `S`.
    pub recorder: Recorder<S>,
    done: bool,
}

impl<S: Rows> InProcess<S> {
    /// The lockstep loop of `loaded` over in-memory queues, its rows going to `sink`.
    pub fn new(loaded: &Loaded, sink: S) -> Result<Self> {
        Self::over(loaded, sink, Memory)
    }
}

impl<S: Rows, H: Hops> InProcess<S, H> {
    /// The lockstep loop of `loaded` over the channels of `hops`, its rows going to `sink`.
    pub fn over(loaded: &Loaded, sink: S, mut hops: H) -> Result<Self> {
        let s = &loaded.scenario;
        let (true_tx, true_rx) = hops.sensor()?;
        let (attacked_tx, attacked_rx) = hops.sensor()?;
        let (command_tx, command_rx) = hops.command()?;
        let (actuator_tx, actuator_rx) = hops.actuator()?;
        let telemetry = (Q::default(), Q::default(), Q::default());
        let mode = Mode::Lockstep;
        let plant = PlantRunner::new(
            s,
            mode,
            (true_tx, actuator_rx, telemetry.0.clone()),
            no_clock,
        )?;
        let attacker = AttackerRunner::new(
            AttackerRole::from_loaded(loaded)?,
            s.dt,
            mode,
            AttackerPorts {
                sensor_true: true_rx,
                sensor_attacked: attacked_tx,
                command: command_rx,
                actuator: actuator_tx,
                telemetry: telemetry.1.clone(),
            },
            NoSwaps,
            no_clock,
        );
        let controller = ControllerRunner::new(
            s,
            mode,
            (attacked_rx, command_tx, telemetry.2.clone()),
            no_clock,
        )?;
        let n = s.plant.order;
        let metrics = MetricsAccumulator::new(n, s.dt, s.steps, s.divergence_bound);
        Ok(Self {
            plant,
            attacker,
            controller,
            telemetry,
            recorder: Recorder::new(sink, metrics),
            done: false,
        })
    }

    /// One round: each runner handles what is queued for it, in the loop's order (plant,
    /// attacker, controller, attacker), then the telemetry is joined into rows. One round is
    /// one step of the loop. Returns false once the loop is over.
    pub fn round(&mut self) -> Result<bool> {
        if self.done {
            return Ok(false);
        }
        let mut progressed = false;
        let mut all_done = true;
        for r in [
            pump(&mut self.plant)?,
            pump(&mut self.attacker)?,
            pump(&mut self.controller)?,
            pump(&mut self.attacker)?,
        ] {
            progressed |= r.0;
            all_done &= r.1;
        }
        let (p, a, c) = &self.telemetry;
        while let Some(t) = p.try_recv()? {
            self.recorder.push_plant(t);
        }
        while let Some(t) = a.try_recv()? {
            self.recorder.push_attacker(t);
        }
        while let Some(t) = c.try_recv()? {
            self.recorder.push_controller(t);
        }
        self.recorder.join()?;
        // Rows stop at the first one beyond the bound: nothing after it is recorded.
        self.done = all_done || self.recorder.stopped;
        if !self.done && !progressed {
            bail!("the in-process loop stalled: every role waits for a frame");
        }
        Ok(!self.done)
    }

    /// Runs the loop to its end.
    pub fn run(&mut self) -> Result<()> {
        while self.round()? {}
        Ok(())
    }
}

/// Polls `step` until it waits; (handled a frame, is done).
fn pump(step: &mut impl Step) -> Result<(bool, bool)> {
    let mut progressed = false;
    loop {
        match step.poll()? {
            Poll::Progress => progressed = true,
            Poll::Pending(_) => return Ok((progressed, false)),
            Poll::Done => return Ok((progressed, true)),
        }
    }
}
