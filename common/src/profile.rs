//! Attack-profile specification (what a profile file says); the attacker crate compiles it.
//!
//! A profile is a list of components, each optionally limited to a time window, combined in
//! order: sensor components act on the sensor channel x → x̌, actuator components add to ϱ_u.
//! Expression variables: `t`, `step`, `x1..xn` (the true state the attacker sees), `v` (the
//! command last forwarded).

use serde::{Deserialize, Serialize};

/// A time window [start, end) in seconds; `end` absent means "until the end of the run".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    pub start: f64,
    #[serde(default)]
    pub end: Option<f64>,
}

impl Window {
    pub fn contains(&self, t: f64) -> bool {
        t >= self.start && self.end.is_none_or(|e| t < e)
    }
}

/// One attack component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AttackComponent {
    /// Sensor deception x̌_i = (1 + a_i(t, x)) x_i (Assumption 1 requires 1 + a_i > 0).
    SensorScale {
        /// a_i, one expression per state.
        a: Vec<String>,
        #[serde(default)]
        window: Option<Window>,
    },
    /// Additive false-data injection x̌_i += b_i(t, x).
    SensorBias {
        b: Vec<String>,
        #[serde(default)]
        window: Option<Window>,
    },
    /// Actuator injection ϱ_u(t, x), added on the actuator channel.
    ActuatorInject {
        rho: String,
        #[serde(default)]
        window: Option<Window>,
    },
}

/// A whole attack profile, as written in a profile TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttackProfileSpec {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Set to true by profiles that deliberately violate Assumption 1 (1 + a_i ≤ 0 somewhere).
    #[serde(default)]
    pub outside_assumption1: bool,
    #[serde(default, rename = "component")]
    pub components: Vec<AttackComponent>,
}

impl AttackProfileSpec {
    /// Parses a profile file's text.
    pub fn from_toml(text: &str) -> Result<Self, toml::de::Error> {
        toml::from_str(text)
    }

    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }
}
