//! Joins the three roles' telemetry into trajectory rows, the same join for `sim` (in-memory)
//! and for the launcher of `run` (iceoryx2), and builds the latency histograms from the hop
//! stamps.

use std::collections::VecDeque;

use anyhow::Result;
use cpsloop_common::frames::{
    AttackerTelemetry, ControllerTelemetry, PlantTelemetry, TELEMETRY_DIVERGED, TELEMETRY_LAST,
};
use cpsloop_common::metrics::MetricsAccumulator;
use cpsloop_common::telemetry::TrajectoryRow;
use hdrhistogram::Histogram;

use super::tap::Tap;
use super::SwapTracker;
use crate::summary::{FaultDropped, ForgedFrames, HopsNs, LatencyStats};

/// Latency histograms of the loop and its four hops (ns).
pub struct Latency {
    /// The round trip plant → attacker → controller → attacker → plant.
    pub loop_rt: Histogram<u64>,
    /// The four hops in loop order: plant → attacker, attacker → controller, controller →
    /// attacker, attacker → plant.
    pub hops: [Histogram<u64>; 4],
}

fn hist() -> Histogram<u64> {
    // 1 ns .. 100 s, 3 significant digits: constant, valid bounds.
    Histogram::<u64>::new_with_bounds(1, 100_000_000_000, 3)
        .expect("constant histogram bounds are valid")
}

/// The count, percentiles and maximum of a histogram.
pub fn stats(h: &Histogram<u64>) -> LatencyStats {
    LatencyStats {
        count: h.len(),
        p50: h.value_at_quantile(0.5),
        p90: h.value_at_quantile(0.9),
        p99: h.value_at_quantile(0.99),
        p999: h.value_at_quantile(0.999),
        max: h.max(),
    }
}

impl Latency {
    /// Empty histograms (1 ns to 100 s, 3 significant digits).
    pub fn new() -> Self {
        Self {
            loop_rt: hist(),
            hops: [hist(), hist(), hist(), hist()],
        }
    }

    /// Records one answered sample from the plant's telemetry (skips unstamped ones).
    pub fn record(&mut self, t: &PlantTelemetry) {
        let s = &t.stamps;
        if s.plant_send == 0 || t.plant_recv == 0 || s.controller_send == 0 {
            return;
        }
        let d = |a: u64, b: u64| b.saturating_sub(a).max(1);
        let _ = self.loop_rt.record(d(s.plant_send, t.plant_recv));
        let _ = self.hops[0].record(d(s.plant_send, s.attacker_sensor));
        let _ = self.hops[1].record(d(s.attacker_sensor, s.controller_recv));
        let _ = self.hops[2].record(d(s.controller_send, s.attacker_actuator));
        let _ = self.hops[3].record(d(s.attacker_actuator, t.plant_recv));
    }

    /// The four hops' statistics, as `summary.json` has them.
    pub fn hops_ns(&self) -> HopsNs {
        HopsNs {
            plant_to_attacker: stats(&self.hops[0]),
            attacker_to_controller: stats(&self.hops[1]),
            controller_to_attacker: stats(&self.hops[2]),
            attacker_to_plant: stats(&self.hops[3]),
        }
    }
}

impl Default for Latency {
    fn default() -> Self {
        Self::new()
    }
}

/// Where joined rows go (a row is handed over once, in step order).
pub trait Rows {
    /// Takes the next row.
    fn push(&mut self, row: &TrajectoryRow) -> Result<()>;
}

/// Rows handed to a closure (`sim`'s sink).
pub struct RowFn<F>(pub F);

impl<F: FnMut(&TrajectoryRow) -> Result<()>> Rows for RowFn<F> {
    fn push(&mut self, row: &TrajectoryRow) -> Result<()> {
        (self.0)(row)
    }
}

/// Counters the roles report in their telemetry (cumulative; the last value wins).
#[derive(Debug, Default, Clone, Copy)]
pub struct Counters {
    /// Frames the role refused (it held the last good value instead).
    pub rejected_frames: u64,
    /// Frames that never arrived (gaps in the step numbers).
    pub lost_frames: u64,
    /// Realtime periods whose deadline the role missed.
    pub deadline_misses: u64,
    /// Realtime: actuator frames that reached the plant after their sample's period.
    pub late_frames: u64,
    /// Realtime: commands that reached the attacker after their sample's period.
    pub late_commands: u64,
}

/// Most gaps [`MissingSteps`] lists one by one.
const MAX_LISTED_GAPS: usize = 8;

/// Steps of the loop that have no row in `trajectory.csv`.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct MissingSteps {
    /// How many steps are missing.
    pub steps: u64,
    /// The first few gaps, as inclusive [first, last] step ranges.
    pub ranges: Vec<[u64; 2]>,
}

