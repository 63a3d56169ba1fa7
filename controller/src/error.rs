//! Errors of the controller: construction (bad order, bad parameter lengths or values) and
//! per-step (non-finite input or output). A step that errs changes no state.

use thiserror::Error;

/// Everything that can go wrong building or stepping a [`crate::Controller`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControllerError {
    /// The plant order is outside 2..=MAX_ORDER.
    #[error("plant order {n} is outside 2..={max}")]
    BadOrder {
        /// The order asked for.
        n: usize,
        /// The largest order supported.
        max: usize,
    },
    /// A per-step parameter vector has the wrong number of entries.
    #[error("parameter `{name}` has {len} entries, expected {expected}")]
    ParamLength {
        /// The parameter's key.
        name: &'static str,
        /// Its number of entries.
        len: usize,
        /// The number of entries accepted (e.g. `n` or `n - 1 or n`).
        expected: String,
    },
    /// A parameter value is not usable (non-finite, or not positive where it divides).
    #[error("parameter `{name}` = {value} is invalid: expected {expected}")]
    InvalidParam {
        /// The parameter's key (with the index of the entry, for a vector).
        name: String,
        /// Its value.
        value: f64,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// The attacked state handed to `step` has the wrong length.
    #[error("step {step}: input has {len} entries, expected {expected} (the plant order)")]
    InputLength {
        /// The step k.
        step: u64,
        /// Entries of the input.
        len: usize,
        /// The plant order n.
        expected: usize,
    },
    /// The attacked state handed to `step` holds NaN or ±inf.
    #[error("step {step}: input x̌_{} = {value} is not finite", index + 1)]
    NonFiniteInput {
        /// The step k.
        step: u64,
        /// 0-based index of the entry (shown 1-based).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The control law or a new internal state would be NaN or ±inf.
    #[error("step {step}: {signal} would be non-finite; the controller state was left unchanged")]
    NonFiniteOutput {
        /// The step k.
        step: u64,
        /// The signal that would be non-finite (e.g. `ν (77)`).
        signal: &'static str,
    },
}
