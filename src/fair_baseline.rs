//! The fair baseline: when a scenario runs the gain-matched baseline without gains of its own,
//! they are found here, once, at load time. The resilient scheme runs the same scenario
//! without attack; the Nussbaum arguments Φ* it ends with (its operating point) go into the
//! matching rule [`cpsloop_controller::baseline::matched_gains`].

use anyhow::{Context, Result};
use cpsloop_attacker::builtin_profile;
use cpsloop_common::scenario::ControllerKind;

use crate::load::Loaded;
use crate::sim::simulate;

/// Φ at the last sample of the resilient run of `loaded` with no attack and no timeline.
pub fn resilient_operating_point(loaded: &Loaded) -> Result<Vec<f64>> {
    let mut reference = loaded.clone();
    reference.scenario.controller.kind = ControllerKind::Paper;
    reference.scenario.attack = "none".into();
    reference.scenario.timeline.clear();
    reference.timeline.clear();
    reference.profile = builtin_profile("none")?;
    let n = reference.scenario.plant.order;
    let mut last = vec![0.0; n];
    simulate(&reference, |row| {
        last.copy_from_slice(&row.controller.big_phi[..n]);
        Ok(())
    })
    .context("the resilient reference run of the gain-matching rule")?;
    Ok(last)
}

/// Fills `controller.params.baseline.c` by the matching rule when the gain-matched baseline
/// runs without gains of its own; anything else is left as it is.
pub fn resolve(loaded: &mut Loaded) -> Result<()> {
    let spec = &loaded.scenario.controller;
    if spec.kind != ControllerKind::Baseline || spec.params.baseline.c.is_some() {
        return Ok(());
    }
    let phi = resilient_operating_point(loaded)?;
    let n = loaded.scenario.plant.order;
    let params = &mut loaded.scenario.controller.params;
    let c = cpsloop_controller::baseline::matched_gains(params, n, &phi);
    tracing::debug!(?phi, ?c, "gain-matched baseline");
    params.baseline.c = Some(c);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::{ControllerArg, ScenarioOpts};

    #[test]
    fn the_matched_baseline_gets_the_resilient_loops_effective_gains() {
        let opts = |controller| ScenarioOpts {
            controller: Some(controller),
            steps: Some(2000),
            ..ScenarioOpts::default()
        };
        let resilient = opts(ControllerArg::Paper).load().unwrap();
        assert_eq!(resilient.scenario.controller.params.baseline.c, None);
        let phi = resilient_operating_point(&resilient).unwrap();
        let matched = opts(ControllerArg::Baseline).load().unwrap();
        let p = &matched.scenario.controller.params;
        let c = p.baseline.c.clone().unwrap();
        let n = |x: f64| x * x * x.cos();
        assert!((c[0] - n(phi[0]).abs() * p.c[0]).abs() < 1e-12);
        assert!((c[1] - 0.5 * (1.0 + p.etm.delta1) * n(phi[1]).abs() * p.c[1]).abs() < 1e-12);
        // `tuned` starts the Nussbaum search at Φ(0) = [2.5, 3.1]; it barely moves.
        assert!(
            (phi[0] - 2.5).abs() < 0.3 && (phi[1] - 3.1).abs() < 0.3,
            "{phi:?}"
        );
        // Gains given by the user are kept.
        let own = ScenarioOpts {
            set: vec![(
                "controller.params.baseline.c".into(),
                toml::Value::try_from(vec![1.0, 2.0]).unwrap(),
            )],
            ..opts(ControllerArg::Baseline)
        }
        .load()
        .unwrap();
        assert_eq!(
            own.scenario.controller.params.baseline.c,
            Some(vec![1.0, 2.0])
        );
    }
}
