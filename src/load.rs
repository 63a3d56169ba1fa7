//! From command-line options to a validated scenario and a compiled attack profile.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use cpsloop_attacker::{builtin, builtin_profile, parse_profile, CompileContext, CompiledProfile};
use cpsloop_common::profile::AttackProfileSpec;
use cpsloop_common::scenario::{ControllerKind, EtmKind, Scenario};
use toml::Value;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EtmArg {
    Switching,
    Relative,
    Fixed,
    Time,
    TimeRegime,
}

impl From<EtmArg> for EtmKind {
    fn from(e: EtmArg) -> Self {
        match e {
            EtmArg::Switching => EtmKind::Switching,
            EtmArg::Relative => EtmKind::Relative,
            EtmArg::Fixed => EtmKind::Fixed,
            EtmArg::Time => EtmKind::Time,
            EtmArg::TimeRegime => EtmKind::TimeRegime,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllerArg {
    /// The paper's resilient scheme.
    #[value(alias = "resilient")]
    Paper,
    /// The non-resilient baseline, its gains matched to the resilient loop's.
    Baseline,
    /// The non-resilient baseline with its own searched parameter set.
    BaselineTuned,
}

impl From<ControllerArg> for ControllerKind {
    fn from(c: ControllerArg) -> Self {
        match c {
            ControllerArg::Paper => ControllerKind::Paper,
            ControllerArg::Baseline => ControllerKind::Baseline,
            ControllerArg::BaselineTuned => ControllerKind::BaselineTuned,
        }
    }
}

/// Options that choose and override the scenario (shared by `sim`, `run` and the roles).
#[derive(Debug, Clone, Default, Args)]
pub struct ScenarioOpts {
    /// Scenario file (TOML) merged over the built-in paper example.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Controller preset: paper (section IV verbatim), paper-free (every printed number kept,
    /// the unprinted ones searched) or tuned (anything but Φ(0) = 0 searched).
    #[arg(long, value_name = "paper|paper-free|tuned")]
    pub preset: Option<String>,
    /// Attack profile: a built-in name (see `cpsloop attack list`) or a profile file.
    #[arg(long, value_name = "NAME|FILE")]
    pub attack: Option<String>,
    /// Event-trigger strategy.
    #[arg(long, value_enum)]
    pub etm: Option<EtmArg>,
    /// The resilient scheme (paper), the gain-matched baseline, or the searched baseline.
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Number of sample steps.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Sample period in seconds.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Seed of every random choice (random switching, random attacks).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override any scenario key with a TOML value, e.g. `--set controller.params.c=[2,5]`
    /// or `--set plant.x0=[1,-1]` (repeatable; applied after the other options).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_set)]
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

/// A scenario ready to run.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub scenario: Scenario,
    pub profile: AttackProfileSpec,
    /// The profiles of `scenario.timeline`, in its order.
    pub timeline: Vec<AttackProfileSpec>,
}

impl Loaded {
    /// What this scenario's profiles are compiled for.
    pub fn compile_context(&self) -> CompileContext {
        let s = &self.scenario;
        CompileContext {
            n: s.plant.order,
            dt: s.dt,
            horizon: s.horizon(),
            seed: s.seed,
        }
    }

    /// Compiles the attack profile for this scenario's plant.
    pub fn compiled_profile(&self) -> Result<CompiledProfile> {
        CompiledProfile::compile(&self.profile, &self.compile_context())
            .with_context(|| format!("attack profile `{}`", self.scenario.attack))
    }

    /// Warns about each window of a timeline profile that is over when the profile comes
    /// into force (windows count seconds of the run: such a component never acts). Called by
    /// `sim` and the launcher of `run` (not by each role, which would repeat it).
    pub fn warn_windows_in_past(&self) {
        for (j, (entry, spec)) in self
            .scenario
            .timeline
            .iter()
            .zip(&self.timeline)
            .enumerate()
        {
            for w in cpsloop_attacker::windows::windows_in_past(spec, entry.t) {
                tracing::warn!("timeline[{j}]: profile `{}`: {w}", spec.name);
            }
        }
    }

    /// Compiles the timeline: (step from which it is in force, profile) per entry.
    pub fn compiled_timeline(&self) -> Result<Vec<(u64, CompiledProfile)>> {
        let ctx = self.compile_context();
        self.scenario
            .timeline
            .iter()
            .zip(&self.timeline)
            .enumerate()
            .map(|(j, (entry, spec))| {
                let p = CompiledProfile::compile(spec, &ctx)
                    .with_context(|| format!("timeline[{j}]: attack profile `{}`", entry.attack))?;
                Ok((crate::swap::step_at_time(entry.t, ctx.dt), p))
            })
            .collect()
    }
}

impl ScenarioOpts {
    fn overrides(&self) -> Result<Vec<(&str, Value)>> {
        let mut o: Vec<(&str, Value)> = Vec::new();
        if let Some(p) = &self.preset {
            o.push(("controller.preset", Value::String(p.clone())));
        }
        if let Some(a) = &self.attack {
            o.push(("attack", Value::String(a.clone())));
        }
        if let Some(e) = self.etm {
            o.push(("etm", Value::String(EtmKind::from(e).name().into())));
        }
        if let Some(c) = self.controller {
            o.push((
                "controller.kind",
                Value::String(ControllerKind::from(c).name().into()),
            ));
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
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("reading scenario file {}", path.display()))?;
                Scenario::from_toml(&text, &overrides)
                    .with_context(|| format!("scenario file {}", path.display()))?
            }
            None => Scenario::resolve(None, &overrides).context("scenario")?,
        };
        let base = self.scenario.as_deref().and_then(Path::parent);
        let profile = load_profile(&scenario.attack, base)?;
        let mut scenario = scenario;
        let mut timeline = Vec::with_capacity(scenario.timeline.len());
        for (j, entry) in scenario.timeline.iter_mut().enumerate() {
            let (spec, path) =
                load_profile_at(&entry.attack, base).with_context(|| format!("timeline[{j}]"))?;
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
            profile,
            timeline,
        };
        loaded.compiled_profile()?;
        crate::fair_baseline::resolve(&mut loaded)?;
        loaded.compiled_timeline()?;
        Ok(loaded)
    }
}

/// A built-in profile by name, or a profile file (relative paths are tried as given, then
/// relative to the scenario file's folder).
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
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("reading attack profile {}", path.display()))?;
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
    let path = if given.exists() {
        given
    } else if let Some(p) = base.map(|b| b.join(attack)).filter(|p| p.exists()) {
        p
    } else {
        bail!(
            "attack = {attack:?}: neither a built-in profile ({}) nor an existing profile file",
            builtin::builtin_names().join(", ")
        );
    };
    Ok(path)
}
