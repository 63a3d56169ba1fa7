//! From command-line options to a validated scenario and a compiled attack profile.

use std::path::{Path, PathBuf};

pub use crate::Loaded;
use anyhow::{bail, Context, Result};
use cpsloop_attacker::{builtin, builtin_profile, parse_profile};
use cpsloop_common::profile::AttackProfileSpec;
use cpsloop_common::scenario::Scenario;
pub use cpsloop_common::scenario::{ControllerKind, EtmKind, GainMatchRule};
use toml::Value;

/// Options that choose and override the scenario (shared by `sim`, `run` and the roles).
/// Every field left `None` (or empty) keeps the scenario's own value.
#[derive(Debug, Clone, Default)]
pub struct ScenarioOpts {
    /// Scenario file (TOML) merged over the built-in default scenario.
    pub scenario: Option<PathBuf>,
    /// Controller preset: `paper`, `paper-free` or `tuned`.
    pub preset: Option<String>,
    /// Attack profile: a built-in name or a profile file.
    pub attack: Option<String>,
    /// Event-trigger strategy (the scenario's `etm`).
    pub etm: Option<EtmKind>,
    /// Controller kind (the scenario's `controller.kind`).
    pub controller: Option<ControllerKind>,
    /// Number of sample steps.
    pub steps: Option<u64>,
    /// Sample period in seconds.
    pub dt: Option<f64>,
    /// Seed of every random choice (random switching, random attacks).
    pub seed: Option<u64>,
    /// Scenario keys overridden with TOML values (applied after the other options).
    pub set: Vec<(String, Value)>,
}

/// `KEY=VALUE` of `--set`: a dotted scenario key and a TOML value (a bare word is a string).
pub fn parse_set(arg: &str) -> Result<(String, Value), String> {
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| format!("`{arg}`: expected KEY=VALUE, e.g. controller.params.c=[2,5]"))?;
    let key = key.trim();
    let valid = |part: &str| {
        !part.is_empty()
            && part
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    if !key.split('.').all(valid) {
        return Err(format!(
            "`{key}`: a dotted key of letters, digits, `_` and `-` (e.g. plant.x0)"
        ));
    }
    let value = value.trim();
    let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(value.to_string()));
    Ok((key.to_string(), parsed))
}

impl ScenarioOpts {
    /// These options with the gain-matching rule `rule` (`controller.gain_match.rule`; None
    /// keeps the scenario's), set before the `--set` overrides so that they can still change it.
    pub fn with_gain_match(mut self, rule: Option<GainMatchRule>) -> Self {
        if let Some(rule) = rule {
            let value = Value::String(rule.name().into());
            self.set
                .insert(0, ("controller.gain_match.rule".into(), value));
        }
        self
    }

    fn overrides(&self) -> Result<Vec<(&str, Value)>> {
        let mut o: Vec<(&str, Value)> = Vec::new();
        if let Some(p) = &self.preset {
            o.push(("controller.preset", Value::String(p.clone())));
        }
        if let Some(a) = &self.attack {
            o.push(("attack", Value::String(a.clone())));
        }
        if let Some(e) = self.etm {
            o.push(("etm", Value::String(e.name().into())));
        }
        if let Some(c) = self.controller {
            o.push(("controller.kind", Value::String(c.name().into())));
        }
        if let Some(s) = self.steps {
            let s = i64::try_from(s)
                .map_err(|_| anyhow::anyhow!("--steps {s}: at most {}", i64::MAX))?;
            o.push(("steps", Value::Integer(s)));
        }
        if let Some(dt) = self.dt {
            o.push(("dt", Value::Float(dt)));
        }
        if let Some(seed) = self.seed {
            let seed = i64::try_from(seed)
                .map_err(|_| anyhow::anyhow!("--seed {seed}: at most {}", i64::MAX))?;
            o.push(("seed", Value::Integer(seed)));
        }
        o.extend(self.set.iter().map(|(k, v)| (k.as_str(), v.clone())));
        Ok(o)
    }

