//! Validation of the controller parameters: vector lengths against the order n, signs and
//! ranges of every gain, the trigger constants and the fuzzy basis.

use super::{all_positive, finite, positive, vec_len};
use crate::error::{ConfigError, ConfigErrors, Num};
use crate::preset::ControllerParams;

pub(super) fn validate_controller(e: &mut ConfigErrors, c: &ControllerParams, n: usize) {
    validate_vectors(e, c, n);
    validate_scalars(e, c);
}

/// The full key of controller parameter `name`.
fn key(name: &str) -> String {
    format!("controller.params.{name}")
}

/// The per-step vectors: n or n − 1 entries each, positive or finite.
fn validate_vectors(e: &mut ConfigErrors, c: &ControllerParams, n: usize) {
    for (name, v) in [
        ("c", &c.c),
        ("sigma", &c.sigma),
        ("k", &c.k),
        ("theta0", &c.theta0),
    ] {
        if vec_len(e, &key(name), v, &[n]) {
            all_positive(e, &key(name), v);
        }
    }
    if vec_len(e, &key("big_phi0"), &c.big_phi0, &[n]) {
        for (i, x) in c.big_phi0.iter().enumerate() {
            finite(e, &format!("{}[{i}]", key("big_phi0")), *x);
        }
    }
    for (name, v) in [("r1", &c.r1), ("r2", &c.r2)] {
        if vec_len(e, &key(name), v, &[n - 1, n]) {
            all_positive(e, &key(name), v);
        }
    }
    for (name, v) in [("r3", &c.r3), ("eta0", &c.eta0), ("eta1", &c.eta1)] {
        if vec_len(e, &key(name), v, &[n - 1]) {
            all_positive(e, &key(name), v);
        }
    }
    if vec_len(e, &key("lambda0"), &c.lambda0, &[n - 1]) {
        for (i, x) in c.lambda0.iter().enumerate() {
            finite(e, &format!("{}[{i}]", key("lambda0")), *x);
        }
    }
}

/// The scalars, the trigger constants and the fuzzy basis.
fn validate_scalars(e: &mut ConfigErrors, c: &ControllerParams) {
    if !(c.p_bar.is_finite() && c.p_bar >= 2.0) {
        e.push(ConfigError::new(
            key("p_bar"),
            Num(c.p_bar),
            "a finite number ≥ 2",
        ));
    }
    for (name, v) in [
        ("eps_lambda", c.eps_lambda),
        ("sigma_n1", c.sigma_n1),
        ("k_n1", c.k_n1),
        ("m1", c.m1),
        ("b1", c.b1),
        ("gamma1", c.gamma1),
        ("phi0", c.phi0),
        ("phi_hat0", c.phi_hat0),
        ("fuzzy.width", c.fuzzy.width),
        ("etm.m1", c.etm.m1),
        ("etm.mu1", c.etm.mu1),
        ("etm.mu2", c.etm.mu2),
        ("etm.fixed_mu", c.etm.fixed_mu),
        ("etm.relative_mu", c.etm.relative_mu),
        ("baseline.assumed_gain", c.baseline.assumed_gain),
    ] {
        positive(e, &key(name), v);
    }
    finite(e, &key("eta1_0"), c.eta1_0);
    if !(c.etm.delta1 > 0.0 && c.etm.delta1 < 1.0) {
        e.push(ConfigError::new(
            key("etm.delta1"),
            Num(c.etm.delta1),
            "a number in (0, 1)",
        ));
    }
    if !(c.etm.relative_delta >= 0.0 && c.etm.relative_delta < 1.0) {
        e.push(ConfigError::new(
            key("etm.relative_delta"),
            Num(c.etm.relative_delta),
            "a number in [0, 1)",
        ));
    }
    let rules = c.fuzzy.centres.len();
    if !(1..=64).contains(&rules) {
        e.push(ConfigError::new(
            key("fuzzy.centres"),
            format!("{rules} centres"),
            "1 to 64 rule centres",
        ));
    }
    for (i, x) in c.fuzzy.centres.iter().enumerate() {
        finite(e, &format!("{}[{i}]", key("fuzzy.centres")), *x);
    }
}
