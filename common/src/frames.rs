//! The plain-data frames the roles exchange over iceoryx2 (`#[repr(C)]`, no pointers, no Drop).
//! Each carries a sequence number (= step in lockstep) and CLOCK_MONOTONIC stamps of each hop.

#[cfg(feature = "ipc")]
use iceoryx2_bb_derive_macros::ZeroCopySend;
#[cfg(feature = "ipc")]
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// Largest system order a frame can carry.
pub const MAX_ORDER: usize = 8;

/// CLOCK_MONOTONIC nanoseconds at each hop of one loop iteration (0 = not yet stamped).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct HopStamps {
    /// Plant published the true state.
    pub plant_send: u64,
    /// Attacker forwarded the attacked state.
    pub attacker_sensor: u64,
    /// Controller received the attacked state.
    pub controller_recv: u64,
    /// Controller published its command.
    pub controller_send: u64,
    /// Attacker forwarded the command (with ϱ_u) to the plant.
    pub attacker_actuator: u64,
}

/// Sensor channel frame: plant → attacker (true x) and attacker → controller (x̌).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct SensorFrame {
    pub seq: u64,
    pub step: u64,
    pub t: f64,
    /// σ(t) as the plant knows it (the attacker and controller do not use it).
    pub mode: u32,
    pub n: u32,
    /// [`FLAG_STOP`]: no more steps; the receiver forwards it and ends.
    pub flags: u32,
    pub _pad: u32,
    pub x: [f64; MAX_ORDER],
    pub stamps: HopStamps,
}

/// Sensor-frame flag: the run ends here (all steps done, divergence or shutdown).
pub const FLAG_STOP: u32 = 1;

/// Telemetry of the plant: its record plus what only the plant knows of the loop.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct PlantTelemetry {
    pub record: crate::telemetry::PlantRecord,
    /// Stamps of the actuator frame that answered this step, and its arrival time.
    pub stamps: HopStamps,
    pub plant_recv: u64,
    /// Cumulative counters of the plant process.
    pub rejected_frames: u64,
    pub lost_frames: u64,
    pub deadline_misses: u64,
    /// [`TELEMETRY_LAST`] on the final frame, [`TELEMETRY_DIVERGED`] when the run stopped
    /// because the state left the bound (then `record.step`/`record.t` say where).
    pub flags: u32,
    pub _pad: u32,
}

/// Telemetry flag: the plant's final frame (carries counters; `record` not a row).
pub const TELEMETRY_LAST: u32 = 1;
/// Telemetry flag: the run diverged at `record.step`.
pub const TELEMETRY_DIVERGED: u32 = 2;

/// Telemetry of the attacker.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct AttackerTelemetry {
    pub record: crate::telemetry::AttackRecord,
    pub lost_frames: u64,
}

/// Telemetry of the controller.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct ControllerTelemetry {
    pub record: crate::telemetry::ControllerRecord,
    pub rejected_frames: u64,
    pub lost_frames: u64,
}

/// Command channel frame: controller → attacker.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct CommandFrame {
    pub seq: u64,
    pub step: u64,
    /// The command v in force.
    pub v: f64,
    /// 1 when this frame carries a fresh ETM event.
    pub event: u32,
    pub _pad: u32,
    pub stamps: HopStamps,
}

/// Actuator channel frame: attacker → plant (command as forwarded, plus the injection ϱ_u).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct ActuatorFrame {
    pub seq: u64,
    pub step: u64,
    pub v: f64,
    pub rho_u: f64,
    /// Bit flags: [`ACTUATOR_EVENT`] (carries a fresh ETM event), [`ACTUATOR_DROPPED`] (the
    /// attacker dropped the command: the plant keeps its held v, ϱ_u still applies).
    pub event: u32,
    pub _pad: u32,
    pub stamps: HopStamps,
}

/// Actuator-frame flag: this frame carries a fresh ETM event.
pub const ACTUATOR_EVENT: u32 = 1;
/// Actuator-frame flag: the command was dropped on the way (denial of service).
pub const ACTUATOR_DROPPED: u32 = 2;

/// True when every value a frame would carry is finite (never publish NaN or ±inf).
pub fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}
