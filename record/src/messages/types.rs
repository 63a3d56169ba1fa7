//! The message types of a recording's channels: the loop's four data channels, the three
//! telemetry channels and the profile channel.

use serde::{Deserialize, Serialize};

use super::Stamp;
use crate::num::Num;

/// A sensor frame (sensor/true or sensor/attacked).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorMsg {
    /// The step k.
    pub step: u64,
    /// Sequence number of the frame (= the step).
    pub seq: u64,
    /// t_k.
    pub t: Num,
    /// σ(t_k), as the plant knows it.
    pub mode: u32,
    /// The state: x on sensor/true, x̌ on sensor/attacked (n entries).
    pub x: Vec<Num>,
    /// When it was sent (null: not stamped).
    pub send: Option<Stamp>,
    /// When it was received (null: not stamped).
    pub recv: Option<Stamp>,
}

/// A command frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommandMsg {
    /// The step k.
    pub step: u64,
    /// Sequence number of the frame (= the step).
    pub seq: u64,
    /// The command v.
    pub v: Num,
    /// True when the frame carries a fresh ETM event.
    pub event: bool,
    /// When it was sent (null: not stamped).
    pub send: Option<Stamp>,
    /// When the attacker took it (null: not stamped, or a realtime event that came after the next
    /// sample).
    pub recv: Option<Stamp>,
}

/// An actuator frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActuatorMsg {
    /// The step (sample period) in which the attacker sent it.
    pub step: u64,
    /// The sample it answers.
    pub seq: u64,
    /// The command v as forwarded.
    pub v: Num,
    /// The injection ϱ_u.
    pub rho_u: Num,
    /// True when it carries a fresh ETM event.
    pub event: bool,
    /// A DoS component dropped the command: the plant keeps its held v, ϱ_u still applies
    /// (null in a recording made before the telemetry carried it).
    pub dropped: Option<bool>,
    /// When it was sent (null: not stamped).
    pub send: Option<Stamp>,
    /// When the plant received it (null: not stamped, or a frame the plant passed over).
    pub recv: Option<Stamp>,
}

/// The hop stamps of the frame that answered a step (CLOCK_MONOTONIC ns, 0 = not stamped).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct HopsMsg {
    /// The plant published the true state.
    pub plant_send: u64,
    /// The attacker forwarded the attacked state.
    pub attacker_sensor: u64,
    /// The controller received the attacked state.
    pub controller_recv: u64,
    /// The controller published its command.
    pub controller_send: u64,
    /// The attacker forwarded the command to the plant.
    pub attacker_actuator: u64,
    /// The plant received the actuator frame.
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
    /// The step k.
    pub step: u64,
    /// t_k.
    pub t: Num,
    /// σ(t_k).
    pub mode: u32,
    /// The order n.
    pub n: u32,
    /// x(t_k), the state at the start of the step.
    pub x: Vec<Num>,
    /// u_s, the hysteresis output held over the step.
    pub u_s: Num,
    /// d(x_k, t_k), the disturbance.
    pub d: Num,
    /// The hop stamps of the frame that answered the step.
    pub hops: HopsMsg,
    /// Cumulative: actuator frames the plant refused.
    pub rejected_frames: u64,
    /// Cumulative, realtime: samples of which no actuator frame came.
    pub lost_frames: u64,
    /// Cumulative, realtime: sample periods that ended without an actuator frame.
    pub deadline_misses: u64,
    /// Realtime: actuator frames that came after their sample's period (0 in a recording
    /// made before it was counted).
    #[serde(default)]
    pub late_frames: u64,
    /// True-state frames dropped on purpose by `--link-fault` (absent while 0, and in a
    /// recording made before it was carried).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fault_dropped: u64,
    /// [`TELEMETRY_LAST`](cpsloop_common::frames::TELEMETRY_LAST) on the final frame,
    /// [`TELEMETRY_DIVERGED`](cpsloop_common::frames::TELEMETRY_DIVERGED) when the run stopped
    /// diverged.
    pub flags: u32,
}

/// The attacker's telemetry of one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttackerMsg {
    /// The step k.
    pub step: u64,
    /// x̌, what the controller received.
    pub x_attacked: Vec<Num>,
    /// The command forwarded to the plant.
    pub v: Num,
    /// The injection ϱ_u held over the step.
    pub rho_u: Num,
    /// Index of the profile in force (`profile` column of the trajectory).
    pub profile: u32,
    /// Name of the profile in force.
    pub profile_name: String,
    /// The iceoryx2 node id (hex) of the client that sent the profile in force; null for the
    /// launch profile and the scenario's timeline.
    pub sender: Option<String>,
    /// Cumulative, realtime: true-state frames that never reached the attacker.
    pub lost_frames: u64,
    /// Realtime: commands that came after their sample's period (0 in a recording made
    /// before it was counted).
    #[serde(default)]
    pub late_commands: u64,
    /// Commands that never reached the attacker (0 in a recording made before it was
    /// counted).
    #[serde(default)]
    pub lost_commands: u64,
    /// Attacked-state frames dropped on purpose by `--link-fault` (absent while 0, and in a
    /// recording made before they were carried).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fault_dropped_sensor: u64,
    /// Actuator frames dropped on purpose by `--link-fault` (absent while 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fault_dropped_actuator: u64,
}

/// The controller's telemetry of one step (every array has n entries).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerMsg {
    /// The step k.
    pub step: u64,
    /// ν, the control law (77) before the trigger.
    pub nu: Num,
    /// v, the command in force after the trigger.
    pub v: Num,
    /// True when the step transmitted (an ETM event).
    pub event: bool,
    /// ž_i.
    pub z: Vec<Num>,
    /// Θ̂_i.
    pub theta: Vec<Num>,
    /// Φ_i, the Nussbaum arguments.
    pub big_phi: Vec<Num>,
    /// Λ_i, the compensating signals (7).
    pub lambda: Vec<Num>,
    /// α_i^f, the filtered virtual controls (6).
    pub alpha_f: Vec<Num>,
    /// φ̂_1 of the disturbance observer (55).
    pub phi_hat: Num,
    /// Υ̂_1 of the disturbance observer (56).
    pub upsilon: Num,
    /// h_1 = ž_n − ξ_1 (48).
    pub h1: Num,
    /// Cumulative: attacked-state frames the controller refused.
    pub rejected_frames: u64,
    /// Cumulative, realtime: attacked-state frames that never reached it.
    pub lost_frames: u64,
    /// Commands dropped on purpose by `--link-fault` (absent while 0, and in a recording
    /// made before it was carried).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fault_dropped: u64,
}

/// A profile coming into force (the launch profile at step 0, then each swap).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProfileMsg {
    /// The step from which it is in force.
    pub step: u64,
    /// t of that step.
    pub t: Num,
    /// Its index in the trajectory's `profile` column.
    pub index: u32,
    /// The profile's name.
    pub name: String,
    /// The iceoryx2 node id (hex) of the client that sent it; null for the launch profile and the
    /// timeline.
    pub sender: Option<String>,
    /// The profile's TOML text (null when it could not be found).
    pub text: Option<String>,
}
