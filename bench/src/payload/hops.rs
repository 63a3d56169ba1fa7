//! The bare 4-hop lockstep loop with frames of one size (see [`super::frame`]), over any
//! transport that moves byte frames; the same stamps and histograms as the typed floor.

use std::time::Instant;

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::PlantTelemetry;

use super::frame::Head;
use crate::floor::PlantOutcome;
use cpsloop_runtime::ipc::clock::now_ns;
use cpsloop_runtime::ipc::WaitError;
use cpsloop_runtime::recorder::Latency;

/// Sends byte frames of one size on one channel (the frame is produced in the send buffer).
pub(crate) trait BlobTx {
    fn send(&mut self, head: &Head) -> Result<()>;
}

/// Receives byte frames of one size on one channel, with the process's wait strategy (the
/// frame is consumed where it arrived).
pub(crate) trait BlobRx {
    fn recv(&mut self, what: &'static str) -> Result<Head, WaitError>;
}

fn next(rx: &mut impl BlobRx, what: &'static str, role: &str, k: u64) -> Result<Head> {
    match rx.recv(what) {
        Ok(h) => Ok(h),
        Err(WaitError::Shutdown) => bail!("{role}: termination requested at step {k}"),
        Err(e) => Err(e).with_context(|| format!("{role} at step {k}")),
    }
}

fn in_sequence(role: &str, what: &str, expected: u64, got: u64) -> Result<()> {
    if got != expected {
        bail!("{role}: {what} out of sequence: expected {expected}, got {got}");
    }
    Ok(())
}

/// The plant: `steps` round trips, then a stop frame.
pub(crate) fn plant(
    tx: &mut impl BlobTx,
    rx: &mut impl BlobRx,
    steps: u64,
) -> Result<PlantOutcome> {
    let mut latency = Latency::new();
    let mut answered = PlantTelemetry::default();
    let started = Instant::now();
    for k in 0..steps {
        let mut head = Head {
            seq: k,
            ..Default::default()
        };
        head.stamps.plant_send = now_ns();
        tx.send(&head)?;
        let a = next(rx, "actuator frames", "plant", k)?;
        answered.plant_recv = now_ns();
        in_sequence("plant", "actuator frame", k, a.seq)?;
        answered.stamps = a.stamps;
        latency.record(&answered);
    }
    let wall_s = started.elapsed().as_secs_f64();
    tx.send(&Head {
        seq: steps,
        stop: true,
        ..Default::default()
    })?;
    Ok(PlantOutcome::of(&latency, wall_s))
}

/// The attacker: forwards each sensor frame, then the command answering it, stamping both.
pub(crate) fn attacker(
    rx_true: &mut impl BlobRx,
    tx_attacked: &mut impl BlobTx,
    rx_command: &mut impl BlobRx,
    tx_actuator: &mut impl BlobTx,
) -> Result<()> {
    let mut k = 0;
    loop {
        let mut f = next(rx_true, "true-state frames", "attacker", k)?;
        if f.stop {
            return tx_attacked.send(&f);
        }
        k = f.seq;
        f.stamps.attacker_sensor = now_ns();
        tx_attacked.send(&f)?;
        let mut c = next(rx_command, "commands", "attacker", k)?;
        in_sequence("attacker", "command", k, c.seq)?;
        c.stamps.attacker_actuator = now_ns();
        tx_actuator.send(&c)?;
    }
}

/// The controller: answers each attacked-state frame at once.
pub(crate) fn controller(rx: &mut impl BlobRx, tx: &mut impl BlobTx) -> Result<()> {
    let mut k = 0;
    loop {
        let mut f = next(rx, "attacked-state frames", "controller", k)?;
        if f.stop {
            return Ok(());
        }
        k = f.seq;
        f.stamps.controller_recv = now_ns();
        f.stamps.controller_send = now_ns();
        tx.send(&f)?;
    }
}
