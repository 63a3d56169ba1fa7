//! How the gain-matched baseline gets its gains c^b (docs/EQUATIONS.md, "Fair baseline"): from
//! the Nussbaum arguments Φ* of a resilient reference run, started from the x(0) this rule
//! names. The configuration (`controller.gain_match.rule`, `.x0`) and, once the scenario is
//! loaded, what the matching found (`.x0`, `.reference`, `.phi_star`; c^b itself goes into
//! `controller.params.baseline.c`).

use serde::{Deserialize, Serialize};

/// Which x(0) the reference run of the gain-matching rule starts from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GainMatchRule {
    /// From the scenario's nominal x(0): `gain_match.x0` when given, else `plant.x0` as the
    /// scenario is loaded. An ensemble of starts then runs one baseline (fixed c^b), as it
    /// runs one resilient parameter set.
    #[default]
    Nominal,
    /// From each run's own x(0): every start of an ensemble gets c^b matched to the resilient
    /// run from that same start.
    PerStart,
}

impl GainMatchRule {
    /// Both rules, the default first.
    pub const ALL: [GainMatchRule; 2] = [Self::Nominal, Self::PerStart];

    /// The name as written in a scenario and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Nominal => "nominal",
            Self::PerStart => "per-start",
        }
    }
}

impl std::str::FromStr for GainMatchRule {
    type Err = super::UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|r| r.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| super::UnknownName {
                given: s.to_string(),
                allowed: Self::ALL.map(Self::name).join(", "),
            })
    }
}

/// Which reference run Φ* came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MatchReference {
    /// The resilient run without attack and without timeline.
    Unattacked,
    /// The resilient run under the scenario's own attack (the unattacked one diverged).
    Attacked,
    /// Both diverged: no operating point, c^b = c unmatched.
    Unmatched,
}

impl MatchReference {
    /// The name as written in a scenario.
    pub fn name(self) -> &'static str {
        match self {
            Self::Unattacked => "unattacked",
            Self::Attacked => "attacked",
            Self::Unmatched => "unmatched",
        }
    }
}

/// `controller.gain_match`: the rule, and what it found once the scenario is loaded.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainMatch {
    /// Which x(0) the reference run starts from.
    #[serde(default)]
    pub rule: GainMatchRule,
    /// The reference run's x(0). Given: the nominal start of rule `nominal`. Filled when the
    /// gains are matched (the start actually used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x0: Option<Vec<f64>>,
    /// Filled when the gains are matched: which reference run Φ* came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<MatchReference>,
    /// Filled when the gains are matched: Φ*, the Φ in force at the reference run's last
    /// sample k = steps − 1, before that sample's Euler update (absent when unmatched).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_star: Option<Vec<f64>>,
}

impl GainMatch {
    /// True when nothing was set or found (then the scenario writes no `[controller.gain_match]`).
    pub fn is_unset(&self) -> bool {
        *self == Self::default()
    }

    /// The x(0) rule `rule` starts the reference run of a scenario starting at `plant_x0` from.
    pub fn reference_start<'a>(&'a self, plant_x0: &'a [f64]) -> &'a [f64] {
        match (self.rule, &self.x0) {
            (GainMatchRule::Nominal, Some(x0)) => x0,
            _ => plant_x0,
        }
    }
}
