//! What a recording's metadata and messages must agree on before anything in it is used.
//! A file is outside data: its order n, step count and sample period are checked against
//! the limits a scenario has, and then against every message, so that what the readers
//! allocate and loop over is bounded by what the file holds, not by a number it states.
//!
//! - `n` (cpsloop.run): an integer in 1..=[`MAX_ORDER`]; every message's `n` and every state
//!   vector has that many entries.
//! - `steps`: an integer in 1..=[`MAX_STEPS`]; every recorded step is below it, the steps
//!   rise, and each has exactly one message on each per-step channel.
//! - `dt`: a finite number in (0, [`MAX_DT`]]; every recorded t is finite and in
//!   [0, steps · dt].
//! - Each channel once: a topic on a second channel is refused (see `read_messages`).
//! - summary.json, when recorded, names the same n, steps and dt.

use cpsloop_common::MAX_ORDER;

use super::{ReadError, Recording};
use crate::messages::PlantMsg;
use crate::num::Num;
use crate::topics;

/// The most steps a recording may state: the scenario's own limit.
pub const MAX_STEPS: u64 = 100_000_000;
/// The longest sample period a recording may state (s): the scenario's own limit.
pub const MAX_DT: f64 = 0.1;

/// The run's order, step count and sample period, as its metadata states them.
#[derive(Debug, Clone, Copy)]
struct Shape {
    n: usize,
    steps: u64,
    dt: f64,
}

/// Checks the metadata of `rec` and its messages against each other.
pub(super) fn check(rec: &Recording, partial: bool) -> Result<(), ReadError> {
    let shape = metadata(rec)?;
    let plant: Vec<&PlantMsg> = rec.plant_steps().collect();
    steps(rec, &shape, &plant, partial)?;
    orders(rec, &shape)?;
    side_channels(rec, &plant)?;
    summary(rec, &shape)
}

fn meta_field(key: &str) -> String {
    format!("`{key}` of the {} metadata", topics::META_RUN)
}

fn metadata(rec: &Recording) -> Result<Shape, ReadError> {
    let path = &rec.path;
    let get = |key: &str, allowed: &str| {
        rec.run
            .get(key)
            .ok_or_else(|| ReadError::refused(path, meta_field(key), "missing", allowed))
    };
    let n_allowed = format!("an integer in 1..={MAX_ORDER}");
    let text = get("n", &n_allowed)?;
    let n = text
        .parse::<usize>()
        .ok()
        .filter(|n| (1..=MAX_ORDER).contains(n))
        .ok_or_else(|| ReadError::refused(path, meta_field("n"), text, &n_allowed))?;
    let steps_allowed = format!("an integer in 1..={MAX_STEPS}");
    let text = get("steps", &steps_allowed)?;
    let steps = text
        .parse::<u64>()
        .ok()
        .filter(|s| (1..=MAX_STEPS).contains(s))
        .ok_or_else(|| ReadError::refused(path, meta_field("steps"), text, &steps_allowed))?;
    let dt_allowed = format!("a finite sample period in (0, {MAX_DT}] seconds");
    let text = get("dt", &dt_allowed)?;
    let dt = text
        .parse::<f64>()
        .ok()
        .filter(|dt| dt.is_finite() && *dt > 0.0 && *dt <= MAX_DT)
        .ok_or_else(|| ReadError::refused(path, meta_field("dt"), text, &dt_allowed))?;
    if let Some(mode) = rec.run.get("mode") {
        if mode != "lockstep" && mode != "realtime" {
            return Err(ReadError::refused(
                path,
                meta_field("mode"),
                mode,
                "lockstep or realtime",
            ));
        }
    }
    Ok(Shape { n, steps, dt })
}

fn field(name: &str, k: usize, topic: &str) -> String {
    format!("`{name}` of message {k} on {topic}")
}

