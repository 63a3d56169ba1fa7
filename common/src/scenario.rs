//! Scenario configuration: plant, attack, controller preset, ETM, dt, steps, seed, initial
//! conditions. Loaded from TOML (merged over the built-in paper example), overridden by CLI
//! options, and validated before anything runs.

use serde::{Deserialize, Serialize};
use toml::Value;

use crate::error::{ConfigError, ConfigErrors};
use crate::expr::{state_var_names, Expr};
use crate::preset::{ControllerParams, PRESET_NAMES};
use crate::toml_merge::{merge, set_path};
use crate::MAX_ORDER;

/// Event-trigger strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EtmKind {
    /// The paper's switching threshold (72)–(74).
    Switching,
    /// |ν − v| ≥ δ|v| + μ always.
    Relative,
    /// |ν − v| ≥ μ always.
    Fixed,
    /// Transmit every step (the time-triggered reference: 40000 transmissions).
    Time,
}

impl EtmKind {
    pub const ALL: [EtmKind; 4] = [Self::Switching, Self::Relative, Self::Fixed, Self::Time];
    pub fn name(self) -> &'static str {
        match self {
            Self::Switching => "switching",
            Self::Relative => "relative",
            Self::Fixed => "fixed",
            Self::Time => "time",
        }
    }
}

/// Which controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The paper's resilient scheme (section III).
    Paper,
    /// The non-resilient baseline (Fig. 7 contrast).
    Baseline,
}

