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
pub mod rate;
pub mod server;
pub mod tracker;
pub mod validator;

pub use tracker::SwapTracker;

pub use cpsloop_common::naming::control_service_name as service_name;

/// When a swap takes effect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SwapAt {
    /// The next step the attacker processes.
    Next,
    /// Exactly at step K (refused if the attacker is already past it).
    Step(u64),
    /// At the first step with t_k ≥ T.
    Time(f64),
}

/// The first step k with k · dt ≥ t (within a relative tolerance of 1e-9 steps, so that
/// t = 5.0 at dt = 1 ms is step 5000 despite rounding).
pub fn step_at_time(t: f64, dt: f64) -> u64 {
    let k = t / dt;
    if !(k.is_finite() && k > 0.0) {
        return 0;
    }
    (k - 1e-9 * k.max(1.0)).ceil() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_of_times() {
        assert_eq!(step_at_time(5.0, 0.001), 5000);
        assert_eq!(step_at_time(0.0, 0.001), 0);
        assert_eq!(step_at_time(0.0015, 0.001), 2);
        assert_eq!(step_at_time(20.0, 0.001), 20000);
        assert_eq!(service_name("a"), "cpsloop/a/control/profile");
    }
}
