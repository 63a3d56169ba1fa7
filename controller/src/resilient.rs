//! The paper's resilient scheme (section III) for a general order n, as docs/EQUATIONS.md
//! states it ("Controller, steps i = 1..n−1" and "Step n").
//!
//! Steps i = 1..n − 1 (virtual controls):
//! ```text
//! ž_1 = x̌_1, Ž_1 = [ž_1, x̌_1];   ž_i = x̌_i − α_{i−1}^f, Ž_i = [ž_i, x̌_1..x̌_i, Θ̂_{i−1}]   (5)
//! α_i = N(Φ_i)(c_i ž_i + Θ̂_i ž_i s_i/(2k_i²) − Λ_i)                                  (18)
//! Φ̇_i = c_i ž_i² + Θ̂_i ž_i² s_i/(2k_i²) − ž_i Λ_i                                     (19)
//! Θ̂̇_i = ž_i² s_i/(2k_i²) − σ_i Θ̂_i                                                   (20)
//! α_i → command filter (6) → α_i^f;  e_i = α_i^f − α_i;  Λ̇_i by (7)
//! ```
//! Step n: h_1 and the disturbance observer (48)(49)(55)(56), then
//! ```text
//! α_n = N(Φ_n)(c_n ž_n + Θ̂_n ž_n s_n/(2k_n²)) − Υ̂_1/φ_0                              (78)
//! Φ̇_n = c_n ž_n² + Θ̂_n ž_n² s_n/(2k_n²)                                              (79)
//! Θ̂̇_n = ž_n² s_n/(2k_n²) − σ_n Θ̂_n                                                  (80)
//! ν = −(1 + δ)(α_n tanh(α_n ž_n/γ_1) + μ tanh(μ ž_n/γ_1))                              (77)
//! ```
//! α_i^f used by step i + 1 is the filter's current output (its state before this sample's
//! update). All derivatives are computed from the current values, then every state is advanced
//! together by one explicit Euler step of dt.
//!
//! First sample: each filter is put at rest on its input, φ_{i0}(0) = α_i(0) and
//! φ_{i1}(0) = 0, so e_i(0) = 0; with `Xi1Init::Match`, ξ_1(0) = ž_n(0) so h_1(0) = 0.

use cpsloop_common::preset::Xi1Init;
use cpsloop_common::telemetry::ControllerRecord;
use cpsloop_common::MAX_ORDER;

use crate::adaptive::{fuzzy_term, theta_dot};
use crate::command_filter::CommandFilter;
use crate::compensating::lambda_dot;
use crate::event_trigger::Regime;
use crate::fuzzy::{antecedent, FuzzyBasis, MAX_INPUTS};
use crate::mechanisms::{direction_gain, fuzzy_s};
use crate::observer::DisturbanceObserver;
use crate::params::Gains;
use crate::signed::{step_n_nu, StepNLaw};
use crate::Evaluation;

/// All states of the resilient scheme (plain data: copied, advanced, then committed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResilientState {
    /// False until the first sample has been processed (filter and ξ_1 initialisation).
    pub(crate) started: bool,
    /// Θ̂_i, i = 1..n.
    pub(crate) theta: [f64; MAX_ORDER],
    /// Φ_i, i = 1..n.
    pub(crate) big_phi: [f64; MAX_ORDER],
    /// Λ_i, i = 1..n − 1.
    pub(crate) lambda: [f64; MAX_ORDER],
    /// Filters (6), i = 1..n − 1.
    pub(crate) filters: [CommandFilter; MAX_ORDER],
    /// The disturbance observer's states ξ_1, φ̂_1, η_1 (49)(55)(56).
    pub(crate) observer: DisturbanceObserver,
}

/// The resilient controller (without the event trigger).
#[derive(Debug, Clone, PartialEq)]
pub struct ResilientScheme {
    gains: Gains,
    fuzzy: FuzzyBasis,
    law: StepNLaw,
    state: ResilientState,
}

impl ResilientScheme {
    /// The scheme at t = 0 with the initial values of the parameters, step n by (77).
    pub fn new(gains: Gains, fuzzy: FuzzyBasis) -> Self {
        Self::with_law(gains, fuzzy, StepNLaw::Paper)
    }

    /// The scheme at t = 0 with step-n law `law`.
    pub fn with_law(gains: Gains, fuzzy: FuzzyBasis, law: StepNLaw) -> Self {
        let state = ResilientState {
            started: false,
            theta: gains.theta0,
            big_phi: gains.big_phi0,
            lambda: gains.lambda0,
            filters: [CommandFilter::default(); MAX_ORDER],
            observer: DisturbanceObserver::new(gains.phi_hat0, gains.eta1_0),
        };
        Self {
            gains,
            fuzzy,
            law,
            state,
        }
    }

    /// The current states.
    pub fn state(&self) -> &ResilientState {
        &self.state
    }

