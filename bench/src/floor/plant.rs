//! The floor's plant: the lockstep protocol of the real plant's runner (one sensor frame per
//! step, the answer's sequence number checked, the stop frame after the last step, its
//! telemetry one step late, after the next sensor frame) with no plant to integrate: every
//! sample carries the same fixed state.

use cpsloop_runtime::runner::waits;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Result};
use cpsloop_common::frames::{
    ActuatorFrame, HopStamps, PlantTelemetry, SensorFrame, FLAG_STOP, FLAG_STOP_INTERRUPTED,
    TELEMETRY_LAST,
};
use cpsloop_common::MAX_ORDER;
use cpsloop_runtime::ipc::clock::now_ns;
use cpsloop_runtime::runner::{Poll, Step};
use cpsloop_runtime::transport::{FrameRx, FrameTx};

use super::latency::{LatencySink, PlantOutcome};

/// The state order of the fixed sample (the default scenario's n = 2).
const ORDER: usize = 2;
/// The fixed state every sample carries.
const STATE: [f64; MAX_ORDER] = {
    let mut x = [0.0; MAX_ORDER];
    x[0] = 0.5;
    x[1] = -0.25;
    x
};
/// Sample period the sample times are stamped with (the default scenario's 1 ms).
const DT: f64 = 1e-3;

/// Where the plant is within step k.
enum Phase {
    Sample,
    Answer,
    Done,
}

/// The floor's plant over a sensor channel `S` and an actuator channel `A`.
pub(crate) struct FloorPlant<S, A> {
    sensor: S,
    actuator: A,
    telemetry: LatencySink,
    steps: u64,
    k: u64,
    phase: Phase,
    /// The previous step's telemetry, sent after the next sensor frame.
    pending: Option<PlantTelemetry>,
    started: Option<Instant>,
    wall: Duration,
}

impl<S: FrameTx<SensorFrame>, A: FrameRx<ActuatorFrame>> FloorPlant<S, A> {
    /// A plant of `steps` lockstep steps.
    pub(crate) fn new(sensor: S, actuator: A, steps: u64) -> Self {
        Self {
            sensor,
            actuator,
            telemetry: LatencySink::default(),
            steps,
            k: 0,
            phase: Phase::Sample,
            pending: None,
            started: None,
            wall: Duration::ZERO,
        }
    }

    /// What the plant measured so far.
    pub(crate) fn outcome(&self) -> PlantOutcome {
        self.telemetry.outcome(self.wall.as_secs_f64())
    }

    fn flush(&mut self) -> Result<()> {
        match self.pending.take() {
            Some(p) => self.telemetry.send(&p),
            None => Ok(()),
        }
    }

    /// Ends the run at step k: the pending telemetry, the stop frame (with `why`), the final
    /// telemetry frame.
    fn stop(&mut self, why: u32) -> Result<Poll> {
        self.phase = Phase::Done;
        self.wall = self.started.map_or(Duration::ZERO, |s| s.elapsed());
        self.flush()?;
        let k = self.k;
        self.sensor.send(&SensorFrame {
            seq: k,
            step: k,
            t: k as f64 * DT,
            n: ORDER as u32,
            flags: FLAG_STOP | why,
            ..Default::default()
        })?;
        self.telemetry.send(&PlantTelemetry {
            flags: TELEMETRY_LAST,
            ..Default::default()
        })?;
        self.telemetry.flush()?;
        Ok(Poll::Done)
    }

    fn sample(&mut self) -> Result<Poll> {
        let k = self.k;
        if k == self.steps {
            return self.stop(0);
        }
        self.started.get_or_insert_with(Instant::now);
        self.sensor.send(&SensorFrame {
            seq: k,
            step: k,
            t: k as f64 * DT,
            n: ORDER as u32,
            x: STATE,
            stamps: HopStamps {
                plant_send: now_ns(),
                ..Default::default()
            },
            ..Default::default()
        })?;
        self.flush()?;
        self.phase = Phase::Answer;
        Ok(Poll::Progress)
    }

    fn answer(&mut self) -> Result<Poll> {
        let Some(a) = self.actuator.try_recv()? else {
            return Ok(Poll::Pending(waits::ACTUATOR));
        };
        let recv = now_ns();
        if a.seq != self.k {
            bail!(
                "actuator frame out of sequence: expected {}, got {}",
                self.k,
                a.seq
            );
        }
        self.pending = Some(PlantTelemetry {
            stamps: a.stamps,
            plant_recv: recv,
            ..Default::default()
        });
        self.k += 1;
        self.phase = Phase::Sample;
        Ok(Poll::Progress)
    }
}

impl<S: FrameTx<SensorFrame>, A: FrameRx<ActuatorFrame>> Step for FloorPlant<S, A> {
    fn poll(&mut self) -> Result<Poll> {
        match self.phase {
            Phase::Done => Ok(Poll::Done),
            Phase::Sample => self.sample(),
            Phase::Answer => self.answer(),
        }
    }

    fn block(&self, _port: usize, slice: Duration) -> Result<bool> {
        self.actuator.block(slice)
    }

    fn interrupted(&mut self) -> anyhow::Error {
        let k = self.k;
        // The attacker is owed the stop frame, as by the real plant.
        let stopped = match self.phase {
            Phase::Done => None,
            _ => self.stop(FLAG_STOP_INTERRUPTED).err(),
        };
        let e = anyhow!("termination requested at step {k}");
        match stopped {
            Some(s) => s.context(e),
            None => e,
        }
    }

    fn whereabouts(&self) -> String {
        format!("floor plant at step {}", self.k)
    }
}
