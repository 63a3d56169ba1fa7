//! "Where resilience matters": every attack family swept in magnitude (and frequency), for
//! every controller and preset, each cell an ensemble of initial states. The study runs
//! in-process on a thread pool; tables, the "wins" comparison and figures are computed from
//! its cells.

mod figure;
mod mechanisms;
mod mechanisms_table;
mod robust;
mod table;
mod wins;

pub use figure::figures;
pub use mechanisms::{
    attacks as mechanism_attacks, mechanisms_run_count, run_mechanisms, variants, MechCell,
    MechStudy, Variant, LARGE_GAMMA1, PRINTED_GAMMA1,
};
pub use mechanisms_table::{mechanisms_csv, mechanisms_markdown, verdict, DIVERGED_SHIFT};
pub use robust::{
    default_timings, paper_scaled, parse_timings, robust_csv, robust_markdown, robust_run_count,
    run_robustness, RobustPlan, RobustRow, Timing, DEFAULT_SCALES,
};
pub use table::{csv, json, markdown, Row, CSV_HEADER};
pub use wins::{beats, comparisons, Comparison, RESILIENT};

use std::collections::HashMap;

use anyhow::{bail, Context, Result};
use cpsloop_attacker::{Family, FamilyContext, Point};
use cpsloop_common::profile::AttackProfileSpec;

use crate::ensemble::{at_start, EnsembleStats, Starts};
use crate::parallel::parallel_map;
use cpsloop_runtime::load::{ControllerKind, Loaded, ScenarioOpts};
use cpsloop_runtime::sim::simulate;
use cpsloop_runtime::summary::GainMatchSummary;

/// The points of one family in a study.
#[derive(Debug, Clone, PartialEq)]
pub struct FamilyPlan {
    /// The attack family.
    pub family: Family,
    /// Its magnitudes m.
    pub magnitudes: Vec<f64>,
    /// Empty for a family without a frequency.
    pub omegas: Vec<f64>,
}

impl FamilyPlan {
    /// The family's default magnitudes and frequencies (at sample period `dt`).
    pub fn default_for(family: Family, dt: f64) -> Self {
        Self {
            family,
            magnitudes: family.default_magnitudes(),
            omegas: family.default_omegas(dt),
        }
    }

    /// Every (m, ω), m varying slowest.
    pub fn points(&self) -> Vec<Point> {
        let omegas: Vec<Option<f64>> = if self.omegas.is_empty() {
            vec![None]
        } else {
            self.omegas.iter().copied().map(Some).collect()
        };
        self.magnitudes
            .iter()
            .flat_map(|&m| omegas.iter().map(move |&omega| Point { m, omega }))
            .collect()
    }
}

/// What a study runs.
#[derive(Debug, Clone)]
pub struct Study {
    /// The families and their points.
    pub families: Vec<FamilyPlan>,
    /// The controllers each point runs.
    pub controllers: Vec<ControllerKind>,
    /// The controller presets each point runs.
    pub presets: Vec<String>,
    /// The initial states x(0) of each cell's ensemble.
    pub starts: Starts,
    /// The band threshold of [`EnsembleStats::frac_band_within`].
    pub band_threshold: f64,
}

/// The name a controller has on the command line (`paper`, `baseline`, …).
pub fn controller_name(c: ControllerKind) -> String {
    c.name().to_string()
}

/// The controllers a study compares by default: the paper's scheme and both baselines (the
/// extension beyond the paper, `signed`, only when asked for).
pub fn all_controllers() -> Vec<ControllerKind> {
    ControllerKind::PAPER_AND_BASELINES.to_vec()
}

/// One cell: a family point, a controller and a preset, summarised over the starts.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The attack family.
    pub family: Family,
    /// Its point (m, ω).
    pub point: Point,
    /// The controller's name.
    pub controller: String,
    /// The preset's name.
    pub preset: String,
    /// The name of the family's profile at the point.
    pub profile: String,
    /// The ensemble's statistics.
    pub stats: EnsembleStats,
}

/// The context the families are generated in for this scenario.
pub fn family_context(loaded: &Loaded) -> FamilyContext {
    let s = &loaded.scenario;
    let h = &s.plant.hysteresis;
    FamilyContext {
        horizon: s.horizon(),
        dt: s.dt,
        actuator_slope: if h.enabled { h.phi } else { 1.0 },
    }
}

/// What decides a run besides x(0): two generated profiles with the same components run
/// identically (every family's m = 0 is the same empty profile), so they run once.
fn profile_key(p: &AttackProfileSpec) -> String {
    let mut p = p.clone();
    p.name.clear();
    p.description.clear();
    p.to_toml()
}

/// A cell before it ran.
struct Planned {
    family: Family,
    point: Point,
    controller: String,
    preset: String,
    profile: String,
    /// Position of the point within its family.
    at: usize,
    job: usize,
}

