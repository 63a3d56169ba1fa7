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
use crate::runtime::recorder::{Recorder, Rows};
use crate::runtime::role::AttackerRole;
use crate::runtime::transport::memory::Queue;
use crate::runtime::transport::FrameRx;
use crate::runtime::Loaded;
use crate::runtime::Mode;

type Q<T> = Queue<T>;

/// In-process hop stamps: none (they measure transport latency, there is no transport).
fn no_clock() -> u64 {
    0
}

/// The three runners of one loop, their channels and the recorder of their telemetry.
pub struct InProcess<S> {
    pub plant: PlantRunner<Q<SensorFrame>, Q<ActuatorFrame>, Q<PlantTelemetry>>,
    #[allow(clippy::type_complexity)]
    pub attacker: AttackerRunner<
        Q<SensorFrame>,
        Q<SensorFrame>,
        Q<CommandFrame>,
        Q<ActuatorFrame>,
        Q<AttackerTelemetry>,
        NoSwaps,
    >,
    pub controller: ControllerRunner<Q<SensorFrame>, Q<CommandFrame>, Q<ControllerTelemetry>>,
    telemetry: (
        Q<PlantTelemetry>,
        Q<AttackerTelemetry>,
        Q<ControllerTelemetry>,
    ),
    pub recorder: Recorder<S>,
    done: bool,
}

impl<S: Rows> InProcess<S> {
    /// The lockstep loop of `loaded`, its rows going to `sink`.
    pub fn new(loaded: &Loaded, sink: S) -> Result<Self> {
        let s = &loaded.scenario;
        let (sensor_true, sensor_attacked) = (Q::default(), Q::default());
        let (command, actuator) = (Q::default(), Q::default());
        let telemetry = (Q::default(), Q::default(), Q::default());
        let mode = Mode::Lockstep;
        let plant = PlantRunner::new(
            s,
            mode,
            (sensor_true.clone(), actuator.clone(), telemetry.0.clone()),
            no_clock,
        )?;
        let attacker = AttackerRunner::new(
            AttackerRole::from_loaded(loaded)?,
            s.dt,
            mode,
            AttackerPorts {
                sensor_true,
                sensor_attacked: sensor_attacked.clone(),
                command: command.clone(),
                actuator,
                telemetry: telemetry.1.clone(),
            },
            NoSwaps,
            no_clock,
        );
        let controller = ControllerRunner::new(
            s,
            mode,
            (sensor_attacked, command, telemetry.2.clone()),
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
