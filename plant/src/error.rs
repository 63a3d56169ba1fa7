//! Why a plant could not be built from its spec, or could not take a step.

use cpsloop_common::error::{sig_point, Num, Sig};
use cpsloop_common::expr::ExprError;
use cpsloop_common::MAX_ORDER;

/// Errors of [`crate::Plant::new`] (bad spec) and [`crate::Plant::step`] (bad input or a
/// non-finite result). A failed step leaves the plant exactly as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    #[error("plant order {order} is outside 2..={MAX_ORDER}")]
    Order { order: usize },
    #[error("x0 has {len} entries but the plant order is {order}")]
    InitialStateLength { len: usize, order: usize },
    #[error("x0[{index}] = {value} is not finite")]
    NonFiniteInitialState { index: usize, value: f64 },
    #[error("substeps = {0}: an integer in 1..=1000")]
    Substeps(u32),
    #[error("plant model: {0}")]
    Model(String),
    #[error("plant model f_({mode},{state}): {source}")]
    ModelExpr {
        /// σ, 1-based.
        mode: usize,
        /// i, 1-based.
        state: usize,
        source: ExprError,
    },
    #[error("disturbance: {0}")]
    Disturbance(String),
    #[error("disturbance expression: {0}")]
    DisturbanceExpr(ExprError),
    #[error("hysteresis {name} = {value}: {allowed}")]
    Hysteresis {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    #[error("switching: {0}")]
    Switching(String),
    #[error(
        "step {step}: non-finite input (v = {}, rho_u = {}, dt = {})",
        Num(*.v), Num(*.rho_u), Num(*.dt)
    )]
    NonFiniteCommand {
        step: u64,
        v: f64,
        rho_u: f64,
        dt: f64,
    },
    #[error("step {step}: sample period dt = {dt} must be > 0")]
    SamplePeriod { step: u64, dt: f64 },
    #[error("step {step}: sample period changed from {first} to {dt} (t_k = k·dt needs one dt)")]
    SamplePeriodChanged { step: u64, first: f64, dt: f64 },
    #[error(
        "step {step} (t = {}): the plant state or actuator output would become non-finite",
        Sig(*.t)
    )]
    NonFiniteState { step: u64, t: f64 },
    /// A mode dynamics f_{mode,index} evaluated to NaN or ±inf at a finite state (at the
    /// start of the step or at an RK4 stage inside it): a model error, not a divergence.
    #[error(
        "step {step}: plant f_{{{mode},{index}}} is not finite at t = {}, x = {}",
        Sig(*.t), sig_point(.x)
    )]
    NonFinite {
        step: u64,
        /// σ, 1-based.
        mode: u32,
        /// i, 1-based.
        index: usize,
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
