//! Fuzzy disturbance observer of step n: auxiliary variable h_1 (48), ξ_1 (49), the projection
//! law for φ̂_1 (55) and the observer Υ̂_1 (56).
//!
//! ```text
//! h_1 = ž_n − ξ_1
//! ξ̇_1 = b_1 h_1 + φ̂_1 h_1 s_{n1} / (2 m_1 k_{n1}²)                      (49)
//! ι_1 = h_1² s_{n1} / (2 m_1 k_{n1}²) − σ_{n1} φ̂_1;  φ̂̇_1 = ι_1 if ι_1 ≤ 0, else 0   (55)
//! Υ̂_1 = m_1 (h_1 − η_1);   η̇_1 = −b_1 h_1 + Υ̂_1                        (56)
//! ```
//! s_{n1} uses the same fuzzy basis and antecedent Ž_n as s_n.
//!
//! φ̂_1 is nonincreasing by construction, and stays positive under explicit Euler while
//! σ_{n1}·dt < 1: when ι_1 ≤ 0 the step is φ̂_1 + dt·ι_1 ≥ φ̂_1 (1 − σ_{n1} dt).
//!
//! ξ_1(0) (Xi1Init, docs/EQUATIONS.md note 9): `Zero` keeps ξ_1 = 0; `Match` sets ξ_1 = ž_n at
//! the controller's first step, so h_1(0) = 0 and Υ̂_1(0) = −m_1 η_1(0) instead of the large
//! m_1 ž_n(0).

/// Constants of the observer (49)(55)(56).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverGains {
    /// b_1 of (49) and (56).
    pub(crate) b1: f64,
    /// m_1 of (49), (55) and Υ̂_1 = m_1 (h_1 − η_1) (56).
    pub(crate) m1: f64,
    /// k_{n1} of (49) and (55).
    pub(crate) k_n1: f64,
    /// σ_{n1}, the leakage of φ̂_1 in (55).
    pub(crate) sigma_n1: f64,
}

/// States ξ_1, φ̂_1, η_1.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DisturbanceObserver {
    /// ξ_1 of (49); h_1 = ž_n − ξ_1 (48).
    pub(crate) xi1: f64,
    /// φ̂_1, the adaptive estimate of (55).
    pub(crate) phi_hat: f64,
    /// η_1 of (56).
    pub(crate) eta1: f64,
}

/// Signals of one observer evaluation and the derivatives of its states.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ObserverOutput {
    /// h_1 (48).
    pub(crate) h1: f64,
    /// Υ̂_1 (56).
    pub(crate) upsilon: f64,
    /// ξ̇_1 (49).
    pub(crate) xi1_dot: f64,
    /// φ̂̇_1, the projection of ι_1 (55).
    pub(crate) phi_hat_dot: f64,
    /// η̇_1 (56).
    pub(crate) eta1_dot: f64,
}

/// The projection of (55): φ̂̇_1 = ι_1 when ι_1 ≤ 0, else 0.
pub fn projection(iota: f64) -> f64 {
    if iota <= 0.0 {
        iota
    } else {
        0.0
    }
}

impl DisturbanceObserver {
    /// Observer with ξ_1(0) = 0, φ̂_1(0) and η_1(0) as given.
    pub fn new(phi_hat0: f64, eta1_0: f64) -> Self {
        Self {
            xi1: 0.0,
            phi_hat: phi_hat0,
            eta1: eta1_0,
        }
    }

    /// h_1 (48), Υ̂_1 (56) and the derivatives (49), (55), (56) for ž_n and s_{n1}.
    pub fn evaluate(&self, z_n: f64, s_n1: f64, g: &ObserverGains) -> ObserverOutput {
        let h1 = z_n - self.xi1;
        let gain = s_n1 / (2.0 * g.m1 * g.k_n1 * g.k_n1);
        let upsilon = g.m1 * (h1 - self.eta1);
        let iota = h1 * h1 * gain - g.sigma_n1 * self.phi_hat;
        ObserverOutput {
            h1,
            upsilon,
            xi1_dot: g.b1 * h1 + self.phi_hat * h1 * gain,
            phi_hat_dot: projection(iota),
            eta1_dot: -g.b1 * h1 + upsilon,
        }
    }

    /// States after one explicit Euler step of length dt with the derivatives in `out`.
    pub fn stepped(&self, out: &ObserverOutput, dt: f64) -> Self {
        Self {
            xi1: self.xi1 + dt * out.xi1_dot,
            phi_hat: self.phi_hat + dt * out.phi_hat_dot,
            eta1: self.eta1 + dt * out.eta1_dot,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> ObserverGains {
        ObserverGains {
            b1: 20.0,
            m1: 15.0,
            k_n1: 6.0,
            sigma_n1: 3.0,
        }
    }

    #[test]
    fn projection_law_keeps_phi_hat_nonincreasing_and_positive() {
        let g = paper();
        let dt = 1e-3;
        let mut obs = DisturbanceObserver::new(0.8, 0.0);
        let mut prev = obs.phi_hat;
        let mut saw_positive_iota = false;
        for k in 0..20_000 {
            let t = k as f64 * dt;
            // ž_n with big, fast excursions so that h_1 gets large (|h_1| up to hundreds).
            let z_n = 400.0 * (7.0 * t).sin() + 50.0 * (31.0 * t).cos();
            let out = obs.evaluate(z_n, 1.0, &g);
            if out.h1 * out.h1 / (2.0 * g.m1 * g.k_n1 * g.k_n1) > g.sigma_n1 * obs.phi_hat {
                saw_positive_iota = true;
                assert_eq!(out.phi_hat_dot, 0.0);
            }
            obs = obs.stepped(&out, dt);
            assert!(obs.phi_hat <= prev, "φ̂_1 increased at step {k}");
            assert!(obs.phi_hat > 0.0, "φ̂_1 = {} at step {k}", obs.phi_hat);
            prev = obs.phi_hat;
        }
        assert!(
            saw_positive_iota,
            "the test never exercised the ι_1 > 0 branch"
        );
        assert!(prev < 0.8);
    }

    #[test]
    fn estimates_a_constant_disturbance_on_z_n() {
        // ż_n = d: the observer's Υ̂_1 converges to ≈ d (φ̂_1 s/(2 m_1 k_n1²) ≪ b_1).
        let g = paper();
        let dt = 1e-3;
        let d = 2.0;
        let mut obs = DisturbanceObserver::new(0.8, 0.0);
        let mut z = 0.3;
        obs.xi1 = z;
        let mut out = obs.evaluate(z, 1.0, &g);
        assert_eq!(out.h1, 0.0);
        for _ in 0..5000 {
            out = obs.evaluate(z, 1.0, &g);
            obs = obs.stepped(&out, dt);
            z += dt * d;
        }
        assert!((out.upsilon - d).abs() < 0.01, "Υ̂_1 = {}", out.upsilon);
    }
}
