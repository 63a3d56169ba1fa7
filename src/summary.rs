//! `summary.json`: the fields every run reports, plus what this run was.

use std::path::Path;

use anyhow::Result;
use cpsloop_common::metrics::RunMetrics;
use cpsloop_common::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// Latency statistics of one histogram, in nanoseconds (as `summary.json` and `bench.json`
/// store them).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LatencyStats {
    pub count: u64,
    pub p50: u64,
    pub p90: u64,
    pub p99: u64,
    pub p999: u64,
    pub max: u64,
}

impl LatencyStats {
    /// (label, value in ns) of the percentiles, in drawing order.
    pub fn labelled(&self) -> [(&'static str, u64); 5] {
        [
            ("p50", self.p50),
            ("p90", self.p90),
            ("p99", self.p99),
            ("p99.9", self.p999),
            ("max", self.max),
        ]
    }
}

/// The four hops of the loop.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct HopsNs {
    pub plant_to_attacker: LatencyStats,
    pub attacker_to_controller: LatencyStats,
    pub controller_to_attacker: LatencyStats,
    pub attacker_to_plant: LatencyStats,
}

/// One attacker-profile swap: from `step` (time `t`) on, `profile` was in force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Swap {
    pub step: u64,
    pub t: f64,
    pub profile: String,
    /// The profile's index in trajectory.csv's `profile` column (the one `attack set`
    /// answered with).
    pub index: u32,
    /// The iceoryx2 node id (hex) of the `attack set` client that sent it; null for the
    /// scenario's timeline.
    pub sender: Option<String>,
}

/// One outage of a role (e.g. the attacker restarted in realtime mode).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outage {
    pub role: String,
    /// Wall-clock seconds the role was down.
    pub duration_s: f64,
    /// Plant steps taken without fresh data meanwhile.
    pub steps_without_fresh_data: u64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub mode: String,
    pub scenario: String,
    pub preset: String,
    pub controller: String,
    pub etm: String,
    pub attack: String,
    pub n: usize,
    pub steps: u64,
    pub steps_run: u64,
    pub dt: f64,
    pub seed: u64,
    pub complete: bool,
    pub transmissions: u64,
    pub diverged: bool,
    pub diverged_step: Option<u64>,
    pub diverged_t: Option<f64>,
    pub max_abs_x_last_half: f64,
    pub iae: f64,
    pub ise: f64,
    pub control_effort: f64,
    pub min_inter_event_s: Option<f64>,
    pub mean_inter_event_s: Option<f64>,
    pub lost_frames: u64,
    /// Steps of a multi-process run without a row in trajectory.csv (telemetry lost).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing_steps: Option<u64>,
    /// The first gaps among them, as inclusive [first, last] step ranges.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub missing_ranges: Vec<[u64; 2]>,
    pub rejected_frames: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deadline_misses: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub latency_ns: Option<LatencyStats>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hops_ns: Option<HopsNs>,
    pub trajectory_sha256: String,
    pub wall_s: f64,
    /// Attacker-profile swaps (empty when the profile never changed).
    pub swaps: Vec<Swap>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub outages: Vec<Outage>,
    /// Wait strategy and loop id of a multi-process run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wait: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loop_id: Option<String>,
    /// Why the run is incomplete (absent when complete).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

impl Summary {
    /// The parts every mode shares.
    pub fn new(mode: &str, s: &Scenario, m: &RunMetrics) -> Self {
        Self {
            mode: mode.into(),
            scenario: s.name.clone(),
            preset: s.controller.preset.clone(),
            controller: s.controller.kind.name().into(),
            etm: s.etm.name().into(),
            attack: s.attack.clone(),
            n: s.plant.order,
            steps: s.steps,
            steps_run: m.steps_run,
            dt: s.dt,
            seed: s.seed,
            complete: true,
            transmissions: m.transmissions,
            diverged: m.diverged,
            diverged_step: m.diverged_step,
            diverged_t: m.diverged_t,
            max_abs_x_last_half: m.max_abs_x_last_half,
            iae: m.iae,
            ise: m.ise,
            control_effort: m.control_effort,
            min_inter_event_s: m.min_inter_event_s,
            mean_inter_event_s: m.mean_inter_event_s,
            lost_frames: 0,
            missing_steps: None,
            missing_ranges: Vec::new(),
            rejected_frames: 0,
            deadline_misses: None,
            latency_ns: None,
            hops_ns: None,
            trajectory_sha256: String::new(),
            wall_s: 0.0,
            swaps: Vec::new(),
            outages: Vec::new(),
            wait: None,
            loop_id: None,
            failure: None,
        }
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        let json = serde_json::to_string_pretty(self)?;
        crate::output::write_atomic(&dir.join("summary.json"), format!("{json}\n").as_bytes())
    }

