//! The bare 4-hop lockstep loop of the floor benchmarks, written once over any transport:
//! plant → attacker → controller → attacker → plant, the real frame types on every hop, the
//! same hop stamps and the same latency histograms as the real loop, and no role compute.

use std::time::Instant;

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::{
    ActuatorFrame, CommandFrame, HopStamps, PlantTelemetry, SensorFrame, FLAG_STOP,
};

use cpsloop_runtime::ipc::clock::now_ns;
use cpsloop_runtime::ipc::WaitError;
use cpsloop_runtime::recorder::{stats, Latency};

use super::report::{Hops, Stats};

pub use cpsloop_runtime::transport::FrameTx;

/// Receives the next frame of type T on one channel, with the transport's wait strategy.
pub trait WaitedRx<T> {
    fn recv(&self, what: &'static str) -> Result<T, WaitError>;
}

/// What the plant of a floor measured.
pub struct PlantOutcome {
    pub latency: Stats,
    pub hops: Hops,
    pub wall_s: f64,
}

impl PlantOutcome {
    /// The statistics of the plant's histograms, with the wall time of its stepping loop.
    pub fn of(latency: &Latency, wall_s: f64) -> Self {
        Self {
            latency: stats(&latency.loop_rt),
            hops: latency.hops_ns(),
            wall_s,
        }
    }
}

fn received<T>(r: Result<T, WaitError>, role: &str, step: u64) -> Result<T> {
    match r {
        Ok(f) => Ok(f),
        Err(WaitError::Shutdown) => bail!("{role}: termination requested at step {step}"),
        Err(e) => Err(e).with_context(|| format!("{role} at step {step}")),
    }
}

/// The plant: `steps` lockstep round trips, then a stop frame.
pub fn plant(
    tx: &impl FrameTx<SensorFrame>,
    rx: &impl WaitedRx<ActuatorFrame>,
    steps: u64,
) -> Result<PlantOutcome> {
    let mut latency = Latency::new();
    let mut answered = PlantTelemetry::default();
    let started = Instant::now();
    for k in 0..steps {
        let frame = SensorFrame {
            seq: k,
            step: k,
            t: k as f64,
            n: 2,
            stamps: HopStamps {
                plant_send: now_ns(),
                ..Default::default()
            },
            ..Default::default()
        };
        tx.send(&frame)?;
        let a = received(rx.recv("actuator frames"), "plant", k)?;
        let plant_recv = now_ns();
        if a.seq != k {
            bail!(
                "plant: actuator frame out of sequence: expected {k}, got {}",
                a.seq
            );
        }
        answered.stamps = a.stamps;
        answered.plant_recv = plant_recv;
        latency.record(&answered);
    }
    let wall_s = started.elapsed().as_secs_f64();
    tx.send(&SensorFrame {
        seq: steps,
        step: steps,
        flags: FLAG_STOP,
        ..Default::default()
    })?;
    Ok(PlantOutcome::of(&latency, wall_s))
}

/// The attacker: forwards each sensor frame, then the command answering it, stamping both.
pub fn attacker(
    rx_true: &impl WaitedRx<SensorFrame>,
    tx_attacked: &impl FrameTx<SensorFrame>,
    rx_command: &impl WaitedRx<CommandFrame>,
    tx_actuator: &impl FrameTx<ActuatorFrame>,
) -> Result<()> {
    let mut k = 0;
    loop {
        let mut f = received(rx_true.recv("true-state frames"), "attacker", k)?;
        if f.flags & FLAG_STOP != 0 {
            return tx_attacked.send(&f);
        }
        k = f.seq;
        f.stamps.attacker_sensor = now_ns();
        tx_attacked.send(&f)?;
        let c = received(rx_command.recv("commands"), "attacker", k)?;
        if c.seq != k {
            bail!(
                "attacker: command out of sequence: expected {k}, got {}",
                c.seq
            );
        }
        let mut stamps = c.stamps;
        stamps.attacker_actuator = now_ns();
        tx_actuator.send(&ActuatorFrame {
            seq: c.seq,
            step: c.step,
            v: c.v,
            rho_u: 0.0,
            event: c.event,
            _pad: 0,
            stamps,
        })?;
    }
}

/// The controller: answers each attacked-state frame with a command at once.
pub fn controller(rx: &impl WaitedRx<SensorFrame>, tx: &impl FrameTx<CommandFrame>) -> Result<()> {
    let mut k = 0;
    loop {
        let f = received(rx.recv("attacked-state frames"), "controller", k)?;
        if f.flags & FLAG_STOP != 0 {
            return Ok(());
        }
        k = f.seq;
        let mut stamps = f.stamps;
        stamps.controller_recv = now_ns();
        stamps.controller_send = now_ns();
        tx.send(&CommandFrame {
            seq: f.seq,
            step: f.step,
            v: -0.5 * f.x[0],
            event: 1,
            number: f.seq as u32,
            stamps,
        })?;
    }
}
