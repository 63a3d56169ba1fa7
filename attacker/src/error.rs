//! Why a profile (or a swap) was refused.

use std::fmt;

use cpsloop_common::error::{sig_point, Sig};
use cpsloop_common::expr::ExprError;

/// A probe point at which an expression was evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbePoint {
    pub t: f64,
    /// x1..xn.
    pub x: Vec<f64>,
    /// The probed command (actuator expressions only).
    pub v: Option<f64>,
    /// What the expression gave there.
    pub value: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AttackError {
    #[error("profile `{profile}`: cannot parse: {message}")]
    Parse { profile: String, message: String },
    #[error("unknown attack profile `{0}`; built-ins: {1}")]
    UnknownProfile(String, String),
    #[error("profile `{profile}`: name {message}")]
    BadName { profile: String, message: String },
    #[error("profile `{profile}`: {count} components: at most {max}")]
    TooManyComponents {
        profile: String,
        count: usize,
        max: usize,
    },
    #[error("profile `{profile}`, component {component} ({kind}), {key}: {source}")]
    Expression {
        profile: String,
        component: usize,
        kind: &'static str,
        /// The key as written, e.g. `a[1]` (or `a` for one expression for every state).
        key: String,
        source: Box<ExprError>,
    },
    #[error(
        "profile `{profile}`, component {component} ({kind}), {key} = `{text}`: uses `v`, \
         the command, which only actuator components see; allowed here: {allowed}"
    )]
    SensorUsesCommand {
        profile: String,
        component: usize,
        kind: &'static str,
        key: String,
        text: String,
        allowed: String,
    },
    #[error(
        "profile `{profile}`, component {component} ({kind}), {key} = `{text}` is {} at t = {}, \
         x = {}{}: expressions must be finite for t in [0, T] at the probe states in [-2, 2]^n",
        Sig(.at.value), Sig(.at.t), sig_point(&.at.x), .at.v.map(|v| format!(", v = {}", Sig(v))).unwrap_or_default()
    )]
    NonFinite {
        profile: String,
        component: usize,
        kind: &'static str,
        key: String,
        text: String,
        at: Box<ProbePoint>,
    },
    #[error("profile `{profile}`, component {component} ({kind}): {got} expressions, the plant has {n} states")]
    WrongStateCount {
        profile: String,
        component: usize,
        kind: &'static str,
        got: usize,
        n: usize,
    },
    #[error("profile `{profile}`, component {component} ({kind}): {message}")]
    Invalid {
        profile: String,
        component: usize,
        kind: &'static str,
        message: String,
    },
    #[error(
        "profile `{profile}`: 1 + a_{state} = {} ≤ 0 at t = {} (Assumption 1 requires 1 + a_i > 0); \
         set outside_assumption1 = true to run it anyway",
        Sig(*.value), Sig(*.t)
    )]
    OutsideAssumption1 {
        profile: String,
        state: usize,
        t: f64,
        value: f64,
    },
    #[error("swap at step {requested} refused: the attacker is already at step {next}")]
    SwapInPast { requested: u64, next: u64 },
    #[error(
        "swap refused: {} profiles were scheduled in this run, the most there can be",
        u32::MAX
    )]
    TooManySwaps,
    /// More than one problem in one profile (each is one of the other variants).
    #[error("{}", Several(.profile, .errors))]
    Several {
        profile: String,
        errors: Vec<AttackError>,
    },
}

impl AttackError {
    /// The single problems this error stands for (itself unless it is [`AttackError::Several`]).
    pub fn errors(&self) -> Vec<&AttackError> {
        match self {
            Self::Several { errors, .. } => errors.iter().flat_map(AttackError::errors).collect(),
            other => vec![other],
        }
    }

    /// One error for a list of them (`None` for an empty list).
    pub fn collect(profile: &str, mut errors: Vec<AttackError>) -> Option<AttackError> {
        match errors.len() {
            0 => None,
            1 => errors.pop(),
            _ => Some(Self::Several {
                profile: profile.to_string(),
                errors,
            }),
        }
    }
}

/// Formats several errors of one profile: one line each, without repeating the profile.
struct Several<'a>(&'a str, &'a [AttackError]);

impl fmt::Display for Several<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (profile, errors) = (self.0, self.1);
        write!(f, "profile `{profile}`: {} errors:", errors.len())?;
        let with_comma = format!("profile `{profile}`, ");
        let with_colon = format!("profile `{profile}`: ");
        for e in errors {
            let line = e.to_string();
            let line = line
                .strip_prefix(&with_comma)
                .or_else(|| line.strip_prefix(&with_colon))
                .unwrap_or(&line);
            write!(f, "\n  - {line}")?;
        }
        Ok(())
    }
}
