//! Why a profile (or a swap) was refused.

use std::fmt;

use cpsloop_common::error::{sig_point, Sig};
use cpsloop_common::expr::ExprError;

/// A probe point at which an expression was evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbePoint {
    /// The time t of the probe.
    pub t: f64,
    /// x1..xn.
    pub x: Vec<f64>,
    /// The probed command (actuator expressions only).
    pub v: Option<f64>,
    /// What the expression gave there.
    pub value: f64,
}

/// Why an attack profile (or a swap to one) was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AttackError {
    /// The profile text is not valid TOML or not a profile.
    #[error("profile `{profile}`: cannot parse: {message}")]
    Parse {
        /// Where the text came from (a built-in name, a file, a request).
        profile: String,
        /// What the parser objected to.
        message: String,
    },
    /// The name is not one of the built-in profiles (the second string lists them).
    #[error("unknown attack profile `{0}`; built-ins: {1}")]
    UnknownProfile(String, String),
    /// The profile's name is empty or too long.
    #[error("profile `{profile}`: name {message}")]
    BadName {
        /// The profile's name.
        profile: String,
        /// What is wrong with the name.
        message: String,
    },
    /// The profile has more than [`MAX_COMPONENTS`](crate::profile::MAX_COMPONENTS) components.
    #[error("profile `{profile}`: {count} components: at most {max}")]
    TooManyComponents {
        /// The profile's name.
        profile: String,
        /// Components in the profile.
        count: usize,
        /// The most a profile may have.
        max: usize,
    },
    /// An expression of a component does not compile.
    #[error("profile `{profile}`, component {component} ({kind}), {key}: {source}")]
    Expression {
        /// The profile's name.
        profile: String,
        /// Index of the component in the profile (0-based).
        component: usize,
        /// The component's `kind`.
        kind: &'static str,
        /// The key as written, e.g. `a[1]` (or `a` for one expression for every state).
        key: String,
        /// Why the expression was refused.
        source: Box<ExprError>,
    },
    /// A sensor component's expression reads `v`, the command, which only actuator components see.
    #[error(
        "profile `{profile}`, component {component} ({kind}), {key} = `{text}`: uses `v`, \
         the command, which only actuator components see; allowed here: {allowed}"
    )]
    SensorUsesCommand {
        /// The profile's name.
        profile: String,
        /// Index of the component in the profile (0-based).
        component: usize,
        /// The component's `kind`.
        kind: &'static str,
        /// The key of the expression as written, e.g. `a[1]`.
        key: String,
        /// The expression as written.
        text: String,
        /// The variables it may read, comma-separated.
        allowed: String,
    },
    /// An expression is NaN or ±inf at a probe point inside its window.
    #[error(
        "profile `{profile}`, component {component} ({kind}), {key} = `{text}` is {} at t = {}, \
         x = {}{}: expressions must be finite for t in [0, T] at the probe states in [-2, 2]^n",
        Sig(.at.value), Sig(.at.t), sig_point(&.at.x), .at.v.map(|v| format!(", v = {}", Sig(v))).unwrap_or_default()
    )]
    NonFinite {
        /// The profile's name.
        profile: String,
        /// Index of the component in the profile (0-based).
        component: usize,
        /// The component's `kind`.
        kind: &'static str,
        /// The key of the expression as written, e.g. `a[1]`.
        key: String,
        /// The expression as written.
        text: String,
        /// Where it is not finite.
        at: Box<ProbePoint>,
    },
    /// A per-state list has another number of expressions than the plant has states.
    #[error("profile `{profile}`, component {component} ({kind}): {got} expressions, the plant has {n} states")]
    WrongStateCount {
        /// The profile's name.
        profile: String,
        /// Index of the component in the profile (0-based).
        component: usize,
        /// The component's `kind`.
        kind: &'static str,
        /// Expressions given.
        got: usize,
        /// The plant order n.
        n: usize,
    },
    /// A component's parameter or window is out of range.
    #[error("profile `{profile}`, component {component} ({kind}): {message}")]
    Invalid {
        /// The profile's name.
        profile: String,
        /// Index of the component in the profile (0-based).
        component: usize,
        /// The component's `kind`.
        kind: &'static str,
        /// What is wrong and what is accepted.
        message: String,
    },
    /// A sensor scale violates Assumption 1: 1 + a_i ≤ 0 somewhere in [0, T] and the profile does
    /// not declare `outside_assumption1`.
    #[error(
        "profile `{profile}`: 1 + a_{state} = {} ≤ 0 at t = {} (Assumption 1 requires 1 + a_i > 0); \
         set outside_assumption1 = true to run it anyway",
        Sig(*.value), Sig(*.t)
    )]
    OutsideAssumption1 {
        /// The profile's name.
        profile: String,
        /// i, 1-based.
        state: usize,
        /// A time at which it happens.
        t: f64,
        /// 1 + a_i there.
        value: f64,
    },
    /// A swap was asked for a step the attacker has already processed.
    #[error("swap at step {requested} refused: the attacker is already at step {next}")]
    SwapInPast {
        /// The step asked for.
        requested: u64,
        /// The first step a swap can still take effect at.
        next: u64,
    },
    /// The run has scheduled as many profiles as an index of the `profile` column can count.
    #[error(
        "swap refused: {} profiles were scheduled in this run, the most there can be",
        u32::MAX
    )]
    TooManySwaps,
    /// More than one problem in one profile (each is one of the other variants).
    #[error("{}", Several(.profile, .errors))]
    Several {
        /// The profile's name.
        profile: String,
        /// The problems, in the order found.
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
