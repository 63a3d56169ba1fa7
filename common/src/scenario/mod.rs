//! Scenario configuration: plant, attack, controller preset, ETM, dt, steps, seed, initial
//! conditions. Loaded from TOML (merged over the built-in default scenario), overridden by CLI
//! options, and validated before anything runs.

use serde::{Deserialize, Serialize};
use toml::Value;

use crate::error::{ConfigError, ConfigErrors};
use crate::preset::{ControllerParams, BASELINE_TUNED_PRESET, PRESET_NAMES};
use crate::toml_merge::{merge, set_path};
use crate::MAX_ORDER;

mod gain_match;
mod kinds;
mod plant;
mod repair;

pub use gain_match::{GainMatch, GainMatchRule, MatchReference};
pub use kinds::{ControllerKind, EtmKind, UnknownName};
pub use plant::{DisturbanceSpec, HysteresisSpec, PlantModelSpec, PlantSpec, SwitchingSpec};
use repair::{deserialize_all, is_under};

/// The controller of a scenario: which one runs and its resolved parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Which controller runs.
    pub kind: ControllerKind,
    /// Name of the preset the parameters started from (`paper` or `tuned`).
    pub preset: String,
    /// The resolved parameters (the preset with the file's `[controller.params]` over it).
    pub params: ControllerParams,
    /// How the gain-matched baseline's c^b are found, and what was found (docs/EQUATIONS.md,
    /// "Fair baseline"); only `kind = "baseline"` without `params.baseline.c` uses it.
    #[serde(default, skip_serializing_if = "GainMatch::is_unset")]
    pub gain_match: GainMatch,
}

/// One entry of a scenario's attack timeline: from time `t` on (the first step with
/// t_k ≥ t), profile `attack` (a built-in name or a profile file) is in force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimelineEntry {
    /// From when the entry is in force, in seconds.
    pub t: f64,
    /// The profile: a built-in name or a profile file path.
    pub attack: String,
}

/// The first step k with k · dt ≥ t (within a relative tolerance of 1e-9 steps, so that
/// t = 5.0 at dt = 1 ms is step 5000 despite rounding): where a timeline entry or a swap at
/// time t takes effect.
pub fn step_at_time(t: f64, dt: f64) -> u64 {
    let k = t / dt;
    if !(k.is_finite() && k > 0.0) {
        return 0;
    }
    (k - 1e-9 * k.max(1.0)).ceil() as u64
}

/// A complete, validated scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name of the scenario in outputs (summary, report titles).
    pub name: String,
    /// Sample period in seconds.
    pub dt: f64,
    /// Number of sample steps; the horizon is T = steps · dt.
    pub steps: u64,
    /// Seed of every random draw (random switching, random attack components, DoS).
    pub seed: u64,
    /// Attack profile: a built-in name or a profile file path.
    pub attack: String,
    /// Profile swaps at known times (applied identically by `sim` and `run`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub timeline: Vec<TimelineEntry>,
    /// The event-trigger strategy.
    pub etm: EtmKind,
    /// The controller and its parameters.
    pub controller: ControllerSpec,
    /// The plant.
    pub plant: PlantSpec,
    /// The run stops with `diverged: true` when some |x_i| exceeds this.
    pub divergence_bound: f64,
    /// The controller rejects an attacked frame with some |x̌_i| above this (an absurd
    /// magnitude), as it rejects NaN and ±inf: it keeps its last command and state.
    pub input_bound: f64,
}

/// Preset the default scenario starts from.
pub const DEFAULT_PRESET: &str = "tuned";

impl Scenario {
    /// The default scenario: the paper's section-IV example (its plant, disturbance,
    /// hysteresis, x(0), paper attack and switching ETM; 40000 steps of 1 ms, σ = 1 for 2.2 s
    /// then σ = 2 for 1.8 s, as public codes of this family do) with the paper's controller
    /// under the [`DEFAULT_PRESET`] (`tuned`) parameters, not the paper's printed ones (preset
    /// `paper`). Named `paper-example` in outputs, for the example it runs.
    pub fn default_scenario() -> Self {
        Self {
            name: "paper-example".into(),
            dt: 0.001,
            steps: 40_000,
            seed: 1,
            attack: "paper".into(),
            timeline: Vec::new(),
            etm: EtmKind::Switching,
            controller: ControllerSpec {
                kind: ControllerKind::Paper,
                preset: DEFAULT_PRESET.into(),
                params: ControllerParams::tuned(),
                gain_match: GainMatch::default(),
            },
            plant: PlantSpec {
                order: 2,
                model: PlantModelSpec::Paper,
                disturbance: DisturbanceSpec::Paper,
                hysteresis: HysteresisSpec {
                    enabled: true,
                    omega: 2.0,
                    phi: 0.5,
                    xi: 1.0,
                    u0: 0.0,
                },
                switching: SwitchingSpec::Periodic {
                    dwell: vec![2.2, 1.8],
                },
                x0: vec![0.5, -0.5],
                substeps: 1,
            },
            divergence_bound: 1e3,
            input_bound: 1e6,
        }
    }

