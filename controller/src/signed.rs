//! Beyond the paper: the sign-keeping step-n law of `--controller signed`
//! (docs/EQUATIONS.md, "Extension: a sign-keeping step-n law"). Not the paper's controller.
//!
//! (77) is even in α_n: α tanh(α ž/γ_1) = |α| tanh(|α| ž/γ_1), so ν always has the sign of
//! −ž_n and the sign of N(Φ_n) never reaches the actuator. The extension multiplies (77) by
//! the sign of −N(Φ_n):
//!
//! ```text
//! ν_s = −sign(N(Φ_n)) · ν_(77) = (1 + δ) sign(N(Φ_n)) (|α_n| tanh(|α_n| ž_n/γ_1) + μ tanh(μ ž_n/γ_1))
//! ```
//! so ν_s = ν_(77) wherever N(Φ_n) < 0 (the stabilising sign for a positive actuator gain) and
//! ν_s = −ν_(77) where N(Φ_n) > 0; sign(0) = 0, so ν_s = 0 while N(Φ_n) = 0 (Φ_n(0) = 0).

use crate::odd_power::sign;

/// Which step-n law turns α_n into ν.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepNLaw {
    /// (77) as printed.
    Paper,
    /// The sign-keeping extension ν_s = −sign(N(Φ_n)) ν_(77).
    Signed,
}

/// ν of the law `law` from ν_(77) and the gain N(Φ_n) the scheme used (`n_gain`).
pub fn step_n_nu(law: StepNLaw, nu77: f64, n_gain: f64) -> f64 {
    match law {
        StepNLaw::Paper => nu77,
        StepNLaw::Signed => -sign(n_gain) * nu77,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_signed_law_keeps_the_sign_of_n() {
        assert_eq!(step_n_nu(StepNLaw::Paper, -0.7, 5.0), -0.7);
        // N < 0: the same as (77); N > 0: reversed; N = 0: no command.
        assert_eq!(step_n_nu(StepNLaw::Signed, -0.7, -2.0), -0.7);
        assert_eq!(step_n_nu(StepNLaw::Signed, -0.7, 2.0), 0.7);
        assert_eq!(step_n_nu(StepNLaw::Signed, -0.7, 0.0), 0.0);
    }
}
