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
/// With [`FLAG_STOP`] before the last step: the run diverged.
pub const FLAG_STOP_DIVERGED: u32 = 2;
/// With [`FLAG_STOP`] before the last step: the plant failed (its process reports why).
pub const FLAG_STOP_FAILED: u32 = 4;
/// With [`FLAG_STOP`] before the last step: the plant was asked to terminate.
pub const FLAG_STOP_INTERRUPTED: u32 = 8;

/// Telemetry of the plant: its record plus what only the plant knows of the loop.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::PlantTelemetry.v3")
)]
pub struct PlantTelemetry {
    pub record: crate::telemetry::PlantRecord,
    /// Stamps of the actuator frame that answered this step, and its arrival time.
    pub stamps: HopStamps,
    pub plant_recv: u64,
    /// Cumulative counters of the plant process. Realtime: `lost_frames` samples of which no
    /// actuator frame ever came (a later sample's did), `deadline_misses` sample periods that
    /// ended without one, `late_frames` actuator frames that came after their sample's period.
    pub rejected_frames: u64,
    pub lost_frames: u64,
    pub deadline_misses: u64,
    pub late_frames: u64,
    /// Cumulative: true-state frames the plant's sender dropped on purpose (`--link-fault`).
    pub fault_dropped: u64,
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
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::AttackerTelemetry.v3")
)]
pub struct AttackerTelemetry {
    /// The step's record; its v and ϱ_u are those of the step's last actuator frame.
    pub record: crate::telemetry::AttackRecord,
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
    pub forward_count: u32,
    pub _pad: u32,
    /// Cumulative, realtime: commands that reached the attacker after their sample's period
    /// (they become the held command, never an ETM event of their own sample).
    pub late_commands: u64,
    /// Cumulative: commands that never reached the attacker (gaps in their `number`).
    pub lost_commands: u64,
    /// Cumulative: attacked-state and actuator frames its senders dropped on purpose
    /// (`--link-fault`).
    pub fault_dropped_sensor: u64,
    pub fault_dropped_actuator: u64,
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
    pub seq: u64,
    pub v: f64,
    pub rho_u: f64,
    /// CLOCK_MONOTONIC ns the command it carries arrived from the controller (0 for the held
    /// command forwarded at a realtime sample).
    pub command_recv: u64,
    /// CLOCK_MONOTONIC ns it was sent (its `stamps.attacker_actuator`).
    pub sent: u64,
    /// The frame's flags: [`ACTUATOR_EVENT`], [`ACTUATOR_DROPPED`].
    pub flags: u32,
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

/// Longest profile name a frame carries, in bytes.
pub const NAME_BYTES: usize = 64;

/// A short UTF-8 text in a fixed buffer (zero-padded).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::NameBytes.v1")
)]
pub struct NameBytes {
    pub bytes: [u8; NAME_BYTES],
}

impl Default for NameBytes {
    fn default() -> Self {
        Self {
            bytes: [0; NAME_BYTES],
        }
    }
}

impl NameBytes {
    /// `name` cut to the longest prefix of whole characters that fits.
    pub fn new(name: &str) -> Self {
        let mut out = Self::default();
        let len = fit(name, NAME_BYTES);
        out.bytes[..len].copy_from_slice(&name.as_bytes()[..len]);
        out
    }

    pub fn as_str(&self) -> &str {
        let len = self
            .bytes
            .iter()
            .position(|b| *b == 0)
            .unwrap_or(NAME_BYTES);
        std::str::from_utf8(&self.bytes[..len]).unwrap_or("")
    }
}

/// Longest prefix of `s` of at most `max` bytes that ends on a character boundary.
fn fit(s: &str, max: usize) -> usize {
    let mut len = s.len().min(max);
    while !s.is_char_boundary(len) {
        len -= 1;
    }
    len
}

