//! Checks a [`ControllerParams`] for plant order n and copies it into fixed arrays indexed by
//! step i − 1 (so a step allocates nothing).

use cpsloop_common::preset::{ControllerParams, Mechanisms, Xi1Init};
use cpsloop_common::MAX_ORDER;

use crate::compensating::CompensatingGains;
use crate::error::ControllerError;
use crate::observer::ObserverGains;

/// The validated, fixed-size parameters of one controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Plant order n.
    pub(crate) n: usize,
    /// Sample period dt, the Euler step of every internal state.
    pub(crate) dt: f64,
    /// c_i, i = 1..n: gains of the virtual controls (18)(34)(42) and of α_n (78).
    pub(crate) c: [f64; MAX_ORDER],
    /// σ_i, i = 1..n: leakage of Θ̂_i (20)(80).
    pub(crate) sigma: [f64; MAX_ORDER],
    /// k_i, i = 1..n: the FLS constants of the s_i/(2k_i²) terms (18)(78).
    pub(crate) k: [f64; MAX_ORDER],
    /// Λ_i constants (7), i = 1..n − 1.
    pub(crate) comp: [CompensatingGains; MAX_ORDER],
    /// Filter (6) gains η_{i0}, i = 1..n − 1 (the square-root term).
    pub(crate) eta0: [f64; MAX_ORDER],
    /// Filter (6) gains η_{i1}, i = 1..n − 1 (the sign term).
    pub(crate) eta1: [f64; MAX_ORDER],
    /// Disturbance-observer constants (49)(55)(56).
    pub(crate) observer: ObserverGains,
    /// γ_1 of the tanh terms of (77).
    pub(crate) gamma1: f64,
    /// φ_0 of the observer term −Υ̂_1/φ_0 of (78).
    pub(crate) phi0: f64,
    /// Θ̂_i(0), i = 1..n.
    pub(crate) theta0: [f64; MAX_ORDER],
    /// Φ_i(0), i = 1..n (docs/EQUATIONS.md note 8).
    pub(crate) big_phi0: [f64; MAX_ORDER],
    /// Λ_i(0), i = 1..n − 1.
    pub(crate) lambda0: [f64; MAX_ORDER],
    /// φ̂_1(0).
    pub(crate) phi_hat0: f64,
    /// How ξ_1(0) is chosen (docs/EQUATIONS.md note 9).
    pub(crate) xi1_init: Xi1Init,
    /// η_1(0).
    pub(crate) eta1_0: f64,
    /// φ̄, the actuator gain the baseline assumes.
    pub(crate) assumed_gain: f64,
    /// The baseline's gains: `baseline.c` when given, else c.
    pub(crate) baseline_c: [f64; MAX_ORDER],
    /// Which parts of the resilient scheme run (all: the paper's).
    pub(crate) mechanisms: Mechanisms,
}

fn bad(name: impl Into<String>, value: f64, expected: &'static str) -> ControllerError {
    ControllerError::InvalidParam {
        name: name.into(),
        value,
        expected,
    }
}

/// A finite scalar (positive when `positive`).
fn scalar(name: &'static str, v: f64, positive: bool) -> Result<f64, ControllerError> {
    if !v.is_finite() {
        Err(bad(name, v, "a finite number"))
    } else if positive && v <= 0.0 {
        Err(bad(name, v, "a finite number > 0"))
    } else {
        Ok(v)
    }
}

/// The first `used` entries of a vector that must have one of the lengths `lens`.
fn vector(
    name: &'static str,
    v: &[f64],
    lens: &[usize],
    used: usize,
    positive: bool,
) -> Result<[f64; MAX_ORDER], ControllerError> {
    if !lens.contains(&v.len()) {
        let expected = lens
            .iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(" or ");
        return Err(ControllerError::ParamLength {
            name,
            len: v.len(),
            expected,
        });
    }
    let mut out = [0.0; MAX_ORDER];
    for (i, (&x, o)) in v.iter().zip(out.iter_mut()).take(used).enumerate() {
        if !x.is_finite() || (positive && x <= 0.0) {
            let expected = if positive {
                "a finite number > 0"
            } else {
                "a finite number"
            };
            return Err(bad(format!("{name}[{i}]"), x, expected));
        }
        *o = x;
    }
    Ok(out)
}

