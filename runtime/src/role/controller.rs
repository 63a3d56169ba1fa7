//! The controller role: the paper's controller plus the hold-on-reject policy.

use anyhow::{Context, Result};
use cpsloop_common::frames::{CommandFrame, HopStamps};
use cpsloop_common::scenario::Scenario;
use cpsloop_common::telemetry::ControllerRecord;
use cpsloop_controller::Controller;

/// Controller plus the hold-on-reject policy: an attacked frame carrying NaN, ±inf or an
/// absurd magnitude (|x̌_i| > `input_bound`), or a step whose result would be non-finite,
/// leaves the controller untouched and keeps the last command. Logged once per burst.
pub struct ControllerRole {
    ctl: Controller,
    last: ControllerRecord,
    input_bound: f64,
    in_burst: bool,
    /// Sensor frames refused (the last good one was held).
    pub rejected_frames: u64,
}

impl ControllerRole {
    /// The controller of scenario `s` (the paper's scheme or a baseline).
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
            input_bound: s.input_bound,
            in_burst: false,
            rejected_frames: 0,
        })
    }

    /// The command frame answering step `seq` with the record `rec`.
    pub fn command_frame(
        seq: u64,
        rec: &ControllerRecord,
        stamps: HopStamps,
        number: u32,
    ) -> CommandFrame {
        CommandFrame {
            seq,
            step: rec.step,
            v: rec.v,
            event: rec.event,
            number,
            stamps,
        }
    }

    /// One step on the attacked state x̌ (len n).
    pub fn on_attacked(&mut self, step: u64, x_attacked: &[f64]) -> ControllerRecord {
        let absurd = x_attacked
            .iter()
            .position(|x| x.is_finite() && x.abs() > self.input_bound);
        let result = match absurd {
            Some(i) => Err(format!(
                "|x̌_{}| = {:e} exceeds input_bound {:e}",
                i + 1,
                x_attacked[i].abs(),
                self.input_bound
            )),
            None => self.ctl.step(step, x_attacked).map_err(|e| e.to_string()),
        };
        match result {
            Ok(rec) => {
                if self.in_burst {
                    tracing::info!(
                        step,
                        rejected_total = self.rejected_frames,
                        "controller accepts frames again"
                    );
                }
                self.in_burst = false;
                self.last = rec;
                rec
            }
            Err(e) => {
                if !self.in_burst {
                    tracing::warn!(step, error = %e, "controller rejected an attacked frame; holding its last command and state");
                }
                self.in_burst = true;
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
}
