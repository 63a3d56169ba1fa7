//! The loop's runtime, free of any command-line types: the roles ([`role`]), the runner that
//! drives them over a transport ([`runner`], [`transport`]), and the telemetry join
//! ([`recorder`]) shared by `sim` and the launcher.

pub mod recorder;
pub mod role;
pub mod runner;
pub mod transport;

use serde::Serialize;

/// Lockstep (deterministic, one frame per hop per step) or realtime (wall-clock plant).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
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
