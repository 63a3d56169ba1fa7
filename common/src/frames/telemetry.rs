//! The telemetry frames each role sends the launcher (and a recorder) once per step: its
//! per-step record plus what only that role knows of the loop (stamps, loss and drop counters).

#[cfg(feature = "ipc")]
use iceoryx2_bb_derive_macros::ZeroCopySend;
#[cfg(feature = "ipc")]
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

use super::{HopStamps, NameBytes};

/// Telemetry of the plant: its record plus what only the plant knows of the loop.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::PlantTelemetry.v4")
)]
pub struct PlantTelemetry {
    /// The plant's record of the step.
    pub record: crate::telemetry::PlantRecord,
    /// Stamps of the actuator frame that answered this step, and its arrival time.
    pub stamps: HopStamps,
    /// CLOCK_MONOTONIC ns the actuator frame arrived at the plant.
    pub plant_recv: u64,
    /// Cumulative: actuator frames the plant refused (v or ϱ_u non-finite or beyond
    /// `input_bound`); it held the last command.
    pub rejected_frames: u64,
    /// Cumulative, realtime: samples of which no actuator frame ever came (a later sample's did).
    pub lost_frames: u64,
    /// Cumulative, realtime: sample periods that ended without an actuator frame.
    pub deadline_misses: u64,
    /// Cumulative, realtime: actuator frames that came after their sample's period.
    pub late_frames: u64,
    /// Cumulative: true-state frames the plant's sender dropped on purpose (`--link-fault`).
    pub fault_dropped: u64,
    /// [`TELEMETRY_LAST`] on the final frame, [`TELEMETRY_DIVERGED`] when the run stopped
    /// because the state left the bound (then `record.step`/`record.t` say where).
    pub flags: u32,
    /// Padding (zero).
    pub _pad: u32,
    /// Cumulative: messages on `actuator` the plant dropped as forged, replayed or malformed
    /// (a network transport's tags; never applied).
    pub forged_frames: u64,
}

/// Telemetry flag: the plant's final frame (carries counters; `record` not a row).
pub const TELEMETRY_LAST: u32 = 1;
/// Telemetry flag: the run diverged at `record.step`.
pub const TELEMETRY_DIVERGED: u32 = 2;

/// Telemetry of the attacker.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::AttackerTelemetry.v4")
)]
pub struct AttackerTelemetry {
    /// The step's record; its v and ϱ_u are those of the step's last actuator frame.
    pub record: crate::telemetry::AttackRecord,
    /// Cumulative, realtime: true-state frames that never reached the attacker (gaps in their
    /// sequence numbers).
    pub lost_frames: u64,
    /// Name of the profile in force (`record.profile` is its index), for `summary.swaps`.
    pub profile_name: NameBytes,
    /// The iceoryx2 node id of the client that sent the profile in force (high, low 64 bits;
    /// 0 for the launch profile and the scenario's timeline).
    pub sender: [u64; 2],
    /// CLOCK_MONOTONIC ns the true-state frame of the step arrived (0 = not stamped).
    pub sensor_recv: u64,
    /// The stamps of the attacked-state frame it sent: `plant_send` (of the true-state frame
    /// it answers) and `attacker_sensor`.
    pub sensor_stamps: HopStamps,
    /// The actuator frames sent in the step, in order: the first `forward_count`.
    pub forwards: [Forward; MAX_FORWARDS],
    /// How many entries of `forwards` are valid (at most [`MAX_FORWARDS`]).
    pub forward_count: u32,
    /// Padding (zero).
    pub _pad: u32,
    /// Cumulative, realtime: commands that reached the attacker after their sample's period
    /// (they become the held command, never an ETM event of their own sample).
    pub late_commands: u64,
    /// Cumulative: commands that never reached the attacker (gaps in their `number`).
    pub lost_commands: u64,
    /// Cumulative: attacked-state frames its sender dropped on purpose (`--link-fault`).
    pub fault_dropped_sensor: u64,
    /// Cumulative: actuator frames its sender dropped on purpose (`--link-fault`).
    pub fault_dropped_actuator: u64,
    /// Cumulative: messages on `sensor/true` it dropped as forged, replayed or malformed.
    pub forged_sensor: u64,
    /// Cumulative: messages on `command` it dropped as forged, replayed or malformed.
    pub forged_commands: u64,
}

/// Most actuator frames the attacker sends in one step: in realtime the held command at the
/// sample, then the ETM event answering it; in lockstep one.
pub const MAX_FORWARDS: usize = 2;

/// One actuator frame as the attacker sent it, for the telemetry (and so the recording).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::Forward.v1")
)]
pub struct Forward {
    /// Sequence number of the actuator frame.
    pub seq: u64,
    /// The command v as forwarded (the held one when the command was dropped).
    pub v: f64,
    /// The actuator injection ϱ_u added to ẋ_n.
    pub rho_u: f64,
    /// CLOCK_MONOTONIC ns the command it carries arrived from the controller (0 for the held
    /// command forwarded at a realtime sample).
    pub command_recv: u64,
    /// CLOCK_MONOTONIC ns it was sent (its `stamps.attacker_actuator`).
    pub sent: u64,
    /// The frame's flags: [`ACTUATOR_EVENT`](super::ACTUATOR_EVENT),
    /// [`ACTUATOR_DROPPED`](super::ACTUATOR_DROPPED).
    pub flags: u32,
    /// Padding (zero).
    pub _pad: u32,
}

impl AttackerTelemetry {
    /// The actuator frames of the step.
    pub fn forwards(&self) -> &[Forward] {
        &self.forwards[..(self.forward_count as usize).min(MAX_FORWARDS)]
    }

    /// Records one more actuator frame of the step (a third replaces the second: the
    /// attacker's runner never sends one).
    pub fn push_forward(&mut self, f: Forward) {
        let i = (self.forward_count as usize).min(MAX_FORWARDS - 1);
        self.forwards[i] = f;
        self.forward_count = (i + 1) as u32;
    }
}

/// Telemetry of the controller.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::ControllerTelemetry.v4")
)]
pub struct ControllerTelemetry {
    /// The controller's record of the step.
    pub record: crate::telemetry::ControllerRecord,
    /// Cumulative: attacked-state frames the controller refused (non-finite, beyond
    /// `input_bound`, or giving a non-finite ν or state); it held its command and state.
    pub rejected_frames: u64,
    /// Cumulative, realtime: attacked-state frames that never reached it (gaps in their
    /// sequence numbers).
    pub lost_frames: u64,
    /// CLOCK_MONOTONIC ns the attacked-state frame of the step arrived (0 = not stamped).
    pub recv: u64,
    /// CLOCK_MONOTONIC ns its command was sent (0: none was, a realtime step without an ETM
    /// event).
    pub sent: u64,
    /// Cumulative: commands its sender dropped on purpose (`--link-fault`).
    pub fault_dropped: u64,
    /// Cumulative: messages on `sensor/attacked` it dropped as forged, replayed or malformed.
    pub forged_frames: u64,
}
