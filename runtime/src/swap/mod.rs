//! Attacker-profile swaps: at known times from a scenario's timeline, or while a loop runs
//! through the request-response service `cpsloop/<id>/control/profile` (`cpsloop attack set`).
//!
//! Protocol: the client sends the run's token, the profile's TOML text and when it should take
//! effect (the next step, a step K, or the first step with t ≥ T). The attacker polls the
//! service once per step, between two steps (after it received sensor frame k, before it
//! processes it), compiles the text for its loop in a thread of its own (syntax, variables,
//! number of states, Assumption 1) and answers `accepted at step K` or `refused: reason`; a
//! refused swap leaves the running profile in force. An accepted swap takes effect before
//! sensor frame K is processed, so no frame is dropped or duplicated; the trajectory's
//! `profile` column and `summary.swaps` show it, with the index the answer gave. A second
//! swap for the same step replaces the first (the answer says so).

pub mod client;
pub mod log;
pub mod notices;
pub mod rate;
pub mod server;
pub mod validator;

pub use cpsloop_common::naming::control_service_name as service_name;

pub use crate::role::SwapAt;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn service_of_a_loop() {
        assert_eq!(service_name("a"), "cpsloop/a/control/profile");
    }
}
