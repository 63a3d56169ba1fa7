//! Scenario validation: every bad value is reported with its key, the value and what is
//! allowed, all at once, before anything runs.

use super::*;
use crate::error::{num_list, ConfigError, ConfigErrors, Num, Sig};

mod controller;
mod plant;

use controller::validate_controller;
use plant::validate_plant;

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
        if let Some(x0) = &self.controller.gain_match.x0 {
            if x0.len() != n || x0.iter().any(|x| !x.is_finite()) {
                e.push(ConfigError::new(
                    "controller.gain_match.x0",
                    num_list(x0),
                    format!("{n} finite numbers (the reference run's x(0), one per state)"),
                ));
            }
        }
        errs.into_result()
    }
}

pub(super) fn positive(e: &mut ConfigErrors, key: &str, v: f64) {
    if !(v.is_finite() && v > 0.0) {
        e.push(ConfigError::new(key, Num(v), "a finite number > 0"));
    }
}

pub(super) fn finite(e: &mut ConfigErrors, key: &str, v: f64) {
    if !v.is_finite() {
        e.push(ConfigError::new(key, Num(v), "a finite number"));
    }
}

pub(super) fn vec_len(e: &mut ConfigErrors, key: &str, v: &[f64], lens: &[usize]) -> bool {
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

pub(super) fn all_positive(e: &mut ConfigErrors, key: &str, v: &[f64]) {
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