impl MissingSteps {
    /// Records steps `from..to` (exclusive) as missing; nothing when `to <= from`.
    pub fn add(&mut self, from: u64, to: u64) {
        if to <= from {
            return;
        }
        self.steps += to - from;
        if self.ranges.len() < MAX_LISTED_GAPS {
            self.ranges.push([from, to - 1]);
        }
    }
}

/// The join of plant, attacker and controller telemetry by step.
pub struct Recorder<S> {
    plant: VecDeque<PlantTelemetry>,
    attacker: VecDeque<AttackerTelemetry>,
    controller: VecDeque<ControllerTelemetry>,
    /// The metrics of the recorded rows.
    pub metrics: MetricsAccumulator,
    /// The loop's latency histograms.
    pub latency: Latency,
    sink: S,
    /// Rows handed to the sink.
    pub rows: u64,
    /// The plant's final telemetry frame arrived.
    pub finished: bool,
    /// Rows stopped early (divergence): metrics already say where.
    pub stopped: bool,
    plant_counters: Counters,
    attacker_lost: u64,
    late_commands: u64,
    lost_commands: u64,
    controller_counters: Counters,
    /// Frames the roles' senders dropped on purpose (`--link-fault`), by channel.
    dropped_on_purpose: FaultDropped,
    /// Messages the roles' network receivers dropped as forged, replayed or malformed.
    forged: ForgedFrames,
    /// Steps without a row (some role's telemetry frame of that step was lost).
    pub missing: MissingSteps,
    /// The step of the next row if none is missing.
    next_step: u64,
    /// Steps the plant ran, from its final telemetry frame.
    last_step: Option<u64>,
    /// Attack-profile swaps seen in the recorded rows (`summary.swaps`).
    pub swaps: SwapTracker,
    /// A second consumer of the joined telemetry (a recording), if any.
    tap: Option<Box<dyn Tap>>,
}

impl<S: Rows> Recorder<S> {
    /// A recorder joining into `sink`, feeding every row to `metrics`.
    pub fn new(sink: S, metrics: MetricsAccumulator) -> Self {
        Self {
            plant: VecDeque::new(),
            attacker: VecDeque::new(),
            controller: VecDeque::new(),
            metrics,
            latency: Latency::new(),
            sink,
            rows: 0,
            finished: false,
            stopped: false,
            plant_counters: Counters::default(),
            attacker_lost: 0,
            late_commands: 0,
            lost_commands: 0,
            controller_counters: Counters::default(),
            dropped_on_purpose: FaultDropped::default(),
            forged: ForgedFrames::default(),
            missing: MissingSteps::default(),
            next_step: 0,
            last_step: None,
            swaps: SwapTracker::default(),
            tap: None,
        }
    }

    /// Hands every joined step and the plant's final frame to `tap` as well.
    pub fn set_tap(&mut self, tap: Box<dyn Tap>) {
        self.tap = Some(tap);
    }

    /// Takes the plant's telemetry of one step (a row is joined once all three roles' are in).
    pub fn push_plant(&mut self, t: PlantTelemetry) {
        self.plant_counters = Counters {
            rejected_frames: t.rejected_frames,
            lost_frames: t.lost_frames,
            deadline_misses: t.deadline_misses,
            late_frames: t.late_frames,
            late_commands: 0,
        };
        self.dropped_on_purpose.sensor_true = t.fault_dropped;
        self.forged.actuator = t.forged_frames;
        if t.flags & TELEMETRY_DIVERGED != 0 {
            self.metrics.mark_diverged(t.record.step, t.record.t);
        }
        if t.flags & TELEMETRY_LAST != 0 {
            if let Some(tap) = self.tap.as_mut() {
                tap.last(&t);
            }
            self.finished = true;
            self.last_step = Some(t.record.step);
            return;
        }
        self.latency.record(&t);
        self.plant.push_back(t);
    }

    /// Takes the attacker's telemetry of one step.
    pub fn push_attacker(&mut self, t: AttackerTelemetry) {
        self.attacker_lost = t.lost_frames;
        self.late_commands = t.late_commands;
        self.lost_commands = t.lost_commands;
        self.dropped_on_purpose.sensor_attacked = t.fault_dropped_sensor;
        self.dropped_on_purpose.actuator = t.fault_dropped_actuator;
        self.forged.sensor_true = t.forged_sensor;
        self.forged.command = t.forged_commands;
        self.attacker.push_back(t);
    }

    /// Takes the controller's telemetry of one step.
    pub fn push_controller(&mut self, t: ControllerTelemetry) {
        self.controller_counters.rejected_frames = t.rejected_frames;
        self.controller_counters.lost_frames = t.lost_frames;
        self.dropped_on_purpose.command = t.fault_dropped;
        self.forged.sensor_attacked = t.forged_frames;
        self.controller.push_back(t);
    }

