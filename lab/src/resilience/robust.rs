//! Robustness beside the attack families: the paper's attack scaled by k (every a_i and ϱ_u
//! multiplied by k), at several timings (sample period dt × samples, e.g. the 20 s reading of
//! "40000 samples" at 0.5 ms beside 40 s at 1 ms), for every controller and preset, each cell
//! an ensemble of the study's starts.

use anyhow::{bail, Context, Result};
use cpsloop_attacker::builtin_profile;
use cpsloop_common::profile::{AttackComponent, AttackProfileSpec, PerState};
use serde::Serialize;

use super::table::sig;
use crate::ensemble::{EnsembleStats, Starts};
use cpsloop_runtime::load::{ControllerKind, Loaded, ScenarioOpts};

/// One timing: sample period and number of samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Timing {
    /// Sample period in seconds.
    pub dt: f64,
    /// Number of samples; the horizon is steps · dt.
    pub steps: u64,
}

impl Timing {
    /// Parses `DTxSTEPS` (e.g. `0.0005x40000`).
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || {
            anyhow::anyhow!(
                "--timings: `{text}` is not DTxSTEPS (a sample period in (0, 0.1] s and a \
                 whole number of samples ≥ 1, e.g. 0.0005x40000)"
            )
        };
        let (dt, steps) = text.trim().split_once('x').ok_or_else(bad)?;
        let dt: f64 = dt.trim().parse().map_err(|_| bad())?;
        let steps: u64 = steps.trim().parse().map_err(|_| bad())?;
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) || steps == 0 {
            return Err(bad());
        }
        Ok(Self { dt, steps })
    }

    /// The horizon T = steps · dt in seconds.
    pub fn horizon(&self) -> f64 {
        self.steps as f64 * self.dt
    }
}

/// A comma-separated list of [`Timing::parse`] items.
pub fn parse_timings(text: &str) -> Result<Vec<Timing>> {
    text.split(',').map(Timing::parse).collect()
}

/// The default timings beside the scenario's own: the 20 s reading of 40000 samples
/// (0.5 ms × 40000), and the 40 s horizon at 0.5 ms and at 2 ms.
pub fn default_timings(own: Timing) -> Vec<Timing> {
    let mut v = vec![own];
    for t in [
        Timing {
            dt: 0.0005,
            steps: 40_000,
        },
        Timing {
            dt: 0.0005,
            steps: 80_000,
        },
        Timing {
            dt: 0.002,
            steps: 20_000,
        },
    ] {
        if !v.contains(&t) {
            v.push(t);
        }
    }
    v
}

/// The default scales of the paper attack: ×1, ×2, ×3.
pub const DEFAULT_SCALES: [f64; 3] = [1.0, 2.0, 3.0];

/// The paper's attack (profile `paper`) with every sensor scale a_i and the injection ϱ_u
/// multiplied by `k` (k = 1: the profile itself). Assumption 1 (1 + a_i > 0) is checked when
/// the profile is compiled; for the paper attack it holds for k < 10/3.
pub fn paper_scaled(k: f64) -> Result<AttackProfileSpec> {
    if !(k.is_finite() && k >= 0.0) {
        bail!("--paper-scales: {k} is not a finite number ≥ 0");
    }
    let mut spec = builtin_profile("paper")?;
    if k == 1.0 {
        return Ok(spec);
    }
    let scale = |e: &str| format!("{k}*({e})");
    for c in &mut spec.components {
        match c {
            AttackComponent::SensorScale { a, .. } => {
                *a = match a {
                    PerState::All(e) => PerState::All(scale(e)),
                    PerState::Each(v) => PerState::Each(v.iter().map(|e| scale(e)).collect()),
                }
            }
            AttackComponent::ActuatorInject { rho, .. } => *rho = scale(rho),
            _ => {}
        }
    }
    spec.name = format!("paper-x{k}");
    spec.description = format!("the paper's attack, every a_i and ϱ_u multiplied by {k}");
    Ok(spec)
}

/// What the robustness grid runs.
#[derive(Debug, Clone)]
pub struct RobustPlan {
    /// Scales k of the paper attack.
    pub scales: Vec<f64>,
    /// Timings (dt, samples).
    pub timings: Vec<Timing>,
    /// Controllers.
    pub controllers: Vec<ControllerKind>,
    /// Presets.
    pub presets: Vec<String>,
    /// Starts of every cell.
    pub starts: Starts,
    /// Band threshold of [`EnsembleStats::frac_band_within`].
    pub band_threshold: f64,
}

/// One cell of the robustness grid.
#[derive(Debug, Clone, Serialize)]
pub struct RobustRow {
    /// The preset.
    pub preset: String,
    /// The controller.
    pub controller: String,
    /// Scale k of the paper attack.
    pub scale: f64,
    /// The timing.
    pub timing: Timing,
    /// The ensemble's statistics.
    pub stats: EnsembleStats,
}

