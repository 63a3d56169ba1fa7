//! What `--link-fault CHANNEL:loss=P,delay=D[,seed=N]` asks for: the fault of one Zenoh
//! link, parsed and checked by name. The injector that applies it ([`super::fault`]) is part of
//! the `zenoh` feature; the options parse in every build so that a bad value is named.

use std::time::Duration;

use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame, FLAG_STOP};
use cpsloop_common::naming::Channel;

use super::opts::{TransportOptError, DATA_CHANNELS};

/// Longest delay `--link-fault` accepts.
pub const MAX_DELAY: Duration = Duration::from_secs(10);

/// The seed of a fault without `seed=`.
pub const DEFAULT_SEED: u64 = 1;

/// A frame the fault layer never drops (it may still delay it).
pub trait MustArrive {
    /// True when the frame must reach its receiver (default: false).
    fn must_arrive(&self) -> bool {
        false
    }
}

impl MustArrive for SensorFrame {
    /// The stop frame: without it the peers wait until their timeout.
    fn must_arrive(&self) -> bool {
        self.flags & FLAG_STOP != 0
    }
}
impl MustArrive for ActuatorFrame {}
impl MustArrive for CommandFrame {}

/// The fault of one channel's link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkFault {
    /// Probability that a frame is dropped, in [0, 1).
    pub loss: f64,
    /// How long after its send a frame is delivered (at least; the sender thread's wake-up
    /// adds some µs).
    pub delay: Duration,
    /// The seed of the drop decisions (a run with the same seed drops the same frames).
    pub seed: u64,
}

/// `--link-fault` once: the channels it names (`all`: the four data channels) and the fault.
pub fn parse_link_fault(text: &str) -> Result<Vec<(Channel, LinkFault)>, TransportOptError> {
    let bad = |why: String| TransportOptError::Value {
        option: "--link-fault",
        value: text.into(),
        allowed: why,
    };
    let syntax = "CHANNEL:loss=P,delay=D[,seed=N], e.g. command:loss=0.01,delay=5ms";
    let (name, spec) = text
        .split_once(':')
        .ok_or_else(|| bad(format!("expected {syntax}")))?;
    let channels: Vec<Channel> = match name {
        "all" => DATA_CHANNELS.to_vec(),
        _ => match DATA_CHANNELS.into_iter().find(|c| c.suffix() == name) {
            Some(c) => vec![c],
            None => {
                return Err(bad(format!(
                    "channel {name:?} is not one of all, {}",
                    DATA_CHANNELS.map(|c| c.suffix()).join(", ")
                )))
            }
        },
    };
    let mut fault = LinkFault {
        loss: 0.0,
        delay: Duration::ZERO,
        seed: DEFAULT_SEED,
    };
    for item in spec.split(',').filter(|s| !s.is_empty()) {
        let (key, value) = item
            .split_once('=')
            .ok_or_else(|| bad(format!("{item:?}: expected KEY=VALUE ({syntax})")))?;
        match key {
            "loss" => {
                fault.loss = value
                    .parse::<f64>()
                    .ok()
                    .filter(|p| (0.0..1.0).contains(p))
                    .ok_or_else(|| bad(format!("loss={value}: a probability in [0, 1)")))?;
            }
            "delay" => {
                fault.delay = parse_delay(value)
                    .filter(|d| *d <= MAX_DELAY)
                    .ok_or_else(|| {
                        bad(format!(
                            "delay={value}: a duration of 0 to 10 s with a unit (5ms, 500us, 1s)"
                        ))
                    })?;
            }
            "seed" => {
                fault.seed = value
                    .parse()
                    .map_err(|_| bad(format!("seed={value}: an unsigned integer")))?;
            }
            _ => return Err(bad(format!("{key:?}: not one of loss, delay, seed"))),
        }
    }
    Ok(channels.into_iter().map(|c| (c, fault)).collect())
}

/// `5ms`, `500us`, `2s`, `0`.
fn parse_delay(text: &str) -> Option<Duration> {
    if text == "0" {
        return Some(Duration::ZERO);
    }
    let split = text.find(|c: char| !(c.is_ascii_digit() || c == '.'))?;
    let (num, unit) = text.split_at(split);
    let v: f64 = num.parse().ok()?;
    let scale = match unit {
        "ns" => 1e-9,
        "us" | "µs" => 1e-6,
        "ms" => 1e-3,
        "s" => 1.0,
        _ => return None,
    };
    Duration::try_from_secs_f64(v * scale).ok()
}
