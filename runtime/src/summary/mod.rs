//! `summary.json`: the fields every run reports, plus what this run was. One type for the
//! writers (`sim`, `run`) and the readers (`report`).

mod human;
mod incomplete;
mod labels;

use std::path::Path;

use anyhow::{Context, Result};
use cpsloop_common::metrics::RunMetrics;
use cpsloop_common::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// Latency statistics of one histogram, in nanoseconds (as `summary.json` and `bench.json`
/// store them).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LatencyStats {
    /// Samples in the histogram.
    pub count: u64,
    /// Median.
    pub p50: u64,
    /// 90th percentile.
    pub p90: u64,
    /// 99th percentile.
    pub p99: u64,
    /// 99.9th percentile.
    pub p999: u64,
    /// Largest sample.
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
    /// The plant publishes the true state until the attacker forwards the attacked state.
    pub plant_to_attacker: LatencyStats,
    /// The attacker forwards the attacked state until the controller receives it.
    pub attacker_to_controller: LatencyStats,
    /// The controller publishes its command until the attacker forwards it to the plant.
    pub controller_to_attacker: LatencyStats,
    /// The attacker forwards the actuator frame until the plant receives it.
    pub attacker_to_plant: LatencyStats,
}

/// One attacker-profile swap: from `step` (time `t`) on, `profile` was in force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Swap {
    /// The first step the profile was in force.
    pub step: u64,
    /// That step's time, in seconds.
    pub t: f64,
    /// The profile's name.
    pub profile: String,
    /// The profile's index in trajectory.csv's `profile` column (the one `attack set`
    /// answered with).
    #[serde(default)]
    pub index: u32,
    /// The iceoryx2 node id (hex) of the `attack set` client that sent it; null for the
    /// scenario's timeline.
    #[serde(default)]
    pub sender: Option<String>,
}

/// One outage of a role (e.g. the attacker restarted in realtime mode).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outage {
    /// The role that was down (`plant`, `attacker` or `controller`).
    pub role: String,
    /// Wall-clock seconds the role was down.
    pub duration_s: f64,
    /// Plant steps taken without fresh data meanwhile.
    pub steps_without_fresh_data: u64,
}

/// A count of data frames on each of the loop's four channels (summary.json's keys are the
/// channels' names).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ByChannel {
    /// `sensor/true`: true-state frames, plant to attacker.
    #[serde(rename = "sensor/true")]
    pub sensor_true: u64,
    /// `sensor/attacked`: attacked-state frames, attacker to controller.
    #[serde(rename = "sensor/attacked")]
    pub sensor_attacked: u64,
    /// `actuator`: actuator frames, attacker to plant.
    pub actuator: u64,
    /// `command`: commands, controller to attacker.
    pub command: u64,
}

/// Realtime: the data frames each link lost, as its receiver sees them (a gap in the sequence
/// numbers). A receiver also misses what was lost before its link (a sample lost on
/// sensor/true never reaches the controller, nor is it answered), so each count is the
/// receiver's gaps less those upstream: `sensor/true` the true-state frames the attacker never
/// got, `sensor/attacked` the attacked-state frames the controller never got of samples the
/// attacker had, `actuator` the samples the attacker had that no actuator frame ever answered
/// at the plant, `command` the commands (realtime: ETM events) the attacker never got, by the
/// gaps in the count each carries (the controller sends only ETM events in realtime).
pub type LostFrames = ByChannel;

/// `--link-fault`: the data frames each channel's sender dropped on purpose (frames it was
/// asked to lose; [`LostFrames`] is what the receivers then missed: fewer on `actuator`,
/// where a held command and an ETM event may answer the same sample).
pub type FaultDropped = ByChannel;

/// Network transports: the messages each channel's receiver dropped, never applied, because
/// they were not genuine new frames of the loop: a tag that does not verify (forged, or
/// sealed with another key), a wire sequence number not newer than the last accepted
/// (replayed), or the wrong length.
pub type ForgedFrames = ByChannel;

impl ByChannel {
    /// The lost frames from the gaps the plant, the attacker (true-state frames, then
    /// commands) and the controller counted.
    pub fn from_gaps(plant: u64, attacker: u64, controller: u64, commands: u64) -> LostFrames {
        Self {
            sensor_true: attacker,
            sensor_attacked: controller.saturating_sub(attacker),
            actuator: plant.saturating_sub(attacker),
            command: commands,
        }
    }

