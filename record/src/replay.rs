//! `cpsloop replay FILE.mcap --role controller`: the recorded inputs of one role fed into a
//! fresh instance of it, in this process through the same runner code the role processes run
//! (over in-memory queues), and every output compared with the recording, bit for bit: the
//! first step that differs, or "identical over N steps".

use anyhow::{bail, Result};
use cpsloop_common::frames::{CommandFrame, ControllerTelemetry, SensorFrame};
use cpsloop_common::MAX_ORDER;
use cpsloop_runtime::runner::{ControllerRunner, Poll, Step};
use cpsloop_runtime::transport::memory::Queue;
use cpsloop_runtime::transport::{FrameRx, FrameTx};
use cpsloop_runtime::Mode;

use super::messages::{CommandMsg, SensorMsg};
use super::num::{array, Num};
use super::read::{controller_record, Recording};
use cpsloop_runtime::load::Loaded;

/// What a replay found.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Every output equals the recording.
    Identical {
        /// Steps compared.
        steps: u64,
    },
    /// The first output that differs.
    Differs {
        /// The step at which it differs.
        step: u64,
        /// What differs, recorded against replayed.
        what: String,
    },
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Self::Identical { steps } => write!(f, "identical over {steps} steps"),
            Self::Differs { step, what } => write!(f, "first difference at step {step}: {what}"),
        }
    }
}

/// Equal as recorded: the same bits (NaN equals NaN).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// The first field of two controller records that differs, named.
fn record_difference(
    got: &cpsloop_common::telemetry::ControllerRecord,
    want: &cpsloop_common::telemetry::ControllerRecord,
    n: usize,
) -> Option<String> {
    let scalars = [
        ("nu", got.nu, want.nu),
        ("v", got.v, want.v),
        ("phi_hat", got.phi_hat, want.phi_hat),
        ("upsilon", got.upsilon, want.upsilon),
        ("h1", got.h1, want.h1),
    ];
    for (name, g, w) in scalars {
        if !same(g, w) {
            return Some(format!("controller {name} = {g:e} (recorded {w:e})"));
        }
    }
    if got.event != want.event {
        return Some(format!(
            "controller event = {} (recorded {})",
            got.event, want.event
        ));
    }
    let arrays: [(&str, &[f64; MAX_ORDER], &[f64; MAX_ORDER]); 5] = [
        ("z", &got.z, &want.z),
        ("theta", &got.theta, &want.theta),
        ("Phi", &got.big_phi, &want.big_phi),
        ("Lambda", &got.lambda, &want.lambda),
        ("alpha_f", &got.alpha_f, &want.alpha_f),
    ];
    for (name, g, w) in arrays {
        for i in 0..n {
            if !same(g[i], w[i]) {
                return Some(format!(
                    "controller {name}{} = {:e} (recorded {:e})",
                    i + 1,
                    g[i],
                    w[i]
                ));
            }
        }
    }
    None
}

/// The first entry of `got` that differs from `want` (as recorded), named `what[i]`.
pub fn first_difference(what: &str, got: &[f64], want: &[Num]) -> Option<String> {
    if got.len() != want.len() {
        return Some(format!(
            "{what}: {} values (recorded {})",
            got.len(),
            want.len()
        ));
    }
    got.iter()
        .zip(want)
        .position(|(g, w)| !same(*g, w.0))
        .map(|i| format!("{what}[{i}] = {:e} (recorded {:e})", got[i], want[i].0))
}

/// The sensor frame a recorded sensor message stands for (stamps left out).
pub fn sensor_frame(m: &SensorMsg, n: usize) -> SensorFrame {
    SensorFrame {
        seq: m.seq,
        step: m.step,
        t: m.t.0,
        mode: m.mode,
        n: n as u32,
        x: array::<MAX_ORDER>(&m.x),
        ..Default::default()
    }
}

fn command_difference(got: &CommandFrame, want: &CommandMsg) -> Option<String> {
    if got.step != want.step || got.seq != want.seq {
        return Some(format!(
            "a command for step {} (seq {}), recorded step {} (seq {})",
            got.step, got.seq, want.step, want.seq
        ));
    }
    if !same(got.v, want.v.0) {
        return Some(format!("command v = {:e} (recorded {:e})", got.v, want.v.0));
    }
    if (got.event != 0) != want.event {
        return Some(format!(
            "command event = {} (recorded {})",
            got.event != 0,
            want.event
        ));
    }
    None
}

/// Replays the controller of `rec` built from `loaded` (the recorded scenario, or one changed
/// on purpose).
pub fn controller(rec: &Recording, loaded: &Loaded) -> Result<Verdict> {
    let n = loaded.scenario.plant.order;
    let mode = match rec.mode() {
        "realtime" => Mode::Realtime,
        _ => Mode::Lockstep,
    };
    if rec.sensor_attacked.len() != rec.controller.len() {
        bail!(
            "{}: {} attacked-state frames but {} controller telemetry messages: the recording \
             lacks inputs or outputs of some steps",
            rec.path.display(),
            rec.sensor_attacked.len(),
            rec.controller.len()
        );
    }
    let (input, commands, telemetry) = (
        Queue::<SensorFrame>::default(),
        Queue::<CommandFrame>::default(),
        Queue::<ControllerTelemetry>::default(),
    );
    let mut runner = ControllerRunner::new(
        &loaded.scenario,
        mode,
        (input.clone(), commands.clone(), telemetry.clone()),
        || 0,
    )?;
    let mut recorded_commands = rec.command.iter();
    for (m, want) in rec.sensor_attacked.iter().zip(&rec.controller) {
        input.send(&sensor_frame(m, n))?;
        while let Poll::Progress = runner.poll()? {}
        let Some(got) = telemetry.try_recv()? else {
            return Ok(Verdict::Differs {
                step: m.step,
                what: "the controller sent no telemetry".into(),
            });
        };
        if let Some(what) = record_difference(&got.record, &controller_record(want), n) {
            return Ok(Verdict::Differs { step: m.step, what });
        }
        while let Some(cmd) = commands.try_recv()? {
            let Some(want) = recorded_commands.next() else {
                return Ok(Verdict::Differs {
                    step: m.step,
                    what: "a command the recording does not have".into(),
                });
            };
            if let Some(what) = command_difference(&cmd, want) {
                return Ok(Verdict::Differs { step: m.step, what });
            }
        }
    }
    if let Some(extra) = recorded_commands.next() {
        return Ok(Verdict::Differs {
            step: extra.step,
            what: "the recording has a command the replayed controller did not send".into(),
        });
    }
    Ok(Verdict::Identical {
        steps: rec.controller.len() as u64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_differing_field_is_named() {
        let a = cpsloop_common::telemetry::ControllerRecord::default();
        let mut b = a;
        assert_eq!(record_difference(&a, &b, 2), None);
        b.theta[1] = 0.5;
        assert_eq!(
            record_difference(&a, &b, 2).as_deref(),
            Some("controller theta2 = 0e0 (recorded 5e-1)")
        );
        let nan = f64::NAN;
        assert!(same(nan, nan) && !same(0.0, -0.0));
    }
}
