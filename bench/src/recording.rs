//! What recording costs the loop: the real lockstep loop (hybrid wait) without and with an
//! MCAP recording (what `run --record` does), in alternated rounds, its round-trip p50 and
//! p99 per round and the ratio of the medians (README.md, "Recording and replay"; the target
//! is at most +10 % on p50, reported, never asserted). A recorded round leaves its per-step
//! latencies in `recording-K/latency.csv` of the bench folder.

use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::report::LoopResult;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::launcher::{self, RunArgs, RunOutcome};
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::placement::PinSpec;
use cpsloop_runtime::proc::Mode;

/// Rounds of each kind (without, with, without, with, …).
pub(crate) const ROUNDS: usize = 2;

/// The recording-cost section of bench.json.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RecordingCost {
    /// Steps of each round.
    pub steps: u64,
    /// The wait strategy of the rounds.
    pub strategy: String,
    /// The rounds without a recording.
    pub without: Vec<LoopResult>,
    /// The rounds with an MCAP recording.
    pub with: Vec<LoopResult>,
    /// Median p50 with / median p50 without (1.0: no cost).
    pub p50_ratio: Option<f64>,
    /// The same ratio of the p99s.
    pub p99_ratio: Option<f64>,
}

fn result(o: &RunOutcome) -> LoopResult {
    let s = &o.summary;
    LoopResult {
        steps: s.metrics.steps_run,
        latency: s.latency_ns,
        hops: s.hops_ns,
        wall_s: s.wall_s,
        vm_hwm_kib: Vec::new(),
        failure: o.failure.clone(),
    }
}

/// One lockstep run of `steps` steps into `out`, recorded into `mcap` when given (with its
/// per-step latencies in `out/latency.csv`).
fn round(
    pin: &PinSpec,
    steps: u64,
    id: &str,
    out: &Path,
    mcap: Option<&Path>,
) -> Result<LoopResult> {
    let args = RunArgs {
        scenario: ScenarioOpts {
            steps: Some(steps),
            ..ScenarioOpts::default()
        },
        mode: Mode::Lockstep,
        wait: Some(WaitStrategy::Hybrid),
        loop_id: Some(id.to_string()),
        out: Some(out.to_path_buf()),
        pin: pin.clone(),
        ..RunArgs::default()
    };
    let Some(path) = mcap else {
        return Ok(result(&launcher::run(&args)?));
    };
    Ok(result(&cpsloop_record::launched::run(
        "bench",
        &args,
        Some(path),
        true,
    )?))
}

fn median(v: impl Iterator<Item = Option<u64>>) -> Option<u64> {
    let mut v: Vec<u64> = v.collect::<Option<_>>()?;
    v.sort_unstable();
    v.get(v.len() / 2).copied()
}

fn ratio(with: Option<u64>, without: Option<u64>) -> Option<f64> {
    match (with, without) {
        (Some(a), Some(b)) if b > 0 => Some(a as f64 / b as f64),
        _ => None,
    }
}

/// Measures [`ROUNDS`] alternated rounds of each kind (a failed round keeps its failure).
pub(crate) fn measure(pin: &PinSpec, steps: u64, id: &str, out: &Path) -> RecordingCost {
    let (mut without, mut with) = (Vec::new(), Vec::new());
    let mcap = out.join("recording-cost.mcap");
    for k in 0..ROUNDS {
        let dir = out.join(format!("recording-{k}"));
        let or_failed = |r: Result<LoopResult>| {
            r.unwrap_or_else(|e| LoopResult::failed(steps, format!("{e:#}")))
        };
        without.push(or_failed(round(
            pin,
            steps,
            &format!("{id}-{k}a"),
            &dir,
            None,
        )));
        with.push(or_failed(round(
            pin,
            steps,
            &format!("{id}-{k}b"),
            &dir,
            Some(&mcap),
        )));
    }
    let _ = std::fs::remove_file(&mcap);
    let p = |rs: &[LoopResult], f: fn(&cpsloop_runtime::summary::LatencyStats) -> u64| {
        median(rs.iter().map(|r| r.latency.as_ref().map(f)))
    };
    RecordingCost {
        steps,
        strategy: WaitStrategy::Hybrid.name().into(),
        p50_ratio: ratio(p(&with, |s| s.p50), p(&without, |s| s.p50)),
        p99_ratio: ratio(p(&with, |s| s.p99), p(&without, |s| s.p99)),
        without,
        with,
    }
}

/// The bench.md section (empty without a measurement).
pub(crate) fn markdown(cost: Option<&RecordingCost>) -> String {
    let Some(c) = cost else {
        return String::new();
    };
    let us = |r: &LoopResult, f: fn(&cpsloop_runtime::summary::LatencyStats) -> u64| {
        r.latency.as_ref().map_or("failed".to_string(), |s| {
            format!("{:.2}", f(s) as f64 / 1e3)
        })
    };
    let mut out = format!(
        "\n## Recording cost\n\nLockstep, {} wait, {} steps, rounds without and with an MCAP \
         recording alternated (round-trip µs).\n\n| round | p50 without | p50 with | p99 without | p99 with |\n|---|---|---|---|---|\n",
        c.strategy, c.steps
    );
    for (k, (a, b)) in c.without.iter().zip(&c.with).enumerate() {
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            k + 1,
            us(a, |s| s.p50),
            us(b, |s| s.p50),
            us(a, |s| s.p99),
            us(b, |s| s.p99)
        ));
    }
    let r = |x: Option<f64>| x.map_or("n/a".to_string(), |x| format!("{x:.3}"));
    out.push_str(&format!(
        "\nMedian with / without: p50 {} (target ≤ 1.10), p99 {}. The per-step latencies of \
         the recorded rounds are in `recording-K/latency.csv` (`step,hop,ns`).\n",
        r(c.p50_ratio),
        r(c.p99_ratio)
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_ratios_need_every_round() {
        assert_eq!(median([Some(3), Some(1), Some(2)].into_iter()), Some(2));
        assert_eq!(median([Some(3), None].into_iter()), None);
        assert_eq!(ratio(Some(11), Some(10)), Some(1.1));
        assert_eq!(ratio(Some(1), Some(0)), None);
        assert_eq!(markdown(None), "");
    }
}
