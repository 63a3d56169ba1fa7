//! The attacker role.

use cpsloop_attacker::{Attacker, CompiledProfile};
use cpsloop_common::telemetry::AttackRecord;
use cpsloop_common::MAX_ORDER;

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
