//! Distributions of run metrics over an ensemble: median, p10 and p90 (linear interpolation
//! between order statistics, the usual "type 7" quantile), the fraction that diverged, and
//! the fraction whose band max|x| (t ≥ T/2) is within a threshold.

use cpsloop_common::metrics::RunMetrics;
use serde::Serialize;

/// The p-quantile (0 ≤ p ≤ 1) of sorted finite values; None when empty.
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// Median, p10 and p90 of `count` values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Dist {
    /// Number of finite values.
    pub count: usize,
    /// Their median.
    pub median: f64,
    /// Their 10th percentile.
    pub p10: f64,
    /// Their 90th percentile.
    pub p90: f64,
}

impl Dist {
    /// The distribution of the finite values among `values`; None when there are none.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        Some(Self {
            count: v.len(),
            median: quantile(&v, 0.5)?,
            p10: quantile(&v, 0.1)?,
            p90: quantile(&v, 0.9)?,
        })
    }
}

/// What an ensemble of runs did. Transmissions, band and IAE are over the runs that did not
/// diverge (a diverged run's count and band describe a run cut short).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleStats {
    /// Runs in the ensemble.
    pub runs: usize,
    /// Runs that diverged.
    pub diverged: usize,
    /// diverged / runs (0 for no run).
    pub frac_diverged: f64,
    /// Transmissions (ETM events) of the runs that did not diverge.
    pub transmissions: Option<Dist>,
    /// The band max |x_i| over t ≥ T/2 of the runs that did not diverge.
    pub band: Option<Dist>,
    /// IAE = ∫|x_1| dt of the runs that did not diverge.
    pub iae: Option<Dist>,
    /// The band threshold of `frac_band_within`.
    pub band_threshold: f64,
    /// Fraction of all runs (diverged ones count as outside) with band ≤ `band_threshold`.
    pub frac_band_within: f64,
}

impl EnsembleStats {
    /// The statistics of `runs`; `band_threshold` is the band counted as regulated.
    pub fn of(runs: &[RunMetrics], band_threshold: f64) -> Self {
        let ok: Vec<&RunMetrics> = runs.iter().filter(|m| !m.diverged).collect();
        let diverged = runs.len() - ok.len();
        let frac = |k: usize| {
            if runs.is_empty() {
                0.0
            } else {
                k as f64 / runs.len() as f64
            }
        };
        let within = ok
            .iter()
            .filter(|m| m.max_abs_x_last_half.is_some_and(|b| b <= band_threshold))
            .count();
        Self {
            runs: runs.len(),
            diverged,
            frac_diverged: frac(diverged),
            transmissions: Dist::of(ok.iter().map(|m| m.transmissions as f64)),
            band: Dist::of(ok.iter().filter_map(|m| m.max_abs_x_last_half)),
            iae: Dist::of(ok.iter().map(|m| m.iae)),
            band_threshold,
            frac_band_within: frac(within),
        }
    }
}

/// A run with the given transmissions, band and outcome (IAE = 2 × band), for tests.
#[cfg(test)]
pub(crate) fn test_run(tx: u64, band: f64, diverged: bool) -> RunMetrics {
    RunMetrics {
        steps_run: 10,
        transmissions: tx,
        iae: band * 2.0,
        ise: 0.0,
        control_effort: 0.0,
        max_abs_x_last_half: (!diverged).then_some(band),
        diverged,
        ..RunMetrics::default()
    }
}

#[cfg(test)]
mod tests {
    use super::test_run as run;
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v: Vec<f64> = (1..=11).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), Some(6.0));
        assert_eq!(quantile(&v, 0.1), Some(2.0));
        assert_eq!(quantile(&v, 0.9), Some(10.0));
        assert_eq!(quantile(&[1.0, 2.0], 0.5), Some(1.5));
        assert_eq!(quantile(&[3.0], 0.9), Some(3.0));
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn diverged_runs_count_in_the_fraction_only() {
        let runs = [
            run(100, 0.01, false),
            run(300, 0.03, false),
            run(200, 0.02, false),
            run(5, 0.0, true),
        ];
        let s = EnsembleStats::of(&runs, 0.02);
        assert_eq!((s.runs, s.diverged, s.frac_diverged), (4, 1, 0.25));
        let tx = s.transmissions.unwrap();
        assert_eq!(
            (tx.count, tx.median, tx.p10, tx.p90),
            (3, 200.0, 120.0, 280.0)
        );
        assert_eq!(s.band.unwrap().median, 0.02);
        assert_eq!(s.frac_band_within, 0.5);
        let none = EnsembleStats::of(&[run(1, 0.0, true)], 0.02);
        assert_eq!((none.transmissions, none.frac_diverged), (None, 1.0));
    }
}
