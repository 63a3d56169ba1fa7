//! Why a plant could not be built from its spec, or could not take a step.

use cpsloop_common::error::{sig_point, Num, Sig};
use cpsloop_common::expr::ExprError;
use cpsloop_common::MAX_ORDER;

/// Errors of [`crate::Plant::new`] (bad spec) and [`crate::Plant::step`] (bad input or a
/// non-finite result). A failed step leaves the plant exactly as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// The order n is outside 2..=[`MAX_ORDER`].
    #[error("plant order {order} is outside 2..={MAX_ORDER}")]
    Order {
        /// The order asked for.
        order: usize,
    },
    /// x(0) does not have n entries.
    #[error("x0 has {len} entries but the plant order is {order}")]
    InitialStateLength {
        /// Entries of x(0).
        len: usize,
        /// The order n.
        order: usize,
    },
    /// An entry of x(0) is NaN or ±inf.
    #[error("x0[{index}] = {value} is not finite")]
    NonFiniteInitialState {
        /// 0-based index of the entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// RK4 sub-steps per sample period outside 1..=1000.
    #[error("substeps = {0}: an integer in 1..=1000")]
    Substeps(u32),
    /// The mode dynamics cannot be built (e.g. the paper model at n ≠ 2).
    #[error("plant model: {0}")]
    Model(String),
    /// A mode dynamics expression f_{σ,i} does not compile.
    #[error("plant model f_({mode},{state}): {source}")]
    ModelExpr {
        /// σ, 1-based.
        mode: usize,
        /// i, 1-based.
        state: usize,
        /// Why the expression was refused.
        source: ExprError,
    },
    /// The disturbance cannot be built (e.g. the paper's at n ≠ 2).
    #[error("disturbance: {0}")]
    Disturbance(String),
    /// The disturbance expression d(t, x) does not compile.
    #[error("disturbance expression: {0}")]
    DisturbanceExpr(ExprError),
    /// A hysteresis constant (ω, φ, ξ, u_s(0)) is out of range.
    #[error("hysteresis {name} = {value}: {allowed}")]
    Hysteresis {
        /// The constant's key.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What would have been accepted.
        allowed: &'static str,
    },
    /// The switching signal cannot be built from its spec.
    #[error("switching: {0}")]
    Switching(String),
    /// A step was given a non-finite command v, injection ϱ_u or period dt.
    #[error(
        "step {step}: non-finite input (v = {}, rho_u = {}, dt = {})",
        Num(*.v), Num(*.rho_u), Num(*.dt)
    )]
    NonFiniteCommand {
        /// The step k.
        step: u64,
        /// The command given.
        v: f64,
        /// The injection given.
        rho_u: f64,
        /// The sample period given.
        dt: f64,
    },
    /// A step was given dt ≤ 0.
    #[error("step {step}: sample period dt = {dt} must be > 0")]
    SamplePeriod {
        /// The step k.
        step: u64,
        /// The sample period given.
        dt: f64,
    },
    /// A step was given another dt than the first step (t_k = k·dt needs one dt).
    #[error("step {step}: sample period changed from {first} to {dt} (t_k = k·dt needs one dt)")]
    SamplePeriodChanged {
        /// The step k.
        step: u64,
        /// The sample period of the first step.
        first: f64,
        /// The sample period given.
        dt: f64,
    },
    /// The step would make the state or u_s non-finite (the plant keeps its state).
    #[error(
        "step {step} (t = {}): the plant state or actuator output would become non-finite",
        Sig(*.t)
    )]
    NonFiniteState {
        /// The step k.
        step: u64,
        /// t_k.
        t: f64,
    },
    /// A mode dynamics f_{mode,index} evaluated to NaN or ±inf at a finite state (at the
    /// start of the step or at an RK4 stage inside it): a model error, not a divergence.
    #[error(
        "step {step}: plant f_{{{mode},{index}}} is not finite at t = {}, x = {}",
        Sig(*.t), sig_point(.x)
    )]
    NonFinite {
        /// The step k.
        step: u64,
        /// σ, 1-based.
        mode: u32,
        /// i, 1-based.
        index: usize,
        /// The time it was evaluated at (an RK4 stage's).
        t: f64,
        /// x1..xn where it was evaluated.
        x: Vec<f64>,
    },
}

#[cfg(test)]
mod message_tests {
    use super::PlantError;

    #[test]
    fn messages_print_short_numbers() {
        let e = PlantError::NonFiniteCommand {
            step: 3,
            v: 1e300,
            rho_u: f64::NAN,
            dt: 0.001,
        };
        assert_eq!(
            e.to_string(),
            "step 3: non-finite input (v = 1e300, rho_u = NaN, dt = 0.001)"
        );
        let e = PlantError::NonFiniteState {
            step: 15200,
            t: 15.200000000000001,
        };
        assert!(e.to_string().starts_with("step 15200 (t = 15.2): "), "{e}");
    }
}