/// One message per recorded step on each per-step channel, the steps rising and below the
/// stated step count, every t finite and inside the run.
fn steps(rec: &Recording, s: &Shape, plant: &[&PlantMsg], partial: bool) -> Result<(), ReadError> {
    let path = &rec.path;
    // No step at all is a recording too (a recorder that was stopped from its start): its
    // per-step channels must then be empty as well.
    let per_step = per_step_steps(rec);
    counts(rec, &per_step, plant.len(), partial)?;
    let t_max = s.steps as f64 * s.dt;
    let mut previous = None;
    for (k, p) in plant.iter().enumerate() {
        let plant_field = |name| field(name, k, topics::TELEMETRY_PLANT);
        if p.step >= s.steps || previous.is_some_and(|prev| p.step <= prev) {
            return Err(ReadError::refused(
                path,
                plant_field("step"),
                p.step,
                format!(
                    "a step above the one before it ({}) and below `steps` = {}",
                    previous.map_or("none".into(), |p: u64| p.to_string()),
                    s.steps
                ),
            ));
        }
        previous = Some(p.step);
        check_t(rec, p.t, t_max, plant_field("t"))?;
        for (topic, got) in &per_step {
            if let Some(&step) = got.get(k).filter(|&&step| step != p.step) {
                return Err(ReadError::refused(
                    path,
                    field("step", k, topic),
                    step,
                    format!(
                        "the step of message {k} on {} ({})",
                        topics::TELEMETRY_PLANT,
                        p.step
                    ),
                ));
            }
        }
    }
    for (k, m) in rec
        .sensor_true
        .iter()
        .chain(&rec.sensor_attacked)
        .enumerate()
    {
        check_t(rec, m.t, t_max, field("t", k, "the sensor channels"))?;
    }
    Ok(())
}