impl Gains {
    /// Validates `p` for order n and sample period dt.
    pub fn new(p: &ControllerParams, n: usize, dt: f64) -> Result<Self, ControllerError> {
        if !(2..=MAX_ORDER).contains(&n) {
            return Err(ControllerError::BadOrder { n, max: MAX_ORDER });
        }
        let dt = scalar("dt", dt, true)?;
        let m = n - 1;
        let r1 = vector("r1", &p.r1, &[m, n], m, true)?;
        let r2 = vector("r2", &p.r2, &[m, n], m, true)?;
        let r3 = vector("r3", &p.r3, &[m], m, false)?;
        if !(p.p_bar.is_finite() && p.p_bar >= 2.0) {
            return Err(bad("p_bar", p.p_bar, "a finite number ≥ 2"));
        }
        let exponent = 2.0 * p.q() - 1.0;
        let eps = scalar("eps_lambda", p.eps_lambda, true)?;
        let mut comp = [CompensatingGains {
            r1: 0.0,
            r2: 0.0,
            r3: 0.0,
            exponent,
            eps,
        }; MAX_ORDER];
        for (i, g) in comp.iter_mut().enumerate().take(m) {
            g.r1 = r1[i];
            g.r2 = r2[i];
            g.r3 = r3[i];
        }
        let etm = &p.etm;
        for (name, v) in [
            ("etm.m1", etm.m1),
            ("etm.delta1", etm.delta1),
            ("etm.mu1", etm.mu1),
            ("etm.mu2", etm.mu2),
            ("etm.fixed_mu", etm.fixed_mu),
            ("etm.relative_delta", etm.relative_delta),
            ("etm.relative_mu", etm.relative_mu),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(name, v, "a finite number ≥ 0"));
            }
        }
        Ok(Self {
            n,
            dt,
            c: vector("c", &p.c, &[n], n, false)?,
            sigma: vector("sigma", &p.sigma, &[n], n, false)?,
            k: vector("k", &p.k, &[n], n, true)?,
            comp,
            eta0: vector("eta0", &p.eta0, &[m], m, false)?,
            eta1: vector("eta1", &p.eta1, &[m], m, false)?,
            observer: ObserverGains {
                b1: scalar("b1", p.b1, false)?,
                m1: scalar("m1", p.m1, true)?,
                k_n1: scalar("k_n1", p.k_n1, true)?,
                sigma_n1: scalar("sigma_n1", p.sigma_n1, false)?,
            },
            gamma1: scalar("gamma1", p.gamma1, true)?,
            phi0: scalar("phi0", p.phi0, true)?,
            theta0: vector("theta0", &p.theta0, &[n], n, false)?,
            big_phi0: vector("big_phi0", &p.big_phi0, &[n], n, false)?,
            lambda0: vector("lambda0", &p.lambda0, &[m], m, false)?,
            phi_hat0: scalar("phi_hat0", p.phi_hat0, false)?,
            xi1_init: p.xi1_init,
            eta1_0: scalar("eta1_0", p.eta1_0, false)?,
            assumed_gain: scalar("baseline.assumed_gain", p.baseline.assumed_gain, true)?,
            baseline_c: vector(
                "baseline.c",
                p.baseline.c.as_ref().unwrap_or(&p.c),
                &[n],
                n,
                false,
            )?,
            mechanisms: p.mechanisms,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_preset_is_accepted_and_lengths_are_checked() {
        let p = ControllerParams::paper();
        let g = Gains::new(&p, 2, 1e-3).unwrap();
        assert_eq!(g.c[..2], [22.0, 25.0]);
        assert!((g.comp[0].exponent - 0.2).abs() < 1e-12);
        assert_eq!(
            Gains::new(&p, 1, 1e-3),
            Err(ControllerError::BadOrder {
                n: 1,
                max: MAX_ORDER
            })
        );
        assert_eq!(
            Gains::new(&p, MAX_ORDER + 1, 1e-3).unwrap_err(),
            ControllerError::BadOrder { n: 9, max: 8 }
        );
        assert!(matches!(
            Gains::new(&p, 3, 1e-3),
            Err(ControllerError::ParamLength {
                name: "r3",
                len: 1,
                ..
            })
        ));
        let mut q = p.clone();
        q.c.push(1.0);
        assert!(matches!(
            Gains::new(&q, 2, 1e-3),
            Err(ControllerError::ParamLength {
                name: "c",
                len: 3,
                ..
            })
        ));
        let mut q = p.clone();
        q.k[1] = 0.0;
        assert!(matches!(
            Gains::new(&q, 2, 1e-3),
            Err(ControllerError::InvalidParam { .. })
        ));
        assert!(matches!(
            Gains::new(&p, 2, 0.0),
            Err(ControllerError::InvalidParam { .. })
        ));
        assert!(matches!(
            Gains::new(&p, 2, f64::NAN),
            Err(ControllerError::InvalidParam { .. })
        ));
    }
}
