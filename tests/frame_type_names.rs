//! Every frame that crosses a process boundary carries a stable, versioned iceoryx2 type name
//! (`cpsloop::<Type>.v<N>`): iceoryx2 compares it when a port opens a service, so a process
//! built from a different frame layout is refused instead of misreading bytes. A change of a
//! frame's layout must bump its version here and in the type's attribute.

use cpsloop_common::frames::{
    ActuatorFrame, AttackerTelemetry, AttackerTelemetryBatch, CommandFrame, ControllerTelemetry,
    ControllerTelemetryBatch, HopStamps, NameBytes, PlantTelemetry, PlantTelemetryBatch,
    ProfileRequest, ProfileResponse, SensorFrame,
};
use cpsloop_common::telemetry::{AttackRecord, ControllerRecord, PlantRecord};
use iceoryx2::prelude::ZeroCopySend;

fn name<T: ZeroCopySend>() -> &'static str {
    // SAFETY: `type_name` only returns the name the derive wrote; nothing is read or sent.
    unsafe { <T as ZeroCopySend>::type_name() }
}

#[test]
fn frames_have_stable_versioned_type_names() {
    let names = [
        (name::<SensorFrame>(), "cpsloop::SensorFrame.v1"),
        (name::<CommandFrame>(), "cpsloop::CommandFrame.v2"),
        (name::<ActuatorFrame>(), "cpsloop::ActuatorFrame.v1"),
        (name::<PlantTelemetry>(), "cpsloop::PlantTelemetry.v3"),
        (name::<AttackerTelemetry>(), "cpsloop::AttackerTelemetry.v3"),
        (
            name::<ControllerTelemetry>(),
            "cpsloop::ControllerTelemetry.v3",
        ),
        (
            name::<PlantTelemetryBatch>(),
            "cpsloop::PlantTelemetryBatch.v3",
        ),
        (
            name::<AttackerTelemetryBatch>(),
            "cpsloop::AttackerTelemetryBatch.v3",
        ),
        (
            name::<ControllerTelemetryBatch>(),
            "cpsloop::ControllerTelemetryBatch.v3",
        ),
        (name::<ProfileRequest>(), "cpsloop::ProfileRequest.v1"),
        (name::<ProfileResponse>(), "cpsloop::ProfileResponse.v1"),
        (name::<HopStamps>(), "cpsloop::HopStamps.v1"),
        (name::<NameBytes>(), "cpsloop::NameBytes.v1"),
        (name::<PlantRecord>(), "cpsloop::PlantRecord.v1"),
        (name::<AttackRecord>(), "cpsloop::AttackRecord.v1"),
        (name::<ControllerRecord>(), "cpsloop::ControllerRecord.v1"),
    ];
    for (got, want) in names {
        assert_eq!(got, want);
    }
}
