//! The attacker: a man in the middle of the sensor and actuator channels (Assumption 1).
//!
//! Sensor channel: x̌_i = (1 + a_i(t, x)) x_i + b_i(t, x) (components applied in order).
//! Actuator channel: ϱ_u(t, x, v) added to the plant's last equation; computed from the true
//! state the attacker saw on the sensor channel at the same step.

pub mod builtin;
pub mod error;
pub mod profile;

use cpsloop_common::profile::AttackProfileSpec;
use cpsloop_common::telemetry::AttackRecord;
use cpsloop_common::MAX_ORDER;

pub use error::AttackError;
pub use profile::CompiledProfile;
use profile::{fill_values, Component};

/// Parses a profile's TOML text.
pub fn parse_profile(text: &str, origin: &str) -> Result<AttackProfileSpec, AttackError> {
    AttackProfileSpec::from_toml(text).map_err(|e| AttackError::Parse {
        profile: origin.to_string(),
        message: e.to_string(),
    })
}

/// The spec of a built-in profile.
pub fn builtin_profile(name: &str) -> Result<AttackProfileSpec, AttackError> {
    let text = builtin::builtin_toml(name).ok_or_else(|| {
        AttackError::UnknownProfile(name.to_string(), builtin::builtin_names().join(", "))
    })?;
    parse_profile(text, name)
}

/// The attacker of one loop.
#[derive(Debug, Clone)]
pub struct Attacker {
    n: usize,
    profile: CompiledProfile,
    profile_index: u32,
    /// True state seen on the sensor channel at the current step.
    seen_x: [f64; MAX_ORDER],
    seen_t: f64,
    seen_step: u64,
    values: [f64; 3 + MAX_ORDER],
}

impl Attacker {
    pub fn new(profile: CompiledProfile, n: usize) -> Self {
        Self {
            n,
            profile,
            profile_index: 0,
            seen_x: [0.0; MAX_ORDER],
            seen_t: 0.0,
            seen_step: 0,
            values: [0.0; 3 + MAX_ORDER],
        }
    }

    pub fn profile_name(&self) -> &str {
        &self.profile.name
    }

    /// Sensor channel at step k: returns x̌ (entries past n are zero).
    pub fn on_sensor(&mut self, step: u64, t: f64, x: &[f64]) -> [f64; MAX_ORDER] {
        let n = self.n;
        self.seen_x[..n].copy_from_slice(&x[..n]);
        self.seen_t = t;
        self.seen_step = step;
        let mut out = [0.0; MAX_ORDER];
        out[..n].copy_from_slice(&x[..n]);
        fill_values(&mut self.values, t, step, 0.0, &x[..n]);
        for c in &self.profile.components {
            match c {
                Component::SensorScale { a, window } if window.is_none_or(|w| w.contains(t)) => {
                    for (o, e) in out.iter_mut().zip(a) {
                        *o *= 1.0 + e.eval(&self.values);
                    }
                }
                Component::SensorBias { b, window } if window.is_none_or(|w| w.contains(t)) => {
                    for (o, e) in out.iter_mut().zip(b) {
                        *o += e.eval(&self.values);
                    }
                }
                _ => {}
            }
        }
        out
    }

    /// Actuator channel at the current step: returns (command forwarded, ϱ_u).
    pub fn on_command(&mut self, v: f64) -> (f64, f64) {
        fill_values(
            &mut self.values,
            self.seen_t,
            self.seen_step,
            v,
            &self.seen_x[..self.n],
        );
        let mut rho = 0.0;
        for c in &self.profile.components {
            if let Component::ActuatorInject { rho: e, window } = c {
                if window.is_none_or(|w| w.contains(self.seen_t)) {
                    rho += e.eval(&self.values);
                }
            }
        }
        (v, rho)
    }

