//! Event-triggered transmission of the command: the paper's switching threshold (72)–(74) and
//! the comparison strategies of [`EtmKind`]. v is the command last transmitted (zero-order
//! hold between events, (72)); ε = ν − v is the measurement error.
//!
//! - `switching` (73): while |v| ≤ M_1, an event when |ν − v| ≥ δ_1|v| + μ_1; while |v| > M_1,
//!   when |ν − v| ≥ μ_2. The paper switches on |u_s|, the hysteresis output, which the
//!   controller cannot measure; this switches on |v| (docs/EQUATIONS.md note 6).
//! - `relative`: |ν − v| ≥ δ|v| + μ with the `relative_*` constants.
//! - `fixed`: |ν − v| ≥ `fixed_mu`.
//! - `time`: every step, with δ = μ = 0 inside ν (the time-triggered reference).
//! - `time-regime`: every step, ν keeping (74)'s (δ, μ).
//!
//! The controller's first step (t_0) always transmits; before it v = 0.
//!
//! The (δ, μ) inside ν (77) follow the regime of (74) on the same |v| for every strategy but
//! `time`, so the control law is identical and only the transmission rule differs between
//! them; `time` drops the threshold terms altogether.

use cpsloop_common::preset::EtmParams;
use cpsloop_common::scenario::EtmKind;

/// (δ, μ) of (74) used inside ν (77).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regime {
    /// δ of (74): δ_1 in the small-command regime, else 0.
    pub(crate) delta: f64,
    /// μ of (74): μ_1 in the small-command regime, else μ_2.
    pub(crate) mu: f64,
}

/// Event trigger: strategy, constants, the command in force and the number of transmissions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventTrigger {
    kind: EtmKind,
    m1: f64,
    delta1: f64,
    mu1: f64,
    mu2: f64,
    fixed_mu: f64,
    relative_delta: f64,
    relative_mu: f64,
    /// v: the command last transmitted (0 before the first transmission).
    v: f64,
    started: bool,
    transmissions: u64,
}

impl EventTrigger {
    /// A trigger that has not transmitted yet (v = 0).
    pub fn new(kind: EtmKind, p: &EtmParams) -> Self {
        Self {
            kind,
            m1: p.m1,
            delta1: p.delta1,
            mu1: p.mu1,
            mu2: p.mu2,
            fixed_mu: p.fixed_mu,
            relative_delta: p.relative_delta,
            relative_mu: p.relative_mu,
            v: 0.0,
            started: false,
            transmissions: 0,
        }
    }

    /// v(t), the command in force (72).
    pub fn command(&self) -> f64 {
        self.v
    }

    /// Number of transmissions (events) so far.
    pub fn transmissions(&self) -> u64 {
        self.transmissions
    }

    /// True while the small-command regime of (73)/(74) holds: |v| ≤ M_1
    /// (docs/EQUATIONS.md note 6).
    pub fn small_regime(&self) -> bool {
        self.v.abs() <= self.m1
    }

    /// (δ, μ) of (74): (δ_1, μ_1) when |v| ≤ M_1, (0, μ_2) otherwise; (0, 0) for the
    /// time-triggered reference.
    pub fn regime(&self) -> Regime {
        if self.kind == EtmKind::Time {
            Regime {
                delta: 0.0,
                mu: 0.0,
            }
        } else if self.small_regime() {
            Regime {
                delta: self.delta1,
                mu: self.mu1,
            }
        } else {
            Regime {
                delta: 0.0,
                mu: self.mu2,
            }
        }
    }

    /// Whether ν would be transmitted now (the triggering conditions of (73) and variants).
    pub fn fires(&self, nu: f64) -> bool {
        if !self.started {
            return true;
        }
        let err = (nu - self.v).abs();
        match self.kind {
            EtmKind::Switching => {
                if self.small_regime() {
                    err >= self.delta1 * self.v.abs() + self.mu1
                } else {
                    err >= self.mu2
                }
            }
            EtmKind::Relative => err >= self.relative_delta * self.v.abs() + self.relative_mu,
            EtmKind::Fixed => err >= self.fixed_mu,
            EtmKind::Time | EtmKind::TimeRegime => true,
        }
    }

