//! The loop's two modes and the roles' default patience.

use serde::Serialize;

/// Lockstep (deterministic, one frame per hop per step) or realtime (wall-clock plant).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Each role waits for the step's frames: deterministic, the trajectory of `sim`.
    Lockstep,
    /// The plant samples on the wall clock every dt; a late frame is a deadline miss.
    Realtime,
}

impl Mode {
    /// The name in `--mode` (`lockstep`, `realtime`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Lockstep => "lockstep",
            Self::Realtime => "realtime",
        }
    }
}

/// Longest wait of any role for one frame or connection when none is given, in seconds.
pub const DEFAULT_TIMEOUT_S: f64 = 10.0;