impl ControllerKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Baseline => "baseline",
        }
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
    /// Mode `modes[j]` from `times[j]` on (times increasing, times[0] = 0).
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
    /// The paper's section-IV example: 40000 steps of 1 ms (40 s), switching σ = 1 for 2.2 s
    /// then σ = 2 for 1.8 s (as public codes of this family do), paper attack.
    pub fn paper_example() -> Self {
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

    /// Resolves a scenario: the paper example, then the user's file (if any), then CLI
    /// overrides `(dotted key, value)`; then the controller preset named by
    /// `controller.preset` with the user's `[controller.params]` over it; then validation.
    pub fn resolve(user: Option<Value>, overrides: &[(&str, Value)]) -> Result<Self, ConfigErrors> {
        let mut merged = Value::try_from(Self::paper_example())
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
        let preset_name = merged
            .get("controller")
            .and_then(|c| c.get("preset"))
            .and_then(Value::as_str)
            .unwrap_or(DEFAULT_PRESET)
            .to_string();
        let preset = ControllerParams::preset(&preset_name).ok_or_else(|| {
            ConfigError::new(
                "controller.preset",
                &preset_name,
                format!("one of {}", PRESET_NAMES.join(", ")),
            )
        })?;
        let mut params = Value::try_from(preset)
            .map_err(|e| ConfigError::new("controller.params", "preset", e.to_string()))?;
        if let Some(Value::Table(c)) = merged.get_mut("controller") {
            if let Some(user_params) = c.remove("params") {
                merge(&mut params, user_params);
            }
        }
        set_path(&mut merged, "controller.params", params);
        let scenario: Scenario = serde_path_to_error::deserialize(merged).map_err(|e| {
            let path = e.path().to_string();
            ConfigError::new(path, "(as written)", e.into_inner().to_string())
        })?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Parses a scenario file's text and resolves it (see [`Scenario::resolve`]).
    pub fn from_toml(text: &str, overrides: &[(&str, Value)]) -> Result<Self, ConfigErrors> {
        let user: Value = toml::from_str(text).map_err(|e| {
            ConfigError::new(
                "scenario file",
                "(syntax)",
                e.to_string().trim().to_string(),
            )
        })?;
        Self::resolve(Some(user), overrides)
    }

    /// Checks every value; reports all problems at once.
    pub fn validate(&self) -> Result<(), ConfigErrors> {
        let mut errs = ConfigErrors::default();
        let e = &mut errs;
        positive(e, "dt", self.dt);
        if self.dt > 0.1 {
            e.push(ConfigError::new(
                "dt",
                self.dt,
                "a sample period in (0, 0.1] seconds",
            ));
        }
        if self.steps == 0 || self.steps > 100_000_000 {
            e.push(ConfigError::new(
                "steps",
                self.steps,
                "an integer in 1..=100000000",
            ));
        }
        if self.attack.trim().is_empty() {
            e.push(ConfigError::new(
                "attack",
                "\"\"",
                "a built-in profile name or a profile file path",
            ));
        }
        validate_timeline(e, &self.timeline, self.horizon());
        positive(e, "divergence_bound", self.divergence_bound);
        positive(e, "input_bound", self.input_bound);
        validate_plant(e, &self.plant);
        let n = self.plant.order;
        if (2..=MAX_ORDER).contains(&n) {
            validate_controller(e, &self.controller.params, n);
        }
        errs.into_result()
    }

    /// Final time T = steps · dt.
    pub fn horizon(&self) -> f64 {
        self.steps as f64 * self.dt
    }
}

fn positive(e: &mut ConfigErrors, key: &str, v: f64) {
    if !(v.is_finite() && v > 0.0) {
        e.push(ConfigError::new(key, v, "a finite number > 0"));
    }
}

fn finite(e: &mut ConfigErrors, key: &str, v: f64) {
    if !v.is_finite() {
        e.push(ConfigError::new(key, v, "a finite number"));
    }
}

fn vec_len(e: &mut ConfigErrors, key: &str, v: &[f64], lens: &[usize]) -> bool {
    if lens.contains(&v.len()) {
        true
    } else {
        let allowed = lens
            .iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(" or ");
        e.push(ConfigError::new(
            key,
            format!("{v:?}"),
            format!("a list of {allowed} numbers (one per step i)"),
        ));
        false
    }
}

fn all_positive(e: &mut ConfigErrors, key: &str, v: &[f64]) {
    for (i, x) in v.iter().enumerate() {
        positive(e, &format!("{key}[{i}]"), *x);
    }
}

fn validate_timeline(e: &mut ConfigErrors, timeline: &[TimelineEntry], horizon: f64) {
    let mut last = f64::NEG_INFINITY;
    for (j, entry) in timeline.iter().enumerate() {
        if !(entry.t.is_finite() && entry.t >= 0.0 && entry.t < horizon) {
            e.push(ConfigError::new(
                format!("timeline[{j}].t"),
                entry.t,
                format!("a time in [0, {horizon}) (steps · dt)"),
            ));
        } else if entry.t <= last {
            e.push(ConfigError::new(
                format!("timeline[{j}].t"),
                entry.t,
                "strictly increasing times",
            ));
        }
        last = last.max(entry.t);
        if entry.attack.trim().is_empty() {
            e.push(ConfigError::new(
                format!("timeline[{j}].attack"),
                "\"\"",
                "a built-in profile name or a profile file path",
            ));
        }
    }
}

fn validate_plant(e: &mut ConfigErrors, p: &PlantSpec) {
    let n = p.order;
    if !(2..=MAX_ORDER).contains(&n) {
        e.push(ConfigError::new(
            "plant.order",
            n,
            format!("an integer in 2..={MAX_ORDER}"),
        ));
        return;
    }
    if p.x0.len() != n {
        e.push(ConfigError::new(
            "plant.x0",
            format!("{:?}", p.x0),
            format!("{n} numbers (plant.order)"),
        ));
    }
    for (i, x) in p.x0.iter().enumerate() {
        finite(e, &format!("plant.x0[{i}]"), *x);
    }
    if p.substeps == 0 || p.substeps > 1000 {
        e.push(ConfigError::new(
            "plant.substeps",
            p.substeps,
            "an integer in 1..=1000",
        ));
    }
    let names = state_var_names(n);
    match &p.model {
        PlantModelSpec::Paper => {
            if n != 2 {
                e.push(ConfigError::new(
                    "plant.model.kind",
                    "paper",
                    "the paper model has order 2; use kind = \"expr\"",
                ));
            }
        }
        PlantModelSpec::Expr { modes } => {
            if modes.is_empty() {
                e.push(ConfigError::new(
                    "plant.model.modes",
                    "[]",
                    "at least one mode (a list of n expressions)",
                ));
            }
            for (s, fs) in modes.iter().enumerate() {
                if fs.len() != n {
                    e.push(ConfigError::new(
                        format!("plant.model.modes[{s}]"),
                        format!("{} expressions", fs.len()),
                        format!("{n} expressions f_(σ,1..{n}) (plant.order)"),
                    ));
                }
                for (i, f) in fs.iter().enumerate() {
                    // Strict-feedback form: f_{σ,i} depends on t and x1..x_i only.
                    let mut vars: Vec<&str> = vec!["t"];
                    vars.extend(names[..=i.min(n - 1)].iter().map(String::as_str));
                    if let Err(err) = Expr::compile(f, &vars) {
                        e.push(ConfigError::new(
                            format!("plant.model.modes[{s}][{i}]"),
                            format!("{f:?}"),
                            err.to_string(),
                        ));
                    }
                }
            }
        }
    }
    match &p.disturbance {
        DisturbanceSpec::Paper if n != 2 => {
            e.push(ConfigError::new(
                "plant.disturbance.kind",
                "paper",
                "the paper disturbance uses x1, x2: order 2 only",
            ));
        }
        DisturbanceSpec::Expr { d } => {
            let mut vars: Vec<&str> = vec!["t"];
            vars.extend(names.iter().map(String::as_str));
            if let Err(err) = Expr::compile(d, &vars) {
                e.push(ConfigError::new(
                    "plant.disturbance.d",
                    format!("{d:?}"),
                    err.to_string(),
                ));
            }
        }
        _ => {}
    }
    let h = &p.hysteresis;
    positive(e, "plant.hysteresis.omega", h.omega);
    positive(e, "plant.hysteresis.phi", h.phi);
    finite(e, "plant.hysteresis.xi", h.xi);
    finite(e, "plant.hysteresis.u0", h.u0);
    let m = p.modes();
    match &p.switching {
        SwitchingSpec::Periodic { dwell } => {
            if dwell.len() != m {
                e.push(ConfigError::new(
                    "plant.switching.dwell",
                    format!("{dwell:?}"),
                    format!("{m} dwell times, one per mode"),
                ));
            }
            all_positive(e, "plant.switching.dwell", dwell);
        }
        SwitchingSpec::Schedule { times, modes } => {
            if times.is_empty() || times.len() != modes.len() {
                e.push(ConfigError::new(
                    "plant.switching.times",
                    format!("{} times, {} modes", times.len(), modes.len()),
                    "as many times as modes, at least one",
                ));
            }
            if times.first().is_some_and(|t| *t != 0.0) {
                e.push(ConfigError::new(
                    "plant.switching.times[0]",
                    times[0],
                    "0 (the schedule starts at t = 0)",
                ));
            }
            for (j, w) in times.windows(2).enumerate() {
                if !(w[1] > w[0] && w[1].is_finite()) {
                    e.push(ConfigError::new(
                        format!("plant.switching.times[{}]", j + 1),
                        w[1],
                        "strictly increasing finite times",
                    ));
                }
            }
            for (j, s) in modes.iter().enumerate() {
                if *s == 0 || *s as usize > m {
                    e.push(ConfigError::new(
                        format!("plant.switching.modes[{j}]"),
                        s,
                        format!("a mode in 1..={m}"),
                    ));
                }
            }
        }
        SwitchingSpec::Random {
            min_dwell,
            max_dwell,
        } => {
            positive(e, "plant.switching.min_dwell", *min_dwell);
            if !(max_dwell.is_finite() && max_dwell >= min_dwell) {
                e.push(ConfigError::new(
                    "plant.switching.max_dwell",
                    max_dwell,
                    "a finite number ≥ min_dwell",
                ));
            }
        }
    }
}

fn validate_controller(e: &mut ConfigErrors, c: &ControllerParams, n: usize) {
    let k = |name: &str| format!("controller.params.{name}");
    for (name, v) in [
        ("c", &c.c),
        ("sigma", &c.sigma),
        ("k", &c.k),
        ("theta0", &c.theta0),
    ] {
        if vec_len(e, &k(name), v, &[n]) {
            all_positive(e, &k(name), v);
        }
    }
    if vec_len(e, &k("big_phi0"), &c.big_phi0, &[n]) {
        for (i, x) in c.big_phi0.iter().enumerate() {
            finite(e, &format!("{}[{i}]", k("big_phi0")), *x);
        }
    }
    for (name, v) in [("r1", &c.r1), ("r2", &c.r2)] {
        if vec_len(e, &k(name), v, &[n - 1, n]) {
            all_positive(e, &k(name), v);
        }
    }
    for (name, v) in [("r3", &c.r3), ("eta0", &c.eta0), ("eta1", &c.eta1)] {
        if vec_len(e, &k(name), v, &[n - 1]) {
            all_positive(e, &k(name), v);
        }
    }
    if vec_len(e, &k("lambda0"), &c.lambda0, &[n - 1]) {
        for (i, x) in c.lambda0.iter().enumerate() {
            finite(e, &format!("{}[{i}]", k("lambda0")), *x);
        }
    }
    if !(c.p_bar.is_finite() && c.p_bar >= 2.0) {
        e.push(ConfigError::new(k("p_bar"), c.p_bar, "a finite number ≥ 2"));
    }
    for (name, v) in [
        ("eps_lambda", c.eps_lambda),
        ("sigma_n1", c.sigma_n1),
        ("k_n1", c.k_n1),
        ("m1", c.m1),
        ("b1", c.b1),
        ("gamma1", c.gamma1),
        ("phi0", c.phi0),
        ("phi_hat0", c.phi_hat0),
        ("fuzzy.width", c.fuzzy.width),
        ("etm.m1", c.etm.m1),
        ("etm.mu1", c.etm.mu1),
        ("etm.mu2", c.etm.mu2),
        ("etm.fixed_mu", c.etm.fixed_mu),
        ("etm.relative_mu", c.etm.relative_mu),
        ("baseline.assumed_gain", c.baseline.assumed_gain),
    ] {
        positive(e, &k(name), v);
    }
    finite(e, &k("eta1_0"), c.eta1_0);
    if !(c.etm.delta1 > 0.0 && c.etm.delta1 < 1.0) {
        e.push(ConfigError::new(
            k("etm.delta1"),
            c.etm.delta1,
            "a number in (0, 1)",
        ));
    }
    if !(c.etm.relative_delta >= 0.0 && c.etm.relative_delta < 1.0) {
        e.push(ConfigError::new(
            k("etm.relative_delta"),
            c.etm.relative_delta,
            "a number in [0, 1)",
        ));
    }
    let rules = c.fuzzy.centres.len();
    if !(1..=64).contains(&rules) {
        e.push(ConfigError::new(
            k("fuzzy.centres"),
            format!("{rules} centres"),
            "1 to 64 rule centres",
        ));
    }
    for (i, x) in c.fuzzy.centres.iter().enumerate() {
        finite(e, &format!("{}[{i}]", k("fuzzy.centres")), *x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn errors_of(toml_text: &str) -> ConfigErrors {
        Scenario::from_toml(toml_text, &[]).expect_err("should be rejected")
    }

    #[test]
    fn default_scenario_is_valid_and_round_trips() {
        let s = Scenario::resolve(None, &[]).unwrap();
        assert_eq!(s, Scenario::paper_example());
        let text = toml::to_string(&s).unwrap();
        assert_eq!(Scenario::from_toml(&text, &[]).unwrap(), s);
    }

    #[test]
    fn cli_overrides_and_preset_resolution() {
        let s = Scenario::from_toml(
            "[controller.params]\nc = [1.0, 2.0]\n",
            &[
                ("controller.preset", Value::String("paper".into())),
                ("steps", Value::Integer(10)),
            ],
        )
        .unwrap();
        assert_eq!(s.steps, 10);
        assert_eq!(s.controller.preset, "paper");
        assert_eq!(s.controller.params.c, vec![1.0, 2.0]);
        assert_eq!(s.controller.params.sigma, ControllerParams::paper().sigma);
    }

    #[test]
    fn rejects_each_bad_field_by_name() {
        let cases: &[(&str, &str)] = &[
            ("dt = -0.001", "dt"),
            ("dt = 0.5", "dt"),
            ("steps = 0", "steps"),
            ("attack = \"\"", "attack"),
            (
                "[[timeline]]\nt = 5.0\nattack = \"none\"\n[[timeline]]\nt = 5.0\nattack = \"paper\"",
                "timeline[1].t",
            ),
            ("[[timeline]]\nt = 99.0\nattack = \"none\"", "timeline[0].t"),
            ("[[timeline]]\nt = 1.0\nattack = \"\"", "timeline[0].attack"),
            ("divergence_bound = 0.0", "divergence_bound"),
            ("input_bound = -1.0", "input_bound"),
            ("[plant]\norder = 1", "plant.order"),
            ("[plant]\nx0 = [1.0]", "plant.x0"),
            ("[plant]\nsubsteps = 0", "plant.substeps"),
            ("[plant.hysteresis]\nomega = -2.0", "plant.hysteresis.omega"),
            ("[plant.hysteresis]\nphi = 0.0", "plant.hysteresis.phi"),
            (
                "[plant.switching]\nkind = \"periodic\"\ndwell = [1.0]",
                "plant.switching.dwell",
            ),
            (
                "[plant.switching]\nkind = \"periodic\"\ndwell = [1.0, -1.0]",
                "plant.switching.dwell[1]",
            ),
            (
                "[plant.switching]\nkind = \"schedule\"\ntimes = [0.0, 1.0]\nmodes = [1, 3]",
                "plant.switching.modes[1]",
            ),
            (
                "[plant.switching]\nkind = \"schedule\"\ntimes = [0.0, 0.0]\nmodes = [1, 2]",
                "plant.switching.times[1]",
            ),
            (
                "[plant.switching]\nkind = \"random\"\nmin_dwell = 1.0\nmax_dwell = 0.5",
                "plant.switching.max_dwell",
            ),
            (
                "[plant.model]\nkind = \"expr\"\nmodes = [[\"x1\", \"x1 + q\"]]",
                "plant.model.modes[0][1]",
            ),
            (
                "[plant.model]\nkind = \"expr\"\nmodes = [[\"x2\", \"x1\"]]",
                "plant.model.modes[0][0]",
            ),
            (
                "[plant.model]\nkind = \"expr\"\nmodes = [[\"x1\"]]",
                "plant.model.modes[0]",
            ),
            (
                "[plant.disturbance]\nkind = \"expr\"\nd = \"sin(\"",
                "plant.disturbance.d",
            ),
            ("[controller]\npreset = \"fancy\"", "controller.preset"),
            ("[controller.params]\nc = [1.0]", "controller.params.c"),
            (
                "[controller.params]\nc = [1.0, -3.0]",
                "controller.params.c[1]",
            ),
            (
                "[controller.params]\np_bar = 1.0",
                "controller.params.p_bar",
            ),
            (
                "[controller.params]\ngamma1 = 0.0",
                "controller.params.gamma1",
            ),
            (
                "[controller.params]\neta0 = [5.0, 1.0]",
                "controller.params.eta0",
            ),
            (
                "[controller.params.etm]\ndelta1 = 1.5",
                "controller.params.etm.delta1",
            ),
            (
                "[controller.params.fuzzy]\ncentres = []",
                "controller.params.fuzzy.centres",
            ),
            (
                "[controller.params.fuzzy]\nwidth = -1.0",
                "controller.params.fuzzy.width",
            ),
        ];
        for (text, key) in cases {
            let errs = errors_of(text);
            assert!(errs.has_key(key), "{text:?} should name {key}, got: {errs}");
        }
    }

    #[test]
    fn unknown_keys_and_wrong_types_name_their_path() {
        let errs = errors_of("[plant.hysteresis]\nomgea = 2.0");
        assert_eq!(errs.0[0].key, "plant.hysteresis.omgea");
        assert!(errs.0[0].allowed.contains("omgea"), "{errs}");
        let errs = errors_of("etm = \"sometimes\"");
        assert_eq!(errs.0[0].key, "etm");
        let errs = errors_of("steps = \"many\"");
        assert_eq!(errs.0[0].key, "steps");
    }

    #[test]
    fn reports_all_errors_at_once() {
        let errs = errors_of("dt = -1.0\nsteps = 0\n[plant.hysteresis]\nomega = 0.0");
        assert!(errs.0.len() >= 3, "{errs}");
    }
}
