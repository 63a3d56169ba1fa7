//! A recording's telemetry messages back into the telemetry frames the roles sent (pure): what
//! `replay FILE.mcap` without `--role` republishes. A frame with a non-finite value is refused
//! (nothing non-finite is published to another process).

use cpsloop_common::frames::{
    AttackerTelemetry, ControllerTelemetry, Forward, HopStamps, NameBytes, PlantTelemetry,
    ACTUATOR_DROPPED, ACTUATOR_EVENT,
};
use cpsloop_common::telemetry::AttackRecord;
use cpsloop_common::MAX_ORDER;

use crate::messages::{
    ActuatorMsg, AttackerMsg, CommandMsg, ControllerMsg, PlantMsg, SensorMsg, Stamp,
};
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
        late_frames: p.late_frames,
        fault_dropped: p.fault_dropped,
        flags: p.flags,
        _pad: 0,
        // A recording does not carry the network receivers' forged-frame counts.
        forged_frames: 0,
    })
}

/// The loop-channel messages of a step: what the attacker's and the controller's telemetry
/// carry beyond their own messages (the stamps they took, the actuator frames sent).
#[derive(Debug, Clone, Copy, Default)]
pub struct StepFrames<'a> {
    pub sensor_true: Option<&'a SensorMsg>,
    pub sensor_attacked: Option<&'a SensorMsg>,
    pub actuator: &'a [ActuatorMsg],
    pub command: Option<&'a CommandMsg>,
}

fn mono(s: Option<Stamp>) -> u64 {
    s.map_or(0, |s| s.mono_ns)
}

/// The frames of the step as the telemetry carries them (none when the recording has no
/// per-frame `dropped`: it predates them). The command's arrival goes with the frame that
/// forwarded it: an event, or in lockstep the step's one frame.
fn forwards(step: u64, f: &StepFrames) -> Result<Vec<Forward>, FrameError> {
    if f.actuator.iter().any(|m| m.dropped.is_none()) {
        return Ok(Vec::new());
    }
    let lockstep_frame = f.actuator.len() == 1 && f.command.is_some_and(|c| !c.event);
    f.actuator
        .iter()
        .map(|m| {
            finite(step, "actuator v, rho_u", &[m.v.0, m.rho_u.0])?;
            let answered = m.seq == step && (m.event || lockstep_frame);
            Ok(Forward {
                seq: m.seq,
                v: m.v.0,
                rho_u: m.rho_u.0,
                command_recv: if answered {
                    mono(f.command.and_then(|c| c.recv))
                } else {
                    0
                },
                sent: mono(m.send),
                flags: if m.event { ACTUATOR_EVENT } else { 0 }
                    | if m.dropped == Some(true) {
                        ACTUATOR_DROPPED
                    } else {
                        0
                    },
                _pad: 0,
            })
        })
        .collect()
}

/// The attacker's telemetry frame of a message and the step's frames.
pub fn attacker_frame(
    a: &AttackerMsg,
    frames: &StepFrames,
) -> Result<AttackerTelemetry, FrameError> {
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
    let mut t = AttackerTelemetry {
        record: AttackRecord {
            step: a.step,
            x_attacked: x,
            v: a.v.0,
            rho_u: a.rho_u.0,
            profile: a.profile,
        },
        lost_frames: a.lost_frames,
        late_commands: a.late_commands,
        lost_commands: a.lost_commands,
        fault_dropped_sensor: a.fault_dropped_sensor,
        fault_dropped_actuator: a.fault_dropped_actuator,
        profile_name: NameBytes::new(&a.profile_name),
        sender,
        sensor_recv: mono(frames.sensor_true.and_then(|m| m.recv)),
        sensor_stamps: HopStamps {
            plant_send: mono(frames.sensor_true.and_then(|m| m.send)),
            attacker_sensor: mono(frames.sensor_attacked.and_then(|m| m.send)),
            ..HopStamps::default()
        },
        ..Default::default()
    };
    for f in forwards(a.step, frames)? {
        t.push_forward(f);
    }
    Ok(t)
}

/// The controller's telemetry frame of a message and the step's frames.
pub fn controller_frame(
    c: &ControllerMsg,
    frames: &StepFrames,
) -> Result<ControllerTelemetry, FrameError> {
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
        recv: mono(frames.sensor_attacked.and_then(|m| m.recv)),
        sent: mono(frames.command.and_then(|m| m.send)),
        fault_dropped: c.fault_dropped,
        forged_frames: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{step_messages, StepMessages, WallOffset};

    fn frames_of(m: &StepMessages) -> StepFrames<'_> {
        StepFrames {
            sensor_true: Some(&m.sensor_true),
            sensor_attacked: Some(&m.sensor_attacked),
            actuator: &m.actuator,
            command: m.command.as_ref(),
        }
    }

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
        a.sensor_stamps.plant_send = 11;
        let mut c = ControllerTelemetry::default();
        c.record.step = 7;
        c.record.nu = 0.1 + 0.2;
        (c.recv, c.sent) = (30, 40);
        let clock = WallOffset {
            wall_minus_mono_ns: 0,
        };
        a.sensor_recv = 12;
        a.push_forward(Forward {
            seq: 7,
            v: 0.25,
            rho_u: -0.5,
            command_recv: 50,
            sent: 60,
            flags: 0,
            _pad: 0,
        });
        p.stamps.attacker_actuator = 60;
        let m = step_messages(&p, &a, &c, &clock, true);
        assert_eq!(plant_frame(&m.plant), Ok(p));
        assert_eq!(attacker_frame(&m.attacker, &frames_of(&m)), Ok(a));
        assert_eq!(controller_frame(&m.controller, &frames_of(&m)), Ok(c));
        // Realtime: the held command, then a dropped ETM event, which the plant applied.
        a.forward_count = 0;
        a.push_forward(Forward {
            command_recv: 0,
            ..a.forwards[0]
        });
        a.push_forward(Forward {
            seq: 7,
            v: 0.75,
            rho_u: -0.5,
            command_recv: 70,
            sent: 80,
            flags: ACTUATOR_EVENT | ACTUATOR_DROPPED,
            _pad: 0,
        });
        c.record.event = 1;
        p.stamps.attacker_actuator = 80;
        let m = step_messages(&p, &a, &c, &clock, false);
        let recv: Vec<_> = m
            .actuator
            .iter()
            .map(|f| f.recv.map(|s| s.mono_ns))
            .collect();
        assert_eq!(recv, [None, Some(99)]);
        assert_eq!(m.actuator[1].dropped, Some(true));
        assert_eq!(
            m.command.as_ref().and_then(|c| c.recv).map(|s| s.mono_ns),
            Some(70)
        );
        assert_eq!(attacker_frame(&m.attacker, &frames_of(&m)), Ok(a));
        c.record.theta[1] = f64::NAN;
        let m = step_messages(&p, &a, &c, &clock, true);
        let e = controller_frame(&m.controller, &frames_of(&m)).unwrap_err();
        assert_eq!(
            e,
            FrameError::NotFinite {
                step: 7,
                field: "controller theta"
            }
        );
    }
}
