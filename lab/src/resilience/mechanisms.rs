//! Which mechanism does the work: the resilient scheme with one named part switched off at a
//! time (`controller.params.mechanisms`, or γ_1 moved), over the same starts and every attack
//! family of the study, each variant compared with the scheme as it is, start by start.

use anyhow::{Context, Result};
use cpsloop_attacker::{Family, Point};
use cpsloop_common::metrics::RunMetrics;
use cpsloop_common::preset::ControllerParams;
use cpsloop_common::profile::AttackProfileSpec;
use serde::Serialize;

use super::family_context;
use crate::ensemble::{at_start, EnsembleStats, PairedRatio};
use crate::parallel::parallel_map;
use cpsloop_runtime::load::{ControllerKind, Loaded, ScenarioOpts};
use cpsloop_runtime::sim::simulate;

/// The printed γ_1 of section IV (the `paper` preset).
pub const PRINTED_GAMMA1: f64 = 0.25;
/// A γ_1 large enough that tanh(·/γ_1) is linear over the operating range of (77).
pub const LARGE_GAMMA1: f64 = 10.0;

/// One variant of the scheme: a label and the change it makes to the parameters.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    /// What is switched off or moved.
    pub label: &'static str,
    /// The equations it concerns.
    pub replaces: &'static str,
    /// The change (None: the scheme as it is).
    pub apply: Option<fn(&mut ControllerParams)>,
}

/// The scheme as it is, then each part switched off (or γ_1 moved) alone.
pub fn variants() -> Vec<Variant> {
    let v = |label, replaces, apply: fn(&mut ControllerParams)| Variant {
        label,
        replaces,
        apply: Some(apply),
    };
    vec![
        Variant {
            label: "the scheme as it is",
            replaces: "",
            apply: None,
        },
        v(
            "Nussbaum gain → known direction −|N(Φ_i)|",
            "(18)(78)",
            |p| p.mechanisms.nussbaum = false,
        ),
        v("compensating signals Λ_i ≡ 0", "(7)(18)(19)", |p| {
            p.mechanisms.compensating = false
        }),
        v("command filter → α_i^f = α_i", "(6)", |p| {
            p.mechanisms.command_filter = false
        }),
        v(
            "disturbance observer Υ̂_1 ≡ 0",
            "(48)(49)(55)(56)(78)",
            |p| p.mechanisms.observer = false,
        ),
        v("tanh robust term: γ_1 → printed 0.25", "(77)", |p| {
            p.gamma1 = PRINTED_GAMMA1
        }),
        v("tanh robust term: γ_1 → 10 (linear)", "(77)", |p| {
            p.gamma1 = LARGE_GAMMA1
        }),
        v(
            "fuzzy approximator s_i ≡ 0",
            "(18)–(20)(49)(55)(78)–(80)",
            |p| p.mechanisms.fuzzy = false,
        ),
        v("event trigger → every sample", "(72)–(74)", |p| {
            p.mechanisms.event_trigger = false
        }),
    ]
}

/// The attacks of the study: no attack, the scenario's own (the paper's), and each family at
/// the middle of its nonzero default magnitudes (its default frequency).
pub fn attacks(loaded: &Loaded) -> Result<Vec<(String, AttackProfileSpec)>> {
    let ctx = family_context(loaded);
    let mut out = vec![
        (
            "none".to_string(),
            cpsloop_attacker::builtin_profile("none")?,
        ),
        (loaded.profile.name.clone(), loaded.profile.clone()),
    ];
    for f in Family::ALL {
        let ms: Vec<f64> = f
            .default_magnitudes()
            .into_iter()
            .filter(|m| *m > 0.0)
            .collect();
        let Some(&m) = ms.get(ms.len() / 2) else {
            continue;
        };
        let spec = f.profile(Point { m, omega: None }, &ctx)?;
        out.push((f.profile_name(Point { m, omega: None }), spec));
    }
    Ok(out)
}

/// One (variant, attack) cell and its paired comparison with the scheme as it is.
#[derive(Debug, Clone, Serialize)]
pub struct MechCell {
    /// The variant's label.
    pub variant: String,
    /// The equations it concerns.
    pub replaces: String,
    /// The attack profile's name.
    pub attack: String,
    /// The ensemble's statistics.
    pub stats: EnsembleStats,
    /// The reference's (the scheme as it is) diverged fraction under the same attack.
    pub reference_frac_diverged: f64,
    /// Paired ratio of the band, variant / reference.
    pub band: PairedRatio,
    /// Paired ratio of the transmissions, variant / reference.
    pub transmissions: PairedRatio,
}

