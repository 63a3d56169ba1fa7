//! A second consumer of the joined telemetry beside the trajectory rows: the recording of
//! `--record FILE.mcap` (implemented above the runtime, which links no recording format).
//! The recorder hands it every joined step and the plant's final frame, on the thread that
//! drains the telemetry; an implementation keeps that cheap (copy, batch, write elsewhere).

use cpsloop_common::frames::{AttackerTelemetry, ControllerTelemetry, PlantTelemetry};

/// Receives the telemetry the recorder joined (in step order).
pub trait Tap {
    /// The three roles' telemetry of one step, as joined into a trajectory row.
    fn step(&mut self, p: &PlantTelemetry, a: &AttackerTelemetry, c: &ControllerTelemetry);
    /// The plant's final frame (counters, the last step; not a row).
    fn last(&mut self, p: &PlantTelemetry);
}
