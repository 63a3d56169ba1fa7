//! What a floor measures: the plant's telemetry channel in the floor is a sink in the plant's
//! own process that records each answered sample into the same histograms the launcher's
//! recorder keeps for the real loop (round trip and the four hops, from the frames' hop
//! stamps), instead of publishing it to another process.

use std::cell::RefCell;

use anyhow::Result;
use cpsloop_common::frames::{PlantTelemetry, TELEMETRY_LAST};
use cpsloop_runtime::recorder::{stats, Latency};
use cpsloop_runtime::transport::FrameTx;

use crate::report::{Hops, Stats};

/// The plant's telemetry channel of a floor: records the latency of every answered sample.
/// The final frame of a run (`TELEMETRY_LAST`, which repeats the last step's stamps) is not a
/// sample and is left out.
#[derive(Default)]
pub(crate) struct LatencySink {
    latency: RefCell<Latency>,
}

impl LatencySink {
    /// What the sink recorded, with the wall time of the stepping loop.
    pub(crate) fn outcome(&self, wall_s: f64) -> PlantOutcome {
        PlantOutcome::of(&self.latency.borrow(), wall_s)
    }
}

impl FrameTx<PlantTelemetry> for LatencySink {
    fn send(&self, t: &PlantTelemetry) -> Result<()> {
        if t.flags & TELEMETRY_LAST == 0 {
            self.latency.borrow_mut().record(t);
        }
        Ok(())
    }
}

/// What the plant of a floor measured.
#[derive(Debug, Clone)]
pub(crate) struct PlantOutcome {
    /// Round trip plant → plant over every step.
    pub(crate) latency: Stats,
    /// The four hops over every step.
    pub(crate) hops: Hops,
    /// Wall time of the stepping loop (step 0 sent to the last answer), seconds.
    pub(crate) wall_s: f64,
}

impl PlantOutcome {
    /// The statistics of the plant's histograms, with the wall time of its stepping loop.
    pub(crate) fn of(latency: &Latency, wall_s: f64) -> Self {
        Self {
            latency: stats(&latency.loop_rt),
            hops: latency.hops_ns(),
            wall_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_common::frames::HopStamps;

    #[test]
    fn the_sink_records_answered_samples_and_skips_the_final_frame() {
        let sink = LatencySink::default();
        let answered = PlantTelemetry {
            stamps: HopStamps {
                plant_send: 100,
                attacker_sensor: 200,
                controller_recv: 300,
                controller_send: 400,
                attacker_actuator: 500,
            },
            plant_recv: 600,
            ..Default::default()
        };
        sink.send(&answered).expect("a sample");
        let last = PlantTelemetry {
            flags: TELEMETRY_LAST,
            ..answered
        };
        sink.send(&last).expect("the final frame");
        let o = sink.outcome(1.0);
        assert_eq!(o.latency.count, 1);
        assert_eq!(o.hops.attacker_to_plant.count, 1);
    }
}