/// What the study runs.
#[derive(Debug, Clone)]
pub struct MechStudy {
    /// The scenario options (preset, controller, timing, overrides).
    pub base: ScenarioOpts,
    /// The starts of every cell.
    pub states: Vec<Vec<f64>>,
    /// Band threshold of [`EnsembleStats::frac_band_within`].
    pub band_threshold: f64,
}

fn band(m: &RunMetrics) -> Option<f64> {
    (!m.diverged).then_some(m.max_abs_x_last_half).flatten()
}

fn tx(m: &RunMetrics) -> Option<f64> {
    (!m.diverged).then_some(m.transmissions as f64)
}

/// The scenarios: attack by attack, variant by variant.
fn scenarios(study: &MechStudy) -> Result<Vec<(Variant, String, Loaded)>> {
    let loaded = ScenarioOpts {
        controller: Some(study.base.controller.unwrap_or(ControllerKind::Paper)),
        ..study.base.clone()
    }
    .load()?;
    let mut out = Vec::new();
    for (name, spec) in attacks(&loaded)? {
        for v in variants() {
            let mut l = loaded.clone();
            if let Some(apply) = v.apply {
                apply(&mut l.scenario.controller.params);
            }
            l.scenario.attack = spec.name.clone();
            l.profile = spec.clone();
            l.compiled_profile()
                .with_context(|| format!("attack {name}"))?;
            out.push((v, name.clone(), l));
        }
    }
    Ok(out)
}

/// Runs the study on up to `jobs` threads; `done()` after each run.
pub fn run_mechanisms(
    study: &MechStudy,
    jobs: usize,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<MechCell>> {
    let cells = scenarios(study)?;
    let k = study.states.len();
    let work: Vec<(usize, usize)> = (0..cells.len())
        .flat_map(|c| (0..k).map(move |s| (c, s)))
        .collect();
    let metrics = parallel_map(
        &work,
        jobs,
        &|&(c, s)| {
            let (v, attack, l) = &cells[c];
            let x0 = &study.states[s];
            let res = simulate(&at_start(l, x0)?, |_| Ok(()))
                .with_context(|| format!("{}, attack {attack}, x(0) = {x0:?}", v.label))?;
            Ok(res.metrics)
        },
        &|_, _| done(),
    )?;
    let runs: Vec<&[RunMetrics]> = metrics.chunks(k.max(1)).collect();
    let per_attack = variants().len();
    Ok(cells
        .iter()
        .enumerate()
        .map(|(c, (v, attack, _))| {
            let reference = runs[c - c % per_attack];
            let mine = runs[c];
            let values = |f: fn(&RunMetrics) -> Option<f64>, r: &[RunMetrics]| {
                r.iter().map(f).collect::<Vec<_>>()
            };
            let ref_stats = EnsembleStats::of(reference, study.band_threshold);
            MechCell {
                variant: v.label.to_string(),
                replaces: v.replaces.to_string(),
                attack: attack.clone(),
                stats: EnsembleStats::of(mine, study.band_threshold),
                reference_frac_diverged: ref_stats.frac_diverged,
                band: PairedRatio::of(&values(band, reference), &values(band, mine)),
                transmissions: PairedRatio::of(&values(tx, reference), &values(tx, mine)),
            }
        })
        .collect())
}

/// Runs the study takes, for a progress bar.
pub fn mechanisms_run_count(study: &MechStudy) -> Result<usize> {
    Ok(scenarios(study)?.len() * study.states.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_variant_switches_one_part_and_the_first_is_the_scheme() {
        let vs = variants();
        assert!(vs[0].apply.is_none());
        let paper = ControllerParams::tuned();
        for v in &vs[1..] {
            let mut p = paper.clone();
            (v.apply.unwrap())(&mut p);
            assert_ne!(p, paper, "{}", v.label);
        }
    }

    #[test]
    fn a_small_study_pairs_every_variant_with_the_scheme_as_it_is() {
        let study = MechStudy {
            base: ScenarioOpts {
                steps: Some(300),
                ..ScenarioOpts::default()
            },
            states: vec![vec![0.5, -0.5], vec![-0.3, 0.2]],
            band_threshold: 0.05,
        };
        let cells = run_mechanisms(&study, 2, &|| {}).unwrap();
        assert_eq!(cells.len(), variants().len() * (Family::ALL.len() + 2));
        let first = &cells[0];
        assert_eq!(first.attack, "none");
        if let Some(d) = first.band.ratio {
            assert_eq!((d.p10, d.median, d.p90), (1.0, 1.0, 1.0));
        }
    }
}
