//! Scenario configuration: plant, attack, controller preset, ETM, dt, steps, seed, initial
//! conditions. Loaded from TOML (merged over the built-in default scenario), overridden by CLI
//! options, and validated before anything runs.

use serde::{Deserialize, Serialize};
use toml::Value;

use crate::error::{ConfigError, ConfigErrors};
use crate::expr::{state_var_names, Expr};
use crate::preset::{ControllerParams, BASELINE_TUNED_PRESET, PRESET_NAMES};
use crate::toml_merge::{merge, set_path};
use crate::MAX_ORDER;

/// Event-trigger strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EtmKind {
    /// The paper's switching threshold (72)–(74).
    Switching,
    /// |ν − v| ≥ δ|v| + μ always.
    Relative,
    /// |ν − v| ≥ μ always.
    Fixed,
    /// The time-triggered reference: ν transmitted every step, with δ = μ = 0 inside (77)
    /// (no threshold terms, as the paper's time-triggered comparison).
    Time,
    /// Every step, but ν keeps (74)'s (δ, μ) of the switching regime: the switching
    /// trigger's control law without its transmission rule.
    TimeRegime,
}

impl EtmKind {
    pub const ALL: [EtmKind; 5] = [
        Self::Switching,
        Self::Relative,
        Self::Fixed,
        Self::Time,
        Self::TimeRegime,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Self::Switching => "switching",
            Self::Relative => "relative",
            Self::Fixed => "fixed",
            Self::Time => "time",
            Self::TimeRegime => "time-regime",
        }
    }
}

/// A name that is none of an enum's names (parsing [`EtmKind`] or [`ControllerKind`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{given}` is not one of {allowed}")]
pub struct UnknownName {
    pub given: String,
    /// The accepted names, comma-separated.
    pub allowed: String,
}

/// The variant of `all` named `s` (ASCII case ignored) or, failing that, of `aliases`.
fn parse_named<T: Copy>(
    s: &str,
    all: &[T],
    name: impl Fn(T) -> &'static str,
    aliases: &[(&str, T)],
) -> Result<T, UnknownName> {
    all.iter()
        .map(|&v| (name(v), v))
        .chain(aliases.iter().copied())
        .find(|(n, _)| n.eq_ignore_ascii_case(s))
        .map(|(_, v)| v)
        .ok_or_else(|| UnknownName {
            given: s.to_string(),
            allowed: all.iter().map(|&v| name(v)).collect::<Vec<_>>().join(", "),
        })
}

impl std::str::FromStr for EtmKind {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_named(s, &Self::ALL, Self::name, &[])
    }
}

impl std::fmt::Display for EtmKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The paper's resilient scheme (section III).
    Paper,
    /// The non-resilient baseline (Fig. 7 contrast) with gains matched to the resilient
    /// loop's effective gains (docs/EQUATIONS.md, "Fair baseline"), unless
    /// `params.baseline.c` is given.
    Baseline,
    /// The baseline with its own parameter set (preset `baseline-tuned`), found by the same
    /// search and budget as the resilient presets.
    BaselineTuned,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 3] = [Self::Paper, Self::Baseline, Self::BaselineTuned];

    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Baseline => "baseline",
            Self::BaselineTuned => "baseline-tuned",
        }
    }

    /// True for the two baseline variants.
    pub fn is_baseline(self) -> bool {
        matches!(self, Self::Baseline | Self::BaselineTuned)
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = UnknownName;
    /// A name of [`ControllerKind::name`] or `resilient` (the paper's scheme).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_named(s, &Self::ALL, Self::name, &[("resilient", Self::Paper)])
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    pub kind: ControllerKind,
    /// Name of the preset the parameters started from (`paper` or `tuned`).
    pub preset: String,
    /// The resolved parameters (the preset with the file's `[controller.params]` over it).
    pub params: ControllerParams,
}

/// Mode dynamics f_{σ,i}.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantModelSpec {
    /// The paper's section-IV example (n = 2, M = 2), in native code.
    Paper,
    /// User expressions: `modes[s][i]` is f_{s+1,i+1}(t, x1..x_{i+1}).
    Expr { modes: Vec<Vec<String>> },
}

/// External disturbance d(x, t) on the last state equation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DisturbanceSpec {
    None,
    /// d = 0.5 sin(x1 x2) sin(3t) (section IV).
    Paper,
    Expr {
        d: String,
    },
}

/// Backlash-like hysteresis du_s/dt = ω|dv/dt|(φ v − u_s) + ξ dv/dt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HysteresisSpec {
    /// false: u_s = v (no actuator nonlinearity).
    pub enabled: bool,
    pub omega: f64,
    pub phi: f64,
    pub xi: f64,
    /// u_s(0) (with v(0) = 0).
    pub u0: f64,
}

/// Switching signal σ(t) ∈ {1..M}.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SwitchingSpec {
    /// Modes 1..M in turn, mode s held for `dwell[s−1]` seconds.
    Periodic { dwell: Vec<f64> },
    /// Mode `modes[j]` from `times[j]` on (times increasing, `times[0]` = 0).
    Schedule { times: Vec<f64>, modes: Vec<u32> },
    /// A random different mode after a dwell drawn uniformly in [min_dwell, max_dwell], from
    /// the scenario seed.
    Random { min_dwell: f64, max_dwell: f64 },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// System order n ≥ 2.
    pub order: usize,
    pub model: PlantModelSpec,
    pub disturbance: DisturbanceSpec,
    pub hysteresis: HysteresisSpec,
    pub switching: SwitchingSpec,
    /// x(0).
    pub x0: Vec<f64>,
    /// RK4 sub-steps per sample period (command held over the whole period).
    pub substeps: u32,
}

