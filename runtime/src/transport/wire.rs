//! The data frames as bytes on a network: a fixed layout, field by field, little-endian,
//! independent of the struct's memory layout (docs/PERFORMANCE.md "Zenoh" gives the sizes).
//! Padding fields are not sent; a frame of the wrong length or with an order above
//! [`MAX_ORDER`] is refused.

use cpsloop_common::frames::{ActuatorFrame, CommandFrame, HopStamps, SensorFrame, MAX_ORDER};

/// A frame that could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WireError {
    /// A frame of the wrong length.
    #[error("{frame}: {got} bytes, expected {expected}")]
    Length {
        /// The frame type.
        frame: &'static str,
        /// Its length on the wire.
        expected: usize,
        /// The bytes received.
        got: usize,
    },
    /// A frame whose order n is above [`MAX_ORDER`].
    #[error("{frame}: order n = {n} is above the largest, {MAX_ORDER}")]
    Order {
        /// The frame type.
        frame: &'static str,
        /// The order it carries.
        n: u32,
    },
}

/// A frame with a fixed little-endian encoding of [`WireFrame::LEN`] bytes.
pub trait WireFrame: Sized {
    /// Name in error messages.
    const NAME: &'static str;
    /// Encoded length in bytes.
    const LEN: usize;
    /// Appends the encoding to `out`.
    fn encode(&self, out: &mut Vec<u8>);
    /// Decodes exactly [`WireFrame::LEN`] bytes.
    fn decode(bytes: &[u8]) -> Result<Self, WireError>;
}

/// Reads fields in order from a buffer whose length was checked.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let (head, rest) = self.0.split_at(N);
        self.0 = rest;
        let mut a = [0u8; N];
        a.copy_from_slice(head);
        a
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
}

fn checked<'a, T: WireFrame>(bytes: &'a [u8]) -> Result<Reader<'a>, WireError> {
    if bytes.len() != T::LEN {
        return Err(WireError::Length {
            frame: T::NAME,
            expected: T::LEN,
            got: bytes.len(),
        });
    }
    Ok(Reader(bytes))
}

const STAMPS_LEN: usize = 5 * 8;

fn put_stamps(s: &HopStamps, out: &mut Vec<u8>) {
    for v in [
        s.plant_send,
        s.attacker_sensor,
        s.controller_recv,
        s.controller_send,
        s.attacker_actuator,
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

fn get_stamps(r: &mut Reader<'_>) -> HopStamps {
    HopStamps {
        plant_send: r.u64(),
        attacker_sensor: r.u64(),
        controller_recv: r.u64(),
        controller_send: r.u64(),
        attacker_actuator: r.u64(),
    }
}

impl WireFrame for SensorFrame {
    const NAME: &'static str = "sensor frame";
    /// seq, step, t, mode, n, flags, x[MAX_ORDER], stamps.
    const LEN: usize = 3 * 8 + 3 * 4 + MAX_ORDER * 8 + STAMPS_LEN;

    fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.seq.to_le_bytes());
        out.extend_from_slice(&self.step.to_le_bytes());
        out.extend_from_slice(&self.t.to_le_bytes());
        for v in [self.mode, self.n, self.flags] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for x in &self.x {
            out.extend_from_slice(&x.to_le_bytes());
        }
        put_stamps(&self.stamps, out);
    }

    fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let mut r = checked::<Self>(bytes)?;
        let mut f = SensorFrame {
            seq: r.u64(),
            step: r.u64(),
            t: r.f64(),
            mode: r.u32(),
            n: r.u32(),
            flags: r.u32(),
            ..Default::default()
        };
        if f.n as usize > MAX_ORDER {
            return Err(WireError::Order {
                frame: Self::NAME,
                n: f.n,
            });
        }
        for x in &mut f.x {
            *x = r.f64();
        }
        f.stamps = get_stamps(&mut r);
        Ok(f)
    }
}

impl WireFrame for CommandFrame {
    const NAME: &'static str = "command frame";
    /// seq, step, v, event, number, stamps.
    const LEN: usize = 3 * 8 + 2 * 4 + STAMPS_LEN;

    fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.seq.to_le_bytes());
        out.extend_from_slice(&self.step.to_le_bytes());
        out.extend_from_slice(&self.v.to_le_bytes());
        out.extend_from_slice(&self.event.to_le_bytes());
        out.extend_from_slice(&self.number.to_le_bytes());
        put_stamps(&self.stamps, out);
    }

    fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let mut r = checked::<Self>(bytes)?;
        Ok(CommandFrame {
            seq: r.u64(),
            step: r.u64(),
            v: r.f64(),
            event: r.u32(),
            number: r.u32(),
            stamps: get_stamps(&mut r),
        })
    }
}

impl WireFrame for ActuatorFrame {
    const NAME: &'static str = "actuator frame";
    /// seq, step, v, rho_u, event, stamps.
    const LEN: usize = 4 * 8 + 4 + STAMPS_LEN;

    fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.seq.to_le_bytes());
        out.extend_from_slice(&self.step.to_le_bytes());
        out.extend_from_slice(&self.v.to_le_bytes());
        out.extend_from_slice(&self.rho_u.to_le_bytes());
        out.extend_from_slice(&self.event.to_le_bytes());
        put_stamps(&self.stamps, out);
    }

    fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let mut r = checked::<Self>(bytes)?;
        Ok(ActuatorFrame {
            seq: r.u64(),
            step: r.u64(),
            v: r.f64(),
            rho_u: r.f64(),
            event: r.u32(),
            _pad: 0,
            stamps: get_stamps(&mut r),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stamps(base: u64) -> HopStamps {
        HopStamps {
            plant_send: base,
            attacker_sensor: base + 1,
            controller_recv: base + 2,
            controller_send: base + 3,
            attacker_actuator: u64::MAX - base,
        }
    }

    fn round_trip<T: WireFrame + PartialEq + std::fmt::Debug>(f: &T) -> Vec<u8> {
        let mut bytes = Vec::new();
        f.encode(&mut bytes);
        assert_eq!(bytes.len(), T::LEN, "{} encodes to LEN bytes", T::NAME);
        assert_eq!(&T::decode(&bytes).expect("decodes"), f);
        for bad in [0, T::LEN - 1, T::LEN + 1] {
            let mut b = bytes.clone();
            b.resize(bad, 0);
            assert_eq!(
                T::decode(&b),
                Err(WireError::Length {
                    frame: T::NAME,
                    expected: T::LEN,
                    got: bad
                })
            );
        }
        bytes
    }

    #[test]
    fn a_sensor_frame_round_trips_and_is_little_endian() {
        let mut f = SensorFrame {
            seq: 0x0102_0304_0506_0708,
            step: 9,
            t: -0.125,
            mode: 2,
            n: 3,
            flags: 1,
            stamps: stamps(100),
            ..Default::default()
        };
        f.x[0] = 1.5;
        f.x[MAX_ORDER - 1] = -3.0e-300;
        let bytes = round_trip(&f);
        assert_eq!(bytes.len(), 140);
        assert_eq!(
            bytes[..8],
            [8, 7, 6, 5, 4, 3, 2, 1],
            "seq, least byte first"
        );
        assert_eq!(bytes[16..24], (-0.125f64).to_le_bytes());
    }

    #[test]
    fn a_sensor_frame_with_too_high_an_order_is_refused() {
        let f = SensorFrame {
            n: MAX_ORDER as u32 + 1,
            ..Default::default()
        };
        let mut bytes = Vec::new();
        f.encode(&mut bytes);
        assert!(matches!(
            SensorFrame::decode(&bytes),
            Err(WireError::Order { n, .. }) if n == MAX_ORDER as u32 + 1
        ));
    }

    #[test]
    fn command_and_actuator_frames_round_trip() {
        let c = CommandFrame {
            seq: 5,
            step: 4,
            v: 2.75,
            event: 1,
            number: u32::MAX,
            stamps: stamps(7),
        };
        assert_eq!(round_trip(&c).len(), 72);
        let a = ActuatorFrame {
            seq: 6,
            step: u64::MAX,
            v: -1.0,
            rho_u: 0.5,
            event: 3,
            _pad: 0,
            stamps: stamps(11),
        };
        assert_eq!(round_trip(&a).len(), 76);
    }
}
