//! Validation of the plant: order, x(0), sub-steps, the mode dynamics f_{σ,i} and the
//! disturbance (compiled and probed for non-finite values), the hysteresis and the switching
//! signal.

use super::{all_positive, finite, positive};
use crate::error::{num_list, sig_point, ConfigError, ConfigErrors, Num, Sig};
use crate::expr::probe::{probe_state, probe_times, PROBE_VALUES};
use crate::expr::{state_var_names, Expr};
use crate::scenario::{DisturbanceSpec, PlantModelSpec, PlantSpec, SwitchingSpec};
use crate::MAX_ORDER;

/// Probes a compiled plant expression (value table `[t, x1, .., xn]`) for NaN/inf over
/// t ∈ [0, T] at the probe states; returns (t, x, value) of the first such point.
fn first_non_finite(f: &Expr, n: usize, horizon: f64) -> Option<(f64, Vec<f64>, f64)> {
    let mut values = [0.0; MAX_ORDER + 1];
    for t in probe_times(horizon, 100_000) {
        values[0] = t;
        for p in 0..PROBE_VALUES.len() {
            let x = probe_state(p, n);
            values[1..=n].copy_from_slice(&x[..n]);
            let v = f.eval(&values);
            if !v.is_finite() {
                return Some((t, x[..n].to_vec(), v));
            }
        }
    }
    None
}

pub(super) fn validate_plant(e: &mut ConfigErrors, p: &PlantSpec, horizon: f64) {
    let n = p.order;
    if !(2..=MAX_ORDER).contains(&n) {
        e.push(ConfigError::new(
            "plant.order",
            n,
            format!("an integer in 2..={MAX_ORDER}"),
        ));
        return;
    }
    if p.x0.len() != n {
        e.push(ConfigError::new(
            "plant.x0",
            num_list(&p.x0),
            format!("{n} numbers (plant.order)"),
        ));
    }
    for (i, x) in p.x0.iter().enumerate() {
        finite(e, &format!("plant.x0[{i}]"), *x);
    }
    if p.substeps == 0 || p.substeps > 1000 {
        e.push(ConfigError::new(
            "plant.substeps",
            p.substeps,
            "an integer in 1..=1000",
        ));
    }
    let names = state_var_names(n);
    validate_model(e, &p.model, n, &names, horizon);
    validate_disturbance(e, &p.disturbance, n, &names, horizon);
    let h = &p.hysteresis;
    positive(e, "plant.hysteresis.omega", h.omega);
    positive(e, "plant.hysteresis.phi", h.phi);
    finite(e, "plant.hysteresis.xi", h.xi);
    finite(e, "plant.hysteresis.u0", h.u0);
    validate_switching(e, &p.switching, p.modes());
}

/// The mode dynamics: the paper model needs n = 2; expressions, n per mode, each in
/// strict-feedback form and finite at the probe points.
fn validate_model(
    e: &mut ConfigErrors,
    model: &PlantModelSpec,
    n: usize,
    names: &[String],
    horizon: f64,
) {
    match model {
        PlantModelSpec::Paper => {
            if n != 2 {
                e.push(ConfigError::new(
                    "plant.model.kind",
                    "paper",
                    "the paper model has order 2; use kind = \"expr\"",
                ));
            }
        }
        PlantModelSpec::Expr { modes } => {
            if modes.is_empty() {
                e.push(ConfigError::new(
                    "plant.model.modes",
                    "[]",
                    "at least one mode (a list of n expressions)",
                ));
            }
            for (s, fs) in modes.iter().enumerate() {
                if fs.len() != n {
                    e.push(ConfigError::new(
                        format!("plant.model.modes[{s}]"),
                        format!("{} expressions", fs.len()),
                        format!("{n} expressions f_(σ,1..{n}) (plant.order)"),
                    ));
                }
                for (i, f) in fs.iter().enumerate() {
                    validate_mode_expression(e, f, (s, i), n, names, horizon);
                }
            }
        }
    }
}

