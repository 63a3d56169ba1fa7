//! The attacker role.

use cpsloop_attacker::{Attacker, CompiledProfile};
use cpsloop_common::telemetry::AttackRecord;
use cpsloop_common::MAX_ORDER;

/// What the attacker sends on to the plant at one step.
#[derive(Debug, Clone, Copy)]
pub struct ActuatorOut {
    /// Command forwarded.
    pub v: f64,
    /// Injection ϱ_u.
    pub rho_u: f64,
    /// The command was dropped (DoS): the plant keeps its held v; ϱ_u still applies.
    pub dropped: bool,
    pub record: AttackRecord,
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

    /// The actuator channel at this step: what goes on to the plant.
    pub fn on_command(&mut self, x_attacked: [f64; MAX_ORDER], v: f64) -> ActuatorOut {
        let (v_fwd, rho) = self.attacker.on_command(v);
        ActuatorOut {
            v: v_fwd,
            rho_u: rho,
            dropped: false,
            record: self.attacker.record(x_attacked, v_fwd, rho),
        }
    }
}
