//! The switched strict-feedback plant of model (1):
//! `ẋ_i = f_{σ,i}(x̄_i) + x_{i+1}` (i < n), `ẋ_n = f_{σ,n}(x̄_n) + u_s(v) + ϱ_u + d(x̄_n, t)`,
//! `y = x_1`, with backlash-like hysteresis u_s(v) on the actuator and switching signal σ(t).
//! One call of [`Plant::step`] advances one sample period with the command held. No I/O, no
//! allocation per step.
#![warn(missing_docs)]

pub mod disturbance;
pub mod dynamics;
pub mod error;
pub mod hysteresis;
pub mod integrator;
pub mod switching;

use cpsloop_common::scenario::PlantSpec;
use cpsloop_common::telemetry::PlantRecord;
use cpsloop_common::MAX_ORDER;

pub use disturbance::Disturbance;
pub use dynamics::Dynamics;
pub use error::PlantError;
pub use hysteresis::Hysteresis;
pub use switching::Switching;

use dynamics::var_table;
use integrator::{State, StrictFeedback};

/// The plant: state x(t_k), step counter k, actuator and switching state.
#[derive(Debug, Clone)]
pub struct Plant {
    n: usize,
    x: State,
    k: u64,
    /// The sample period of the first step (t_k = k · dt needs a fixed one).
    dt: Option<f64>,
    substeps: u32,
    dynamics: Dynamics,
    disturbance: Disturbance,
    hysteresis: Hysteresis,
    switching: Switching,
}

impl Plant {
    /// Builds the plant from its spec; `seed` drives random switching. Every bad value is an
    /// error (never a panic), even though scenarios are validated before.
    pub fn new(spec: &PlantSpec, seed: u64) -> Result<Self, PlantError> {
        let n = spec.order;
        if !(2..=MAX_ORDER).contains(&n) {
            return Err(PlantError::Order { order: n });
        }
        if spec.x0.len() != n {
            return Err(PlantError::InitialStateLength {
                len: spec.x0.len(),
                order: n,
            });
        }
        if let Some((index, &value)) = spec.x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PlantError::NonFiniteInitialState { index, value });
        }
        if !(1..=1000).contains(&spec.substeps) {
            return Err(PlantError::Substeps(spec.substeps));
        }
        let dynamics = Dynamics::new(&spec.model, n)?;
        let disturbance = Disturbance::new(&spec.disturbance, n)?;
        let hysteresis = Hysteresis::new(&spec.hysteresis)?;
        let switching = Switching::new(&spec.switching, dynamics.modes(), seed)?;
        let mut x = [0.0; MAX_ORDER];
        x[..n].copy_from_slice(&spec.x0);
        Ok(Self {
            n,
            x,
            k: 0,
            dt: None,
            substeps: spec.substeps,
            dynamics,
            disturbance,
            hysteresis,
            switching,
        })
    }

    /// System order n.
    pub fn order(&self) -> usize {
        self.n
    }

    /// Number of modes M.
    pub fn modes(&self) -> usize {
        self.dynamics.modes()
    }

    /// x(t_k), n entries.
    pub fn state(&self) -> &[f64] {
        &self.x[..self.n]
    }

    /// t_k = k · dt (0 before the first step).
    pub fn time(&self) -> f64 {
        self.dt.map_or(0.0, |dt| self.k as f64 * dt)
    }

    /// k, the number of steps taken.
    pub fn step_index(&self) -> u64 {
        self.k
    }

    /// The current actuator output u_s (u0 before the first step).
    pub fn u_s(&self) -> f64 {
        self.hysteresis.output()
    }

    /// σ(t) ∈ 1..=M, a deterministic function of t and the seed (`&mut` only for the lazily
    /// generated random switching times).
    pub fn mode(&mut self, t: f64) -> u32 {
        self.switching.mode(t)
    }

    /// Advances one sample period: applies the command v (hysteresis jump at the start of the
    /// step if v changed), holds u_s and the actuator injection ϱ_u over [t_k, t_k + dt) with
    /// σ held at σ(t_k), and integrates with RK4 (`substeps` sub-steps of dt/substeps).
    /// Returns the record of step k: t_k, σ(t_k), x(t_k) (the state at the START of the
    /// step), u_s (after the jump) and d(x_k, t_k). dt must be the same at every step. On any
    /// error the plant is left unchanged.
    pub fn step(&mut self, v: f64, rho_u: f64, dt: f64) -> Result<PlantRecord, PlantError> {
        let step = self.k;
        if !(v.is_finite() && rho_u.is_finite() && dt.is_finite()) {
            return Err(PlantError::NonFiniteCommand { step, v, rho_u, dt });
        }
        if dt <= 0.0 {
            return Err(PlantError::SamplePeriod { step, dt });
        }
        if let Some(first) = self.dt {
            if first.to_bits() != dt.to_bits() {
                return Err(PlantError::SamplePeriodChanged { step, first, dt });
            }
        }
        let t = step as f64 * dt;
        let mode = self.switching.mode(t);
        let u_s = self.hysteresis.output_after(v);
        let d = self.disturbance.eval(&var_table(t, &self.x));
        let model = StrictFeedback {
            dynamics: &self.dynamics,
            disturbance: &self.disturbance,
            n: self.n,
            mode,
            u_s,
            rho_u,
        };
        let next = model.integrate(t, dt, self.substeps, &self.x);
        if !(u_s.is_finite() && next[..self.n].iter().all(|x| x.is_finite())) {
            if let Some((i, at, x)) = model.first_non_finite_f(t, dt, self.substeps, &self.x) {
                return Err(PlantError::NonFinite {
                    step,
                    mode,
                    index: i + 1,
                    t: at,
                    x: x[..self.n].to_vec(),
                });
            }
            return Err(PlantError::NonFiniteState { step, t });
        }
        let record = PlantRecord {
            step,
            t,
            mode,
            n: self.n as u32,
            x: self.x,
            u_s,
            d,
        };
        self.hysteresis.commit(v, u_s);
        self.x = next;
        self.k += 1;
        self.dt = Some(dt);
        Ok(record)
    }
}

#[cfg(test)]
mod tests;
