//! `replay --role plant`: the recorded actuator frames fed into a fresh plant through the
//! plant's runner, and every true-state frame and plant record compared with the recording.
//! Lockstep only. A recording made before the telemetry carried which actuator frames a DoS
//! component dropped (`dropped` null) is refused when its profiles may drop frames: the
//! plant's input is not known there.

use anyhow::{bail, Result};
use cpsloop_common::frames::{
    ActuatorFrame, PlantTelemetry, SensorFrame, ACTUATOR_DROPPED, ACTUATOR_EVENT, TELEMETRY_LAST,
};
use cpsloop_runtime::runner::{PlantRunner, Poll, Step};
use cpsloop_runtime::transport::memory::Queue;
use cpsloop_runtime::transport::{FrameRx, FrameTx};
use cpsloop_runtime::Mode;

use super::messages::{ActuatorMsg, PlantMsg};
use super::read::Recording;
use super::replay::{first_difference, Verdict};
use cpsloop_runtime::load::Loaded;

fn differs(step: u64, what: String) -> Verdict {
    Verdict::Differs { step, what }
}

/// The first difference of a replayed plant record from the recorded one.
fn plant_difference(got: &PlantTelemetry, want: &PlantMsg, n: usize) -> Option<String> {
    let r = &got.record;
    if r.mode != want.mode {
        return Some(format!(
            "plant mode σ = {} (recorded {})",
            r.mode, want.mode
        ));
    }
    first_difference("plant x", &r.x[..n], &want.x).or_else(|| {
        first_difference(
            "plant (t, u_s, d)",
            &[r.t, r.u_s, r.d],
            &[want.t, want.u_s, want.d],
        )
    })
}

/// Replays the plant of `rec` built from `loaded`.
pub fn plant(rec: &Recording, loaded: &Loaded) -> Result<Verdict> {
    check_inputs_known(rec)?;
    let n = loaded.scenario.plant.order;
    let want: Vec<&PlantMsg> = rec.plant_steps().collect();
    if rec.actuator.len() != want.len() || rec.sensor_true.len() != want.len() {
        bail!(
            "{}: {} actuator frames, {} true-state frames, {} plant records: one of each per \
             step expected",
            rec.path.display(),
            rec.actuator.len(),
            rec.sensor_true.len(),
            want.len()
        );
    }
    let (frames, records) = run(rec, loaded)?;
    Ok(compare(rec, &want, &frames, &records, n))
}

/// Refuses a realtime recording, and one whose profiles may drop actuator frames when it does
/// not carry which were dropped.
fn check_inputs_known(rec: &Recording) -> Result<()> {
    if rec.mode() != "lockstep" {
        bail!(
            "{}: replay --role plant needs a lockstep recording (this one is {})",
            rec.path.display(),
            rec.mode()
        );
    }
    let unknown_drops = rec.actuator.iter().any(|a| a.dropped.is_none());
    if let Some(p) = rec
        .profiles
        .iter()
        .filter(|_| unknown_drops)
        .find(|p| p.text.as_deref().is_none_or(|t| t.contains("\"dos\"")))
    {
        bail!(
            "{}: profile `{}` (from step {}) may drop actuator frames (DoS), and the \
             recording does not carry which were dropped: the plant's inputs are unknown",
            rec.path.display(),
            p.name,
            p.step
        );
    }
    Ok(())
}

/// Runs a fresh plant on every recorded actuator frame: the true-state frames it sent and its
/// telemetry records (its final frame left out).
fn run(rec: &Recording, loaded: &Loaded) -> Result<(Vec<SensorFrame>, Vec<PlantTelemetry>)> {
    let (sensor, actuator, telemetry) = (
        Queue::<SensorFrame>::default(),
        Queue::<ActuatorFrame>::default(),
        Queue::<PlantTelemetry>::default(),
    );
    let mut runner = PlantRunner::new(
        &loaded.scenario,
        Mode::Lockstep,
        (sensor.clone(), actuator.clone(), telemetry.clone()),
        || 0,
    )?;
    // Run the plant on every recorded input, then compare step by step (its telemetry of
    // step k goes out after the true-state frame of step k + 1).
    let (mut frames, mut records) = (Vec::new(), Vec::new());
    let drain = |records: &mut Vec<PlantTelemetry>| -> Result<()> {
        while let Some(t) = telemetry.try_recv()? {
            if t.flags & TELEMETRY_LAST == 0 {
                records.push(t);
            }
        }
        Ok(())
    };
    for a in &rec.actuator {
        while let Poll::Progress = runner.poll()? {}
        frames.extend(sensor.try_recv()?);
        drain(&mut records)?;
        actuator.send(&actuator_frame(a))?;
    }
    while let Poll::Progress = runner.poll()? {}
    drain(&mut records)?;
    Ok((frames, records))
}

/// The actuator frame of a recorded actuator message.
fn actuator_frame(a: &ActuatorMsg) -> ActuatorFrame {
    ActuatorFrame {
        seq: a.seq,
        step: a.step,
        v: a.v.0,
        rho_u: a.rho_u.0,
        event: if a.event { ACTUATOR_EVENT } else { 0 }
            | if a.dropped == Some(true) {
                ACTUATOR_DROPPED
            } else {
                0
            },
        ..Default::default()
    }
}

/// The replayed true-state frames and plant records against the recorded ones, step by step.
fn compare(
    rec: &Recording,
    want: &[&PlantMsg],
    frames: &[SensorFrame],
    records: &[PlantTelemetry],
    n: usize,
) -> Verdict {
    for (k, (s, w)) in rec.sensor_true.iter().zip(want).enumerate() {
        let Some(got) = frames.get(k) else {
            return differs(s.step, "the plant sent no true-state frame".into());
        };
        let t = first_difference("true-state t", &[got.t], &[s.t]);
        if let Some(what) = t.or_else(|| first_difference("true-state x", &got.x[..n], &s.x)) {
            return differs(s.step, what);
        }
        let Some(got) = records.get(k) else {
            return differs(w.step, "the plant sent no record".into());
        };
        if let Some(what) = plant_difference(got, w, n) {
            return differs(w.step, what);
        }
    }
    Verdict::Identical {
        steps: want.len() as u64,
    }
}
