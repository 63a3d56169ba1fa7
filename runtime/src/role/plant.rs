//! The plant role: the switched plant plus the reject-non-finite-command policy, and what one
//! step reads from and writes into frames (the sensor frame of step k, the actuator frame
//! answering it).

use anyhow::{Context, Result};
use cpsloop_common::frames::{ActuatorFrame, HopStamps, SensorFrame, ACTUATOR_DROPPED};
use cpsloop_common::scenario::Scenario;
use cpsloop_common::telemetry::PlantRecord;
use cpsloop_common::MAX_ORDER;
use cpsloop_plant::{Plant, PlantError};

/// Plant plus its policy: a non-finite command, or one beyond the scenario's `input_bound`
/// (|v| or |ϱ_u|), is rejected (the held command stays).
pub struct PlantRole {
    plant: Plant,
    dt: f64,
    input_bound: f64,
    held_v: f64,
    held_rho: f64,
    in_burst: bool,
    /// Actuator frames refused (the held input was kept).
    pub rejected_frames: u64,
}

/// Why the plant could not take a step.
#[derive(Debug, Clone, PartialEq)]
pub enum PlantStop {
    /// The integrated state would not be finite (the run has diverged).
    Diverged,
    /// The plant itself failed: a mode dynamics f_{σ,i} not finite at a finite state (a
    /// model error, not a divergence), or any other plant error. The run fails.
    Failed(PlantError),
}

impl From<PlantError> for PlantStop {
    fn from(e: PlantError) -> Self {
        match e {
            PlantError::NonFiniteState { .. } => PlantStop::Diverged,
            e => PlantStop::Failed(e),
        }
    }
}

impl PlantRole {
    /// The plant of scenario `s`, at its initial state.
    pub fn new(s: &Scenario) -> Result<Self> {
        let plant = Plant::new(&s.plant, s.seed).context("building the plant")?;
        Ok(Self {
            plant,
            dt: s.dt,
            input_bound: s.input_bound,
            held_v: 0.0,
            held_rho: 0.0,
            in_burst: false,
            rejected_frames: 0,
        })
    }

    /// The system order n.
    pub fn order(&self) -> usize {
        self.plant.order()
    }

    /// Time t_k, σ(t_k) and x(t_k) to publish on the sensor channel at step k.
    pub fn sample(&self) -> (f64, [f64; MAX_ORDER]) {
        let mut x = [0.0; MAX_ORDER];
        let st = self.plant.state();
        x[..st.len()].copy_from_slice(st);
        (self.plant.time(), x)
    }

    /// The sensor frame of step k: t_k, σ(t_k) and x(t_k), stamped `plant_send`.
    pub fn sensor_frame(&mut self, k: u64, t: f64, x: [f64; MAX_ORDER], now: u64) -> SensorFrame {
        SensorFrame {
            seq: k,
            step: k,
            t,
            mode: self.plant.mode(t),
            n: self.plant.order() as u32,
            x,
            stamps: HopStamps {
                plant_send: now,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// One step with the actuator frame that answered it (None: nothing came in time, the held
    /// command stays). A dropped command (DoS) keeps the held v, its ϱ_u applies.
    pub fn on_actuator(&mut self, a: Option<&ActuatorFrame>) -> Result<PlantRecord, PlantStop> {
        match a {
            Some(a) if a.event & ACTUATOR_DROPPED != 0 => self.apply_dropped(a.rho_u),
            Some(a) => self.apply(a.v, a.rho_u),
            None => self.apply_held(),
        }
    }

    /// Realtime, no answer in time: one sample period with the held command (not a rejection).
    pub fn apply_held(&mut self) -> Result<PlantRecord, PlantStop> {
        self.plant
            .step(self.held_v, self.held_rho, self.dt)
            .map_err(PlantStop::from)
    }

    /// The attacker dropped the command (DoS): the held v stays, the injection ϱ_u applies.
    pub fn apply_dropped(&mut self, rho_u: f64) -> Result<PlantRecord, PlantStop> {
        let v = self.held_v;
        self.apply(v, rho_u)
    }

    /// Applies (v, ϱ_u) over one sample period; returns the record of this step.
    pub fn apply(&mut self, v: f64, rho_u: f64) -> Result<PlantRecord, PlantStop> {
        let bounded = |u: f64| u.is_finite() && u.abs() <= self.input_bound;
        if bounded(v) && bounded(rho_u) {
            self.held_v = v;
            self.held_rho = rho_u;
            self.in_burst = false;
        } else {
            if !self.in_burst {
                // Once per burst of rejected frames, not per frame.
                tracing::warn!(
                    v,
                    rho_u,
                    input_bound = self.input_bound,
                    "plant rejected a non-finite command or one beyond input_bound; holding \
                     the last one"
                );
            }
            self.in_burst = true;
            self.rejected_frames += 1;
        }
        self.plant
            .step(self.held_v, self.held_rho, self.dt)
            .map_err(PlantStop::from)
    }
}
