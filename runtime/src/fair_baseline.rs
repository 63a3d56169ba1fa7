//! The fair baseline: when a scenario runs the gain-matched baseline without gains of its own,
//! they are found here, once, at load time. The resilient scheme runs the same scenario
//! without attack; the Nussbaum arguments Φ* it ends with (its operating point) go into the
//! matching rule [`cpsloop_controller::baseline::matched_gains`]. Where that run diverges (it
//! has no operating point), the run with the scenario's own attack is used; where both
//! diverge, the baseline keeps the preset's c unmatched, and a warning says so.

use anyhow::{Context, Result};
use cpsloop_attacker::builtin_profile;
use cpsloop_common::scenario::ControllerKind;

use crate::sim::simulate;
use crate::Loaded;

/// Φ at the last sample of the resilient run of `loaded` (with no attack and no timeline when
/// `unattacked`), or None when that run diverges.
fn final_phi(loaded: &Loaded, unattacked: bool) -> Result<Option<Vec<f64>>> {
    let mut reference = loaded.clone();
    reference.scenario.controller.kind = ControllerKind::Paper;
    if unattacked {
        reference.scenario.attack = "none".into();
        reference.scenario.timeline.clear();
        reference.timeline.clear();
        reference.profile = builtin_profile("none")?;
    }
    let n = reference.scenario.plant.order;
    let mut last = vec![0.0; n];
    let res = simulate(&reference, |row| {
        last.copy_from_slice(&row.controller.big_phi[..n]);
        Ok(())
    })
    .context("the resilient reference run of the gain-matching rule")?;
    Ok((!res.metrics.diverged).then_some(last))
}

/// The resilient loop's operating point Φ*: Φ at the end of its run without attack, else of
/// its run under the scenario's attack; None when both diverge.
pub fn resilient_operating_point(loaded: &Loaded) -> Result<Option<Vec<f64>>> {
    match final_phi(loaded, true)? {
        Some(phi) => Ok(Some(phi)),
        None => final_phi(loaded, false),
    }
}

/// Fills `controller.params.baseline.c` by the matching rule when the gain-matched baseline
/// runs without gains of its own; anything else is left as it is.
pub fn resolve(loaded: &mut Loaded) -> Result<()> {
    let spec = &loaded.scenario.controller;
    if spec.kind != ControllerKind::Baseline || spec.params.baseline.c.is_some() {
        return Ok(());
    }
    let n = loaded.scenario.plant.order;
    let Some(phi) = resilient_operating_point(loaded)? else {
        tracing::warn!(
            "gain matching: the resilient loop diverges with and without the attack, so it has \
             no operating point; the baseline keeps c unmatched"
        );
        let params = &mut loaded.scenario.controller.params;
        params.baseline.c = Some(params.c.clone());
        return Ok(());
    };
    let params = &mut loaded.scenario.controller.params;
    let c = cpsloop_controller::baseline::matched_gains(params, n, &phi);
    tracing::debug!(?phi, ?c, "gain-matched baseline");
    params.baseline.c = Some(c);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::{ControllerKind, ScenarioOpts};

    #[test]
    fn the_matched_baseline_gets_the_resilient_loops_effective_gains() {
        let opts = |controller| ScenarioOpts {
            controller: Some(controller),
            steps: Some(2000),
            ..ScenarioOpts::default()
        };
        let resilient = opts(ControllerKind::Paper).load().unwrap();
        assert_eq!(resilient.scenario.controller.params.baseline.c, None);
        let phi = resilient_operating_point(&resilient).unwrap().unwrap();
        let matched = opts(ControllerKind::Baseline).load().unwrap();
        let p = &matched.scenario.controller.params;
        let c = p.baseline.c.clone().unwrap();
        let n = |x: f64| x * x * x.cos();
        assert!((c[0] - n(phi[0]).abs() * p.c[0]).abs() < 1e-12);
        assert!((c[1] - 0.5 * (1.0 + p.etm.delta1) * n(phi[1]).abs() * p.c[1]).abs() < 1e-12);
        // Φ̇ ≥ 0 near the origin: the Nussbaum arguments have moved up from Φ(0) = 0.
        assert!(phi.iter().all(|p| *p > 0.0), "{phi:?}");
        // Gains given by the user are kept.
        let own = ScenarioOpts {
            set: vec![(
                "controller.params.baseline.c".into(),
                toml::Value::try_from(vec![1.0, 2.0]).unwrap(),
            )],
            ..opts(ControllerKind::Baseline)
        }
        .load()
        .unwrap();
        assert_eq!(
            own.scenario.controller.params.baseline.c,
            Some(vec![1.0, 2.0])
        );
    }

    #[test]
    fn a_reference_that_diverges_without_attack_is_replaced_by_the_attacked_run() {
        // The paper's preset diverges without attack (t ≈ 1.7 s) but not under the paper attack.
        let loaded = ScenarioOpts {
            preset: Some("paper".into()),
            controller: Some(ControllerKind::Paper),
            ..ScenarioOpts::default()
        }
        .load()
        .unwrap();
        assert_eq!(final_phi(&loaded, true).unwrap(), None);
        let attacked = final_phi(&loaded, false).unwrap().unwrap();
        assert_eq!(resilient_operating_point(&loaded).unwrap(), Some(attacked));
    }
}