/// Largest profile text a hot-swap request carries, in bytes.
pub const PROFILE_TEXT_BYTES: usize = 16384;
/// Length of a run token in a frame (ASCII hex digits).
pub const TOKEN_BYTES: usize = 32;
/// Largest answer text of a hot-swap response, in bytes.
pub const SWAP_MESSAGE_BYTES: usize = 1024;

/// When a requested swap takes effect: [`SWAP_AT_NEXT`] (the next step the attacker
/// processes), [`SWAP_AT_STEP`] (`at_step`), [`SWAP_AT_TIME`] (first step with t ≥ `at_t`).
pub const SWAP_AT_NEXT: u32 = 0;
pub const SWAP_AT_STEP: u32 = 1;
pub const SWAP_AT_TIME: u32 = 2;
/// Not a swap: asks for the profile in force and the pending swaps (`cpsloop attack status`).
pub const SWAP_STATUS: u32 = 3;

/// Hot-swap request (`cpsloop attack set` → attacker): the profile's TOML text itself, so the
/// attacker validates exactly what the client read.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::ProfileRequest.v1")
)]
pub struct ProfileRequest {
    pub at_step: u64,
    pub at_t: f64,
    pub at_kind: u32,
    pub len: u32,
    /// The run's token (see the README's "Security model"): a request without it is refused.
    pub token: [u8; TOKEN_BYTES],
    pub text: [u8; PROFILE_TEXT_BYTES],
}

impl ProfileRequest {
    /// None when `text` is longer than [`PROFILE_TEXT_BYTES`].
    pub fn new(
        text: &str,
        at_kind: u32,
        at_step: u64,
        at_t: f64,
        token: [u8; TOKEN_BYTES],
    ) -> Option<Self> {
        if text.len() > PROFILE_TEXT_BYTES {
            return None;
        }
        let mut r = Self {
            at_step,
            at_t,
            at_kind,
            len: text.len() as u32,
            token,
            text: [0; PROFILE_TEXT_BYTES],
        };
        r.text[..text.len()].copy_from_slice(text.as_bytes());
        Some(r)
    }

    /// The profile text (an error when it is not UTF-8 or its length is out of range).
    pub fn text(&self) -> Result<&str, std::str::Utf8Error> {
        let len = (self.len as usize).min(PROFILE_TEXT_BYTES);
        std::str::from_utf8(&self.text[..len])
    }
}

/// Hot-swap answer (attacker → client).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::ProfileResponse.v1")
)]
pub struct ProfileResponse {
    /// The step from which the new profile is in force (when accepted).
    pub step: u64,
    /// Its time t = step · dt.
    pub t: f64,
    /// 1 accepted, 0 refused (then `message` says why).
    pub accepted: u32,
    /// Index the profile has in the trajectory's `profile` column (fixed when accepted).
    pub index: u32,
    pub len: u32,
    /// Index of the swap pending at the same step that this one replaced (0: none; the launch
    /// profile, index 0, is never pending).
    pub replaced: u32,
    /// Name of the profile it replaced.
    pub replaced_name: NameBytes,
    pub message: [u8; SWAP_MESSAGE_BYTES],
}

impl ProfileResponse {
    pub fn new(accepted: bool, step: u64, t: f64, index: u32, message: &str) -> Self {
        let len = fit(message, SWAP_MESSAGE_BYTES);
        let mut r = Self {
            step,
            t,
            accepted: accepted as u32,
            index,
            len: len as u32,
            replaced: 0,
            replaced_name: NameBytes::default(),
            message: [0; SWAP_MESSAGE_BYTES],
        };
        r.message[..len].copy_from_slice(&message.as_bytes()[..len]);
        r
    }

    pub fn message(&self) -> &str {
        let len = (self.len as usize).min(SWAP_MESSAGE_BYTES);
        std::str::from_utf8(&self.message[..len]).unwrap_or("(not UTF-8)")
    }
}

