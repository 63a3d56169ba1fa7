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
    pub sec: u64,
    pub nsec: u32,
}

/// When a frame was sent or received: CLOCK_MONOTONIC ns (the clock every role stamps with)
/// and the wall time it corresponds to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stamp {
    pub mono_ns: u64,
    pub wall: WallTime,
}

/// CLOCK_REALTIME − CLOCK_MONOTONIC, sampled once when the recording starts: every process of
/// the machine shares CLOCK_MONOTONIC, so a monotonic stamp maps to wall time with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WallOffset {
    pub wall_minus_mono_ns: i128,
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

/// A sensor frame (sensor/true or sensor/attacked).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorMsg {
    pub step: u64,
    pub seq: u64,
    pub t: Num,
    pub mode: u32,
    pub x: Vec<Num>,
    pub send: Option<Stamp>,
    pub recv: Option<Stamp>,
}

/// A command frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommandMsg {
    pub step: u64,
    pub seq: u64,
    pub v: Num,
    pub event: bool,
    pub send: Option<Stamp>,
    pub recv: Option<Stamp>,
}

/// An actuator frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActuatorMsg {
    /// The step (sample period) in which the attacker sent it.
    pub step: u64,
    /// The sample it answers.
    pub seq: u64,
    pub v: Num,
    pub rho_u: Num,
    pub event: bool,
    /// A DoS component dropped the command: the plant keeps its held v, ϱ_u still applies
    /// (null in a recording made before the telemetry carried it).
    pub dropped: Option<bool>,
    pub send: Option<Stamp>,
    pub recv: Option<Stamp>,
}

/// The hop stamps of the frame that answered a step (CLOCK_MONOTONIC ns, 0 = not stamped).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct HopsMsg {
    pub plant_send: u64,
    pub attacker_sensor: u64,
    pub controller_recv: u64,
    pub controller_send: u64,
    pub attacker_actuator: u64,
    pub plant_recv: u64,
}

/// A counter that is absent from a message while it is 0 (`--link-fault` drop counts: most
/// runs have none, and a 40000-step recording would carry 160000 zeros).
fn is_zero(v: &u64) -> bool {
    *v == 0
}

/// The plant's telemetry of one step (or its final frame, `flags` & 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantMsg {
    pub step: u64,
    pub t: Num,
    pub mode: u32,
    pub n: u32,
    pub x: Vec<Num>,
    pub u_s: Num,
    pub d: Num,
    pub hops: HopsMsg,
    pub rejected_frames: u64,
    pub lost_frames: u64,
    pub deadline_misses: u64,
    /// Realtime: actuator frames that came after their sample's period (0 in a recording
    /// made before it was counted).
    #[serde(default)]
    pub late_frames: u64,
    /// True-state frames dropped on purpose by `--link-fault` (absent while 0, and in a
    /// recording made before it was carried).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fault_dropped: u64,
    pub flags: u32,
}

/// The attacker's telemetry of one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttackerMsg {
    pub step: u64,
    pub x_attacked: Vec<Num>,
    pub v: Num,
    pub rho_u: Num,
    pub profile: u32,
    pub profile_name: String,
    /// The iceoryx2 node id (hex) of the client that sent the profile in force; null for the
    /// launch profile and the scenario's timeline.
    pub sender: Option<String>,
    pub lost_frames: u64,
    /// Realtime: commands that came after their sample's period (0 in a recording made
    /// before it was counted).
    #[serde(default)]
    pub late_commands: u64,
    /// Commands that never reached the attacker (0 in a recording made before it was
    /// counted).
    #[serde(default)]
    pub lost_commands: u64,
    /// Attacked-state and actuator frames dropped on purpose by `--link-fault` (absent
    /// while 0, and in a recording made before they were carried).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fault_dropped_sensor: u64,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fault_dropped_actuator: u64,
}

/// The controller's telemetry of one step (every array has n entries).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerMsg {
    pub step: u64,
    pub nu: Num,
    pub v: Num,
    pub event: bool,
    pub z: Vec<Num>,
    pub theta: Vec<Num>,
    pub big_phi: Vec<Num>,
    pub lambda: Vec<Num>,
    pub alpha_f: Vec<Num>,
    pub phi_hat: Num,
    pub upsilon: Num,
    pub h1: Num,
    pub rejected_frames: u64,
    pub lost_frames: u64,
    /// Commands dropped on purpose by `--link-fault` (absent while 0, and in a recording
    /// made before it was carried).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fault_dropped: u64,
}

/// A profile coming into force (the launch profile at step 0, then each swap).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProfileMsg {
    pub step: u64,
    pub t: Num,
    pub index: u32,
    pub name: String,
    pub sender: Option<String>,
    /// The profile's TOML text (null when it could not be found).
    pub text: Option<String>,
}

