//! The lateness of a probe's wake-ups, counted exactly per bucket and in a histogram.

use std::time::Duration;

use hdrhistogram::Histogram;

use crate::rt::deadline::meets_period;

/// The highest lateness the histogram tells apart (an hour; later wake-ups count as one).
const MAX_TRACKED_NS: u64 = 3_600_000_000_000;

/// The upper edges (exclusive, ns) and labels of the report's buckets; the last bucket
/// holds everything from 5 ms on.
pub(super) const BUCKETS: [(u64, &str); 9] = [
    (10_000, "<10us"),
    (20_000, "<20us"),
    (50_000, "<50us"),
    (100_000, "<100us"),
    (200_000, "<200us"),
    (500_000, "<500us"),
    (1_000_000, "<1ms"),
    (2_000_000, "<2ms"),
    (5_000_000, "<5ms"),
];
/// The label of the last bucket.
pub(super) const LAST_BUCKET: &str = ">=5ms";

/// The lateness of a thread's wake-ups: a histogram, the report's buckets (counted exactly),
/// the over-budget count, the sum and the maximum.
#[derive(Debug, Clone)]
pub struct Tally {
    pub(super) hist: Histogram<u64>,
    pub(super) buckets: [u64; BUCKETS.len() + 1],
    pub(super) over_budget: u64,
    pub(super) sum_ns: u128,
    pub(super) max_ns: u64,
}

impl Default for Tally {
    fn default() -> Self {
        Self {
            // Constant bounds, valid for hdrhistogram (1 ≤ low, 2·low ≤ high, 3 figures).
            hist: Histogram::new_with_bounds(1, MAX_TRACKED_NS, 3).expect("valid bounds"),
            buckets: [0; BUCKETS.len() + 1],
            over_budget: 0,
            sum_ns: 0,
            max_ns: 0,
        }
    }
}

impl Tally {
    /// Records one wake-up `late` after its deadline, in a period of `period` with `work`
    /// to do.
    pub fn record(&mut self, late: Duration, work: Duration, period: Duration) {
        let ns = u64::try_from(late.as_nanos()).unwrap_or(u64::MAX);
        self.hist.saturating_record(ns);
        let bucket = BUCKETS
            .iter()
            .position(|&(edge, _)| ns < edge)
            .unwrap_or(BUCKETS.len());
        self.buckets[bucket] += 1;
        if !meets_period(late, work, period) {
            self.over_budget += 1;
        }
        self.sum_ns += u128::from(ns);
        self.max_ns = self.max_ns.max(ns);
    }

    /// Adds another thread's tally to this one.
    pub fn merge(&mut self, other: &Tally) {
        // Both histograms have the same bounds: adding cannot fail.
        let _ = self.hist.add(&other.hist);
        for (a, b) in self.buckets.iter_mut().zip(other.buckets) {
            *a += b;
        }
        self.over_budget += other.over_budget;
        self.sum_ns += other.sum_ns;
        self.max_ns = self.max_ns.max(other.max_ns);
    }

    /// The wake-ups recorded.
    pub fn count(&self) -> u64 {
        self.hist.len()
    }
}
