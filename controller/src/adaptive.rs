//! The fuzzy-approximation terms and the adaptive law for Θ̂_i shared by every backstepping step
//! (resilient scheme and baseline).

/// Θ̂_i ž_i s_i / (2k_i²), the fuzzy term of α_i (18)(34)(42)(78)
/// (docs/EQUATIONS.md note 3: linear in ž_i).
pub fn fuzzy_term(theta: f64, z: f64, s: f64, k: f64) -> f64 {
    theta * z * s / (2.0 * k * k)
}

/// Θ̂̇_i = ž_i² s_i / (2k_i²) − σ_i Θ̂_i (20)(36)(44)(80).
pub fn theta_dot(theta: f64, z: f64, s: f64, k: f64, sigma: f64) -> f64 {
    z * z * s / (2.0 * k * k) - sigma * theta
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_and_leakage() {
        assert_eq!(fuzzy_term(0.8, 2.0, 0.5, 2.0), 0.8 * 2.0 * 0.5 / 8.0);
        assert!((theta_dot(0.8, 2.0, 0.5, 2.0, 3.0) - (4.0 * 0.5 / 8.0 - 2.4)).abs() < 1e-15);
        // With ž = 0 the estimate leaks to 0 at rate σ.
        let mut th = 0.8;
        for _ in 0..10_000 {
            th += 1e-3 * theta_dot(th, 0.0, 1.0, 6.0, 3.0);
        }
        assert!(th > 0.0 && th < 1e-10);
    }
}
