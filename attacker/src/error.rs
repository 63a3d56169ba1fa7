//! Why a profile (or a swap) was refused.

use cpsloop_common::expr::ExprError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AttackError {
    #[error("profile `{profile}`: cannot parse: {message}")]
    Parse { profile: String, message: String },
    #[error("unknown attack profile `{0}`; built-ins: {1}")]
    UnknownProfile(String, String),
    #[error("profile `{profile}`: name {message}")]
    BadName { profile: String, message: String },
    #[error("profile `{profile}`, component {component} ({kind}): {source}")]
    Expression {
        profile: String,
        component: usize,
        kind: &'static str,
        source: ExprError,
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
        "profile `{profile}`: 1 + a_{state} = {value} ≤ 0 at t = {t} (Assumption 1 requires 1 + a_i > 0); \
         set outside_assumption1 = true to run it anyway"
    )]
    OutsideAssumption1 {
        profile: String,
        state: usize,
        t: f64,
        value: f64,
    },
    #[error("swap at step {requested} refused: the attacker is already at step {next}")]
    SwapInPast { requested: u64, next: u64 },
}
