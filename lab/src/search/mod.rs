//! Parameter search for presets: random exploration of a [`Space`], then local refinement
//! around the best point, each candidate scored on an ensemble of starts x(0) by
//! [`Targets::score`]. Deterministic for a seed. The same budget is given to every space, so a
//! baseline is tuned with the same effort as the method it is compared with.

mod objective;
mod space;

pub use objective::Targets;
pub use space::{builtin_names, builtin_text, set_param, Param, Space, SpaceError};

use anyhow::Result;
use cpsloop_common::metrics::RunMetrics;
use cpsloop_common::preset::ControllerParams;

use crate::ensemble::{run_states, EnsembleStats, SplitMix64};
use cpsloop_runtime::load::Loaded;

/// How a search spends its budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchConfig {
    /// Candidates evaluated in all (the first is the space's starting point).
    pub budget: usize,
    /// Seed of the draws and perturbations.
    pub seed: u64,
    /// Fraction of the budget drawn uniformly in the space before refinement starts.
    pub explore: f64,
    /// Threads for the starts of one candidate.
    pub jobs: usize,
}

/// One evaluated candidate.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Its place in the search (0: the space's starting point).
    pub index: usize,
    /// The point in the unit cube of the space.
    pub unit: Vec<f64>,
    /// The parameter values, in the space's order.
    pub values: Vec<f64>,
    /// The controller parameters with the values set.
    pub params: ControllerParams,
    /// None when the parameters were refused or a run failed (`error` says why).
    pub stats: Option<EnsembleStats>,
    /// True when a screening start diverged, so the other starts were not run.
    pub screened_out: bool,
    /// Its score (lower is better; see [`Targets::score`]).
    pub score: f64,
    /// True when it meets every target.
    pub met: bool,
    /// Why the parameters were refused or a run failed.
    pub error: Option<String>,
}

/// What the candidates run on: the scenario, the starts and which of them screen first.
pub struct Bench<'a> {
    /// The scenario the candidates run.
    pub loaded: &'a Loaded,
    /// The initial states x(0) of each candidate's ensemble.
    pub states: &'a [Vec<f64>],
    /// Indices into `states` run first; if one diverges the rest are skipped.
    pub screen: &'a [usize],
    /// What the candidates are scored against.
    pub targets: Targets,
}

fn gaussian(rng: &mut SplitMix64) -> f64 {
    let u1 = rng.next_f64().max(1e-300);
    let u2 = rng.next_f64();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

impl Bench<'_> {
    fn runs(
        &self,
        params: &ControllerParams,
        which: &[Vec<f64>],
        jobs: usize,
    ) -> Result<Vec<RunMetrics>> {
        let mut l = self.loaded.clone();
        l.scenario.controller.params = params.clone();
        run_states(&l, which, jobs, &|_| {})
    }

    /// Evaluates `params` (screening starts first).
    pub fn evaluate(
        &self,
        index: usize,
        unit: Vec<f64>,
        values: Vec<f64>,
        params: ControllerParams,
        jobs: usize,
    ) -> Candidate {
        let mut c = Candidate {
            index,
            unit,
            values,
            params,
            stats: None,
            screened_out: false,
            score: f64::INFINITY,
            met: false,
            error: None,
        };
        let screen: Vec<Vec<f64>> = self
            .screen
            .iter()
            .map(|&i| self.states[i].clone())
            .collect();
        let rest: Vec<Vec<f64>> = (0..self.states.len())
            .filter(|i| !self.screen.contains(i))
            .map(|i| self.states[i].clone())
            .collect();
        let result = self.runs(&c.params, &screen, jobs).and_then(|first| {
            if first.iter().any(|m| m.diverged) {
                return Ok((first, true));
            }
            let mut all = first;
            all.extend(self.runs(&c.params, &rest, jobs)?);
            Ok((all, false))
        });
        match result {
            Ok((runs, screened_out)) => {
                let stats = EnsembleStats::of(&runs, self.targets.band_target);
                c.score = self.targets.score(&stats);
                c.met = !screened_out && self.targets.met(&stats);
                c.screened_out = screened_out;
                c.stats = Some(stats);
            }
            Err(e) => c.error = Some(format!("{e:#}")),
        }
        c
    }
}