    /// The frames of all four channels.
    pub(crate) fn total(&self) -> u64 {
        self.sensor_true + self.sensor_attacked + self.actuator + self.command
    }
}

/// How the gain-matched baseline got its gains c^b (docs/EQUATIONS.md, "Fair baseline"):
/// summary.json's `gain_match`, present for `controller = "baseline"` only.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GainMatchSummary {
    /// `nominal`, `per-start`, or `given` (the scenario's own `params.baseline.c`).
    pub rule: String,
    /// The reference run's x(0) (absent for `given`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x0: Option<Vec<f64>>,
    /// `unattacked`, `attacked` or `unmatched` (absent for `given`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    /// Φ*: Φ in force at the reference run's last sample, before its update.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi_star: Option<Vec<f64>>,
    /// The gains c^b the baseline ran with.
    pub c: Vec<f64>,
}

impl GainMatchSummary {
    /// One line: the rule, the gains and where they came from (under `per-start`, the gains of
    /// the scenario's own x(0); an ensemble matches again for each start).
    pub fn describe(&self) -> String {
        let list = |v: &[f64]| {
            let items: Vec<String> = v.iter().map(|x| format!("{x:.6}")).collect();
            format!("[{}]", items.join(", "))
        };
        let mut s = format!("{}: c^b = {}", self.rule, list(&self.c));
        if let (Some(x0), Some(r)) = (&self.x0, &self.reference) {
            s += &format!(" from x(0) = {} ({r}", list(x0));
            if let Some(phi) = &self.phi_star {
                s += &format!(", Φ* = {}", list(phi));
            }
            s += ")";
        }
        if self.rule == "per-start" {
            s += "; matched again from every start of an ensemble";
        }
        s
    }

    /// The record of scenario `s` (None unless it runs the gain-matched baseline).
    pub fn of(s: &Scenario) -> Option<Self> {
        let c = &s.controller;
        if c.kind != cpsloop_common::scenario::ControllerKind::Baseline {
            return None;
        }
        let gm = &c.gain_match;
        let gains = c
            .params
            .baseline
            .c
            .clone()
            .unwrap_or_else(|| c.params.c.clone());
        let Some(reference) = gm.reference else {
            return Some(Self {
                rule: "given".into(),
                c: gains,
                ..Self::default()
            });
        };
        Some(Self {
            rule: gm.rule.name().into(),
            x0: gm.x0.clone(),
            reference: Some(reference.name().into()),
            phi_star: gm.phi_star.clone(),
            c: gains,
        })
    }
}