    /// Writes every row whose three parts have arrived.
    pub fn join(&mut self) -> Result<()> {
        while let (Some(p), Some(a), Some(c)) = (
            self.plant.front(),
            self.attacker.front(),
            self.controller.front(),
        ) {
            let step = p.record.step;
            // Drop parts of steps another role has no record of (telemetry gaps).
            let min = step.min(a.record.step).min(c.record.step);
            if p.record.step != min || a.record.step != min || c.record.step != min {
                if p.record.step == min {
                    self.plant.pop_front();
                }
                if a.record.step == min {
                    self.attacker.pop_front();
                }
                if c.record.step == min {
                    self.controller.pop_front();
                }
                continue;
            }
            let parts = self.tap.as_ref().map(|_| (*p, *a, *c));
            let row = TrajectoryRow {
                plant: p.record,
                attack: a.record,
                controller: c.record,
            };
            let profile_name = a.profile_name;
            let sender = (u128::from(a.sender[0]) << 64) | u128::from(a.sender[1]);
            self.plant.pop_front();
            self.attacker.pop_front();
            self.controller.pop_front();
            if self.stopped {
                continue;
            }
            self.missing.add(self.next_step, step);
            self.next_step = step + 1;
            if !self.metrics.record(&row) {
                self.stopped = true;
                continue;
            }
            self.sink.push(&row)?;
            if let (Some(tap), Some((p, a, c))) = (self.tap.as_mut(), parts) {
                tap.step(&p, &a, &c);
            }
            self.rows += 1;
            self.swaps
                .observe(row.plant.step, row.plant.t, row.attack.profile, || {
                    (profile_name.as_str().to_string(), sender)
                });
        }
        Ok(())
    }

    /// The roles' counters, over the whole loop.
    pub fn counters(&self) -> Counters {
        Counters {
            rejected_frames: self.plant_counters.rejected_frames
                + self.controller_counters.rejected_frames,
            // Each receiver's gaps less those of the links before it (the attacker's).
            lost_frames: self.attacker_lost
                + self
                    .controller_counters
                    .lost_frames
                    .saturating_sub(self.attacker_lost)
                + self
                    .plant_counters
                    .lost_frames
                    .saturating_sub(self.attacker_lost),
            deadline_misses: self.plant_counters.deadline_misses,
            late_frames: self.plant_counters.late_frames,
            late_commands: self.late_commands,
        }
    }

    /// The frames each channel's sender dropped on purpose (`--link-fault`), as the roles'
    /// latest telemetry counts them.
    pub fn dropped_on_purpose(&self) -> FaultDropped {
        self.dropped_on_purpose
    }

    /// The messages each channel's receiver dropped as forged, replayed or malformed (a
    /// network transport's), as the roles' latest telemetry counts them.
    pub fn forged(&self) -> ForgedFrames {
        self.forged
    }

    /// The gaps each receiver counted: the plant (samples no actuator frame answered), the
    /// attacker (true-state frames), the controller (attacked-state frames) and the attacker
    /// again (commands).
    pub fn lost_by_receiver(&self) -> [u64; 4] {
        [
            self.plant_counters.lost_frames,
            self.attacker_lost,
            self.controller_counters.lost_frames,
            self.lost_commands,
        ]
    }

    /// Counts the steps after the last row up to the plant's last step as missing. Only for a
    /// loop that ended normally: an interrupted one stops recording wherever it stopped.
    pub fn close_tail(&mut self) {
        if let (Some(last), false) = (self.last_step, self.stopped) {
            self.missing.add(self.next_step, last);
            self.next_step = self.next_step.max(last);
        }
    }

    /// The row sink, the metrics and the latency histograms.
    pub fn finish(self) -> (S, MetricsAccumulator, Latency) {
        (self.sink, self.metrics, self.latency)
    }
}

#[cfg(test)]
mod tests {
    use super::MissingSteps;

    #[test]
    fn missing_steps_count_steps_not_gaps() {
        let mut m = MissingSteps::default();
        m.add(0, 0);
        m.add(5, 4);
        assert_eq!(m, MissingSteps::default());
        m.add(10, 15);
        m.add(20, 21);
        assert_eq!(m.steps, 6);
        assert_eq!(m.ranges, vec![[10, 14], [20, 20]]);
    }

    #[test]
    fn only_the_first_gaps_are_listed() {
        let mut m = MissingSteps::default();
        for k in 0..100 {
            m.add(2 * k, 2 * k + 1);
        }
        assert_eq!(m.steps, 100);
        assert_eq!(m.ranges.len(), super::MAX_LISTED_GAPS);
    }
}