/// The scenarios to run (one per distinct (preset, controller, profile)) and the cells.
fn plan(base: &ScenarioOpts, study: &Study) -> Result<(Vec<Loaded>, Vec<Planned>)> {
    let mut jobs: Vec<Loaded> = Vec::new();
    let mut index: HashMap<(usize, usize, String), usize> = HashMap::new();
    let mut cells = Vec::new();
    for (pi, preset) in study.presets.iter().enumerate() {
        for (ci, &controller) in study.controllers.iter().enumerate() {
            let opts = ScenarioOpts {
                preset: Some(preset.clone()),
                controller: Some(controller),
                ..base.clone()
            };
            let loaded = opts.load().with_context(|| format!("--preset {preset}"))?;
            if !loaded.scenario.timeline.is_empty() {
                bail!(
                    "the scenario has a timeline of attack swaps; the resilience study sets the \
                     attack itself: remove the timeline"
                );
            }
            let ctx = family_context(&loaded);
            for plan in &study.families {
                for (at, point) in plan.points().into_iter().enumerate() {
                    let spec = plan.family.profile(point, &ctx)?;
                    let key = (pi, ci, profile_key(&spec));
                    let job = match index.get(&key) {
                        Some(&j) => j,
                        None => {
                            let mut l = loaded.clone();
                            l.scenario.attack = spec.name.clone();
                            l.profile = spec.clone();
                            l.compiled_profile()?;
                            jobs.push(l);
                            index.insert(key, jobs.len() - 1);
                            jobs.len() - 1
                        }
                    };
                    cells.push(Planned {
                        family: plan.family,
                        point,
                        controller: controller_name(controller),
                        preset: preset.clone(),
                        profile: spec.name,
                        at,
                        job,
                    });
                }
            }
        }
    }
    Ok((jobs, cells))
}

/// The gain-matched baseline's rule and gains for each preset of `presets` (empty when the
/// study runs no `baseline`): what resilience.json records.
pub fn gain_matches(
    base: &ScenarioOpts,
    presets: &[String],
    controllers: &[ControllerKind],
) -> Result<Vec<(String, GainMatchSummary)>> {
    if !controllers.contains(&ControllerKind::Baseline) {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for preset in presets {
        let loaded = ScenarioOpts {
            preset: Some(preset.clone()),
            controller: Some(ControllerKind::Baseline),
            ..base.clone()
        }
        .load()
        .with_context(|| format!("--preset {preset}"))?;
        if let Some(g) = GainMatchSummary::of(&loaded.scenario) {
            out.push((preset.clone(), g));
        }
    }
    Ok(out)
}

/// The page's gain-matching paragraph: which rule and which gains the baseline ran with.
pub fn gain_match_text(matches: &[(String, GainMatchSummary)]) -> String {
    matches
        .iter()
        .map(|(preset, g)| {
            format!(
                "\n\nGain-matched baseline, preset {preset}: {}.",
                g.describe()
            )
        })
        .collect()
}

/// How many runs `study` takes (distinct scenarios × starts), for a progress bar.
pub fn run_count(base: &ScenarioOpts, study: &Study) -> Result<usize> {
    let (jobs, _) = plan(base, study)?;
    let n = jobs.first().map_or(0, |l| l.scenario.plant.order);
    Ok(jobs.len() * study.starts.states(n)?.len())
}

/// Every scenario from every start, on up to `jobs` threads, scenario by scenario (the starts
/// of one scenario together); `done()` is called as each run finishes.
pub(crate) fn run_at_starts(
    scenarios: &[&Loaded],
    states: &[Vec<f64>],
    jobs: usize,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<cpsloop_common::metrics::RunMetrics>> {
    let work: Vec<(usize, usize)> = (0..scenarios.len())
        .flat_map(|j| (0..states.len()).map(move |s| (j, s)))
        .collect();
    parallel_map(
        &work,
        jobs,
        &|&(j, s)| {
            let l = scenarios[j];
            let res = simulate(&at_start(l, &states[s])?, |_| Ok(())).with_context(|| {
                format!(
                    "attack {}, controller {}, x(0) = {:?}",
                    l.scenario.attack,
                    l.scenario.controller.kind.name(),
                    states[s]
                )
            })?;
            Ok(res.metrics)
        },
        &|_, _| done(),
    )
}

/// Runs the study on up to `jobs` threads; `done()` is called as each run finishes. Cells come
/// back family by family, point by point, in the order of `study`'s presets and controllers.
pub fn run_study(
    base: &ScenarioOpts,
    study: &Study,
    jobs: usize,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<Cell>> {
    let (scenarios, planned) = plan(base, study)?;
    let Some(first) = scenarios.first() else {
        return Ok(Vec::new());
    };
    let states = study.starts.states(first.scenario.plant.order)?;
    let metrics = run_at_starts(&scenarios.iter().collect::<Vec<_>>(), &states, jobs, done)?;
    let stats: Vec<EnsembleStats> = metrics
        .chunks(states.len())
        .map(|runs| EnsembleStats::of(runs, study.band_threshold))
        .collect();
    let mut planned = planned;
    // Family by family, point by point; presets and controllers keep their order in a point.
    let fam_pos = |f: Family| study.families.iter().position(|p| p.family == f);
    planned.sort_by_key(|p| (fam_pos(p.family), p.at));
    Ok(planned
        .into_iter()
        .map(|p| Cell {
            family: p.family,
            point: p.point,
            controller: p.controller,
            preset: p.preset,
            profile: p.profile,
            stats: stats[p.job].clone(),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_vary_the_magnitude_slowest() {
        let p = FamilyPlan {
            family: Family::SensorFast,
            magnitudes: vec![0.0, 0.5],
            omegas: vec![1.0, 10.0],
        };
        let pts: Vec<(f64, Option<f64>)> = p.points().iter().map(|p| (p.m, p.omega)).collect();
        assert_eq!(
            pts,
            vec![
                (0.0, Some(1.0)),
                (0.0, Some(10.0)),
                (0.5, Some(1.0)),
                (0.5, Some(10.0))
            ]
        );
        let b = FamilyPlan::default_for(Family::Bias, 1e-3);
        assert!(b.points().iter().all(|p| p.omega.is_none()));
    }

    #[test]
    fn controller_names_are_the_command_line_ones() {
        let names: Vec<String> = all_controllers().into_iter().map(controller_name).collect();
        assert!(names.contains(&RESILIENT.to_string()), "{names:?}");
        assert!(names.len() >= 2);
    }
}
