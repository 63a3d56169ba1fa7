//! Finite-time command filter (6), a Levant-type robust differentiator: its output
//! α_i^f = φ_{i0} tracks the virtual control α_i, and φ_{i1} estimates α̇_i.
//!
//! ```text
//! l_{i0} = −η_{i0} [φ_{i0} − α_i]^{1/2} + φ_{i1};   φ̇_{i0} = l_{i0};   φ̇_{i1} = −η_{i1} sign(φ_{i1} − l_{i0})
//! ```
//! Integrated by explicit Euler at the sample period dt. Because φ̇_{i1} is a pure sign term,
//! in discrete time φ_{i1} chatters around its ideal value with amplitude ≈ η_{i1}·dt (one
//! Euler increment), and φ_{i0} around α_i with a much smaller amplitude (order η_{i1}·dt²).
//! The filter converges (in finite time, for a bounded |α̈_i| ≤ L) when η_{i1} > L and η_{i0}
//! is large enough relative to √η_{i1} (Levant's conditions); see the tests for a measured pair.
//!
//! Initial state: the controller sets φ_{i0}(0) = α_i(0) at its first step (so e_i(0) = 0)
//! and φ_{i1}(0) = 0.

use crate::odd_power::{odd_power, sign};

/// State (φ_{i0}, φ_{i1}) of one filter (6).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CommandFilter {
    /// φ_{i0}: the filtered virtual control α_i^f.
    pub phi0: f64,
    /// φ_{i1}: the estimate of α̇_i.
    pub phi1: f64,
}

impl CommandFilter {
    /// A filter at rest on `alpha`: φ_{i0} = α, φ_{i1} = 0.
    pub fn at(alpha: f64) -> Self {
        Self {
            phi0: alpha,
            phi1: 0.0,
        }
    }

    /// The output α_i^f = φ_{i0} (6).
    pub fn output(&self) -> f64 {
        self.phi0
    }

    /// (φ̇_{i0}, φ̇_{i1}) of (6) for input α_i.
    pub fn derivatives(&self, alpha: f64, eta0: f64, eta1: f64) -> (f64, f64) {
        let l0 = -eta0 * odd_power(self.phi0 - alpha, 0.5) + self.phi1;
        (l0, -eta1 * sign(self.phi1 - l0))
    }

    /// The state after one explicit Euler step of (6) of length dt with input α_i.
    pub fn stepped(&self, alpha: f64, eta0: f64, eta1: f64, dt: f64) -> Self {
        let (d0, d1) = self.derivatives(alpha, eta0, eta1);
        Self {
            phi0: self.phi0 + dt * d0,
            phi1: self.phi1 + dt * d1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-3;

    /// Largest |φ0 − sin t| over t ∈ [t_from, t_end], filter started at rest at 0.
    fn sine_error(eta0: f64, eta1: f64, t_from: f64, t_end: f64) -> (f64, f64) {
        let mut f = CommandFilter::default();
        let (mut worst0, mut worst1) = (0.0f64, 0.0f64);
        let steps = (t_end / DT) as usize;
        for k in 0..=steps {
            let t = k as f64 * DT;
            if t >= t_from {
                worst0 = worst0.max((f.phi0 - t.sin()).abs());
                worst1 = worst1.max((f.phi1 - t.cos()).abs());
            }
            f = f.stepped(t.sin(), eta0, eta1, DT);
        }
        (worst0, worst1)
    }

    #[test]
    fn tracks_a_sine_after_a_transient() {
        // η0 = 5, η1 = 3 (|d²/dt² sin t| ≤ 1 < η1), dt = 1 ms: over t ∈ [2, 20] s the measured
        // worst errors are 7.4e-6 on φ0 ≈ sin t and 7.7e-3 on φ1 ≈ cos t.
        let (e0, e1) = sine_error(5.0, 3.0, 2.0, 20.0);
        assert!(e0 < 2e-5, "|φ0 − sin t| up to {e0}");
        assert!(e1 < 2e-2, "|φ1 − cos t| up to {e1}");
        // Other pairs work too (measured 3.5e-5 for (10, 3), 1.4e-4 for (20, 10), 9.0e-6 for
        // the paper's (5, 1), which is at the edge η1 = L for sin t); bigger η1 chatters more.
        assert!(sine_error(10.0, 3.0, 2.0, 20.0).0 < 1e-4);
        assert!(sine_error(20.0, 10.0, 2.0, 20.0).0 < 3e-4);
        assert!(sine_error(5.0, 1.0, 2.0, 20.0).0 < 3e-5);
    }

    #[test]
    fn settles_in_finite_time_after_a_step() {
        // Input jumps from 0 to 1 at t = 0, filter at rest at 0.
        let (eta0, eta1) = (5.0, 3.0);
        let mut f = CommandFilter::default();
        let tol = 1e-4;
        let mut settled_at = None;
        for k in 0..10_000 {
            let inside = (f.phi0 - 1.0).abs() < tol;
            match (inside, settled_at) {
                (true, None) => settled_at = Some(k),
                (false, Some(_)) => settled_at = None,
                _ => {}
            }
            f = f.stepped(1.0, eta0, eta1, DT);
        }
        let k = settled_at.expect("never settled");
        // Settles (and then stays within 1e-4 until t = 10 s) at t ≈ 0.58 s (measured).
        assert!(
            (k as f64) * DT < 1.0,
            "settled only at t = {}",
            k as f64 * DT
        );
        // Chatter on φ1 has the size of one Euler increment of the sign term.
        assert!(f.phi1.abs() <= 2.0 * eta1 * DT, "φ1 = {}", f.phi1);
    }

    #[test]
    fn at_rest_on_a_constant_stays_there() {
        let mut f = CommandFilter::at(0.7);
        for _ in 0..1000 {
            f = f.stepped(0.7, 5.0, 1.0, DT);
        }
        assert_eq!(f, CommandFilter::at(0.7));
    }
}
