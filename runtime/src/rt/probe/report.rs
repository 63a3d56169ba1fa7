//! The report of a probe: what `rtcheck` prints, and its JSON.

use super::tally::{Tally, BUCKETS, LAST_BUCKET};
use super::ProbeOpts;

/// What a probe measured (the JSON of `rtcheck --json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProbeReport {
    /// Wake-ups per second of each thread.
    pub rate_hz: f64,
    /// How long the threads probed, in seconds.
    pub seconds: f64,
    /// Probe threads.
    pub threads: usize,
    /// Whether each thread was pinned to a CPU of its own.
    pub pinned: bool,
    /// The policy the threads got (`fifo:49`, `other`; several joined by commas).
    pub scheduling: String,
    /// Why they did not get SCHED_FIFO, when it was asked for by default and refused.
    pub warning: Option<String>,
    /// The step path a wake-up must leave room for.
    pub work_ns: u64,
    /// Periods of all threads.
    pub periods: u64,
    /// Wake-ups later than `period − work`.
    pub over_budget: u64,
    /// The median lateness of a wake-up (ns).
    pub p50_ns: u64,
    /// The 90th percentile of the lateness (ns).
    pub p90_ns: u64,
    /// The 99th percentile of the lateness (ns).
    pub p99_ns: u64,
    /// The 99.9th percentile of the lateness (ns).
    pub p999_ns: u64,
    /// The latest wake-up (ns).
    pub max_ns: u64,
    /// The mean lateness (ns).
    pub mean_ns: f64,
    /// Wake-ups per lateness bucket, `<10us` to `>=5ms`.
    pub buckets: Vec<(String, u64)>,
}

/// How the threads of one probe were set up.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// Probe threads started.
    pub threads: usize,
    /// Whether each was pinned to a CPU of its own.
    pub pinned: bool,
    /// The policies they got (`fifo:49`, `other`; several joined by commas).
    pub scheduling: String,
    /// Why they did not get SCHED_FIFO, when it was asked for by default and refused.
    pub warning: Option<String>,
}

impl ProbeReport {
    /// The report of a probe with `opts`, set up as `setup`, that recorded `tally`.
    pub fn new(opts: &ProbeOpts, setup: Setup, tally: &Tally) -> Self {
        let q = |q: f64| tally.hist.value_at_quantile(q);
        let count = tally.count();
        let labels = BUCKETS.iter().map(|&(_, l)| l).chain([LAST_BUCKET]);
        Self {
            rate_hz: opts.rate_hz,
            seconds: opts.seconds,
            threads: setup.threads,
            pinned: setup.pinned,
            scheduling: setup.scheduling,
            warning: setup.warning,
            work_ns: u64::try_from(opts.work.as_nanos()).unwrap_or(u64::MAX),
            periods: count,
            over_budget: tally.over_budget,
            p50_ns: q(0.5),
            p90_ns: q(0.9),
            p99_ns: q(0.99),
            p999_ns: q(0.999),
            max_ns: tally.max_ns,
            mean_ns: if count == 0 {
                0.0
            } else {
                tally.sum_ns as f64 / count as f64
            },
            buckets: labels
                .zip(tally.buckets)
                .map(|(l, n)| (l.to_string(), n))
                .collect(),
        }
    }

    /// The report as text: the setup, the over-budget count, percentiles in µs and the
    /// buckets as a table with bars.
    pub fn human(&self) -> String {
        let us = |ns: f64| ns / 1000.0;
        let pct = |n: u64| 100.0 * n as f64 / self.periods.max(1) as f64;
        let placed = if self.pinned {
            "one pinned per CPU"
        } else {
            "unpinned"
        };
        let period_us = 1e6 / self.rate_hz;
        let work_us = us(self.work_ns as f64);
        let mut out = format!(
            "wake-up probe: {} thread(s) ({placed}), {} Hz for {} s, scheduling {}\n",
            self.threads, self.rate_hz, self.seconds, self.scheduling
        );
        out += &format!(
            "periods {}, over budget {} ({:.3} %): woke later than {:.1} us \
             (period {period_us:.1} us - work {work_us:.1} us)\n",
            self.periods,
            self.over_budget,
            pct(self.over_budget),
            (period_us - work_us).max(0.0),
        );
        out += &format!(
            "lateness us: p50 {:.1}  p90 {:.1}  p99 {:.1}  p99.9 {:.1}  max {:.1}  mean {:.1}\n",
            us(self.p50_ns as f64),
            us(self.p90_ns as f64),
            us(self.p99_ns as f64),
            us(self.p999_ns as f64),
            us(self.max_ns as f64),
            us(self.mean_ns),
        );
        let widest = self
            .buckets
            .iter()
            .map(|(_, n)| *n)
            .max()
            .unwrap_or(0)
            .max(1);
        out += &format!("  {:<7} {:>12} {:>8}\n", "late", "wake-ups", "%");
        for (label, n) in &self.buckets {
            // A bar of up to 40 marks, and one for any non-empty bucket.
            let marks = (n * 40).div_ceil(widest) as usize;
            let row = format!(
                "  {label:<7} {n:>12} {:>8.3} {}",
                pct(*n),
                "#".repeat(marks)
            );
            out += row.trim_end();
            out.push('\n');
        }
        if let Some(w) = &self.warning {
            out += &format!("warning: {w}\n");
        }
        out
    }
}