    /// A short human summary.
    pub fn human(&self) -> String {
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4} s"));
        let mut s = format!(
            "{} | {} preset={} controller={} etm={} attack={} | n={} steps={}/{} dt={} s\n",
            self.mode,
            self.scenario,
            self.preset,
            self.controller,
            self.etm,
            self.attack,
            self.n,
            self.steps_run,
            self.steps,
            self.dt
        );
        s += &format!(
            "  diverged={}{}  max|x| (t ≥ T/2) = {:.5}  IAE={:.4}  ISE={:.5}  effort={:.2}\n",
            self.diverged,
            self.diverged_t
                .map_or(String::new(), |t| format!(" at t={t:.3} s")),
            self.max_abs_x_last_half,
            self.iae,
            self.ise,
            self.control_effort
        );
        s += &format!(
            "  transmissions={} of {} ({:.2} %)  inter-event min={} mean={}  rejected={} lost={}\n",
            self.transmissions,
            self.steps_run,
            100.0 * self.transmissions as f64 / self.steps_run.max(1) as f64,
            opt(self.min_inter_event_s),
            opt(self.mean_inter_event_s),
            self.rejected_frames,
            self.lost_frames
        );
        s += &self.missing_line();
        if let Some(l) = &self.latency_ns {
            s += &latency_table(l, self.hops_ns.as_ref());
        }
        s += &format!("  wall {:.3} s", self.wall_s);
        if let Some(f) = &self.failure {
            s += &format!("\n  INCOMPLETE: {f}");
        }
        s
    }
}

impl Summary {
    /// "missing N rows …" with the first gaps, or nothing when no step lacks its row.
    fn missing_line(&self) -> String {
        let Some(n) = self.missing_steps.filter(|&n| n > 0) else {
            return String::new();
        };
        let ranges: Vec<String> = self
            .missing_ranges
            .iter()
            .map(|[a, b]| {
                if a == b {
                    format!("{a}")
                } else {
                    format!("{a}-{b}")
                }
            })
            .collect();
        let listed: u64 = self.missing_ranges.iter().map(|[a, b]| b - a + 1).sum();
        let more = if listed < n { ", ..." } else { "" };
        format!(
            "  MISSING {n} rows: steps {}{more} have no row in trajectory.csv (telemetry lost)\n",
            ranges.join(", ")
        )
    }
}

/// The latency table of the human summary (µs).
pub fn latency_table(loop_ns: &LatencyStats, hops: Option<&HopsNs>) -> String {
    let row = |name: &str, l: &LatencyStats| {
        let us = |v: u64| v as f64 / 1000.0;
        format!(
            "  {name:<24} {:>8} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>9.1}\n",
            l.count,
            us(l.p50),
            us(l.p90),
            us(l.p99),
            us(l.p999),
            us(l.max)
        )
    };
    let mut s = format!(
        "  {:<24} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9}\n",
        "latency (µs)", "count", "p50", "p90", "p99", "p99.9", "max"
    );
    s += &row("loop round trip", loop_ns);
    if let Some(h) = hops {
        s += &row("plant → attacker", &h.plant_to_attacker);
        s += &row("attacker → controller", &h.attacker_to_controller);
        s += &row("controller → attacker", &h.controller_to_attacker);
        s += &row("attacker → plant", &h.attacker_to_plant);
    }
    s
}
