//! The latency channel: the hops of one step, from the stamps of the frame that answered it.

use cpsloop_common::frames::PlantTelemetry;
use serde::{Deserialize, Serialize};

/// The latency of one step (ns; null where a stamp is missing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatencyMsg {
    /// The step k.
    pub step: u64,
    /// plant_send → plant_recv.
    pub loop_ns: Option<u64>,
    /// plant_send → attacker_sensor.
    pub plant_to_attacker_ns: Option<u64>,
    /// attacker_sensor → controller_recv.
    pub attacker_to_controller_ns: Option<u64>,
    /// controller_recv → controller_send (computing the command).
    pub controller_ns: Option<u64>,
    /// controller_send → attacker_actuator.
    pub controller_to_attacker_ns: Option<u64>,
    /// attacker_actuator → plant_recv.
    pub attacker_to_plant_ns: Option<u64>,
}

/// The hops of [`LatencyMsg`], as `latency.csv` names them.
pub const HOPS: [&str; 6] = [
    "loop",
    "plant_to_attacker",
    "attacker_to_controller",
    "controller",
    "controller_to_attacker",
    "attacker_to_plant",
];

impl LatencyMsg {
    /// The hop values in [`HOPS`] order.
    pub fn values(&self) -> [Option<u64>; 6] {
        [
            self.loop_ns,
            self.plant_to_attacker_ns,
            self.attacker_to_controller_ns,
            self.controller_ns,
            self.controller_to_attacker_ns,
            self.attacker_to_plant_ns,
        ]
    }
}

/// `b − a` when both are stamped and in order.
fn span(a: u64, b: u64) -> Option<u64> {
    (a != 0 && b != 0 && b >= a).then(|| b - a)
}

/// The step's latency from the stamps of the frame that answered it.
pub fn latency_msg(p: &PlantTelemetry) -> LatencyMsg {
    let s = &p.stamps;
    LatencyMsg {
        step: p.record.step,
        loop_ns: span(s.plant_send, p.plant_recv),
        plant_to_attacker_ns: span(s.plant_send, s.attacker_sensor),
        attacker_to_controller_ns: span(s.attacker_sensor, s.controller_recv),
        controller_ns: span(s.controller_recv, s.controller_send),
        controller_to_attacker_ns: span(s.controller_send, s.attacker_actuator),
        attacker_to_plant_ns: span(s.attacker_actuator, p.plant_recv),
    }
}
