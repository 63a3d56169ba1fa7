//! The named choices of a scenario: the event-trigger strategy and the controller, each
//! parsed from its name as written in a scenario or on the command line.

use serde::{Deserialize, Serialize};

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
    /// Every strategy, the paper's first.
    pub const ALL: [EtmKind; 5] = [
        Self::Switching,
        Self::Relative,
        Self::Fixed,
        Self::Time,
        Self::TimeRegime,
    ];
    /// The name as written in a scenario and on the command line.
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
    /// The name as given.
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
    /// Beyond the paper: the resilient scheme with a step-n law that keeps the sign of
    /// N(Φ_n) (docs/EQUATIONS.md, "Extension: a sign-keeping step-n law"). Not the paper's
    /// controller.
    Signed,
}

impl ControllerKind {
    /// Every controller, the paper's first.
    pub const ALL: [ControllerKind; 4] = [
        Self::Paper,
        Self::Baseline,
        Self::BaselineTuned,
        Self::Signed,
    ];

    /// The paper's scheme and its two baselines (what the resilience atlas compares by default).
    pub const PAPER_AND_BASELINES: [ControllerKind; 3] =
        [Self::Paper, Self::Baseline, Self::BaselineTuned];

    /// The name as written in a scenario and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Baseline => "baseline",
            Self::BaselineTuned => "baseline-tuned",
            Self::Signed => "signed",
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
