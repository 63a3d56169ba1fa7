//! The plant part of a scenario: the switched strict-feedback plant of model (1), its mode
//! dynamics, disturbance, hysteresis and switching signal.

use serde::{Deserialize, Serialize};

/// Mode dynamics f_{σ,i}.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantModelSpec {
    /// The paper's section-IV example (n = 2, M = 2), in native code.
    Paper,
    /// User expressions: `modes[s][i]` is f_{s+1,i+1}(t, x1..x_{i+1}).
    Expr {
        /// One list of n expressions per mode.
        modes: Vec<Vec<String>>,
    },
}

/// External disturbance d(x, t) on the last state equation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// No disturbance: d = 0.
    None,
    /// d = 0.5 sin(x1 x2) sin(3t) (section IV).
    Paper,
    /// A user expression d(t, x).
    Expr {
        /// d as an expression of t and x1..xn.
        d: String,
    },
}

/// Backlash-like hysteresis du_s/dt = ω|dv/dt|(φ v − u_s) + ξ dv/dt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HysteresisSpec {
    /// false: u_s = v (no actuator nonlinearity).
    pub enabled: bool,
    /// ω, the rate of the hysteresis (section IV: 2).
    pub omega: f64,
    /// φ, the slope of the hysteresis (section IV: 0.5); u_s ≈ φ v + c_0 after a long move.
    pub phi: f64,
    /// ξ, the hysteresis constant (section IV: 1).
    pub xi: f64,
    /// u_s(0) (with v(0) = 0).
    pub u0: f64,
}

/// Switching signal σ(t) ∈ {1..M}.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SwitchingSpec {
    /// Modes 1..M in turn, mode s held for `dwell[s−1]` seconds.
    Periodic {
        /// Dwell time of each mode, in seconds.
        dwell: Vec<f64>,
    },
    /// Mode `modes[j]` from `times[j]` on (times increasing, `times[0]` = 0).
    Schedule {
        /// Switching times, in seconds, increasing from 0.
        times: Vec<f64>,
        /// The mode (1..M) in force from each time on.
        modes: Vec<u32>,
    },
    /// A random different mode after a dwell drawn uniformly in [min_dwell, max_dwell], from
    /// the scenario seed.
    Random {
        /// Shortest dwell time, in seconds.
        min_dwell: f64,
        /// Longest dwell time, in seconds.
        max_dwell: f64,
    },
}

/// The switched strict-feedback plant of model (1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// System order n ≥ 2.
    pub order: usize,
    /// The mode dynamics f_{σ,i}.
    pub model: PlantModelSpec,
    /// The disturbance d on ẋ_n.
    pub disturbance: DisturbanceSpec,
    /// The backlash-like hysteresis u_s(v) between command and actuator output.
    pub hysteresis: HysteresisSpec,
    /// The switching signal σ(t).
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
