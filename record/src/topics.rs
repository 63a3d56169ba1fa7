//! The channels (MCAP topics) of a recording.

/// The true state x, plant → attacker.
pub const SENSOR_TRUE: &str = "/sensor/true";
/// The attacked state x̌, attacker → controller.
pub const SENSOR_ATTACKED: &str = "/sensor/attacked";
/// The command v, controller → attacker.
pub const COMMAND: &str = "/command";
/// The command and injection ϱ_u as forwarded, attacker → plant.
pub const ACTUATOR: &str = "/actuator";
/// The plant's telemetry.
pub const TELEMETRY_PLANT: &str = "/telemetry/plant";
/// The attacker's telemetry.
pub const TELEMETRY_ATTACKER: &str = "/telemetry/attacker";
/// The controller's telemetry.
pub const TELEMETRY_CONTROLLER: &str = "/telemetry/controller";
/// A profile coming into force (the launch profile, then each swap), with its text.
pub const PROFILE: &str = "/profile";
/// The latency of each step, hop by hop.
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
