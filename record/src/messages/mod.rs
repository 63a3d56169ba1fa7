//! The messages of a recording, one type per channel, built from the telemetry the launcher
//! (or the in-process loop) receives. Pure: the clocks come in as values.
//!
//! What the telemetry carries of each loop frame, field by field:
//! Every stamp is the one the sending or receiving role took itself and put in its telemetry:
//! - sensor/true (plant → attacker): seq = step, t, mode, x from the plant's record; sent at
//!   its `plant_send` (as the attacker received it), received at the attacker's `sensor_recv`.
//! - sensor/attacked (attacker → controller): as sensor/true with x = the attacker's x̌;
//!   sent at the attacker's `attacker_sensor`, received at the controller's `recv`.
//! - command (controller → attacker): v and event from the controller's record (lockstep: every
//!   step; realtime: ETM events only); sent at the controller's `sent`, received when the attacker
//!   took it (null for a realtime event that came after the next sample: the attacker then
//!   folds it into the held command).
//! - actuator (attacker → plant): every frame the attacker sent in the step, from its
//!   telemetry: in realtime the held command at the sample and then the ETM event, if one
//!   came; v, ϱ_u, the event and DoS-dropped flags as sent, sent at its own stamp. Received
//!   at `plant_recv` for the frame the plant applied; null for one the plant passed over.
//!
//! A stamp of 0 (not stamped, or `sim`, which has no transport) is null. A recording
//! republished from a file that predates the per-frame telemetry has one actuator message
//! per step with `dropped` null.

use cpsloop_common::frames::{
    AttackerTelemetry, ControllerTelemetry, Forward, PlantTelemetry, ACTUATOR_DROPPED,
    ACTUATOR_EVENT,
};
use serde::{Deserialize, Serialize};

use super::num::{nums, Num};

/// A wall-clock time, as Foxglove writes one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct WallTime {
    /// Whole seconds since the Unix epoch.
    pub sec: u64,
    /// Nanoseconds past `sec`.
    pub nsec: u32,
}

/// When a frame was sent or received: CLOCK_MONOTONIC ns (the clock every role stamps with)
/// and the wall time it corresponds to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stamp {
    /// CLOCK_MONOTONIC ns of the stamp.
    pub mono_ns: u64,
    /// The wall time it corresponds to.
    pub wall: WallTime,
}

/// CLOCK_REALTIME − CLOCK_MONOTONIC, sampled once when the recording starts: every process of
/// the machine shares CLOCK_MONOTONIC, so a monotonic stamp maps to wall time with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WallOffset {
    /// CLOCK_REALTIME − CLOCK_MONOTONIC, in ns.
    pub(crate) wall_minus_mono_ns: i128,
}

impl WallOffset {
    /// The stamp of monotonic time `mono_ns` (None for 0: not stamped).
    pub fn stamp(&self, mono_ns: u64) -> Option<Stamp> {
        if mono_ns == 0 {
            return None;
        }
        let wall = (i128::from(mono_ns) + self.wall_minus_mono_ns).max(0);
        let sec = u64::try_from(wall / 1_000_000_000).unwrap_or(u64::MAX);
        let nsec = (wall % 1_000_000_000) as u32;
        Some(Stamp {
            mono_ns,
            wall: WallTime { sec, nsec },
        })
    }

    /// Wall ns of `mono_ns` (None for 0).
    pub fn wall_ns(&self, mono_ns: u64) -> Option<u64> {
        self.stamp(mono_ns)
            .map(|s| s.wall.sec.saturating_mul(1_000_000_000) + u64::from(s.wall.nsec))
    }
}

mod latency;
mod types;

pub use latency::{latency_msg, LatencyMsg, HOPS};
pub use types::{
    ActuatorMsg, AttackerMsg, CommandMsg, ControllerMsg, HopsMsg, PlantMsg, ProfileMsg, SensorMsg,
};

/// A role's own stamp `own`, else (telemetry republished from a recording that predates it)
/// the one of the frame the plant applied.
fn or(own: u64, applied: u64) -> u64 {
    if own != 0 {
        own
    } else {
        applied
    }
}

fn sender_hex(s: [u64; 2]) -> Option<String> {
    let id = (u128::from(s[0]) << 64) | u128::from(s[1]);
    (id != 0).then(|| format!("{id:032x}"))
}

/// Every message of one joined step.
pub struct StepMessages {
    /// The true state, plant → attacker.
    pub sensor_true: SensorMsg,
    /// The attacked state, attacker → controller.
    pub sensor_attacked: SensorMsg,
    /// None in realtime on a step without an ETM event (no command was sent).
    pub command: Option<CommandMsg>,
    /// The actuator frames of the step, in the order sent (one in lockstep; in realtime the
    /// held command, then the ETM event if one came).
    pub actuator: Vec<ActuatorMsg>,
    /// The plant's telemetry.
    pub plant: PlantMsg,
    /// The attacker's telemetry.
    pub attacker: AttackerMsg,
    /// The controller's telemetry.
    pub controller: ControllerMsg,
    /// The step's latency.
    pub latency: LatencyMsg,
}