/// The latency of one step (ns; null where a stamp is missing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatencyMsg {
    pub step: u64,
    /// plant_send → plant_recv.
    pub loop_ns: Option<u64>,
    pub plant_to_attacker_ns: Option<u64>,
    pub attacker_to_controller_ns: Option<u64>,
    /// controller_recv → controller_send (computing the command).
    pub controller_ns: Option<u64>,
    pub controller_to_attacker_ns: Option<u64>,
    pub attacker_to_plant_ns: Option<u64>,
}

/// The hops of [`LatencyMsg`], as `latency.csv` names them.
pub const HOPS: [&str; 6] = [
    "loop",
    "plant_to_attacker",
    "attacker_to_controller",
    "controller",
    "controller_to_attacker",
    "attacker_to_plant",
];

impl LatencyMsg {
    /// The hop values in [`HOPS`] order.
    pub fn values(&self) -> [Option<u64>; 6] {
        [
            self.loop_ns,
            self.plant_to_attacker_ns,
            self.attacker_to_controller_ns,
            self.controller_ns,
            self.controller_to_attacker_ns,
            self.attacker_to_plant_ns,
        ]
    }
}

/// A role's own stamp `own`, else (telemetry republished from a recording that predates it)
/// the one of the frame the plant applied.
fn or(own: u64, applied: u64) -> u64 {
    if own != 0 {
        own
    } else {
        applied
    }
}

/// `b − a` when both are stamped and in order.
fn span(a: u64, b: u64) -> Option<u64> {
    (a != 0 && b != 0 && b >= a).then(|| b - a)
}

fn sender_hex(s: [u64; 2]) -> Option<String> {
    let id = (u128::from(s[0]) << 64) | u128::from(s[1]);
    (id != 0).then(|| format!("{id:032x}"))
}

/// Every message of one joined step.
pub struct StepMessages {
    pub sensor_true: SensorMsg,
    pub sensor_attacked: SensorMsg,
    /// None in realtime on a step without an ETM event (no command was sent).
    pub command: Option<CommandMsg>,
    /// The actuator frames of the step, in the order sent (one in lockstep; in realtime the
    /// held command, then the ETM event if one came).
    pub actuator: Vec<ActuatorMsg>,
    pub plant: PlantMsg,
    pub attacker: AttackerMsg,
    pub controller: ControllerMsg,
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

/// The step's latency from the stamps of the frame that answered it.
pub fn latency_msg(p: &PlantTelemetry) -> LatencyMsg {
    let s = &p.stamps;
    LatencyMsg {
        step: p.record.step,
        loop_ns: span(s.plant_send, p.plant_recv),
        plant_to_attacker_ns: span(s.plant_send, s.attacker_sensor),
        attacker_to_controller_ns: span(s.attacker_sensor, s.controller_recv),
        controller_ns: span(s.controller_recv, s.controller_send),
        controller_to_attacker_ns: span(s.controller_send, s.attacker_actuator),
        attacker_to_plant_ns: span(s.attacker_actuator, p.plant_recv),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_stamps_map_the_monotonic_clock_and_zero_is_unknown() {
        let clock = WallOffset {
            wall_minus_mono_ns: 1_700_000_000_000_000_000,
        };
        assert_eq!(clock.stamp(0), None);
        let s = clock.stamp(1_500_000_123).unwrap();
        assert_eq!(s.mono_ns, 1_500_000_123);
        assert_eq!(
            s.wall,
            WallTime {
                sec: 1_700_000_001,
                nsec: 500_000_123
            }
        );
    }

    #[test]
    fn a_step_without_stamps_has_no_latency_and_a_stamped_one_has_each_hop() {
        let mut p = PlantTelemetry::default();
        assert_eq!(latency_msg(&p).values(), [None; 6]);
        p.stamps.plant_send = 100;
        p.stamps.attacker_sensor = 110;
        p.stamps.controller_recv = 130;
        p.stamps.controller_send = 160;
        p.stamps.attacker_actuator = 200;
        p.plant_recv = 250;
        assert_eq!(
            latency_msg(&p).values(),
            [Some(150), Some(10), Some(20), Some(30), Some(40), Some(50)]
        );
    }

    #[test]
    fn realtime_steps_without_an_event_have_no_command() {
        let (p, a) = (PlantTelemetry::default(), AttackerTelemetry::default());
        let mut c = ControllerTelemetry::default();
        let clock = WallOffset {
            wall_minus_mono_ns: 0,
        };
        assert!(step_messages(&p, &a, &c, &clock, false).command.is_none());
        assert!(step_messages(&p, &a, &c, &clock, true).command.is_some());
        c.record.event = 1;
        assert!(
            step_messages(&p, &a, &c, &clock, false)
                .command
                .unwrap()
                .event
        );
    }
}
