//! Attack-profile specification (what a profile file says); the attacker crate compiles it.
//!
//! A profile is a list of components, each optionally limited to a time window, combined in
//! order: sensor components act on the sensor channel x → x̌ one after the other (each sees
//! what the previous ones made of x̌), actuator components act on the command channel.
//! Expression variables: `t`, `step`, `x1..xn` (the true state the attacker sees), `v` (the
//! command on its way to the plant).

use serde::{Deserialize, Serialize};

/// A time window [start, end) in seconds; `end` absent means "until the end of the run".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// Start of the window, in seconds (included).
    pub start: f64,
    /// End of the window, in seconds (excluded); None: until the end of the run.
    #[serde(default)]
    pub end: Option<f64>,
}

impl Window {
    /// True when t lies in [start, end).
    pub fn contains(&self, t: f64) -> bool {
        t >= self.start && self.end.is_none_or(|e| t < e)
    }
}

/// One expression per state (`["0.3*cos(t)", "0"]`), or one expression for every state
/// (`"0.05"`), so a profile can be written once for any order n.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerState {
    /// One expression for every state.
    All(String),
    /// One expression per state, x_1 first.
    Each(Vec<String>),
}

/// Which channel a delay holds back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DelayChannel {
    /// Sensor frames: the controller sees x̌ of k − steps.
    #[default]
    Sensor,
    /// Command frames: the plant gets the command of k − steps.
    Command,
}

/// One attack component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AttackComponent {
    /// Sensor deception x̌_i = (1 + a_i(t, x)) x_i (Assumption 1 requires 1 + a_i > 0).
    SensorScale {
        /// a_i, one expression per state (or one for all).
        a: PerState,
        /// Where the component acts (None: the whole run).
        #[serde(default)]
        window: Option<Window>,
    },
    /// Additive false-data injection x̌_i += b_i(t, x).
    SensorBias {
        /// b_i, one expression per state (or one for all).
        b: PerState,
        /// Where the component acts (None: the whole run).
        #[serde(default)]
        window: Option<Window>,
    },
    /// Seeded random scale x̌_i = (1 + a_i) x_i, a_i uniform in [lo, hi], drawn anew every
    /// `period` seconds (default: every step), independently per state.
    RandomScale {
        /// Lower end of the uniform draw of a_i.
        lo: f64,
        /// Upper end of the uniform draw of a_i.
        hi: f64,
        /// Seconds between draws (None: a new draw every step).
        #[serde(default)]
        period: Option<f64>,
        /// Where the component acts (None: the whole run).
        #[serde(default)]
        window: Option<Window>,
    },
    /// Replay: records the sensor frames (as the earlier components left them) during
    /// `record`, and sends them again, in a loop, during `play`, whatever the true state does.
    Replay {
        /// When the frames are recorded.
        record: Window,
        /// When the recorded frames are sent instead of the live ones.
        play: Window,
    },
    /// Holds frames back by `steps` sample steps (sensor or command channel).
    Delay {
        /// Sample steps the frames are held back.
        steps: u64,
        /// The channel delayed.
        #[serde(default)]
        channel: DelayChannel,
        /// Where the component acts (None: the whole run).
        #[serde(default)]
        window: Option<Window>,
    },
    /// Denial of service on the command channel: each command frame is dropped with the
    /// seeded `probability` (default 1: all) inside the window; the plant keeps its held v.
    Dos {
        /// Probability that a command frame is dropped (default 1).
        #[serde(default = "one")]
        probability: f64,
        /// Where the component acts (None: the whole run).
        #[serde(default)]
        window: Option<Window>,
    },
    /// Actuator injection ϱ_u(t, x, v), added on the actuator channel.
    ActuatorInject {
        /// ϱ_u as an expression of t, step, x1..xn and v.
        rho: String,
        /// Where the component acts (None: the whole run).
        #[serde(default)]
        window: Option<Window>,
    },
}

fn one() -> f64 {
    1.0
}

impl AttackComponent {
    /// The `kind` as written in a profile file.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::SensorScale { .. } => "sensor_scale",
            Self::SensorBias { .. } => "sensor_bias",
            Self::RandomScale { .. } => "random_scale",
            Self::Replay { .. } => "replay",
            Self::Delay { .. } => "delay",
            Self::Dos { .. } => "dos",
            Self::ActuatorInject { .. } => "actuator_inject",
        }
    }
}

/// A whole attack profile, as written in a profile TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttackProfileSpec {
    /// The profile's name (the trajectory's `profile` column and the swap reports use it).
    pub name: String,
    /// One line saying what the profile does.
    #[serde(default)]
    pub description: String,
    /// Set to true by profiles that deliberately violate Assumption 1 (1 + a_i ≤ 0 somewhere).
    #[serde(default)]
    pub outside_assumption1: bool,
    /// The components in the order they act (`[[component]]` tables).
    #[serde(default, rename = "component")]
    pub components: Vec<AttackComponent>,
}

impl AttackProfileSpec {
    /// Parses a profile file's text (errors carry the line and column).
    pub fn from_toml(text: &str) -> Result<Self, toml::de::Error> {
        toml::from_str(text)
    }

    /// The profile as TOML text; empty if it cannot be serialised.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_parses_and_round_trips() {
        let text = r#"
name = "all"
[[component]]
kind = "sensor_scale"
a = ["0.1", "0"]
[[component]]
kind = "sensor_bias"
b = "0.05"
window = { start = 1.0, end = 2.0 }
[[component]]
kind = "random_scale"
lo = -0.2
hi = 0.2
period = 0.05
[[component]]
kind = "replay"
record = { start = 1.0, end = 2.0 }
play = { start = 3.0 }
[[component]]
kind = "delay"
steps = 5
channel = "command"
[[component]]
kind = "dos"
probability = 0.5
[[component]]
kind = "actuator_inject"
rho = "v"
"#;
        let spec = AttackProfileSpec::from_toml(text).unwrap();
        assert_eq!(spec.components.len(), 7);
        assert_eq!(spec.components[1].kind(), "sensor_bias");
        assert!(matches!(
            &spec.components[1],
            AttackComponent::SensorBias {
                b: PerState::All(_),
                ..
            }
        ));
        let back = AttackProfileSpec::from_toml(&spec.to_toml()).unwrap();
        assert_eq!(back, spec);
    }

    #[test]
    fn toml_errors_say_where() {
        let err = AttackProfileSpec::from_toml("name = \"x\"\n[[component]\n").unwrap_err();
        assert!(err.to_string().contains("line 2"), "{err}");
    }
}