    /// The record of the current step.
    pub fn record(&self, x_attacked: [f64; MAX_ORDER], v: f64, rho_u: f64) -> AttackRecord {
        AttackRecord {
            step: self.seen_step,
            x_attacked,
            v,
            rho_u,
            profile: self.profile_index,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn compiled(name: &str) -> CompiledProfile {
        CompiledProfile::compile(&builtin_profile(name).unwrap(), 2, 40.0).unwrap()
    }

    #[test]
    fn paper_profile_is_what_section_iv_says() {
        let mut a = Attacker::new(compiled("paper"), 2);
        for k in 0..2000u64 {
            let t = k as f64 * 1e-3 * 7.0;
            let x = [0.4 - 0.001 * k as f64, -0.3 + 0.0007 * k as f64];
            let xa = a.on_sensor(k, t, &x);
            assert!((xa[0] - (1.0 + 0.3 * t.cos()) * x[0]).abs() < 1e-12);
            assert!((xa[1] - (1.2 + 0.5 * t.sin()) * x[1]).abs() < 1e-12);
            let (v, rho) = a.on_command(0.7);
            assert_eq!(v, 0.7);
            assert!((rho - t.cos() * x[0] * x[1].sin()).abs() < 1e-12);
        }
    }

    #[test]
    fn none_profile_is_transparent() {
        let mut a = Attacker::new(compiled("none"), 2);
        let xa = a.on_sensor(3, 0.003, &[0.25, -1.5]);
        assert_eq!(&xa[..2], &[0.25, -1.5]);
        assert_eq!(a.on_command(-2.0), (-2.0, 0.0));
    }

    #[test]
    fn windows_limit_components() {
        let spec = parse_profile(
            "name = \"w\"\n[[component]]\nkind = \"sensor_bias\"\nb = [\"1\", \"0\"]\nwindow = { start = 1.0, end = 2.0 }\n",
            "w",
        )
        .unwrap();
        let mut a = Attacker::new(CompiledProfile::compile(&spec, 2, 5.0).unwrap(), 2);
        assert_eq!(a.on_sensor(0, 0.5, &[0.0, 0.0])[0], 0.0);
        assert_eq!(a.on_sensor(1, 1.5, &[0.0, 0.0])[0], 1.0);
        assert_eq!(a.on_sensor(2, 2.0, &[0.0, 0.0])[0], 0.0);
    }

    #[test]
    fn rejects_bad_profiles_clearly() {
        let bad_count = parse_profile(
            "name = \"b\"\n[[component]]\nkind = \"sensor_scale\"\na = [\"0.1\"]\n",
            "b",
        )
        .unwrap();
        assert!(matches!(
            CompiledProfile::compile(&bad_count, 2, 1.0),
            Err(AttackError::WrongStateCount { got: 1, n: 2, .. })
        ));
        let unknown = parse_profile(
            "name = \"u\"\n[[component]]\nkind = \"actuator_inject\"\nrho = \"x3 + w\"\n",
            "u",
        )
        .unwrap();
        let err = CompiledProfile::compile(&unknown, 2, 1.0).unwrap_err();
        assert!(err.to_string().contains("unknown variable"), "{err}");
        let flip = parse_profile(
            "name = \"f\"\n[[component]]\nkind = \"sensor_scale\"\na = [\"-1.5*sin(t)\", \"0\"]\n",
            "f",
        )
        .unwrap();
        assert!(matches!(
            CompiledProfile::compile(&flip, 2, 10.0),
            Err(AttackError::OutsideAssumption1 { state: 1, .. })
        ));
        let mut declared = flip.clone();
        declared.outside_assumption1 = true;
        assert!(CompiledProfile::compile(&declared, 2, 10.0).is_ok());
        assert!(matches!(
            parse_profile("name = 3", "x"),
            Err(AttackError::Parse { .. })
        ));
        assert!(matches!(
            builtin_profile("nope"),
            Err(AttackError::UnknownProfile(..))
        ));
    }

    #[test]
    fn every_builtin_compiles() {
        for name in builtin::builtin_names() {
            compiled(name);
        }
    }
}