    /// Decides on ν; on an event v ← ν (72). Returns whether this step transmitted.
    pub fn update(&mut self, nu: f64) -> bool {
        let event = self.fires(nu);
        if event {
            self.v = nu;
            self.started = true;
            self.transmissions += 1;
        }
        event
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_common::preset::ControllerParams;

    fn params() -> EtmParams {
        ControllerParams::paper().etm
    }

    /// A wandering ν sequence with slow drifts, jumps and sign changes, |ν| up to ~6.
    fn nu_sequence() -> Vec<f64> {
        (0..5000)
            .map(|k| {
                let t = k as f64 * 1e-2;
                4.0 * (0.7 * t).sin() + 1.5 * (5.3 * t).sin() + if k % 700 < 50 { 2.0 } else { 0.0 }
            })
            .collect()
    }

    #[test]
    fn the_time_triggered_reference_drops_the_threshold_terms() {
        let p = params();
        let mut pure = EventTrigger::new(EtmKind::Time, &p);
        let mut regime = EventTrigger::new(EtmKind::TimeRegime, &p);
        for nu in [0.3, 0.3, -5.0, 1.0] {
            assert!(pure.update(nu) && regime.update(nu));
            assert_eq!(
                pure.regime(),
                Regime {
                    delta: 0.0,
                    mu: 0.0
                }
            );
            let expected = if nu.abs() <= p.m1 {
                Regime {
                    delta: p.delta1,
                    mu: p.mu1,
                }
            } else {
                Regime {
                    delta: 0.0,
                    mu: p.mu2,
                }
            };
            assert_eq!(regime.regime(), expected);
        }
        assert_eq!((pure.transmissions(), regime.transmissions()), (4, 4));
    }

    #[test]
    fn time_triggered_fires_every_step() {
        let mut trig = EventTrigger::new(EtmKind::Time, &params());
        for (k, nu) in nu_sequence().into_iter().enumerate() {
            assert!(trig.update(nu), "no event at step {k}");
            assert_eq!(trig.command(), nu);
        }
        assert_eq!(trig.transmissions(), 5000);
        // Even a constant ν is re-sent.
        assert!(trig.update(trig.command()));
    }

    #[test]
    fn fixed_fires_exactly_when_the_error_reaches_mu() {
        let p = params();
        let mut trig = EventTrigger::new(EtmKind::Fixed, &p);
        let mut events = 0;
        for (k, nu) in nu_sequence().into_iter().enumerate() {
            let v_prev = trig.command();
            let event = trig.update(nu);
            if k == 0 {
                assert!(event, "the first step must transmit");
            } else if event {
                assert!(
                    (nu - v_prev).abs() >= p.fixed_mu,
                    "event at {k} with |ν − v| = {}",
                    (nu - v_prev).abs()
                );
            } else {
                assert!((nu - v_prev).abs() < p.fixed_mu);
                assert_eq!(trig.command(), v_prev, "v changed without an event");
            }
            events += event as u64;
        }
        assert_eq!(trig.transmissions(), events);
        assert!(events > 1 && events < 1000, "{events} events");
    }

    #[test]
    fn switching_uses_the_relative_rule_for_small_v_and_mu2_above_m1() {
        let p = params(); // M1 = 2, δ1 = 0.15, μ1 = 0.5, μ2 = 1.5
        let mut trig = EventTrigger::new(EtmKind::Switching, &p);
        assert!(trig.update(1.0)); // t_0; v = 1 ≤ M1
        assert_eq!(
            trig.regime(),
            Regime {
                delta: p.delta1,
                mu: p.mu1
            }
        );
        // Small regime: threshold δ1·1 + μ1 = 0.65.
        assert!(!trig.fires(1.0 + 0.64));
        assert!(!trig.fires(1.0 - 0.64));
        assert!(trig.fires(1.0 + 0.66));
        assert!(trig.fires(1.0 - 0.66));
        assert!(trig.update(2.0)); // |2 − 1| = 1 ≥ 0.65; v = 2 = M1 is still small
        assert!(trig.small_regime());
        assert!(!trig.fires(2.0 + 0.79)); // threshold 0.15·2 + 0.5 = 0.8
        assert!(trig.fires(2.0 + 0.81));
        assert!(trig.update(3.0)); // v = 3 > M1: large regime
        assert!(!trig.small_regime());
        assert_eq!(
            trig.regime(),
            Regime {
                delta: 0.0,
                mu: p.mu2
            }
        );
        // Large regime: fixed threshold μ2 = 1.5, independent of |v|
        // (the relative rule would give 0.15·3 + 0.5 = 0.95).
        assert!(!trig.fires(3.0 + 1.0));
        assert!(!trig.fires(3.0 - 1.49));
        assert!(trig.fires(3.0 + 1.5));
        assert!(trig.fires(3.0 - 1.51));
        assert_eq!(trig.transmissions(), 3);
        // Back to small when v drops to ≤ M1.
        assert!(trig.update(-1.0));
        assert!(trig.small_regime());
        assert!(!trig.fires(-1.0 + 0.64) && trig.fires(-1.0 - 0.66));
    }

    #[test]
    fn relative_rule_scales_with_v() {
        let p = params();
        let mut trig = EventTrigger::new(EtmKind::Relative, &p);
        assert!(trig.update(10.0));
        // Threshold 0.15·10 + 0.5 = 2.0 even though |v| > M1.
        assert!(!trig.fires(11.99) && trig.fires(12.01));
        assert_eq!(
            trig.regime(),
            Regime {
                delta: 0.0,
                mu: p.mu2
            }
        ); // (74) for ν regardless
    }
}
