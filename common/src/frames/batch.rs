//! Telemetry sent in batches: in lockstep a role sends its telemetry frames of several steps at
//! once.

#[cfg(feature = "ipc")]
use iceoryx2_bb_derive_macros::ZeroCopySend;
#[cfg(feature = "ipc")]
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

use super::{AttackerTelemetry, ControllerTelemetry, PlantTelemetry};

/// Telemetry frames per batch in lockstep: a role sends its telemetry once every this many
/// steps (and at its end), so the loop's critical path pays for one send in sixteen steps.
/// Realtime sends every frame at once (a batch of 1): its steps are far apart, and the
/// launcher watches the roles' telemetry to see that they are alive.
pub const TELEMETRY_BATCH: usize = 16;

/// A batch of telemetry frames: the first `len` of `items` are valid.
pub trait TelemetryBatch: Copy + Default {
    /// One frame of the batch.
    type Item: Copy;
    /// The valid frames.
    fn items(&self) -> &[Self::Item];
    /// Appends `item`; true when the batch is now full.
    fn push(&mut self, item: Self::Item) -> bool;
    /// Empties the batch.
    fn clear(&mut self);
    /// True when the batch holds no frame.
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
            /// How many entries of `items` are valid.
            pub len: u32,
            /// Padding (zero).
            pub _pad: u32,
            /// The frames; the first `len` are valid.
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
    "cpsloop::PlantTelemetryBatch.v4"
);
telemetry_batch!(
    /// The attacker's telemetry frames of up to [`TELEMETRY_BATCH`] steps.
    AttackerTelemetryBatch of AttackerTelemetry,
    "cpsloop::AttackerTelemetryBatch.v4"
);
telemetry_batch!(
    /// The controller's telemetry frames of up to [`TELEMETRY_BATCH`] steps.
    ControllerTelemetryBatch of ControllerTelemetry,
    "cpsloop::ControllerTelemetryBatch.v4"
);
