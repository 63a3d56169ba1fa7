//! The JSON Schemas of a recording's channels (encoding `jsonschema`, messages `json`: what
//! Foxglove plots directly). Numbers may be the strings "NaN", "inf", "-inf" (see
//! [`super::num`]).

use serde_json::{json, Value};

fn num() -> Value {
    json!({"type": ["number", "string"], "description": "a number; \"NaN\", \"inf\" or \"-inf\" when not finite"})
}

fn nums() -> Value {
    json!({"type": "array", "items": num()})
}

fn int() -> Value {
    json!({"type": "integer", "minimum": 0})
}

fn stamp() -> Value {
    json!({
        "type": ["object", "null"],
        "description": "null when not stamped",
        "properties": {
            "mono_ns": int(),
            "wall": {"type": "object", "properties": {"sec": int(), "nsec": int()}}
        }
    })
}

fn object(title: &str, props: Value) -> Value {
    json!({"$schema": "https://json-schema.org/draft/2020-12/schema", "title": title, "type": "object", "properties": props})
}

/// (schema name, schema) of the channel `topic`.
pub fn of(topic: &str) -> (&'static str, Value) {
    match topic {
        super::topics::SENSOR_TRUE | super::topics::SENSOR_ATTACKED => sensor(),
        super::topics::COMMAND => command(),
        super::topics::ACTUATOR => actuator(),
        super::topics::TELEMETRY_PLANT => plant_telemetry(),
        super::topics::TELEMETRY_ATTACKER => attacker_telemetry(),
        super::topics::TELEMETRY_CONTROLLER => controller_telemetry(),
        super::topics::PROFILE => profile(),
        _ => latency(),
    }
}

/// The schema of sensor/true and sensor/attacked.
fn sensor() -> (&'static str, Value) {
    (
        "cpsloop.SensorFrame",
        object(
            "sensor frame",
            json!({
                "step": int(), "seq": int(), "t": num(), "mode": int(), "x": nums(),
                "send": stamp(), "recv": stamp()
            }),
        ),
    )
}

/// The schema of command.
fn command() -> (&'static str, Value) {
    (
        "cpsloop.CommandFrame",
        object(
            "command frame",
            json!({
                "step": int(), "seq": int(), "v": num(), "event": {"type": "boolean"},
                "send": stamp(), "recv": stamp()
            }),
        ),
    )
}

/// The schema of actuator.
fn actuator() -> (&'static str, Value) {
    (
        "cpsloop.ActuatorFrame",
        object(
            "actuator frame",
            json!({
                "step": int(), "seq": int(), "v": num(), "rho_u": num(),
                "event": {"type": "boolean"},
                "dropped": {"type": ["boolean", "null"], "description": "a DoS component dropped the command (null: a recording from before this was carried)"},
                "send": stamp(), "recv": stamp()
            }),
        ),
    )
}

/// The schema of the plant's telemetry.
fn plant_telemetry() -> (&'static str, Value) {
    (
        "cpsloop.PlantTelemetry",
        object(
            "plant telemetry",
            json!({
                "step": int(), "t": num(), "mode": int(), "n": int(), "x": nums(),
                "u_s": num(), "d": num(),
                "hops": {"type": "object", "description": "CLOCK_MONOTONIC ns, 0 = not stamped", "properties": {
                    "plant_send": int(), "attacker_sensor": int(), "controller_recv": int(),
                    "controller_send": int(), "attacker_actuator": int(), "plant_recv": int()
                }},
                "rejected_frames": int(), "lost_frames": int(), "deadline_misses": int(),
                "late_frames": int(), "fault_dropped": int(), "flags": int()
            }),
        ),
    )
}

/// The schema of the attacker's telemetry.
fn attacker_telemetry() -> (&'static str, Value) {
    (
        "cpsloop.AttackerTelemetry",
        object(
            "attacker telemetry",
            json!({
                "step": int(), "x_attacked": nums(), "v": num(), "rho_u": num(),
                "profile": int(), "profile_name": {"type": "string"},
                "sender": {"type": ["string", "null"]}, "lost_frames": int(),
                "late_commands": int(), "lost_commands": int(),
                "fault_dropped_sensor": int(), "fault_dropped_actuator": int()
            }),
        ),
    )
}

/// The schema of the controller's telemetry.
fn controller_telemetry() -> (&'static str, Value) {
    (
        "cpsloop.ControllerTelemetry",
        object(
            "controller telemetry",
            json!({
                "step": int(), "nu": num(), "v": num(), "event": {"type": "boolean"},
                "z": nums(), "theta": nums(), "big_phi": nums(), "lambda": nums(),
                "alpha_f": nums(), "phi_hat": num(), "upsilon": num(), "h1": num(),
                "rejected_frames": int(), "lost_frames": int(), "fault_dropped": int()
            }),
        ),
    )
}

/// The schema of the profile channel.
fn profile() -> (&'static str, Value) {
    (
        "cpsloop.Profile",
        object(
            "attack profile in force",
            json!({
                "step": int(), "t": num(), "index": int(), "name": {"type": "string"},
                "sender": {"type": ["string", "null"]}, "text": {"type": ["string", "null"]}
            }),
        ),
    )
}

/// The schema of the latency channel.
fn latency() -> (&'static str, Value) {
    let ns = || json!({"type": ["integer", "null"], "minimum": 0});
    (
        "cpsloop.Latency",
        object(
            "latency of one step (ns)",
            json!({
                "step": int(), "loop_ns": ns(), "plant_to_attacker_ns": ns(),
                "attacker_to_controller_ns": ns(), "controller_ns": ns(),
                "controller_to_attacker_ns": ns(), "attacker_to_plant_ns": ns()
            }),
        ),
    )
}
