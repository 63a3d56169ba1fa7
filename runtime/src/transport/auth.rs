//! Authenticated frames on the network transports. Every frame a network channel carries is
//! sealed as `frame bytes ‖ wire sequence number (u64, little-endian) ‖ tag (16 bytes)`,
//! where the tag is HMAC-SHA256, truncated to its first 16 bytes, keyed by the run's frame
//! key, over a domain label, the loop id, the channel's name, the frame bytes and the
//! sequence number (the loop id and channel name length-prefixed, so no two of them read
//! alike). A frame of one loop or channel therefore never verifies on another.
//!
//! The frame key is derived from a per-run secret ([`FrameKey::derive`]): the launcher's run
//! token for the roles it starts, or the secret of a key file (`cpsloop keygen`,
//! [`super::key_file`]) for roles started by hand. What it gives and what it does not is in
//! docs/security.md.

use hmac::{Hmac, Mac};
use sha2::Sha256;

use cpsloop_common::naming::Channel;

type HmacSha256 = Hmac<Sha256>;

/// Bytes of the tag each frame carries (HMAC-SHA256 truncated).
pub const TAG_LEN: usize = 16;
/// Bytes of the wire sequence number each frame carries.
pub const SEQ_LEN: usize = 8;
/// Bytes a sealed frame adds to the frame's own ([`super::wire`]).
pub const SEAL_LEN: usize = SEQ_LEN + TAG_LEN;

/// Label of the key derivation (a new label, a new key from the same secret).
const KEY_LABEL: &[u8] = b"cpsloop frame key v1";
/// Label every tag starts with.
const TAG_LABEL: &[u8] = b"cpsloop frame v1";

/// The 32-byte key of a run's frame tags.
#[derive(Clone, PartialEq, Eq)]
pub struct FrameKey([u8; 32]);

impl std::fmt::Debug for FrameKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FrameKey(…)")
    }
}

impl FrameKey {
    /// The frame key of `secret` (a run token's text, or a key file's 32 bytes):
    /// HMAC-SHA256 keyed by the secret over a fixed label.
    pub fn derive(secret: &[u8]) -> Self {
        let mut mac = <HmacSha256 as Mac>::new_from_slice(secret)
            .unwrap_or_else(|_| unreachable!("HMAC takes a key of any length"));
        mac.update(KEY_LABEL);
        Self(mac.finalize().into_bytes().into())
    }
}

/// Why a received message was not accepted as a frame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Rejected {
    /// Not a sealed frame of this channel's length.
    #[error("{got} bytes, expected {expected}")]
    Length {
        /// The sealed frame's length.
        expected: usize,
        /// The bytes received.
        got: usize,
    },
    /// The tag does not verify: forged, sealed with another key, or for another loop or
    /// channel.
    #[error("its tag does not verify (forged, or sealed with another key)")]
    Tag,
    /// A genuine frame whose sequence number is not newer than the last accepted (replayed).
    #[error("sequence number {got} is not newer than {last}, the last accepted (replayed)")]
    Old {
        /// Its wire sequence number.
        got: u64,
        /// The last one accepted on the channel.
        last: u64,
    },
    /// A genuine frame that does not decode (a frame of the wrong layout).
    #[error("{0}")]
    Malformed(#[from] super::wire::WireError),
}

/// The tags of one channel of one loop: the keyed state with the channel's prefix absorbed,
/// cloned for each frame.
#[derive(Clone)]
pub struct ChannelMac {
    prefix: HmacSha256,
}

impl ChannelMac {
    /// The tags of `channel` in loop `loop_id` under `key`.
    pub fn new(key: &FrameKey, loop_id: &str, channel: Channel) -> Self {
        let mut prefix = <HmacSha256 as Mac>::new_from_slice(&key.0)
            .unwrap_or_else(|_| unreachable!("HMAC takes a key of any length"));
        prefix.update(TAG_LABEL);
        for part in [loop_id.as_bytes(), channel.suffix().as_bytes()] {
            prefix.update(&(part.len() as u32).to_le_bytes());
            prefix.update(part);
        }
        Self { prefix }
    }

    fn state(&self, frame: &[u8], seq: [u8; SEQ_LEN]) -> HmacSha256 {
        let mut mac = self.prefix.clone();
        mac.update(frame);
        mac.update(&seq);
        mac
    }

    /// Appends the wire sequence number `seq` and the tag to `buf`, which holds the frame's
    /// bytes.
    pub fn seal(&self, buf: &mut Vec<u8>, seq: u64) {
        let seq = seq.to_le_bytes();
        let tag = self.state(buf, seq).finalize().into_bytes();
        buf.extend_from_slice(&seq);
        buf.extend_from_slice(&tag[..TAG_LEN]);
    }

    /// The frame's bytes and wire sequence number of `sealed`, a message that must be
    /// `frame_len` frame bytes sealed by [`ChannelMac::seal`] with this channel's key (the
    /// tag is compared in constant time).
    pub fn open<'a>(
        &self,
        sealed: &'a [u8],
        frame_len: usize,
    ) -> Result<(&'a [u8], u64), Rejected> {
        let expected = frame_len + SEAL_LEN;
        if sealed.len() != expected {
            return Err(Rejected::Length {
                expected,
                got: sealed.len(),
            });
        }
        let (frame, rest) = sealed.split_at(frame_len);
        let (seq, tag) = rest.split_at(SEQ_LEN);
        let mut seq_bytes = [0u8; SEQ_LEN];
        seq_bytes.copy_from_slice(seq);
        self.state(frame, seq_bytes)
            .verify_truncated_left(tag)
            .map_err(|_| Rejected::Tag)?;
        Ok((frame, u64::from_le_bytes(seq_bytes)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mac(secret: &[u8], loop_id: &str, channel: Channel) -> ChannelMac {
        ChannelMac::new(&FrameKey::derive(secret), loop_id, channel)
    }

    #[test]
    fn a_sealed_frame_opens_only_with_its_key_loop_and_channel() {
        let m = mac(b"secret", "lp", Channel::Actuator);
        let mut buf = vec![1, 2, 3, 4];
        m.seal(&mut buf, 7);
        assert_eq!(buf.len(), 4 + SEAL_LEN);
        assert_eq!(m.open(&buf, 4), Ok((&[1u8, 2, 3, 4][..], 7)));
        for other in [
            mac(b"secret2", "lp", Channel::Actuator),
            mac(b"secret", "lp2", Channel::Actuator),
            mac(b"secret", "lp", Channel::Command),
        ] {
            assert_eq!(other.open(&buf, 4), Err(Rejected::Tag));
        }
        // Any flipped bit of the frame, the sequence number or the tag.
        for i in 0..buf.len() {
            let mut b = buf.clone();
            b[i] ^= 0x10;
            assert_eq!(m.open(&b, 4), Err(Rejected::Tag), "byte {i}");
        }
        assert_eq!(
            m.open(&buf[..buf.len() - 1], 4),
            Err(Rejected::Length {
                expected: 4 + SEAL_LEN,
                got: 4 + SEAL_LEN - 1
            })
        );
        assert!(matches!(
            m.open(&[], 4),
            Err(Rejected::Length { got: 0, .. })
        ));
    }

    #[test]
    fn the_key_depends_on_the_secret_and_is_not_printed() {
        assert_eq!(FrameKey::derive(b"a"), FrameKey::derive(b"a"));
        assert_ne!(FrameKey::derive(b"a"), FrameKey::derive(b"b"));
        assert_eq!(format!("{:?}", FrameKey::derive(b"a")), "FrameKey(…)");
    }
}
