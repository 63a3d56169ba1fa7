//! Shared vocabulary of the cpsloop roles: scenario configuration and its validation, the
//! controller presets of the paper's section IV, attack-profile specifications, compiled
//! user expressions, the `#[repr(C)]` frames sent between processes, per-step telemetry and the
//! run metrics of `summary.json`. Pure: no I/O besides parsing strings the caller read.
#![warn(missing_docs)]

pub mod error;
pub mod expr;
pub mod frames;
pub mod impact;
pub mod metrics;
pub mod naming;
pub mod preset;
pub mod profile;
pub mod rng;
pub mod scenario;
pub mod telemetry;
pub mod toml_merge;

pub use error::{ConfigError, ConfigErrors};
pub use frames::MAX_ORDER;
