//! The launcher's telemetry subscribers, drained into the recorder.

use anyhow::Result;
use cpsloop_common::frames::{
    AttackerTelemetryBatch, ControllerTelemetryBatch, PlantTelemetryBatch, TelemetryBatch,
};
use cpsloop_common::naming::Channel;

use super::writer::DeferredRows;
use crate::ipc::Rx;
use crate::recorder::Recorder;

/// The launcher's three telemetry subscribers.
pub(super) struct TelemetryPorts {
    plant: Rx<PlantTelemetryBatch>,
    attacker: Rx<AttackerTelemetryBatch>,
    controller: Rx<ControllerTelemetryBatch>,
}

/// What one drain of the telemetry queues found.
pub(super) struct Drained {
    pub any: bool,
    /// The most batches taken from one queue.
    pub most: usize,
    pub plant: bool,
    pub attacker: bool,
    pub controller: bool,
}

impl TelemetryPorts {
    pub fn open(node: &iceoryx2::prelude::Node<crate::ipc::Ipc>, loop_id: &str) -> Result<Self> {
        Ok(Self {
            plant: Rx::new(node, loop_id, Channel::TelemetryPlant, false)?,
            attacker: Rx::new(node, loop_id, Channel::TelemetryAttacker, false)?,
            controller: Rx::new(node, loop_id, Channel::TelemetryController, false)?,
        })
    }

    /// Moves every queued frame into the recorder and joins the rows that are whole.
    pub fn drain(&self, rec: &mut Recorder<DeferredRows>) -> Result<Drained> {
        let mut d = Drained {
            any: false,
            most: 0,
            plant: false,
            attacker: false,
            controller: false,
        };
        let mut n = 0;
        while let Some(batch) = self.plant.try_recv()? {
            batch.items().iter().for_each(|t| rec.push_plant(*t));
            n += 1;
        }
        (d.plant, d.most) = (n > 0, n);
        n = 0;
        while let Some(batch) = self.attacker.try_recv()? {
            batch.items().iter().for_each(|t| rec.push_attacker(*t));
            n += 1;
        }
        (d.attacker, d.most) = (n > 0, d.most.max(n));
        n = 0;
        while let Some(batch) = self.controller.try_recv()? {
            batch.items().iter().for_each(|t| rec.push_controller(*t));
            n += 1;
        }
        (d.controller, d.most) = (n > 0, d.most.max(n));
        d.any = d.plant || d.attacker || d.controller;
        rec.join()?;
        Ok(d)
    }
}