/// Runs the search; `progress(candidate, best)` is called after each evaluation. Returns every
/// candidate in evaluation order.
pub fn search(
    bench: &Bench,
    space: &Space,
    start: &ControllerParams,
    cfg: &SearchConfig,
    progress: &dyn Fn(&Candidate, &Candidate),
) -> Result<Vec<Candidate>> {
    let mut rng = SplitMix64::new(cfg.seed);
    let dims = space.params.len();
    let explore = ((cfg.budget as f64) * cfg.explore.clamp(0.0, 1.0)).round() as usize;
    let mut out: Vec<Candidate> = Vec::with_capacity(cfg.budget);
    let mut best: Option<usize> = None;
    for i in 0..cfg.budget {
        let unit: Vec<f64> = if i == 0 {
            space.locate(start)
        } else if i < explore.max(1) || best.is_none() {
            (0..dims).map(|_| rng.next_f64()).collect()
        } else {
            // Refinement: a Gaussian step around the best, shrinking from 0.15 to 0.02.
            let frac = (i - explore) as f64 / (cfg.budget - explore).max(1) as f64;
            let step = 0.15 + (0.02 - 0.15) * frac;
            let b = &out[best.unwrap_or(0)].unit;
            b.iter()
                .map(|u| (u + step * gaussian(&mut rng)).clamp(0.0, 1.0))
                .collect()
        };
        let values: Vec<f64> = space
            .params
            .iter()
            .zip(&unit)
            .map(|(p, &u)| p.value(u))
            .collect();
        let params = if i == 0 {
            Ok(start.clone())
        } else {
            space.apply(start, &unit)
        };
        let cand = match params {
            Ok(params) => bench.evaluate(i, unit, values, params, cfg.jobs),
            Err(e) => Candidate {
                index: i,
                unit,
                values,
                params: start.clone(),
                stats: None,
                screened_out: false,
                score: f64::INFINITY,
                met: false,
                error: Some(e.to_string()),
            },
        };
        let better = best.is_none_or(|b| cand.score < out[b].score);
        out.push(cand);
        if better {
            best = Some(i);
        }
        if let (Some(last), Some(b)) = (out.last(), best) {
            progress(last, &out[b]);
        }
    }
    Ok(out)
}

/// The best candidate (lowest score; the earliest among equals).
pub fn best(cands: &[Candidate]) -> Option<&Candidate> {
    cands
        .iter()
        .filter(|c| c.score.is_finite())
        .min_by(|a, b| a.score.total_cmp(&b.score).then(a.index.cmp(&b.index)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensemble::Starts;
    use cpsloop_runtime::load::{ControllerKind, ScenarioOpts};

    #[test]
    fn a_search_is_deterministic_and_never_worse_than_its_start() {
        let space = Space::builtin("baseline").unwrap();
        let loaded = ScenarioOpts {
            controller: Some(ControllerKind::BaselineTuned),
            steps: Some(400),
            ..ScenarioOpts::default()
        }
        .load()
        .unwrap();
        let states = Starts::Grid {
            lo: vec![-1.0, -1.0],
            hi: vec![1.0, 1.0],
            points: vec![2, 2],
        }
        .states(2)
        .unwrap();
        let bench = Bench {
            loaded: &loaded,
            states: &states,
            screen: &[0],
            targets: Targets::default(),
        };
        let start = space.start(&loaded.scenario.controller.params).unwrap();
        let cfg = SearchConfig {
            budget: 6,
            seed: 3,
            explore: 0.5,
            jobs: 2,
        };
        let a = search(&bench, &space, &start, &cfg, &|_, _| {}).unwrap();
        let b = search(&bench, &space, &start, &cfg, &|_, _| {}).unwrap();
        assert_eq!(a.len(), 6);
        let scores = |v: &[Candidate]| v.iter().map(|c| c.score).collect::<Vec<_>>();
        assert_eq!(scores(&a), scores(&b));
        // Candidate 0 is the start itself.
        assert_eq!(a[0].params, start);
        assert!(best(&a).unwrap().score <= a[0].score);
    }
}
