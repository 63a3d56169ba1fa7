//! A custom attacker component written in Rust, placed in the loop next to the scenario's own
//! attack profile: a slow sensor drift on x1 that starts at t = 10 s (x̌1 += 0.02 (t − 10)),
//! and a command that is scaled by 0.9 while the drift is on. The loop then runs in-process.
//!
//! ```sh
//! cargo run --release --example custom_attack
//! ```

use anyhow::{Context, Result};
use cpsloop_attacker::{CommandOut, CustomComponent, StepView};
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::sim::simulate;

/// x̌1 += rate · (t − start) and v ← gain · v from `start` on.
#[derive(Debug, Clone)]
pub struct Drift {
    pub start: f64,
    pub rate: f64,
    pub gain: f64,
}

impl CustomComponent for Drift {
    fn on_sensor(&mut self, step: &StepView<'_>, out: &mut [f64]) {
        if step.t >= self.start {
            out[0] += self.rate * (step.t - self.start);
        }
    }

    fn on_command(&mut self, step: &StepView<'_>, out: &mut CommandOut) {
        if step.t >= self.start {
            out.v *= self.gain;
        }
    }

    fn clone_box(&self) -> Box<dyn CustomComponent> {
        Box::new(self.clone())
    }
}

/// What one run of the loop showed.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub diverged: bool,
    pub transmissions: u64,
    /// Largest |x̌1 − x1| the controller was shown.
    pub max_sensor_error: f64,
    /// x̌1 − x1 at the last step.
    pub last_sensor_error: f64,
    /// t at the last step.
    pub last_t: f64,
}

/// The default scenario without any other attack (`attack = "none"`), with `drift` in the
/// attacker (None: no attack at all).
pub fn custom_attack(drift: Option<Drift>) -> Result<Outcome> {
    let opts = ScenarioOpts {
        attack: Some("none".into()),
        ..ScenarioOpts::default()
    };
    let mut loaded = opts.load().context("loading the scenario")?;
    if let Some(d) = drift {
        loaded = loaded.with_custom_component(d);
    }
    let (mut max_err, mut last_err, mut last_t) = (0.0_f64, 0.0, 0.0);
    let res = simulate(&loaded, |row| {
        let e = row.attack.x_attacked[0] - row.plant.x[0];
        max_err = max_err.max(e.abs());
        (last_err, last_t) = (e, row.plant.t);
        Ok(())
    })?;
    Ok(Outcome {
        diverged: res.metrics.diverged,
        transmissions: res.metrics.transmissions,
        max_sensor_error: max_err,
        last_sensor_error: last_err,
        last_t,
    })
}

#[allow(dead_code)] // the tests include this file for `custom_attack` alone
fn main() -> Result<()> {
    let drift = Drift {
        start: 10.0,
        rate: 0.02,
        gain: 0.9,
    };
    for (what, o) in [
        ("no attack", custom_attack(None)?),
        ("custom drift", custom_attack(Some(drift))?),
    ] {
        println!(
            "{what:>12}: diverged={} transmissions={} max|x̌1 − x1|={:.4} (at t = {:.3} s: {:.4})",
            o.diverged, o.transmissions, o.max_sensor_error, o.last_t, o.last_sensor_error
        );
    }
    Ok(())
}
