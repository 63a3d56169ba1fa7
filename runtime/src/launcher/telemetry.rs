//! The launcher's telemetry subscribers, drained into the recorder.

use anyhow::Result;
use cpsloop_common::frames::{
    AttackerTelemetryBatch, ControllerTelemetryBatch, PlantTelemetryBatch, TelemetryBatch,
};
use cpsloop_common::naming::Channel;

use super::writer::DeferredRows;
use crate::ipc::Rx;
use crate::runtime::recorder::Recorder;

/// The launcher's three telemetry subscribers.
pub(super) struct TelemetryPorts {
    plant: Rx<PlantTelemetryBatch>,
    attacker: Rx<AttackerTelemetryBatch>,
    controller: Rx<ControllerTelemetryBatch>,
}

/// What one drain of the telemetry queues found.
pub(super) struct Drained {
    pub any: bool,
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
            plant: false,
            attacker: false,
            controller: false,
        };
        while let Some(batch) = self.plant.try_recv()? {
            batch.items().iter().for_each(|t| rec.push_plant(*t));
            d.any = true;
            d.plant = true;
        }
        while let Some(batch) = self.attacker.try_recv()? {
            batch.items().iter().for_each(|t| rec.push_attacker(*t));
            d.any = true;
            d.attacker = true;
        }
        while let Some(batch) = self.controller.try_recv()? {
            batch.items().iter().for_each(|t| rec.push_controller(*t));
            d.any = true;
            d.controller = true;
        }
        rec.join()?;
        Ok(d)
    }
}
