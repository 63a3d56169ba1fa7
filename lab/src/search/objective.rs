//! What a search minimises: the targets of a preset as one number. An ensemble of starts on
//! a grid of x(0) is run under the scenario's attack; the score is 0 only when
//!
//! - no start diverges,
//! - the band max|x| (t ≥ T/2) is ≤ `band_target` in at least `band_fraction` of starts,
//! - the median number of transmissions is ≤ `tx_target`,
//!
//! and grows with each shortfall; ties are broken by median transmissions and band.

use serde::Serialize;

use crate::ensemble::EnsembleStats;

/// The targets a search aims at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Targets {
    /// Median transmissions aimed at (at most).
    pub tx_target: f64,
    /// The band max |x_i| over t ≥ T/2 counted as regulated.
    pub band_target: f64,
    /// Fraction of the starts to end within `band_target` (at least).
    pub band_fraction: f64,
}

impl Default for Targets {
    /// The paper's 264 transmissions of 40000, a band of 0.02 in 95 % of starts.
    fn default() -> Self {
        Self {
            tx_target: 264.0,
            band_target: 0.02,
            band_fraction: 0.95,
        }
    }
}

impl Targets {
    /// True when `s` meets every target.
    pub fn met(&self, s: &EnsembleStats) -> bool {
        s.diverged == 0
            && s.frac_band_within >= self.band_fraction
            && s.transmissions.is_some_and(|t| t.median <= self.tx_target)
    }

    /// The score of `s` (lower is better): 100 per unit fraction diverged, 10 per unit of
    /// band fraction missing, 1 per unit of relative excess transmissions, plus 0.01 ×
    /// (median tx / target + median band / target) as a tie-break.
    pub fn score(&self, s: &EnsembleStats) -> f64 {
        let (Some(tx), Some(band)) = (s.transmissions, s.band) else {
            return 1e3;
        };
        100.0 * s.frac_diverged
            + 10.0 * (self.band_fraction - s.frac_band_within).max(0.0)
            + (tx.median / self.tx_target - 1.0).max(0.0)
            + 0.01 * (tx.median / self.tx_target + band.median / self.band_target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensemble::stats::test_run as run;

    #[test]
    fn meeting_the_targets_scores_below_any_shortfall() {
        let t = Targets::default();
        let good = EnsembleStats::of(&[run(200, 0.01, false), run(250, 0.015, false)], 0.02);
        assert!(t.met(&good));
        let score = t.score(&good);
        assert!(score < 0.05, "{score}");
        let many_tx = EnsembleStats::of(&[run(600, 0.01, false), run(600, 0.01, false)], 0.02);
        assert!(!t.met(&many_tx) && t.score(&many_tx) > 1.0);
        let wide = EnsembleStats::of(&[run(100, 0.5, false), run(100, 0.01, false)], 0.02);
        assert!(!t.met(&wide) && t.score(&wide) > 4.0);
        let one_diverged = EnsembleStats::of(&[run(100, 0.01, false), run(5, 0.0, true)], 0.02);
        assert!(t.score(&one_diverged) > t.score(&wide));
        let all_diverged = EnsembleStats::of(&[run(5, 0.0, true)], 0.02);
        assert_eq!(t.score(&all_diverged), 1e3);
    }
}