/// `summary.json`. Reading tolerates absent keys (older files, `sim` summaries without the
/// multi-process fields): they take their defaults.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Summary {
    /// `sim`, or the `--mode` of a multi-process run (`lockstep`, `realtime`).
    pub mode: String,
    /// The scenario's name.
    pub scenario: String,
    /// The controller preset's name.
    pub preset: String,
    /// The controller's kind (`paper`, `baseline`, `baseline-tuned`, `signed`).
    pub controller: String,
    /// The event-trigger strategy (`switching`, `relative`, `fixed`, `time`, `time-regime`).
    pub etm: String,
    /// The attack profile's name (the launch profile).
    pub attack: String,
    /// The plant's order (the length of x).
    pub n: usize,
    /// Sample steps the scenario asked for.
    pub steps: u64,
    /// Sample period in seconds.
    pub dt: f64,
    /// The scenario's seed.
    pub seed: u64,
    /// The gain-matched baseline's rule and gains (absent for every other controller).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain_match: Option<GainMatchSummary>,
    /// True when the run went to its end (else `failure` says why).
    pub complete: bool,
    /// The run's metrics, at the top level of the JSON object.
    #[serde(flatten)]
    pub metrics: RunMetrics,
    /// Frames that never arrived (realtime: the sum of `lost_by_channel`; lockstep, which
    /// loses no data frame: steps whose telemetry was lost).
    pub lost_frames: u64,
    /// Realtime: the lost data frames by channel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lost_by_channel: Option<LostFrames>,
    /// With `--link-fault`: the frames its fault layer dropped on purpose, by channel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault_dropped: Option<FaultDropped>,
    /// With a channel on a network transport: the messages its receiver dropped as forged,
    /// replayed or malformed, by channel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forged_frames: Option<ForgedFrames>,
    /// Steps of a multi-process run without a row in trajectory.csv (telemetry lost).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing_steps: Option<u64>,
    /// The first gaps among them, as inclusive [first, last] step ranges.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub missing_ranges: Vec<[u64; 2]>,
    /// Frames the plant (actuator) and the controller (attacked state) refused as
    /// non-finite or out of bounds.
    pub rejected_frames: u64,
    /// Realtime: sample periods that ended before any actuator frame answering the sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deadline_misses: Option<u64>,
    /// Realtime: actuator frames that reached the plant after their sample's period (the
    /// plant had held its command; they are discarded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub late_frames: Option<u64>,
    /// Realtime: ETM commands that reached the attacker after their sample's period (it
    /// folded them into the held command).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub late_commands: Option<u64>,
    /// The loop's round trip (plant send to the arrival of the answering actuator frame).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub latency_ns: Option<LatencyStats>,
    /// The round trip's four hops.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hops_ns: Option<HopsNs>,
    /// Which samples the latency histograms count (they hold a sample only for a step the
    /// controller answered).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub latency_covers: Option<String>,
    /// SHA-256 of trajectory.csv as written (None: `--no-trajectory`).
    pub trajectory_sha256: Option<String>,
    /// Every this many steps a row was written to trajectory.csv (1: every step).
    #[serde(skip_serializing_if = "is_one")]
    pub decimate: u64,
    /// Wall-clock seconds the run took.
    pub wall_s: f64,
    /// Attacker-profile swaps (empty when the profile never changed).
    pub swaps: Vec<Swap>,
    /// Realtime: the times a role was down and restarted.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub outages: Vec<Outage>,
    /// The wait strategy of each role of a multi-process run (`plant=hybrid,...`, or one
    /// name when all roles wait alike).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wait: Option<String>,
    /// The loop id of a multi-process run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loop_id: Option<String>,
    /// Where the processes were asked to run: `--pin` as given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pin: Option<String>,
    /// Where they ran: the CPU of each process
    /// (`plant=0,attacker=1,controller=0,launcher=0`, or `none`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub placement: Option<String>,
    /// Telemetry frames per send of each role (`--telemetry-batch`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub telemetry_batch: Option<usize>,
    /// The nice value of the launcher's writer threads (`--recorder-nice`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recorder_nice: Option<i32>,
    /// The scheduling policy each process's step thread actually got, as the kernel reports
    /// it (`plant=fifo:49,attacker=fifo:49,controller=fifo:49,launcher=other`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scheduling: Option<String>,
    /// The CPU the loop used: its roles and its launcher (the `--load` hogs left out).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cpu: Option<crate::rt::cpu::CpuUse>,
    /// CPU-bound threads run beside the loop (`--load N`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load: Option<usize>,
    /// The roles `run` started in a network namespace, role → namespace (`--netns`).
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub netns: std::collections::BTreeMap<String, String>,
    /// Why the run is incomplete (absent when complete).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

fn is_one(v: &u64) -> bool {
    *v == 1
}

impl Summary {
    /// The parts every mode shares; `attack` is the launch profile's name.
    pub fn new(mode: &str, s: &Scenario, attack: &str, m: &RunMetrics) -> Self {
        Self {
            mode: mode.into(),
            scenario: s.name.clone(),
            preset: s.controller.preset.clone(),
            controller: s.controller.kind.name().into(),
            etm: s.etm.name().into(),
            attack: attack.into(),
            n: s.plant.order,
            steps: s.steps,
            dt: s.dt,
            seed: s.seed,
            gain_match: GainMatchSummary::of(s),
            complete: true,
            metrics: m.clone(),
            decimate: 1,
            ..Self::default()
        }
    }

    /// Writes DIR/summary.json (atomically).
    pub(crate) fn write(&self, dir: &Path) -> Result<()> {
        let json = serde_json::to_string_pretty(self)?;
        crate::output::write_atomic(&dir.join("summary.json"), format!("{json}\n").as_bytes())
    }

    /// Reads `path` (a `summary.json`).
    pub fn read(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
    }
}
