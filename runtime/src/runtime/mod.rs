//! The loop's runtime, free of any command-line types: the roles ([`role`]), the runner that
//! drives them over a transport ([`runner`], [`transport`]), and the telemetry join
//! ([`recorder`]) shared by `sim` and the launcher.

mod loaded;
pub mod recorder;
pub mod role;
pub mod runner;
mod swaps;
pub mod tap;
pub mod transport;

use serde::Serialize;

pub use loaded::Loaded;
pub use swaps::SwapTracker;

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

/// The three roles of a loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoleName {
    Plant,
    Attacker,
    Controller,
}

impl RoleName {
    /// In the order the launcher starts them (the plant last: the loop starts with it).
    pub const ALL: [RoleName; 3] = [Self::Controller, Self::Attacker, Self::Plant];

    pub fn name(self) -> &'static str {
        match self {
            Self::Plant => "plant",
            Self::Attacker => "attacker",
            Self::Controller => "controller",
        }
    }
}

impl std::str::FromStr for RoleName {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "plant" => Ok(Self::Plant),
            "attacker" => Ok(Self::Attacker),
            "controller" => Ok(Self::Controller),
            other => Err(format!(
                "unknown role {other:?}: plant, attacker or controller"
            )),
        }
    }
}
