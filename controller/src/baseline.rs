//! Non-resilient baseline for the paper's Fig. 7 contrast: the same command-filtered
//! backstepping, but with the control direction assumed known and positive, no compensating
//! signals (Λ ≡ 0), no disturbance observer (Υ̂ ≡ 0) and no tanh robust terms. It trusts x̌ as
//! if it were x.
//!
//! ```text
//! α_i = −(c_i^b ž_i + Θ̂_i ž_i s_i/(2k_i²))                i = 1..n − 1  ((18) with N(Φ) → −1, Λ_i = 0)
//! α_n = −(c_n^b ž_n + Θ̂_n ž_n s_n/(2k_n²)) / assumed_gain        ((78) with N(Φ) → −1/assumed_gain, Υ̂_1 = 0)
//! ν   = α_n
//! Θ̂̇_i = ž_i² s_i/(2k_i²) − σ_i Θ̂_i                              (20)(80)
//! ```
//! c_i^b = `baseline.c` (filled by [`matched_gains`] at load time when not given). The filters
//! (6) and their first-sample initialisation are those of the resilient scheme.
//! The record's Φ, Λ, φ̂_1, Υ̂_1 and h_1 stay 0.

use cpsloop_common::preset::ControllerParams;
use cpsloop_common::telemetry::ControllerRecord;
use cpsloop_common::MAX_ORDER;

use crate::adaptive::{fuzzy_term, theta_dot};
use crate::command_filter::CommandFilter;
use crate::fuzzy::{antecedent, FuzzyBasis, MAX_INPUTS};
use crate::nussbaum::nussbaum;
use crate::params::Gains;
use crate::Evaluation;

/// The gain-matching rule of the fair baseline (docs/EQUATIONS.md, "Fair baseline"): the
/// baseline gets the resilient loop's effective gains at its operating point Φ* (the Nussbaum
/// arguments the resilient loop settles at):
///
/// ```text
/// c_i^b = |N(Φ_i*)| c_i                      i = 1..n − 1   (α_i = N(Φ_i) c_i ž_i + …, (18))
/// c_n^b = φ̄ (1 + δ_1) |N(Φ_n*)| c_n                         (ν ≈ −(1 + δ_1)|N(Φ_n)| c_n ž_n, (77)(78))
/// ```
/// where φ̄ = `baseline.assumed_gain` (the baseline divides α_n by it) and the last line is the
/// slope of (77) once tanh saturates (|α_n ž_n| ≫ γ_1). `big_phi_star` has length ≥ n.
pub fn matched_gains(p: &ControllerParams, n: usize, big_phi_star: &[f64]) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let base = nussbaum(big_phi_star[i]).abs() * p.c[i];
            if i + 1 == n {
                p.baseline.assumed_gain * (1.0 + p.etm.delta1) * base
            } else {
                base
            }
        })
        .collect()
}

/// States of the baseline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineState {
    /// False until the first sample has been processed (filter initialisation).
    pub(crate) started: bool,
    /// Θ̂_i, i = 1..n.
    pub(crate) theta: [f64; MAX_ORDER],
    /// Filters (6), i = 1..n − 1.
    pub(crate) filters: [CommandFilter; MAX_ORDER],
}

/// The baseline controller (without the event trigger).
#[derive(Debug, Clone, PartialEq)]
pub struct BaselineScheme {
    gains: Gains,
    fuzzy: FuzzyBasis,
    state: BaselineState,
}

impl BaselineScheme {
    /// The baseline at t = 0 (Θ̂(0) from the parameters).
    pub fn new(gains: Gains, fuzzy: FuzzyBasis) -> Self {
        let state = BaselineState {
            started: false,
            theta: gains.theta0,
            filters: [CommandFilter::default(); MAX_ORDER],
        };
        Self {
            gains,
            fuzzy,
            state,
        }
    }

    /// The current states.
    pub fn state(&self) -> &BaselineState {
        &self.state
    }

