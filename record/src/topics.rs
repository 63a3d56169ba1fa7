//! The channels (MCAP topics) of a recording.

pub const SENSOR_TRUE: &str = "/sensor/true";
pub const SENSOR_ATTACKED: &str = "/sensor/attacked";
pub const COMMAND: &str = "/command";
pub const ACTUATOR: &str = "/actuator";
pub const TELEMETRY_PLANT: &str = "/telemetry/plant";
pub const TELEMETRY_ATTACKER: &str = "/telemetry/attacker";
pub const TELEMETRY_CONTROLLER: &str = "/telemetry/controller";
pub const PROFILE: &str = "/profile";
pub const LATENCY: &str = "/latency";

/// Every topic, in the order their channels are written.
pub const ALL: [&str; 9] = [
    SENSOR_TRUE,
    SENSOR_ATTACKED,
    COMMAND,
    ACTUATOR,
    TELEMETRY_PLANT,
    TELEMETRY_ATTACKER,
    TELEMETRY_CONTROLLER,
    PROFILE,
    LATENCY,
];

/// Metadata record of the run (mode, version, git commit, …).
pub const META_RUN: &str = "cpsloop.run";
/// Metadata record of the resolved scenario (`scenario.toml` and, for a profile file,
/// `attack.toml`, as `sim` and `run` write them).
pub const META_SCENARIO: &str = "cpsloop.scenario";
/// Metadata record of the run's summary (`summary.json`), written when the run ended.
pub const META_SUMMARY: &str = "cpsloop.summary";
