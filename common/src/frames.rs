//! The plain-data frames the roles exchange over iceoryx2 (`#[repr(C)]`, no pointers, no Drop).
//! Each carries a sequence number (= step in lockstep) and CLOCK_MONOTONIC stamps of each hop.

#[cfg(feature = "ipc")]
use iceoryx2_bb_derive_macros::ZeroCopySend;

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
    pub x: [f64; MAX_ORDER],
    pub stamps: HopStamps,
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
    pub event: u32,
    pub _pad: u32,
    pub stamps: HopStamps,
}

/// True when every value a frame would carry is finite (never publish NaN or ±inf).
pub fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}
