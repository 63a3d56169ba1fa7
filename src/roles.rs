//! Role adapters shared by the in-process `sim` and the role processes: each wraps one pure
//! library and adds the loop policy (reject a bad input and hold, count rejections), so both
//! loops execute exactly the same code per step.

use anyhow::{Context, Result};
use cpsloop_attacker::{Attacker, CompiledProfile};
use cpsloop_common::scenario::Scenario;
use cpsloop_common::telemetry::{AttackRecord, ControllerRecord, PlantRecord};
use cpsloop_common::MAX_ORDER;
use cpsloop_controller::Controller;
use cpsloop_plant::Plant;

/// Controller plus the hold-on-reject policy: a non-finite attacked frame (or a step whose
/// result would be non-finite) leaves the controller untouched and keeps the last command.
pub struct ControllerRole {
    ctl: Controller,
    last: ControllerRecord,
    pub rejected_frames: u64,
}

impl ControllerRole {
    pub fn new(s: &Scenario) -> Result<Self> {
        let ctl = Controller::new(
            &s.controller.params,
            s.controller.kind,
            s.etm,
            s.plant.order,
            s.dt,
        )
        .context("building the controller")?;
        Ok(Self {
            ctl,
            last: ControllerRecord::default(),
            rejected_frames: 0,
        })
    }

    /// One step on the attacked state x̌ (len n).
    pub fn on_attacked(&mut self, step: u64, x_attacked: &[f64]) -> ControllerRecord {
        match self.ctl.step(step, x_attacked) {
            Ok(rec) => {
                self.last = rec;
                rec
            }
            Err(e) => {
                if self.rejected_frames == 0 {
                    tracing::warn!(step, error = %e, "controller rejected its input; holding the last command");
                }
                self.rejected_frames += 1;
                ControllerRecord {
                    step,
                    event: 0,
                    nu: self.last.nu,
                    v: self.ctl.command(),
                    ..self.last
                }
            }
        }
    }

    pub fn transmissions(&self) -> u64 {
        self.ctl.transmissions()
    }
}

/// Plant plus its policy: a non-finite command is rejected (the held command stays).
pub struct PlantRole {
    plant: Plant,
    dt: f64,
    held_v: f64,
    held_rho: f64,
    pub rejected_frames: u64,
}

/// Why the plant could not take a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantStop {
    /// The integrated state would not be finite (the run has diverged).
    Diverged,
}

impl PlantRole {
    pub fn new(s: &Scenario) -> Result<Self> {
        let plant = Plant::new(&s.plant, s.seed).context("building the plant")?;
        Ok(Self {
            plant,
            dt: s.dt,
            held_v: 0.0,
            held_rho: 0.0,
            rejected_frames: 0,
        })
    }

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

    /// Realtime, no answer in time: one sample period with the held command (not a rejection).
    pub fn apply_held(&mut self) -> Result<PlantRecord, PlantStop> {
        self.plant
            .step(self.held_v, self.held_rho, self.dt)
            .map_err(|_| PlantStop::Diverged)
    }

    /// Applies (v, ϱ_u) over one sample period; returns the record of this step.
    pub fn apply(&mut self, v: f64, rho_u: f64) -> Result<PlantRecord, PlantStop> {
        if v.is_finite() && rho_u.is_finite() {
            self.held_v = v;
            self.held_rho = rho_u;
        } else {
            if self.rejected_frames == 0 {
                tracing::warn!(
                    v,
                    rho_u,
                    "plant rejected a non-finite command; holding the last one"
                );
            }
            self.rejected_frames += 1;
        }
        self.plant
            .step(self.held_v, self.held_rho, self.dt)
            .map_err(|_| PlantStop::Diverged)
    }
}

/// Attacker adapter (the attack itself is the profile's business).
pub struct AttackerRole {
    pub attacker: Attacker,
}

impl AttackerRole {
    pub fn new(profile: CompiledProfile, n: usize) -> Self {
        Self {
            attacker: Attacker::new(profile, n),
        }
    }

    pub fn on_sensor(&mut self, step: u64, t: f64, x: &[f64]) -> [f64; MAX_ORDER] {
        self.attacker.on_sensor(step, t, x)
    }

    /// Returns (v forwarded, ϱ_u, record of this step).
    pub fn on_command(&mut self, x_attacked: [f64; MAX_ORDER], v: f64) -> (f64, f64, AttackRecord) {
        let (v_fwd, rho) = self.attacker.on_command(v);
        (v_fwd, rho, self.attacker.record(x_attacked, v_fwd, rho))
    }
}