    /// ν = α_n for x̌ (len n, finite) and the states after one Euler step, without changing
    /// `self`. Err names a non-finite signal.
    pub fn evaluate(&self, x: &[f64]) -> Result<Evaluation<BaselineState>, &'static str> {
        let g = &self.gains;
        let n = g.n;
        let dt = g.dt;
        let mut cur = self.state;
        let first = !cur.started;
        let mut next = cur;
        let mut rec = ControllerRecord::default();
        let mut zin = [0.0; MAX_INPUTS];
        let mut alpha_f_prev = 0.0;
        let mut nu = 0.0;
        for j in 0..n {
            let z = if j == 0 { x[0] } else { x[j] - alpha_f_prev };
            let m = antecedent(&mut zin, z, &x[..=j], (j > 0).then(|| cur.theta[j - 1]));
            let s = self.fuzzy.psi_t_psi(&zin[..m]);
            let theta = cur.theta[j];
            let alpha = -(g.baseline_c[j] * z + fuzzy_term(theta, z, s, g.k[j]));
            next.theta[j] = theta + dt * theta_dot(theta, z, s, g.k[j], g.sigma[j]);
            rec.z[j] = z;
            rec.theta[j] = theta;
            if j + 1 < n {
                if first {
                    cur.filters[j] = CommandFilter::at(alpha);
                }
                alpha_f_prev = cur.filters[j].output();
                next.filters[j] = cur.filters[j].stepped(alpha, g.eta0[j], g.eta1[j], dt);
                rec.alpha_f[j] = alpha_f_prev;
            } else {
                nu = alpha / g.assumed_gain;
            }
        }
        next.started = true;
        rec.nu = nu;
        if !nu.is_finite() {
            return Err("ν (baseline α_n)");
        }
        if !next.theta[..n].iter().all(|v| v.is_finite()) {
            return Err("Θ̂ (20)(80)");
        }
        if !next.filters[..n - 1]
            .iter()
            .all(|f| f.phi0.is_finite() && f.phi1.is_finite())
        {
            return Err("command filter state (6)");
        }
        Ok(Evaluation {
            record: rec,
            nu,
            next,
        })
    }

    /// Makes `next` (from [`Self::evaluate`]) the current state.
    pub fn commit(&mut self, next: BaselineState) {
        self.state = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matched_gains_follow_the_rule() {
        // c = [0.75, 0.25], δ_1 = 0.3, φ̄ = 0.5 at Φ* = [2.5, 3.1].
        let mut p = ControllerParams::paper();
        p.c = vec![0.75, 0.25];
        p.etm.delta1 = 0.3;
        let phi = [2.5, 3.1];
        let g = matched_gains(&p, 2, &phi);
        let n = |x: f64| x * x * x.cos();
        assert!((g[0] - n(2.5).abs() * 0.75).abs() < 1e-12);
        assert!((g[0] - 3.7554).abs() < 1e-3, "{}", g[0]);
        assert!((g[1] - 0.5 * 1.3 * n(3.1).abs() * 0.25).abs() < 1e-12);
        // At Φ = 0 the Nussbaum gain is 0: no effective gain to match.
        assert_eq!(matched_gains(&p, 2, &[0.0, 0.0]), vec![0.0, 0.0]);
    }

    #[test]
    fn first_sample_is_plain_backstepping() {
        let p = ControllerParams::paper();
        let fz = FuzzyBasis::new(&p.fuzzy).unwrap();
        let b = BaselineScheme::new(Gains::new(&p, 2, 1e-3).unwrap(), fz.clone());
        let x = [0.5, -0.5];
        let ev = b.evaluate(&x).unwrap();
        let s1 = fz.psi_t_psi(&[0.5, 0.5]);
        let alpha1 = -(22.0 * 0.5 + 0.8 * 0.5 * s1 / 72.0);
        assert!((ev.record.alpha_f[0] - alpha1).abs() < 1e-15);
        let z2 = -0.5 - alpha1;
        let s2 = fz.psi_t_psi(&[z2, 0.5, -0.5, 0.8]);
        let alpha2 = -(25.0 * z2 + 0.8 * z2 * s2 / 72.0) / 0.5;
        assert!((ev.nu - alpha2).abs() < 1e-12);
        assert_eq!(ev.record.big_phi, [0.0; MAX_ORDER]);
        assert_eq!(ev.record.lambda, [0.0; MAX_ORDER]);
        assert_eq!(
            (ev.record.phi_hat, ev.record.upsilon, ev.record.h1),
            (0.0, 0.0, 0.0)
        );
    }
}
