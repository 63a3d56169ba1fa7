//! The plain-data frames the roles exchange over iceoryx2 (`#[repr(C)]`, no pointers, no Drop).
//! Each carries a sequence number (= step in lockstep) and CLOCK_MONOTONIC stamps of each hop.

mod batch;
mod name;
mod swap;
mod telemetry;

pub use batch::{
    AttackerTelemetryBatch, ControllerTelemetryBatch, PlantTelemetryBatch, TelemetryBatch,
    TELEMETRY_BATCH,
};
pub use name::{NameBytes, NAME_BYTES};
pub use swap::{
    ProfileRequest, ProfileResponse, SwapNotice, PROFILE_TEXT_BYTES, SWAP_AT_NEXT, SWAP_AT_STEP,
    SWAP_AT_TIME, SWAP_MESSAGE_BYTES, SWAP_STATUS, TOKEN_BYTES,
};
pub use telemetry::{
    AttackerTelemetry, ControllerTelemetry, Forward, PlantTelemetry, MAX_FORWARDS,
    TELEMETRY_DIVERGED, TELEMETRY_LAST,
};

#[cfg(feature = "ipc")]
use iceoryx2_bb_derive_macros::ZeroCopySend;
#[cfg(feature = "ipc")]
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// Largest system order a frame can carry.
pub const MAX_ORDER: usize = 8;

/// CLOCK_MONOTONIC nanoseconds at each hop of one loop iteration (0 = not yet stamped).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::HopStamps.v1")
)]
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
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::SensorFrame.v1")
)]
pub struct SensorFrame {
    /// Sequence number of the frame on its channel (= the step in lockstep).
    pub seq: u64,
    /// The step k whose state the frame carries.
    pub step: u64,
    /// t_k = k · dt.
    pub t: f64,
    /// σ(t) as the plant knows it (the attacker and controller do not use it).
    pub mode: u32,
    /// System order n (entries of `x` past n are zero).
    pub n: u32,
    /// [`FLAG_STOP`]: no more steps; the receiver forwards it and ends.
    pub flags: u32,
    /// Padding (zero) so the layout has no implicit holes.
    pub _pad: u32,
    /// The state: x from the plant, x̌ from the attacker.
    pub x: [f64; MAX_ORDER],
    /// Hop stamps of this iteration so far.
    pub stamps: HopStamps,
}

/// Sensor-frame flag: the run ends here (all steps done, divergence or shutdown).
pub const FLAG_STOP: u32 = 1;
/// With [`FLAG_STOP`] before the last step: the run diverged.
pub const FLAG_STOP_DIVERGED: u32 = 2;
/// With [`FLAG_STOP`] before the last step: the plant failed (its process reports why).
pub const FLAG_STOP_FAILED: u32 = 4;
/// With [`FLAG_STOP`] before the last step: the plant was asked to terminate.
pub const FLAG_STOP_INTERRUPTED: u32 = 8;

/// Command channel frame: controller → attacker.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::CommandFrame.v2")
)]
pub struct CommandFrame {
    /// Sequence number of the frame on the command channel.
    pub seq: u64,
    /// The step k the command answers.
    pub step: u64,
    /// The command v in force.
    pub v: f64,
    /// 1 when this frame carries a fresh ETM event.
    pub event: u32,
    /// How many commands the controller sent before this one (wrapping): in realtime it
    /// sends only on ETM events, so a gap here is how the attacker sees a lost command.
    pub number: u32,
    /// Hop stamps of this iteration so far.
    pub stamps: HopStamps,
}

/// Actuator channel frame: attacker → plant (command as forwarded, plus the injection ϱ_u).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::ActuatorFrame.v1")
)]
pub struct ActuatorFrame {
    /// Sequence number of the frame on the actuator channel.
    pub seq: u64,
    /// The step k the frame answers.
    pub step: u64,
    /// The command v forwarded to the plant.
    pub v: f64,
    /// The actuator injection ϱ_u, held over the sample.
    pub rho_u: f64,
    /// Bit flags: [`ACTUATOR_EVENT`] (carries a fresh ETM event), [`ACTUATOR_DROPPED`] (the
    /// attacker dropped the command: the plant keeps its held v, ϱ_u still applies).
    pub event: u32,
    /// Padding (zero).
    pub _pad: u32,
    /// Hop stamps of this iteration.
    pub stamps: HopStamps,
}

/// Actuator-frame flag: this frame carries a fresh ETM event.
pub const ACTUATOR_EVENT: u32 = 1;
/// Actuator-frame flag: the command was dropped on the way (denial of service).
pub const ACTUATOR_DROPPED: u32 = 2;

/// Largest resolved scenario a configuration frame carries, in bytes.
// ConfigFrame stays in this module: without a `type_name` its iceoryx2 type name is its
// Rust path, `cpsloop_common::frames::ConfigFrame`.
pub const CONFIG_TEXT_BYTES: usize = 65536;

/// A role's resolved scenario (TOML) and its sha256, which the roles of a loop exchange
/// before step 0 and compare.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct ConfigFrame {
    /// sha256 of the text.
    pub digest: [u8; 32],
    /// Bytes of `text` in use.
    pub len: u32,
    /// Padding (zero).
    pub _pad: u32,
    /// The resolved scenario as TOML text, zero-padded.
    pub text: [u8; CONFIG_TEXT_BYTES],
}

impl ConfigFrame {
    /// None when `text` is longer than [`CONFIG_TEXT_BYTES`].
    pub fn new(text: &str, digest: [u8; 32]) -> Option<Self> {
        if text.len() > CONFIG_TEXT_BYTES {
            return None;
        }
        let mut f = Self {
            digest,
            len: text.len() as u32,
            _pad: 0,
            text: [0; CONFIG_TEXT_BYTES],
        };
        f.text[..text.len()].copy_from_slice(text.as_bytes());
        Some(f)
    }

    /// The scenario text ("" when it is not UTF-8 or its length is out of range).
    pub fn text(&self) -> &str {
        let len = (self.len as usize).min(CONFIG_TEXT_BYTES);
        std::str::from_utf8(&self.text[..len]).unwrap_or("")
    }
}
