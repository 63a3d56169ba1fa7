//! Filtering-error compensating signals Λ_i (7), i = 1..n − 1, driven by e_i = α_i^f − α_i.
//!
//! ```text
//! Λ̇_i = −r_{i1} Λ_i − r_{i2} [Λ_i]^{2q−1} − W_i Λ_i + e_i
//! W_i Λ_i = (|ž_i Λ_i| + r_{i3} e_i²) Λ_i / (Λ_i² + ε_Λ)
//! ```
//! Two readings of the printed (7) (docs/EQUATIONS.md): the first term has the − sign the
//! analysis (17) needs (note 1; the paper prints +), and W_i's division by ‖Λ_i‖² is
//! regularised by ε_Λ so that Λ_i = 0 is not singular (note 2).

use crate::odd_power::odd_power;

/// Constants of one compensating signal (7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompensatingGains {
    /// r_{i1} of the linear term −r_{i1} Λ_i of (7).
    pub(crate) r1: f64,
    /// r_{i2} of the finite-time term −r_{i2} [Λ_i]^{2q−1} of (7).
    pub(crate) r2: f64,
    /// r_{i3} of W_i Λ_i = (|ž_i Λ_i| + r_{i3} e_i²) Λ_i / (Λ_i² + ε_Λ).
    pub(crate) r3: f64,
    /// 2q − 1 with q = (2p̄ − 1)/(2p̄ + 1) (1/5 for p̄ = 2).
    pub(crate) exponent: f64,
    /// ε_Λ of the regularised W_i (note 2).
    pub(crate) eps: f64,
}

/// W_i Λ_i, regularised (note 2 to (7)).
pub fn w_lambda(lambda: f64, z: f64, e: f64, g: &CompensatingGains) -> f64 {
    ((z * lambda).abs() + g.r3 * e * e) * lambda / (lambda * lambda + g.eps)
}

/// Λ̇_i of (7) with the − sign of note 1, for the current Λ_i, ž_i and e_i.
pub fn lambda_dot(lambda: f64, z: f64, e: f64, g: &CompensatingGains) -> f64 {
    -g.r1 * lambda - g.r2 * odd_power(lambda, g.exponent) - w_lambda(lambda, z, e, g) + e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> CompensatingGains {
        CompensatingGains {
            r1: 2.0,
            r2: 2.0,
            r3: 1.0,
            exponent: 0.2,
            eps: 1e-4,
        }
    }

    #[test]
    fn zero_is_a_regular_equilibrium() {
        let g = paper();
        assert_eq!(lambda_dot(0.0, 3.0, 0.0, &g), 0.0);
        assert_eq!(w_lambda(0.0, 3.0, 2.0, &g), 0.0);
        // Without filtering error, Λ is driven towards 0 from either side (− sign of note 1).
        assert!(lambda_dot(0.5, 1.0, 0.0, &g) < 0.0);
        assert!(lambda_dot(-0.5, 1.0, 0.0, &g) > 0.0);
        // A filtering error pushes Λ in its own direction from 0.
        assert!(lambda_dot(0.0, 1.0, 0.3, &g) > 0.0);
    }

    #[test]
    fn decays_to_zero_without_filtering_error_and_stays_bounded_with_one() {
        let g = paper();
        let dt = 1e-3;
        let mut lam = 2.0;
        for _ in 0..5000 {
            lam += dt * lambda_dot(lam, 0.5, 0.0, &g);
        }
        assert!(lam.abs() < 1e-2, "Λ = {lam}");
        let mut lam = 0.0f64;
        let mut worst = 0.0f64;
        for k in 0..20_000 {
            let e = 0.5 * (k as f64 * dt).sin();
            lam += dt * lambda_dot(lam, 1.0, e, &g);
            worst = worst.max(lam.abs());
        }
        assert!(lam.is_finite() && worst < 1.0, "|Λ| up to {worst}");
    }
}
