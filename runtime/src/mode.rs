//! The loop's two modes and the roles' default patience.

use serde::Serialize;

/// Lockstep (deterministic, one frame per hop per step) or realtime (wall-clock plant).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    Lockstep,
    Realtime,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Self::Lockstep => "lockstep",
            Self::Realtime => "realtime",
        }
    }
}

/// Longest wait of any role for one frame or connection when none is given, in seconds.
pub const DEFAULT_TIMEOUT_S: f64 = 10.0;