/// The messages of one step from its three telemetry frames; `every_step_commands`: lockstep
/// (the controller sends a command each step).
pub fn step_messages(
    p: &PlantTelemetry,
    a: &AttackerTelemetry,
    c: &ControllerTelemetry,
    clock: &WallOffset,
    every_step_commands: bool,
) -> StepMessages {
    let n = p.record.n as usize;
    let r = &p.record;
    let s = &p.stamps;
    let step = r.step;
    let sensor = |x: &[f64], send: u64, recv: u64| SensorMsg {
        step,
        seq: step,
        t: Num(r.t),
        mode: r.mode,
        x: nums(x, n),
        send: clock.stamp(send),
        recv: clock.stamp(recv),
    };
    let command_recv = a
        .forwards()
        .iter()
        .find(|f| f.command_recv != 0 && f.seq == step)
        .map_or(0, |f| f.command_recv);
    let command = (every_step_commands || c.record.event != 0).then(|| CommandMsg {
        step,
        seq: step,
        v: Num(c.record.v),
        event: c.record.event != 0,
        send: clock.stamp(or(c.sent, s.controller_send)),
        recv: clock.stamp(command_recv),
    });
    StepMessages {
        sensor_true: sensor(
            &r.x,
            or(a.sensor_stamps.plant_send, s.plant_send),
            a.sensor_recv,
        ),
        sensor_attacked: sensor(
            &a.record.x_attacked,
            or(a.sensor_stamps.attacker_sensor, s.attacker_sensor),
            or(c.recv, s.controller_recv),
        ),
        command,
        actuator: actuator_msgs(p, a, c, clock),
        plant: plant_msg(p),
        attacker: AttackerMsg {
            step: a.record.step,
            x_attacked: nums(&a.record.x_attacked, n),
            v: Num(a.record.v),
            rho_u: Num(a.record.rho_u),
            profile: a.record.profile,
            profile_name: a.profile_name.as_str().to_string(),
            sender: sender_hex(a.sender),
            lost_frames: a.lost_frames,
            late_commands: a.late_commands,
            lost_commands: a.lost_commands,
            fault_dropped_sensor: a.fault_dropped_sensor,
            fault_dropped_actuator: a.fault_dropped_actuator,
        },
        controller: controller_msg(c, n),
        latency: latency_msg(p),
    }
}

/// The actuator frames of a step from the attacker's telemetry; a frame is received at
/// `plant_recv` when it is the one the plant applied (same send stamp).
fn actuator_msgs(
    p: &PlantTelemetry,
    a: &AttackerTelemetry,
    c: &ControllerTelemetry,
    clock: &WallOffset,
) -> Vec<ActuatorMsg> {
    let step = p.record.step;
    let applied = p.stamps.attacker_actuator;
    let msg = |f: &Forward| ActuatorMsg {
        step,
        seq: f.seq,
        v: Num(f.v),
        rho_u: Num(f.rho_u),
        event: f.flags & ACTUATOR_EVENT != 0,
        dropped: Some(f.flags & ACTUATOR_DROPPED != 0),
        send: clock.stamp(f.sent),
        recv: (f.sent != 0 && f.sent == applied)
            .then(|| clock.stamp(p.plant_recv))
            .flatten(),
    };
    if a.forward_count > 0 {
        return a.forwards().iter().map(msg).collect();
    }
    // Telemetry without its frames (republished from an older recording): the record's.
    vec![ActuatorMsg {
        step,
        seq: step,
        v: Num(a.record.v),
        rho_u: Num(a.record.rho_u),
        event: c.record.event != 0,
        dropped: None,
        send: clock.stamp(applied),
        recv: clock.stamp(p.plant_recv),
    }]
}

/// The plant's telemetry frame as a message.
pub fn plant_msg(p: &PlantTelemetry) -> PlantMsg {
    let r = &p.record;
    let s = &p.stamps;
    PlantMsg {
        step: r.step,
        t: Num(r.t),
        mode: r.mode,
        n: r.n,
        x: nums(&r.x, r.n as usize),
        u_s: Num(r.u_s),
        d: Num(r.d),
        hops: HopsMsg {
            plant_send: s.plant_send,
            attacker_sensor: s.attacker_sensor,
            controller_recv: s.controller_recv,
            controller_send: s.controller_send,
            attacker_actuator: s.attacker_actuator,
            plant_recv: p.plant_recv,
        },
        rejected_frames: p.rejected_frames,
        lost_frames: p.lost_frames,
        deadline_misses: p.deadline_misses,
        late_frames: p.late_frames,
        fault_dropped: p.fault_dropped,
        flags: p.flags,
    }
}

fn controller_msg(c: &ControllerTelemetry, n: usize) -> ControllerMsg {
    let r = &c.record;
    ControllerMsg {
        step: r.step,
        nu: Num(r.nu),
        v: Num(r.v),
        event: r.event != 0,
        z: nums(&r.z, n),
        theta: nums(&r.theta, n),
        big_phi: nums(&r.big_phi, n),
        lambda: nums(&r.lambda, n),
        alpha_f: nums(&r.alpha_f, n),
        phi_hat: Num(r.phi_hat),
        upsilon: Num(r.upsilon),
        h1: Num(r.h1),
        rejected_frames: c.rejected_frames,
        lost_frames: c.lost_frames,
        fault_dropped: c.fault_dropped,
    }
}

#[cfg(test)]
mod tests;