/// The steps of the messages on each per-step channel.
fn per_step_steps(rec: &Recording) -> [(&'static str, Vec<u64>); 5] {
    [
        (
            topics::SENSOR_TRUE,
            rec.sensor_true.iter().map(|m| m.step).collect(),
        ),
        (
            topics::SENSOR_ATTACKED,
            rec.sensor_attacked.iter().map(|m| m.step).collect(),
        ),
        (
            topics::TELEMETRY_ATTACKER,
            rec.attacker.iter().map(|m| m.step).collect(),
        ),
        (
            topics::TELEMETRY_CONTROLLER,
            rec.controller.iter().map(|m| m.step).collect(),
        ),
        (
            topics::LATENCY,
            rec.latency.iter().map(|m| m.step).collect(),
        ),
    ]
}

/// One message per recorded step on each per-step channel.
fn counts(
    rec: &Recording,
    per_step: &[(&str, Vec<u64>)],
    plants: usize,
    partial: bool,
) -> Result<(), ReadError> {
    for (topic, got) in per_step {
        // A killed writer may have closed its last whole chunk between a step's telemetry
        // and its latency: a partial read may lack the latency of its last steps.
        let short_ok = partial && *topic == topics::LATENCY && got.len() < plants;
        if got.len() != plants && !short_ok {
            return Err(ReadError::refused(
                &rec.path,
                format!("the number of messages on {topic}"),
                got.len(),
                format!(
                    "one per recorded step ({} on {})",
                    plants,
                    topics::TELEMETRY_PLANT
                ),
            ));
        }
    }
    Ok(())
}

fn check_t(rec: &Recording, t: Num, t_max: f64, name: String) -> Result<(), ReadError> {
    if t.0.is_finite() && (0.0..=t_max).contains(&t.0) {
        return Ok(());
    }
    Err(ReadError::refused(
        &rec.path,
        name,
        t.0,
        format!("a finite time in [0, steps · dt = {t_max}]"),
    ))
}

/// Every message carries the order n of the metadata: its `n` and its state vectors.
fn orders(rec: &Recording, s: &Shape) -> Result<(), ReadError> {
    let n = s.n;
    let allowed = || format!("n = {n} (the order in the {} metadata)", topics::META_RUN);
    let len = |name: &str, k: usize, topic: &str, v: &[Num]| {
        if v.len() == n {
            Ok(())
        } else {
            Err(ReadError::refused(
                &rec.path,
                field(name, k, topic),
                format!("{} values", v.len()),
                format!("{n} values, {}", allowed()),
            ))
        }
    };
    for (k, p) in rec.plant.iter().enumerate() {
        if p.n as usize != n {
            let name = field("n", k, topics::TELEMETRY_PLANT);
            return Err(ReadError::refused(&rec.path, name, p.n, allowed()));
        }
        len("x", k, topics::TELEMETRY_PLANT, &p.x)?;
    }
    for (k, m) in rec.sensor_true.iter().enumerate() {
        len("x", k, topics::SENSOR_TRUE, &m.x)?;
    }
    for (k, m) in rec.sensor_attacked.iter().enumerate() {
        len("x", k, topics::SENSOR_ATTACKED, &m.x)?;
    }
    for (k, a) in rec.attacker.iter().enumerate() {
        len("x_attacked", k, topics::TELEMETRY_ATTACKER, &a.x_attacked)?;
    }
    for (k, c) in rec.controller.iter().enumerate() {
        let arrays = [
            ("z", &c.z),
            ("theta", &c.theta),
            ("big_phi", &c.big_phi),
            ("lambda", &c.lambda),
            ("alpha_f", &c.alpha_f),
        ];
        for (name, v) in arrays {
            len(name, k, topics::TELEMETRY_CONTROLLER, v)?;
        }
    }
    Ok(())
}

/// Commands, actuator frames and profiles belong to recorded steps, in order; the plant's
/// final frame comes once, after them.
fn side_channels(rec: &Recording, plant: &[&PlantMsg]) -> Result<(), ReadError> {
    let (Some(first), Some(last)) = (plant.first(), plant.last()) else {
        return Ok(());
    };
    let (first, last) = (first.step, last.step);
    let steps = [
        (
            topics::COMMAND,
            rec.command.iter().map(|m| m.step).collect::<Vec<_>>(),
        ),
        (
            topics::ACTUATOR,
            rec.actuator.iter().map(|m| m.step).collect(),
        ),
        (
            topics::PROFILE,
            rec.profiles.iter().map(|m| m.step).collect(),
        ),
        (
            topics::LATENCY,
            rec.latency.iter().map(|m| m.step).collect(),
        ),
    ];
    for (topic, got) in steps {
        let mut previous = first;
        for (k, step) in got.into_iter().enumerate() {
            if step < previous || step > last {
                return Err(ReadError::refused(
                    &rec.path,
                    field("step", k, topic),
                    step,
                    format!("a recorded step ({first}..={last}), not below the one before it"),
                ));
            }
            previous = step;
        }
    }
    let finals: Vec<_> = rec.plant.iter().filter(|p| p.flags & LAST != 0).collect();
    if finals.len() > 1 || finals.iter().any(|p| p.step < last) {
        return Err(ReadError::refused(
            &rec.path,
            format!("the final frames on {}", topics::TELEMETRY_PLANT),
            format!(
                "{} (steps {:?})",
                finals.len(),
                finals.iter().map(|p| p.step).collect::<Vec<_>>()
            ),
            format!("at most one, after the last recorded step ({last})"),
        ));
    }
    Ok(())
}

const LAST: u32 = cpsloop_common::frames::TELEMETRY_LAST;

/// summary.json, when the recording has one, states the same n, steps and dt as the
/// metadata.
fn summary(rec: &Recording, s: &Shape) -> Result<(), ReadError> {
    let Some(text) = rec.summary.as_deref() else {
        return Ok(());
    };
    let field = |key: &str| format!("`{key}` of the recorded summary.json");
    let json: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        ReadError::refused(&rec.path, "the recorded summary.json", e, "a JSON object")
    })?;
    let expected = [
        ("n", serde_json::json!(s.n)),
        ("steps", serde_json::json!(s.steps)),
        ("dt", serde_json::json!(s.dt)),
    ];
    for (key, want) in expected {
        let got = json.get(key).unwrap_or(&serde_json::Value::Null);
        if *got != want {
            return Err(ReadError::refused(
                &rec.path,
                field(key),
                got,
                format!("{want}, as the {} metadata states", topics::META_RUN),
            ));
        }
    }
    Ok(())
}
