//! What the network transports' frame MAC costs a hop, measured in the bench's own process
//! beside each Zenoh loop: sealing a frame as its sender does (encode, HMAC-SHA256, append the
//! sequence number and the 16-byte tag) and checking it as its receiver does (length, tag in
//! constant time, decode), per frame type, and for the four hops of one round trip (two
//! sensor frames, a command, an actuator frame).

use std::hint::black_box;
use std::time::Instant;

use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_common::naming::Channel;
use cpsloop_runtime::transport::auth::{ChannelMac, FrameKey, SEAL_LEN};
use cpsloop_runtime::transport::wire::WireFrame;
use serde::{Deserialize, Serialize};

/// Frames sealed and checked in one timed batch.
const BATCH: u32 = 20_000;
/// Batches; the median batch counts (a batch pre-empted by another process is an outlier).
const BATCHES: usize = 7;

/// The MAC's cost per hop, by frame type (ns of one seal plus one check).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct MacCost {
    /// A sensor frame (plant → attacker, attacker → controller).
    pub sensor_ns: f64,
    /// A command frame (controller → attacker).
    pub command_ns: f64,
    /// An actuator frame (attacker → plant).
    pub actuator_ns: f64,
}

impl MacCost {
    /// The four hops of a round trip: two sensor frames, a command and an actuator frame.
    pub fn round_trip_ns(&self) -> f64 {
        2.0 * self.sensor_ns + self.command_ns + self.actuator_ns
    }
}

/// Measures [`MacCost`] on this machine now.
pub fn measure() -> MacCost {
    let key = FrameKey::derive(b"bench");
    MacCost {
        sensor_ns: per_hop(&key, Channel::SensorTrue, &SensorFrame::default()),
        command_ns: per_hop(&key, Channel::Command, &CommandFrame::default()),
        actuator_ns: per_hop(&key, Channel::Actuator, &ActuatorFrame::default()),
    }
}

/// ns of one seal and one check of `frame` on `channel` (the median of [`BATCHES`]).
fn per_hop<T: WireFrame>(key: &FrameKey, channel: Channel, frame: &T) -> f64 {
    let mac = ChannelMac::new(key, "bench-mac", channel);
    let mut times: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let start = Instant::now();
            for seq in 0..u64::from(BATCH) {
                let mut buf = Vec::with_capacity(T::LEN + SEAL_LEN);
                black_box(frame).encode(&mut buf);
                mac.seal(&mut buf, seq);
                let checked = mac
                    .open(black_box(&buf), T::LEN)
                    .ok()
                    .and_then(|(f, _)| T::decode(f).ok());
                black_box(checked.is_some());
            }
            start.elapsed().as_secs_f64() * 1e9 / f64::from(BATCH)
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[BATCHES / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cost_is_measured_for_every_frame_and_sums_over_four_hops() {
        let c = measure();
        for v in [c.sensor_ns, c.command_ns, c.actuator_ns] {
            assert!(v.is_finite() && v > 0.0, "{c:?}");
        }
        assert_eq!(
            c.round_trip_ns(),
            2.0 * c.sensor_ns + c.command_ns + c.actuator_ns
        );
    }
}
