//! The controller role: the paper's controller plus the hold-on-reject policy.

use anyhow::{Context, Result};
use cpsloop_common::scenario::Scenario;
use cpsloop_common::telemetry::ControllerRecord;
use cpsloop_controller::Controller;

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