/// f_{s+1,i+1} = `f`: compiled against t, x1..x_{i+1} only (strict-feedback form) and finite at
/// the probe points.
fn validate_mode_expression(
    e: &mut ConfigErrors,
    f: &str,
    (s, i): (usize, usize),
    n: usize,
    names: &[String],
    horizon: f64,
) {
    // Strict-feedback form: f_{σ,i} depends on t and x1..x_i only.
    let mut vars: Vec<&str> = vec!["t"];
    vars.extend(names[..=i.min(n - 1)].iter().map(String::as_str));
    let key = format!("plant.model.modes[{s}][{i}]");
    match Expr::compile(f, &vars) {
        Err(err) => e.push(ConfigError::new(key, format!("{f:?}"), err.to_string())),
        Ok(compiled) => {
            if let Some((t, x, v)) = first_non_finite(&compiled, n, horizon) {
                e.push(ConfigError::new(
                    key,
                    format!("{f:?}"),
                    format!(
                        "plant f_{{{},{}}} = `{f}` is not finite ({}) at t = {}, \
                         x = {}: it must be finite for t in [0, T], x in [-2, 2]^n",
                        s + 1,
                        i + 1,
                        Sig(v),
                        Sig(t),
                        sig_point(&x[..=i.min(n - 1)])
                    ),
                ));
            }
        }
    }
}

/// The disturbance: the paper's needs n = 2; an expression must compile against t, x1..xn
/// and be finite at the probe points.
fn validate_disturbance(
    e: &mut ConfigErrors,
    disturbance: &DisturbanceSpec,
    n: usize,
    names: &[String],
    horizon: f64,
) {
    match disturbance {
        DisturbanceSpec::Paper if n != 2 => {
            e.push(ConfigError::new(
                "plant.disturbance.kind",
                "paper",
                "the paper disturbance uses x1, x2: order 2 only",
            ));
        }
        DisturbanceSpec::Expr { d } => {
            let mut vars: Vec<&str> = vec!["t"];
            vars.extend(names.iter().map(String::as_str));
            match Expr::compile(d, &vars) {
                Err(err) => e.push(ConfigError::new(
                    "plant.disturbance.d",
                    format!("{d:?}"),
                    err.to_string(),
                )),
                Ok(compiled) => {
                    if let Some((t, x, v)) = first_non_finite(&compiled, n, horizon) {
                        e.push(ConfigError::new(
                            "plant.disturbance.d",
                            format!("{d:?}"),
                            format!(
                                "d = `{d}` is not finite ({}) at t = {}, x = {}: it must be \
                                 finite for t in [0, T], x in [-2, 2]^n",
                                Sig(v),
                                Sig(t),
                                sig_point(&x)
                            ),
                        ));
                    }
                }
            }
        }
        _ => {}
    }
}

/// The switching signal over `m` modes.
fn validate_switching(e: &mut ConfigErrors, switching: &SwitchingSpec, m: usize) {
    match switching {
        SwitchingSpec::Periodic { dwell } => {
            if dwell.len() != m {
                e.push(ConfigError::new(
                    "plant.switching.dwell",
                    num_list(dwell),
                    format!("{m} dwell times, one per mode"),
                ));
            }
            all_positive(e, "plant.switching.dwell", dwell);
        }
        SwitchingSpec::Schedule { times, modes } => {
            if times.is_empty() || times.len() != modes.len() {
                e.push(ConfigError::new(
                    "plant.switching.times",
                    format!("{} times, {} modes", times.len(), modes.len()),
                    "as many times as modes, at least one",
                ));
            }
            if times.first().is_some_and(|t| *t != 0.0) {
                e.push(ConfigError::new(
                    "plant.switching.times[0]",
                    Num(times[0]),
                    "0 (the schedule starts at t = 0)",
                ));
            }
            for (j, w) in times.windows(2).enumerate() {
                if !(w[1] > w[0] && w[1].is_finite()) {
                    e.push(ConfigError::new(
                        format!("plant.switching.times[{}]", j + 1),
                        Num(w[1]),
                        "strictly increasing finite times",
                    ));
                }
            }
            for (j, s) in modes.iter().enumerate() {
                if *s == 0 || *s as usize > m {
                    e.push(ConfigError::new(
                        format!("plant.switching.modes[{j}]"),
                        s,
                        format!("a mode in 1..={m}"),
                    ));
                }
            }
        }
        SwitchingSpec::Random {
            min_dwell,
            max_dwell,
        } => {
            positive(e, "plant.switching.min_dwell", *min_dwell);
            if !(max_dwell.is_finite() && max_dwell >= min_dwell) {
                e.push(ConfigError::new(
                    "plant.switching.max_dwell",
                    Num(*max_dwell),
                    "a finite number ≥ min_dwell",
                ));
            }
        }
    }
}