    /// Resolves and validates the scenario and its attack profile.
    pub fn load(&self) -> Result<Loaded> {
        let overrides = self.overrides()?;
        let scenario = match &self.scenario {
            Some(path) => {
                let text = crate::input::read_input(path)
                    .map_err(|e| anyhow::anyhow!("reading scenario file {e}"))?;
                Scenario::from_toml(&text, &overrides)
                    .with_context(|| format!("scenario file {}", path.display()))?
            }
            None => Scenario::resolve(None, &overrides).context("scenario")?,
        };
        let base = self.scenario.as_deref().and_then(Path::parent);
        // A profile named on the command line (--attack) is a path from the working folder;
        // the names in a scenario file are from the file's folder first.
        let from_cli = self.attack.is_some();
        let mut first = true;
        assemble(scenario, |attack| {
            let launch = std::mem::replace(&mut first, false);
            load_profile_at(attack, if launch && from_cli { None } else { base })
        })
    }
}

/// The [`Loaded`] of `scenario`, its profiles from `profile` (the launch profile first, then
/// the timeline's in order; with the file's path when it read one): compiled, the fair
/// baseline's gains resolved, the timeline checked.
pub(crate) fn assemble(
    mut scenario: Scenario,
    mut profile: impl FnMut(&str) -> Result<(AttackProfileSpec, Option<PathBuf>)>,
) -> Result<Loaded> {
    let (launch, _) = profile(&scenario.attack)?;
    let mut timeline = Vec::with_capacity(scenario.timeline.len());
    for (j, entry) in scenario.timeline.iter_mut().enumerate() {
        let (spec, path) = profile(&entry.attack).with_context(|| format!("timeline[{j}]"))?;
        // Roles load the scenario from another folder: name files absolutely.
        if let Some(path) = path {
            entry.attack = std::fs::canonicalize(&path)
                .with_context(|| format!("resolving {}", path.display()))?
                .display()
                .to_string();
        }
        timeline.push(spec);
    }
    let mut loaded = Loaded {
        scenario,
        profile: launch,
        timeline,
        custom: Vec::new(),
    };
    loaded.compiled_profile()?;
    crate::fair_baseline::resolve(&mut loaded)?;
    loaded.compiled_timeline()?;
    Ok(loaded)
}

/// A built-in profile by name, or a profile file (a relative path is tried in `base`, the
/// scenario file's folder, then as given, from the working folder).
pub fn load_profile(attack: &str, base: Option<&Path>) -> Result<AttackProfileSpec> {
    Ok(load_profile_at(attack, base)?.0)
}

/// The TOML text of a built-in profile or a profile file, and the file's path (None for a
/// built-in): what `attack set` sends to a running attacker.
pub fn profile_text(attack: &str, base: Option<&Path>) -> Result<(String, Option<PathBuf>)> {
    if let Some(text) = builtin::builtin_toml(attack) {
        return Ok((text.to_string(), None));
    }
    let path = resolve_profile_path(attack, base)?;
    let text = crate::input::read_input(&path)
        .map_err(|e| anyhow::anyhow!("reading attack profile {e}"))?;
    Ok((text, Some(path)))
}

/// [`load_profile`], also returning the file's path (None for a built-in).
pub fn load_profile_at(
    attack: &str,
    base: Option<&Path>,
) -> Result<(AttackProfileSpec, Option<PathBuf>)> {
    let (text, path) = profile_text(attack, base)?;
    let spec = match &path {
        None => builtin_profile(attack)?,
        Some(p) => parse_profile(&text, &p.display().to_string())?,
    };
    Ok((spec, path))
}

fn resolve_profile_path(attack: &str, base: Option<&Path>) -> Result<PathBuf> {
    let given = PathBuf::from(attack);
    let beside = base
        .filter(|_| given.is_relative())
        .map(|b| b.join(attack))
        .filter(|p| p.exists());
    let path = if let Some(p) = beside {
        p
    } else if given.exists() {
        given
    } else {
        bail!(
            "attack = {attack:?}: neither a built-in profile ({}) nor an existing profile file",
            builtin::builtin_names().join(", ")
        );
    };
    Ok(path)
}