    /// Evaluates ν (77) for the attacked state x̌ (len n, finite) with the (74) regime, and
    /// the states after one Euler step, without changing `self`. Err names a non-finite signal.
    pub fn evaluate(
        &self,
        x: &[f64],
        regime: Regime,
    ) -> Result<Evaluation<ResilientState>, &'static str> {
        let mut cur = self.state;
        let first = !cur.started;
        let mut next = cur;
        let mut rec = ControllerRecord::default();
        let alpha_f_prev = self.virtual_steps(x, first, &mut cur, &mut next, &mut rec);
        let nu = self.final_step(
            x,
            alpha_f_prev,
            regime,
            first,
            &mut cur,
            &mut next,
            &mut rec,
        );
        next.started = true;
        rec.nu = nu;
        if !nu.is_finite() {
            return Err("ν (77)");
        }
        check_state(&next, self.gains.n)?;
        Ok(Evaluation {
            record: rec,
            nu,
            next,
        })
    }

    /// Steps i = 1..n − 1 (index j = i − 1): (5)(6)(7)(18)(19)(20). Returns α_{n−1}^f.
    fn virtual_steps(
        &self,
        x: &[f64],
        first: bool,
        cur: &mut ResilientState,
        next: &mut ResilientState,
        rec: &mut ControllerRecord,
    ) -> f64 {
        let g = &self.gains;
        let mech = &g.mechanisms;
        let dt = g.dt;
        let mut zin = [0.0; MAX_INPUTS];
        let mut alpha_f_prev = 0.0;
        for j in 0..g.n - 1 {
            let z = if j == 0 { x[0] } else { x[j] - alpha_f_prev };
            let m = antecedent(&mut zin, z, &x[..=j], (j > 0).then(|| cur.theta[j - 1]));
            let s = fuzzy_s(mech, self.fuzzy.psi_t_psi(&zin[..m]));
            let (theta, big_phi) = (cur.theta[j], cur.big_phi[j]);
            let lambda = if mech.compensating {
                cur.lambda[j]
            } else {
                0.0
            };
            let fz = fuzzy_term(theta, z, s, g.k[j]);
            let alpha = direction_gain(mech, big_phi) * (g.c[j] * z + fz - lambda); // (18)
            if first {
                cur.filters[j] = CommandFilter::at(alpha);
            }
            let alpha_f = if mech.command_filter {
                cur.filters[j].output()
            } else {
                alpha
            };
            let e = alpha_f - alpha;
            next.big_phi[j] = big_phi + dt * (g.c[j] * z * z + fz * z - z * lambda); // (19)
            next.theta[j] = theta + dt * theta_dot(theta, z, s, g.k[j], g.sigma[j]); // (20)
            if mech.command_filter {
                next.filters[j] = cur.filters[j].stepped(alpha, g.eta0[j], g.eta1[j], dt);
                // (6)
            }
            if mech.compensating {
                next.lambda[j] = lambda + dt * lambda_dot(lambda, z, e, &g.comp[j]);
                // (7)
            }
            rec.z[j] = z;
            rec.theta[j] = theta;
            rec.big_phi[j] = big_phi;
            rec.lambda[j] = lambda;
            rec.alpha_f[j] = alpha_f;
            alpha_f_prev = alpha_f;
        }
        alpha_f_prev
    }

    /// Step n: the observer (48)(49)(55)(56), α_n (78), Φ̇_n (79), Θ̂̇_n (80) and ν (77) (or
    /// the sign-keeping law of [`StepNLaw::Signed`]). Returns ν.
    #[allow(clippy::too_many_arguments)]
    fn final_step(
        &self,
        x: &[f64],
        alpha_f_prev: f64,
        regime: Regime,
        first: bool,
        cur: &mut ResilientState,
        next: &mut ResilientState,
        rec: &mut ControllerRecord,
    ) -> f64 {
        let g = &self.gains;
        let mech = &g.mechanisms;
        let (n, dt) = (g.n, g.dt);
        let mut zin = [0.0; MAX_INPUTS];
        let j = n - 1;
        let z = x[j] - alpha_f_prev;
        let m = antecedent(&mut zin, z, &x[..n], Some(cur.theta[j - 1]));
        let s = fuzzy_s(mech, self.fuzzy.psi_t_psi(&zin[..m])); // s_n = s_{n1}
        if first && g.xi1_init == Xi1Init::Match {
            cur.observer.xi1 = z;
        }
        let obs = cur.observer.evaluate(z, s, &g.observer); // (48)(49)(55)(56)
        let upsilon = if mech.observer { obs.upsilon } else { 0.0 };
        let (theta, big_phi) = (cur.theta[j], cur.big_phi[j]);
        let fz = fuzzy_term(theta, z, s, g.k[j]);
        let gain = direction_gain(mech, big_phi);
        let alpha_n = gain * (g.c[j] * z + fz) - upsilon / g.phi0; // (78)
        let Regime { delta, mu } = regime;
        let nu77 = -(1.0 + delta)
            * (alpha_n * (alpha_n * z / g.gamma1).tanh() + mu * (mu * z / g.gamma1).tanh()); // (77)
        next.big_phi[j] = big_phi + dt * (g.c[j] * z * z + fz * z); // (79)
        next.theta[j] = theta + dt * theta_dot(theta, z, s, g.k[j], g.sigma[j]); // (80)
        if mech.observer {
            next.observer = cur.observer.stepped(&obs, dt);
        }
        rec.z[j] = z;
        rec.theta[j] = theta;
        rec.big_phi[j] = big_phi;
        rec.phi_hat = cur.observer.phi_hat;
        rec.upsilon = upsilon;
        rec.h1 = obs.h1;
        step_n_nu(self.law, nu77, gain)
    }

    /// Makes `next` (from [`Self::evaluate`]) the current state.
    pub fn commit(&mut self, next: ResilientState) {
        self.state = next;
    }
}

