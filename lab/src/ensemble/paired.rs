//! Paired comparisons of two ensembles run from the same starts: the distribution of the
//! per-start ratio variant / reference, over the starts where both runs have the value.

use serde::Serialize;

use super::stats::Dist;

/// The per-start ratios of a metric, variant over reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedRatio {
    /// Starts where both runs have a finite, positive reference value.
    pub pairs: usize,
    /// Median, p10 and p90 of the ratios (None without pairs).
    pub ratio: Option<Dist>,
}

impl PairedRatio {
    /// The ratios `variant[j] / reference[j]` over the starts j where both are finite and the
    /// reference is > 0 (a diverged run has no value: None).
    pub fn of(reference: &[Option<f64>], variant: &[Option<f64>]) -> Self {
        let ratios: Vec<f64> = reference
            .iter()
            .zip(variant)
            .filter_map(|(r, v)| match (r, v) {
                (Some(r), Some(v)) if r.is_finite() && v.is_finite() && *r > 0.0 => Some(v / r),
                _ => None,
            })
            .collect();
        Self {
            pairs: ratios.len(),
            ratio: Dist::of(ratios),
        }
    }

    /// +1 when at least 90 % of the pairs rise (p10 > 1), −1 when at least 90 % fall
    /// (p90 < 1), else 0: a change beyond the ensemble's spread.
    pub fn shift(&self) -> i8 {
        match self.ratio {
            Some(d) if d.p10 > 1.0 => 1,
            Some(d) if d.p90 < 1.0 => -1,
            _ => 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_are_paired_by_start_and_diverged_runs_drop_out() {
        let r = [Some(1.0), Some(2.0), None, Some(4.0)];
        let v = [Some(2.0), Some(4.0), Some(1.0), None];
        let p = PairedRatio::of(&r, &v);
        assert_eq!(p.pairs, 2);
        assert_eq!(p.ratio.unwrap().median, 2.0);
        assert_eq!(p.shift(), 1);
        let same = PairedRatio::of(&r, &r);
        assert_eq!(same.shift(), 0);
        assert_eq!(PairedRatio::of(&[None], &[None]).ratio, None);
    }
}