/// The scenarios of the grid, in (preset, controller, timing, scale) order.
fn scenarios(base: &ScenarioOpts, plan: &RobustPlan) -> Result<Vec<(RobustRow, Loaded)>> {
    let mut out = Vec::new();
    for preset in &plan.presets {
        for &controller in &plan.controllers {
            for &timing in &plan.timings {
                let opts = ScenarioOpts {
                    preset: Some(preset.clone()),
                    controller: Some(controller),
                    dt: Some(timing.dt),
                    steps: Some(timing.steps),
                    ..base.clone()
                };
                let loaded = opts
                    .load()
                    .with_context(|| format!("--preset {preset}, timing {}", label(&timing)))?;
                for &k in &plan.scales {
                    let mut l = loaded.clone();
                    l.profile = paper_scaled(k)?;
                    l.scenario.attack = l.profile.name.clone();
                    l.compiled_profile()
                        .with_context(|| format!("the paper attack ×{k}"))?;
                    let row = RobustRow {
                        preset: preset.clone(),
                        controller: controller.name().to_string(),
                        scale: k,
                        timing,
                        stats: EnsembleStats::of(&[], plan.band_threshold),
                    };
                    out.push((row, l));
                }
            }
        }
    }
    Ok(out)
}

/// Runs of the grid (scenarios × starts), for a progress bar.
pub fn robust_run_count(base: &ScenarioOpts, plan: &RobustPlan) -> Result<usize> {
    let n = base.load()?.scenario.plant.order;
    Ok(scenarios(base, plan)?.len() * plan.starts.states(n)?.len())
}

/// Runs the grid on up to `jobs` threads; `done()` is called as each run finishes.
pub fn run_robustness(
    base: &ScenarioOpts,
    plan: &RobustPlan,
    jobs: usize,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<RobustRow>> {
    let cells = scenarios(base, plan)?;
    let Some((_, first)) = cells.first() else {
        return Ok(Vec::new());
    };
    let states = plan.starts.states(first.scenario.plant.order)?;
    let loaded: Vec<&Loaded> = cells.iter().map(|(_, l)| l).collect();
    let metrics = super::run_at_starts(&loaded, &states, jobs, done)?;
    Ok(cells
        .into_iter()
        .zip(metrics.chunks(states.len()))
        .map(|((mut row, _), runs)| {
            row.stats = EnsembleStats::of(runs, plan.band_threshold);
            row
        })
        .collect())
}

fn label(t: &Timing) -> String {
    format!(
        "{} ms × {} = {} s",
        sig(t.dt * 1e3),
        t.steps,
        sig(t.horizon())
    )
}

/// The Markdown section of the grid: one table, rows by preset, controller and timing,
/// columns by scale.
pub fn robust_markdown(rows: &[RobustRow], scales: &[f64]) -> String {
    let mut out = String::from(
        "## Robustness: the paper attack scaled, the horizon and dt\n\n\
         The paper's attack with every a_i and ϱ_u multiplied by k, at each timing (sample \
         period × samples = horizon). Each cell: diverged / runs · median band [p10, p90] over \
         the runs that did not diverge · fraction of all runs within the band threshold · \
         median transmissions.\n\n| preset | controller | timing |",
    );
    for k in scales {
        out += &format!(" paper ×{} |", sig(*k));
    }
    out += "\n|---|---|---|";
    out += &"---|".repeat(scales.len());
    out += "\n";
    for chunk in rows.chunks(scales.len().max(1)) {
        let r0 = &chunk[0];
        out += &format!(
            "| {} | {} | {} |",
            r0.preset,
            r0.controller,
            label(&r0.timing)
        );
        for r in chunk {
            let s = &r.stats;
            let band = s.band.map_or("–".into(), |d| {
                format!("{} [{}, {}]", sig(d.median), sig(d.p10), sig(d.p90))
            });
            let tx = s.transmissions.map_or("–".into(), |d| sig(d.median));
            out += &format!(
                " {}/{} · {band} · {:.0} % · {tx} tx |",
                s.diverged,
                s.runs,
                100.0 * s.frac_band_within
            );
        }
        out += "\n";
    }
    out
}

/// robustness.csv: one line per cell.
pub fn robust_csv(rows: &[RobustRow]) -> String {
    let mut out = String::from(
        "preset,controller,scale,dt,steps,horizon,runs,diverged,frac_diverged,band_median,\
         band_p10,band_p90,tx_median,frac_band_within\n",
    );
    let o = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for r in rows {
        let s = &r.stats;
        out += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.preset,
            r.controller,
            r.scale,
            r.timing.dt,
            r.timing.steps,
            r.timing.horizon(),
            s.runs,
            s.diverged,
            s.frac_diverged,
            o(s.band.map(|d| d.median)),
            o(s.band.map(|d| d.p10)),
            o(s.band.map(|d| d.p90)),
            o(s.transmissions.map(|d| d.median)),
            s.frac_band_within
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timings_parse_and_the_defaults_include_the_20_s_reading() {
        let t = Timing::parse("0.0005x40000").unwrap();
        assert_eq!((t.dt, t.steps, t.horizon()), (0.0005, 40_000, 20.0));
        for bad in ["0.001", "0x10", "0.001x0", "ax1", "0.2x10"] {
            assert!(Timing::parse(bad).is_err(), "{bad}");
        }
        let own = Timing {
            dt: 0.001,
            steps: 40_000,
        };
        let d = default_timings(own);
        assert_eq!(d[0], own);
        assert!(d.contains(&t));
    }

    #[test]
    fn the_scaled_paper_attack_multiplies_every_term() {
        assert_eq!(
            paper_scaled(1.0).unwrap(),
            builtin_profile("paper").unwrap()
        );
        let p = paper_scaled(2.0).unwrap();
        assert_eq!(p.name, "paper-x2");
        let text = p.to_toml();
        assert!(text.contains("2*(0.3*cos(t))"), "{text}");
        assert!(text.contains("2*(cos(t)*x1*sin(x2))"), "{text}");
        assert!(paper_scaled(f64::NAN).is_err());
    }
}