/// Err names the first non-finite new state.
fn check_state(s: &ResilientState, n: usize) -> Result<(), &'static str> {
    let fin = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !fin(&s.theta[..n]) {
        return Err("Θ̂ (20)(80)");
    }
    if !fin(&s.big_phi[..n]) {
        return Err("Φ (19)(79)");
    }
    if !fin(&s.lambda[..n - 1]) {
        return Err("Λ (7)");
    }
    if !s.filters[..n - 1]
        .iter()
        .all(|f| f.phi0.is_finite() && f.phi1.is_finite())
    {
        return Err("command filter state (6)");
    }
    let o = &s.observer;
    if !(o.xi1.is_finite() && o.phi_hat.is_finite() && o.eta1.is_finite()) {
        return Err("observer state (49)(55)(56)");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_common::preset::ControllerParams;

    fn scheme(p: &ControllerParams, n: usize) -> ResilientScheme {
        ResilientScheme::new(
            Gains::new(p, n, 1e-3).unwrap(),
            FuzzyBasis::new(&p.fuzzy).unwrap(),
        )
    }

    #[test]
    fn first_sample_matches_the_equations_by_hand() {
        let p = ControllerParams::paper();
        let sch = scheme(&p, 2);
        let x = [0.65, -0.3];
        let regime = Regime {
            delta: 0.15,
            mu: 0.5,
        };
        let ev = sch.evaluate(&x, regime).unwrap();
        let fz = FuzzyBasis::new(&p.fuzzy).unwrap();
        // Φ_1(0) = 0 → N = 0 → α_1 = 0, filter at rest on 0 → α_1^f = 0, ž_2 = x̌_2.
        assert_eq!(ev.record.alpha_f[0], 0.0);
        assert_eq!(ev.record.z[..2], [0.65, -0.3]);
        // ξ_1(0) = ž_2 (Match) → h_1 = 0, Υ̂_1 = −m_1 η_1(0) = 0; N(Φ_2(0)) = 0 → α_2 = 0.
        assert_eq!(ev.record.h1, 0.0);
        assert_eq!(ev.record.upsilon, 0.0);
        let z2: f64 = -0.3;
        let nu = -(1.15) * (0.5 * (0.5 * z2 / 0.25).tanh());
        assert!((ev.nu - nu).abs() < 1e-15);
        // Advanced states follow (19), (20).
        let s1 = fz.psi_t_psi(&[0.65, 0.65]);
        let th1 = 0.8 + 1e-3 * (0.65f64.powi(2) * s1 / 72.0 - 3.0 * 0.8);
        assert!((ev.next.theta[0] - th1).abs() < 1e-15);
        let fz1 = 0.8 * 0.65 * s1 / 72.0;
        assert!((ev.next.big_phi[0] - 1e-3 * (22.0 * 0.65 * 0.65 + fz1 * 0.65)).abs() < 1e-15);
        // The scheme itself did not change.
        assert!(!sch.state().started);
    }

    #[test]
    fn second_sample_uses_the_filter_output_before_its_update() {
        let mut p = ControllerParams::paper();
        p.big_phi0 = vec![3.0, 3.0]; // N ≠ 0 so α_1 ≠ 0
        let mut sch = scheme(&p, 2);
        let regime = Regime {
            delta: 0.15,
            mu: 0.5,
        };
        let ev = sch.evaluate(&[0.65, -0.3], regime).unwrap();
        let phi0_after = ev.next.filters[0].phi0;
        sch.commit(ev.next);
        let ev2 = sch.evaluate(&[0.6, -0.2], regime).unwrap();
        assert_eq!(ev2.record.alpha_f[0], phi0_after);
        assert_eq!(ev2.record.z[1], -0.2 - phi0_after);
    }
}
