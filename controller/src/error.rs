//! Errors of the controller: construction (bad order, bad parameter lengths or values) and
//! per-step (non-finite input or output). A step that errs changes no state.

use thiserror::Error;

/// Everything that can go wrong building or stepping a [`crate::Controller`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControllerError {
    /// The plant order is outside 2..=MAX_ORDER.
    #[error("plant order {n} is outside 2..={max}")]
    BadOrder { n: usize, max: usize },
    /// A per-step parameter vector has the wrong number of entries.
    #[error("parameter `{name}` has {len} entries, expected {expected}")]
    ParamLength {
        name: &'static str,
        len: usize,
        expected: String,
    },
    /// A parameter value is not usable (non-finite, or not positive where it divides).
    #[error("parameter `{name}` = {value} is invalid: expected {expected}")]
    InvalidParam {
        name: String,
        value: f64,
        expected: &'static str,
    },
    /// The attacked state handed to `step` has the wrong length.
    #[error("step {step}: input has {len} entries, expected {expected} (the plant order)")]
    InputLength {
        step: u64,
        len: usize,
        expected: usize,
    },
    /// The attacked state handed to `step` holds NaN or ±inf.
    #[error("step {step}: input x̌_{} = {value} is not finite", index + 1)]
    NonFiniteInput { step: u64, index: usize, value: f64 },
    /// The control law or a new internal state would be NaN or ±inf.
    #[error("step {step}: {signal} would be non-finite; the controller state was left unchanged")]
    NonFiniteOutput { step: u64, signal: &'static str },
}
