//! The fair baseline: the one gain-matching rule of the gain-matched baseline
//! (docs/EQUATIONS.md, "Fair baseline"). When a scenario runs `kind = "baseline"` without
//! gains of its own, the resilient scheme runs the same scenario without attack from the
//! reference start of `controller.gain_match` (rule `nominal`: the scenario's nominal x(0);
//! `per-start`: the run's own x(0)); Φ*, the Φ in force at its last sample (k = steps − 1)
//! before that sample's update, goes into [`cpsloop_controller::baseline::matched_gains`].
//! Where that run diverges, the run with the scenario's own attack is used; where both
//! diverge, the baseline keeps the preset's c unmatched, and a warning says so. What was used
//! is written into `controller.gain_match` (and c^b into `params.baseline.c`), so a resolved
//! scenario carries its gains, and [`resolve`] matches again only when the reference start
//! the rule names has changed (an ensemble's next start under `per-start`).

use anyhow::{Context, Result};
use cpsloop_attacker::builtin_profile;
use cpsloop_common::scenario::{ControllerKind, MatchReference};

use crate::sim::simulate;
use crate::Loaded;

/// Φ* of the resilient run of `loaded` from `x0` (with no attack and no timeline when
/// `unattacked`): the Φ in force at its last sample, before that sample's update (the last
/// row's record); None when that run diverges.
fn final_phi(loaded: &Loaded, x0: &[f64], unattacked: bool) -> Result<Option<Vec<f64>>> {
    let mut reference = loaded.clone();
    reference.scenario.controller.kind = ControllerKind::Paper;
    reference.scenario.plant.x0 = x0.to_vec();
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

/// The resilient loop's operating point Φ* from `x0`, and which run it came from: its run
/// without attack, else its run under the scenario's attack; None when both diverge.
pub fn operating_point(loaded: &Loaded, x0: &[f64]) -> Result<Option<(Vec<f64>, MatchReference)>> {
    if let Some(phi) = final_phi(loaded, x0, true)? {
        return Ok(Some((phi, MatchReference::Unattacked)));
    }
    Ok(final_phi(loaded, x0, false)?.map(|phi| (phi, MatchReference::Attacked)))
}

/// [`operating_point`] from the scenario's own x(0), without saying which run.
pub fn resilient_operating_point(loaded: &Loaded) -> Result<Option<Vec<f64>>> {
    let x0 = loaded.scenario.plant.x0.clone();
    Ok(operating_point(loaded, &x0)?.map(|(phi, _)| phi))
}

/// Whether `loaded` runs the gain-matched baseline with gains found by the rule (not given).
pub fn is_matched(loaded: &Loaded) -> bool {
    let c = &loaded.scenario.controller;
    c.kind == ControllerKind::Baseline
        && (c.params.baseline.c.is_none() || c.gain_match.reference.is_some())
}

/// Applies the gain-matching rule: fills `params.baseline.c` and `gain_match` when the
/// gain-matched baseline runs without gains of its own, or when its gains were matched from
/// another reference start than the rule now names; anything else is left as it is.
pub fn resolve(loaded: &mut Loaded) -> Result<()> {
    if !is_matched(loaded) {
        return Ok(());
    }
    let spec = &loaded.scenario.controller;
    let gm = &spec.gain_match;
    let start = gm.reference_start(&loaded.scenario.plant.x0).to_vec();
    if spec.params.baseline.c.is_some() && gm.x0.as_deref() == Some(start.as_slice()) {
        return Ok(());
    }
    let n = loaded.scenario.plant.order;
    let found = operating_point(loaded, &start)?;
    let spec = &mut loaded.scenario.controller;
    spec.gain_match.x0 = Some(start);
    let Some((phi, reference)) = found else {
        tracing::warn!(
            "gain matching: the resilient loop diverges with and without the attack, so it has \
             no operating point; the baseline keeps c unmatched"
        );
        spec.params.baseline.c = Some(spec.params.c.clone());
        spec.gain_match.reference = Some(MatchReference::Unmatched);
        spec.gain_match.phi_star = None;
        return Ok(());
    };
    let c = cpsloop_controller::baseline::matched_gains(&spec.params, n, &phi);
    tracing::debug!(?phi, ?c, "gain-matched baseline");
    spec.params.baseline.c = Some(c);
    spec.gain_match.reference = Some(reference);
    spec.gain_match.phi_star = Some(phi);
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
        let x0 = loaded.scenario.plant.x0.clone();
        assert_eq!(final_phi(&loaded, &x0, true).unwrap(), None);
        let attacked = final_phi(&loaded, &x0, false).unwrap().unwrap();
        assert_eq!(resilient_operating_point(&loaded).unwrap(), Some(attacked));
    }

    fn baseline(set: Vec<(&str, toml::Value)>) -> Loaded {
        ScenarioOpts {
            controller: Some(ControllerKind::Baseline),
            steps: Some(2000),
            set: set.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
            ..ScenarioOpts::default()
        }
        .load()
        .unwrap()
    }

    fn x0(v: [f64; 2]) -> toml::Value {
        toml::Value::try_from(v.to_vec()).unwrap()
    }

    #[test]
    fn phi_star_is_the_phi_in_force_at_the_last_sample_before_its_update() {
        let matched = baseline(vec![]);
        let gm = &matched.scenario.controller.gain_match;
        assert_eq!(gm.reference, Some(MatchReference::Unattacked));
        assert_eq!(gm.x0.as_deref(), Some(&[0.5, -0.5][..]));
        let mut reference = matched.clone();
        reference.scenario.controller.kind = ControllerKind::Paper;
        reference.scenario.attack = "none".into();
        reference.profile = builtin_profile("none").unwrap();
        let mut rows = Vec::new();
        simulate(&reference, |row| {
            rows.push(row.controller.big_phi[..2].to_vec());
            Ok(())
        })
        .unwrap();
        assert_eq!(rows.len(), 2000);
        assert_eq!(gm.phi_star.as_ref(), Some(&rows[1999]));
        assert_ne!(rows[1999], rows[1998]);
    }

    #[test]
    fn nominal_keeps_the_gains_over_starts_and_per_start_matches_again() {
        let nominal = baseline(vec![]);
        let c = nominal.scenario.controller.params.baseline.c.clone();
        let mut moved = nominal.clone();
        moved.scenario.plant.x0 = vec![1.0, -1.0];
        resolve(&mut moved).unwrap();
        assert_eq!(moved.scenario.controller.params.baseline.c, c);
        // The same start set on the scenario itself: the scenario's x(0) is its nominal one.
        let direct = baseline(vec![("plant.x0", x0([1.0, -1.0]))]);
        assert_ne!(direct.scenario.controller.params.baseline.c, c);
        // ... unless the nominal start is pinned: then it equals the ensemble's run.
        let pinned = baseline(vec![
            ("plant.x0", x0([1.0, -1.0])),
            ("controller.gain_match.x0", x0([0.5, -0.5])),
        ]);
        assert_eq!(pinned.scenario, moved.scenario);
        // per-start: the ensemble's run from a start equals the scenario loaded at that start.
        let rule = ("controller.gain_match.rule", toml::Value::from("per-start"));
        let mut per_start = baseline(vec![rule.clone()]);
        per_start.scenario.plant.x0 = vec![1.0, -1.0];
        resolve(&mut per_start).unwrap();
        let direct = baseline(vec![rule, ("plant.x0", x0([1.0, -1.0]))]);
        assert_eq!(per_start.scenario, direct.scenario);
        // A resolved scenario loads again to itself (the roles of `run` load it from a file).
        let text = toml::to_string(&direct.scenario).unwrap();
        let again = cpsloop_common::scenario::Scenario::from_toml(&text, &[]).unwrap();
        assert_eq!(again, direct.scenario);
    }
}
