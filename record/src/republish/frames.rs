//! A recording's telemetry messages back into the telemetry frames the roles sent (pure): what
//! `replay FILE.mcap` without `--role` republishes. A frame with a non-finite value is refused
//! (nothing non-finite is published to another process).

use cpsloop_common::frames::{
    AttackerTelemetry, ControllerTelemetry, HopStamps, NameBytes, PlantTelemetry,
};
use cpsloop_common::telemetry::AttackRecord;
use cpsloop_common::MAX_ORDER;

use crate::messages::{AttackerMsg, ControllerMsg, PlantMsg};
use crate::read::{controller_record, plant_record};

/// A recorded value that cannot be published.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    #[error(
        "step {step}: {field} is not finite; a recording is republished only with finite values"
    )]
    NotFinite { step: u64, field: &'static str },
    #[error("step {step}: attacker sender `{sender}` is not a 32-digit hex node id")]
    Sender { step: u64, sender: String },
}

fn finite(step: u64, field: &'static str, v: &[f64]) -> Result<(), FrameError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(FrameError::NotFinite { step, field })
    }
}

/// The plant's telemetry frame of a message (its final frame included).
pub fn plant_frame(p: &PlantMsg) -> Result<PlantTelemetry, FrameError> {
    let record = plant_record(p);
    finite(p.step, "plant x", &record.x)?;
    finite(p.step, "plant t, u_s, d", &[record.t, record.u_s, record.d])?;
    let h = &p.hops;
    Ok(PlantTelemetry {
        record,
        stamps: HopStamps {
            plant_send: h.plant_send,
            attacker_sensor: h.attacker_sensor,
            controller_recv: h.controller_recv,
            controller_send: h.controller_send,
            attacker_actuator: h.attacker_actuator,
        },
        plant_recv: h.plant_recv,
        rejected_frames: p.rejected_frames,
        lost_frames: p.lost_frames,
        deadline_misses: p.deadline_misses,
        late_frames: 0,
        flags: p.flags,
        _pad: 0,
    })
}

/// The attacker's telemetry frame of a message.
pub fn attacker_frame(a: &AttackerMsg) -> Result<AttackerTelemetry, FrameError> {
    let mut x = [0.0; MAX_ORDER];
    for (d, s) in x.iter_mut().zip(&a.x_attacked) {
        *d = s.0;
    }
    finite(a.step, "attacker x_attacked", &x)?;
    finite(a.step, "attacker v, rho_u", &[a.v.0, a.rho_u.0])?;
    let sender = match &a.sender {
        None => [0, 0],
        Some(hex) => {
            let id = u128::from_str_radix(hex, 16).map_err(|_| FrameError::Sender {
                step: a.step,
                sender: hex.clone(),
            })?;
            [(id >> 64) as u64, id as u64]
        }
    };
    Ok(AttackerTelemetry {
        record: AttackRecord {
            step: a.step,
            x_attacked: x,
            v: a.v.0,
            rho_u: a.rho_u.0,
            profile: a.profile,
        },
        lost_frames: a.lost_frames,
        profile_name: NameBytes::new(&a.profile_name),
        sender,
    })
}

/// The controller's telemetry frame of a message.
pub fn controller_frame(c: &ControllerMsg) -> Result<ControllerTelemetry, FrameError> {
    let record = controller_record(c);
    for (field, v) in [
        ("controller z", &record.z),
        ("controller theta", &record.theta),
        ("controller big_phi", &record.big_phi),
        ("controller lambda", &record.lambda),
        ("controller alpha_f", &record.alpha_f),
    ] {
        finite(c.step, field, v)?;
    }
    let scalars = [
        record.nu,
        record.v,
        record.phi_hat,
        record.upsilon,
        record.h1,
    ];
    finite(c.step, "controller nu, v, phi_hat, upsilon, h1", &scalars)?;
    Ok(ControllerTelemetry {
        record,
        rejected_frames: c.rejected_frames,
        lost_frames: c.lost_frames,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{step_messages, WallOffset};

    #[test]
    fn frames_survive_the_round_trip_through_messages_and_nan_is_refused() {
        let mut p = PlantTelemetry::default();
        p.record.step = 7;
        p.record.n = 2;
        p.record.x[..2].copy_from_slice(&[0.5, -0.25]);
        p.stamps.plant_send = 11;
        p.plant_recv = 99;
        let mut a = AttackerTelemetry::default();
        a.record.step = 7;
        a.record.x_attacked[..2].copy_from_slice(&[0.75, 1e-300]);
        a.profile_name = NameBytes::new("paper");
        a.sender = [1, 2];
        let mut c = ControllerTelemetry::default();
        c.record.step = 7;
        c.record.nu = 0.1 + 0.2;
        let clock = WallOffset {
            wall_minus_mono_ns: 0,
        };
        let m = step_messages(&p, &a, &c, &clock, true);
        assert_eq!(plant_frame(&m.plant), Ok(p));
        assert_eq!(attacker_frame(&m.attacker), Ok(a));
        assert_eq!(controller_frame(&m.controller), Ok(c));
        c.record.theta[1] = f64::NAN;
        let m = step_messages(&p, &a, &c, &clock, true);
        let e = controller_frame(&m.controller).unwrap_err();
        assert_eq!(
            e,
            FrameError::NotFinite {
                step: 7,
                field: "controller theta"
            }
        );
    }
}
