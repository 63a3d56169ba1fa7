//! The Nussbaum function used to search for the unknown control direction caused by the
//! deception attacks (Lemma in section II; used in (18), (34), (42), (78)).

/// N(Φ) = Φ² cos Φ (section II / IV). Positive for |Φ| < π/2, so with Φ(0) = 0 the loop starts
/// with positive feedback until Φ passes π/2: this is the search (docs/EQUATIONS.md note 8).
pub fn nussbaum(big_phi: f64) -> f64 {
    big_phi * big_phi * big_phi.cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn known_values() {
        assert_eq!(nussbaum(0.0), 0.0);
        assert!((nussbaum(PI) + PI * PI).abs() < 1e-12);
        assert!((nussbaum(2.0 * PI) - 4.0 * PI * PI).abs() < 1e-9);
        assert!(nussbaum(PI / 2.0).abs() < 1e-12);
        // Even function.
        assert_eq!(nussbaum(-1.3), nussbaum(1.3));
    }

    #[test]
    fn sign_changes_at_odd_multiples_of_half_pi_with_growing_amplitude() {
        let eps = 1e-3;
        let mut last_peak = 0.0;
        for k in 0..8 {
            let c = (2 * k + 1) as f64 * PI / 2.0;
            let (before, after) = (nussbaum(c - eps), nussbaum(c + eps));
            assert!(before * after < 0.0, "no sign change at {c}");
            // Peak magnitude between consecutive zeros grows (sup N = +inf, inf N = −inf).
            let peak = nussbaum(c + PI / 2.0).abs();
            assert!(peak > last_peak);
            last_peak = peak;
        }
        assert!(nussbaum(1.0) > 0.0 && nussbaum(2.0) < 0.0 && nussbaum(5.0) > 0.0);
    }
}