    /// Resolves a scenario: the default scenario, then the user's file (if any), then CLI
    /// overrides `(dotted key, value)`; then the controller preset named by
    /// `controller.preset` with the user's `[controller.params]` over it; then validation.
    pub fn resolve(user: Option<Value>, overrides: &[(&str, Value)]) -> Result<Self, ConfigErrors> {
        let mut merged = Value::try_from(Self::default_scenario())
            .map_err(|e| ConfigError::new("scenario", "default", e.to_string()))?;
        if let Some(Value::Table(t)) = merged.get_mut("controller") {
            t.remove("params");
        }
        if let Some(u) = user {
            merge(&mut merged, u);
        }
        for (k, v) in overrides {
            set_path(&mut merged, k, v.clone());
        }
        let controller = merged.get("controller");
        let kind = controller
            .and_then(|c| c.get("kind"))
            .and_then(Value::as_str);
        let preset_name = if kind == Some(ControllerKind::BaselineTuned.name()) {
            // The tuned baseline carries its own parameter set.
            BASELINE_TUNED_PRESET.to_string()
        } else {
            controller
                .and_then(|c| c.get("preset"))
                .and_then(Value::as_str)
                .unwrap_or(DEFAULT_PRESET)
                .to_string()
        };
        set_path(
            &mut merged,
            "controller.preset",
            Value::String(preset_name.clone()),
        );
        let mut errs = ConfigErrors::default();
        let preset = ControllerParams::preset(&preset_name).unwrap_or_else(|| {
            errs.push(ConfigError::new(
                "controller.preset",
                format!("{preset_name:?}"),
                format!("one of {}", PRESET_NAMES.join(", ")),
            ));
            ControllerParams::tuned()
        });
        let mut params = Value::try_from(preset)
            .map_err(|e| ConfigError::new("controller.params", "preset", e.to_string()))?;
        let mut defaults = Value::try_from(Self::default_scenario())
            .map_err(|e| ConfigError::new("scenario", "default", e.to_string()))?;
        set_path(&mut defaults, "controller.params", params.clone());
        if let Some(Value::Table(c)) = merged.get_mut("controller") {
            if let Some(user_params) = c.remove("params") {
                merge(&mut params, user_params);
            }
        }
        set_path(&mut merged, "controller.params", params);
        let (scenario, repaired) = deserialize_all(merged, &defaults, &mut errs);
        if let Some(scenario) = &scenario {
            if let Err(more) = scenario.validate() {
                // A key repaired with its default after a type error is reported once, as
                // written; what validation says about the stand-in value is left out.
                errs.0.extend(
                    more.0
                        .into_iter()
                        .filter(|e| !repaired.iter().any(|r| is_under(&e.key, r))),
                );
            }
        }
        errs.into_result()?;
        scenario.ok_or_else(|| {
            ConfigErrors::from(ConfigError::new("scenario", "", "could not be read"))
        })
    }

    /// Parses a scenario file's text and resolves it (see [`Scenario::resolve`]).
    pub fn from_toml(text: &str, overrides: &[(&str, Value)]) -> Result<Self, ConfigErrors> {
        let user: Value = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|span| {
                    let before = &text[..span.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                    format!("line {line}, column {column}")
                })
                .unwrap_or_default();
            ConfigError::new("TOML syntax", at, e.message().trim().to_string())
        })?;
        Self::resolve(Some(user), overrides)
    }

    /// Final time T = steps · dt.
    pub fn horizon(&self) -> f64 {
        self.steps as f64 * self.dt
    }
}

pub mod diff;
mod validate;

#[cfg(test)]
mod tests;
