//! Scenario validation: every bad value is reported with its key, the value and what is
//! allowed, all at once, before anything runs.

use super::*;
use crate::error::{num_list, sig_point, ConfigError, ConfigErrors, Num, Sig};
use crate::expr::probe::{probe_state, probe_times, PROBE_VALUES};

impl Scenario {
    /// Checks every value; reports all problems at once.
    pub fn validate(&self) -> Result<(), ConfigErrors> {
        let mut errs = ConfigErrors::default();
        let e = &mut errs;
        positive(e, "dt", self.dt);
        if self.dt > 0.1 {
            e.push(ConfigError::new(
                "dt",
                Num(self.dt),
                "a sample period in (0, 0.1] seconds",
            ));
        }
        if self.steps == 0 || self.steps > 100_000_000 {
            e.push(ConfigError::new(
                "steps",
                self.steps,
                "an integer in 1..=100000000",
            ));
        }
        if self.attack.trim().is_empty() {
            e.push(ConfigError::new(
                "attack",
                "\"\"",
                "a built-in profile name or a profile file path",
            ));
        }
        validate_timeline(e, &self.timeline, self.horizon());
        positive(e, "divergence_bound", self.divergence_bound);
        positive(e, "input_bound", self.input_bound);
        validate_plant(e, &self.plant, self.horizon());
        let bound = self.divergence_bound;
        if bound.is_finite() && bound > 0.0 {
            for (i, x) in self.plant.x0.iter().enumerate() {
                if x.abs() > bound {
                    e.push(ConfigError::new(
                        format!("plant.x0[{i}]"),
                        Num(*x),
                        format!(
                            "|x0| ≤ divergence_bound = {} (the run would stop as diverged at once)",
                            Num(bound)
                        ),
                    ));
                }
            }
        }
        let n = self.plant.order;
        if (2..=MAX_ORDER).contains(&n) {
            validate_controller(e, &self.controller.params, n);
        }
        errs.into_result()
    }
}

fn positive(e: &mut ConfigErrors, key: &str, v: f64) {
    if !(v.is_finite() && v > 0.0) {
        e.push(ConfigError::new(key, Num(v), "a finite number > 0"));
    }
}

fn finite(e: &mut ConfigErrors, key: &str, v: f64) {
    if !v.is_finite() {
        e.push(ConfigError::new(key, Num(v), "a finite number"));
    }
}

fn vec_len(e: &mut ConfigErrors, key: &str, v: &[f64], lens: &[usize]) -> bool {
    if lens.contains(&v.len()) {
        true
    } else {
        let allowed = lens
            .iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(" or ");
        e.push(ConfigError::new(
            key,
            num_list(v),
            format!("a list of {allowed} numbers (one per step i)"),
        ));
        false
    }
}

fn all_positive(e: &mut ConfigErrors, key: &str, v: &[f64]) {
    for (i, x) in v.iter().enumerate() {
        positive(e, &format!("{key}[{i}]"), *x);
    }
}

fn validate_timeline(e: &mut ConfigErrors, timeline: &[TimelineEntry], horizon: f64) {
    let mut last = f64::NEG_INFINITY;
    for (j, entry) in timeline.iter().enumerate() {
        if !(entry.t.is_finite() && entry.t >= 0.0 && entry.t < horizon) {
            e.push(ConfigError::new(
                format!("timeline[{j}].t"),
                Num(entry.t),
                format!("a time in [0, {}) (steps · dt)", Sig(horizon)),
            ));
        } else if entry.t <= last {
            e.push(ConfigError::new(
                format!("timeline[{j}].t"),
                Num(entry.t),
                "strictly increasing times",
            ));
        }
        last = last.max(entry.t);
        if entry.attack.trim().is_empty() {
            e.push(ConfigError::new(
                format!("timeline[{j}].attack"),
                "\"\"",
                "a built-in profile name or a profile file path",
            ));
        }
    }
}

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

fn validate_plant(e: &mut ConfigErrors, p: &PlantSpec, horizon: f64) {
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
    match &p.model {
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
                    // Strict-feedback form: f_{σ,i} depends on t and x1..x_i only.
                    let mut vars: Vec<&str> = vec!["t"];
                    vars.extend(names[..=i.min(n - 1)].iter().map(String::as_str));
                    let key = format!("plant.model.modes[{s}][{i}]");
                    match Expr::compile(f, &vars) {
                        Err(err) => {
                            e.push(ConfigError::new(key, format!("{f:?}"), err.to_string()))
                        }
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
            }
        }
    }
    match &p.disturbance {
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
    let h = &p.hysteresis;
    positive(e, "plant.hysteresis.omega", h.omega);
    positive(e, "plant.hysteresis.phi", h.phi);
    finite(e, "plant.hysteresis.xi", h.xi);
    finite(e, "plant.hysteresis.u0", h.u0);
    let m = p.modes();
    match &p.switching {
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

fn validate_controller(e: &mut ConfigErrors, c: &ControllerParams, n: usize) {
    let k = |name: &str| format!("controller.params.{name}");
    for (name, v) in [
        ("c", &c.c),
        ("sigma", &c.sigma),
        ("k", &c.k),
        ("theta0", &c.theta0),
    ] {
        if vec_len(e, &k(name), v, &[n]) {
            all_positive(e, &k(name), v);
        }
    }
    if vec_len(e, &k("big_phi0"), &c.big_phi0, &[n]) {
        for (i, x) in c.big_phi0.iter().enumerate() {
            finite(e, &format!("{}[{i}]", k("big_phi0")), *x);
        }
    }
    for (name, v) in [("r1", &c.r1), ("r2", &c.r2)] {
        if vec_len(e, &k(name), v, &[n - 1, n]) {
            all_positive(e, &k(name), v);
        }
    }
    for (name, v) in [("r3", &c.r3), ("eta0", &c.eta0), ("eta1", &c.eta1)] {
        if vec_len(e, &k(name), v, &[n - 1]) {
            all_positive(e, &k(name), v);
        }
    }
    if vec_len(e, &k("lambda0"), &c.lambda0, &[n - 1]) {
        for (i, x) in c.lambda0.iter().enumerate() {
            finite(e, &format!("{}[{i}]", k("lambda0")), *x);
        }
    }
    if !(c.p_bar.is_finite() && c.p_bar >= 2.0) {
        e.push(ConfigError::new(
            k("p_bar"),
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
        positive(e, &k(name), v);
    }
    finite(e, &k("eta1_0"), c.eta1_0);
    if !(c.etm.delta1 > 0.0 && c.etm.delta1 < 1.0) {
        e.push(ConfigError::new(
            k("etm.delta1"),
            Num(c.etm.delta1),
            "a number in (0, 1)",
        ));
    }
    if !(c.etm.relative_delta >= 0.0 && c.etm.relative_delta < 1.0) {
        e.push(ConfigError::new(
            k("etm.relative_delta"),
            Num(c.etm.relative_delta),
            "a number in [0, 1)",
        ));
    }
    let rules = c.fuzzy.centres.len();
    if !(1..=64).contains(&rules) {
        e.push(ConfigError::new(
            k("fuzzy.centres"),
            format!("{rules} centres"),
            "1 to 64 rule centres",
        ));
    }
    for (i, x) in c.fuzzy.centres.iter().enumerate() {
        finite(e, &format!("{}[{i}]", k("fuzzy.centres")), *x);
    }
}