/// Telemetry of the controller.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::ControllerTelemetry.v3")
)]
pub struct ControllerTelemetry {
    pub record: crate::telemetry::ControllerRecord,
    pub rejected_frames: u64,
    pub lost_frames: u64,
    /// CLOCK_MONOTONIC ns the attacked-state frame of the step arrived (0 = not stamped).
    pub recv: u64,
    /// CLOCK_MONOTONIC ns its command was sent (0: none was, a realtime step without an ETM
    /// event).
    pub sent: u64,
    /// Cumulative: commands its sender dropped on purpose (`--link-fault`).
    pub fault_dropped: u64,
}

/// Command channel frame: controller → attacker.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::CommandFrame.v2")
)]
pub struct CommandFrame {
    pub seq: u64,
    pub step: u64,
    /// The command v in force.
    pub v: f64,
    /// 1 when this frame carries a fresh ETM event.
    pub event: u32,
    /// How many commands the controller sent before this one (wrapping): in realtime it
    /// sends only on ETM events, so a gap here is how the attacker sees a lost command.
    pub number: u32,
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

/// Largest resolved scenario a configuration frame carries, in bytes.
pub const CONFIG_TEXT_BYTES: usize = 65536;

/// A role's resolved scenario (TOML) and its sha256, which the roles of a loop exchange
/// before step 0 and compare.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend))]
pub struct ConfigFrame {
    pub digest: [u8; 32],
    pub len: u32,
    pub _pad: u32,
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

/// Telemetry frames per batch in lockstep: a role sends its telemetry once every this many
/// steps (and at its end), so the loop's critical path pays for one send in sixteen steps.
/// Realtime sends every frame at once (a batch of 1): its steps are far apart, and the
/// launcher watches the roles' telemetry to see that they are alive.
pub const TELEMETRY_BATCH: usize = 16;

/// A batch of telemetry frames: the first `len` of `items` are valid.
pub trait TelemetryBatch: Copy + Default {
    type Item: Copy;
    /// The valid frames.
    fn items(&self) -> &[Self::Item];
    /// Appends `item`; true when the batch is now full.
    fn push(&mut self, item: Self::Item) -> bool;
    fn clear(&mut self);
    fn is_empty(&self) -> bool {
        self.items().is_empty()
    }
}

macro_rules! telemetry_batch {
    ($(#[$meta:meta])* $name:ident of $item:ty, $type_name:literal) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name($type_name))]
        pub struct $name {
            pub len: u32,
            pub _pad: u32,
            pub items: [$item; TELEMETRY_BATCH],
        }

        impl Default for $name {
            fn default() -> Self {
                Self {
                    len: 0,
                    _pad: 0,
                    items: [<$item>::default(); TELEMETRY_BATCH],
                }
            }
        }

        impl TelemetryBatch for $name {
            type Item = $item;

            fn items(&self) -> &[$item] {
                &self.items[..(self.len as usize).min(TELEMETRY_BATCH)]
            }

            fn push(&mut self, item: $item) -> bool {
                let i = (self.len as usize).min(TELEMETRY_BATCH - 1);
                self.items[i] = item;
                self.len = (i + 1) as u32;
                i + 1 == TELEMETRY_BATCH
            }

            fn clear(&mut self) {
                self.len = 0;
            }
        }
    };
}

telemetry_batch!(
    /// The plant's telemetry frames of up to [`TELEMETRY_BATCH`] steps.
    PlantTelemetryBatch of PlantTelemetry,
    "cpsloop::PlantTelemetryBatch.v3"
);
telemetry_batch!(
    /// The attacker's telemetry frames of up to [`TELEMETRY_BATCH`] steps.
    AttackerTelemetryBatch of AttackerTelemetry,
    "cpsloop::AttackerTelemetryBatch.v3"
);
telemetry_batch!(
    /// The controller's telemetry frames of up to [`TELEMETRY_BATCH`] steps.
    ControllerTelemetryBatch of ControllerTelemetry,
    "cpsloop::ControllerTelemetryBatch.v3"
);