impl PlantSpec {
    /// Number of modes M.
    pub fn modes(&self) -> usize {
        match &self.model {
            PlantModelSpec::Paper => 2,
            PlantModelSpec::Expr { modes } => modes.len(),
        }
    }
}

/// One entry of a scenario's attack timeline: from time `t` on (the first step with
/// t_k ≥ t), profile `attack` (a built-in name or a profile file) is in force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimelineEntry {
    pub t: f64,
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
    pub name: String,
    /// Sample period in seconds.
    pub dt: f64,
    pub steps: u64,
    pub seed: u64,
    /// Attack profile: a built-in name or a profile file path.
    pub attack: String,
    /// Profile swaps at known times (applied identically by `sim` and `run`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub timeline: Vec<TimelineEntry>,
    pub etm: EtmKind,
    pub controller: ControllerSpec,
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

/// True when `key` is `prefix` or lies under it (`prefix.…` or `prefix[…`).
fn is_under(key: &str, prefix: &str) -> bool {
    key.strip_prefix(prefix)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with('.') || rest.starts_with('['))
}

/// A path into a TOML value.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

fn render_path(path: &[Seg]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if out.is_empty() => out.push_str(k),
            Seg::Key(k) => {
                out.push('.');
                out.push_str(k);
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

fn lookup<'a>(v: &'a Value, path: &[Seg]) -> Option<&'a Value> {
    path.iter().try_fold(v, |v, seg| match seg {
        Seg::Key(k) => v.get(k.as_str()),
        Seg::Index(i) => v.get(*i),
    })
}

/// Replaces the value at `path` by `with` (or removes it when `with` is None); false when
/// there is nothing at `path`.
fn replace(v: &mut Value, path: &[Seg], with: Option<Value>) -> bool {
    let Some((last, parents)) = path.split_last() else {
        return false;
    };
    let mut cur = v;
    for seg in parents {
        let next = match seg {
            Seg::Key(k) => cur.get_mut(k.as_str()),
            Seg::Index(i) => cur.get_mut(*i),
        };
        match next {
            Some(n) => cur = n,
            None => return false,
        }
    }
    match (last, cur, with) {
        (Seg::Key(k), Value::Table(t), Some(w)) => {
            t.insert(k.clone(), w);
            true
        }
        (Seg::Key(k), Value::Table(t), None) => t.remove(k).is_some(),
        (Seg::Index(i), Value::Array(a), Some(w)) if *i < a.len() => {
            a[*i] = w;
            true
        }
        (Seg::Index(i), Value::Array(a), None) if *i < a.len() => {
            a.remove(*i);
            true
        }
        _ => false,
    }
}

/// A value as an error message shows it (short, on one line).
fn render_value(v: &Value) -> String {
    let text = match v {
        Value::Float(f) => crate::error::Num(*f).to_string(),
        Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    };
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if text.chars().count() > 80 {
        format!("{}…", text.chars().take(79).collect::<String>())
    } else {
        text
    }
}

/// Deserialises `merged`, collecting every serde-level error: after each one the offending
/// value is replaced by its default (or removed when it has none, e.g. an unknown key) and
/// deserialisation runs again. Returns the scenario (None if it could not be repaired) and the
/// keys that were repaired.
fn deserialize_all(
    mut merged: Value,
    defaults: &Value,
    errs: &mut ConfigErrors,
) -> (Option<Scenario>, Vec<String>) {
    let mut repaired: Vec<String> = Vec::new();
    for _ in 0..64 {
        let e = match serde_path_to_error::deserialize::<_, Scenario>(merged.clone()) {
            Ok(s) => return (Some(s), repaired),
            Err(e) => e,
        };
        // An internally tagged enum hides the path below it: stop at its table.
        let path: Vec<Seg> = e
            .path()
            .iter()
            .map_while(|seg| match seg {
                serde_path_to_error::Segment::Seq { index } => Some(Seg::Index(*index)),
                serde_path_to_error::Segment::Map { key } => Some(Seg::Key(key.clone())),
                _ => None,
            })
            .collect();
        let message = e.into_inner().message().trim().to_string();
        let key = render_path(&path);
        let missing = message
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'));
        let error = match (missing, lookup(&merged, &path)) {
            (Some(field), _) => ConfigError::new(
                if key.is_empty() {
                    field.to_string()
                } else {
                    format!("{key}.{field}")
                },
                "",
                "missing: this key is required here",
            ),
            (None, Some(v)) => ConfigError::new(key.clone(), render_value(v), message),
            (None, None) => ConfigError::new(key.clone(), "", message),
        };
        errs.push(error);
        if path.is_empty() || repaired.contains(&key) {
            return (None, repaired);
        }
        let default = lookup(defaults, &path).cloned();
        if !replace(&mut merged, &path, default) {
            return (None, repaired);
        }
        repaired.push(key);
    }
    (None, repaired)
}

pub mod diff;
mod validate;

#[cfg(test)]
mod tests;
