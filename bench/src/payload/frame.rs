//! A frame of the payload sweep: `bytes` long, a 56-byte header (sequence number, flags and
//! the five hop stamps, little-endian `u64`s) and then the payload.
//!
//! What each side does with it, per hop, on every transport alike:
//! - the sender writes the header and **every payload byte** (a `memset` to a byte derived
//!   from the sequence number) into the buffer it sends: in place into the loaned iceoryx2
//!   sample, or into its reusable send buffer before the socket copies it into the kernel;
//! - the receiver reads the header and **one byte per 64-byte cache line** of the payload
//!   (and the last byte), checking each against the sequence number: in place in the
//!   iceoryx2 sample, or in its receive buffer after the socket copied the frame out.

use std::mem::MaybeUninit;

use anyhow::{bail, Result};
use cpsloop_common::frames::HopStamps;

/// Header bytes at the start of every frame.
pub(crate) const HEADER: usize = 7 * 8;
/// Smallest frame (the header and a little payload).
pub(crate) const MIN_BYTES: usize = 64;
/// Largest frame the sweep accepts.
pub(crate) const MAX_BYTES: usize = 64 << 20;
/// Distance between the payload bytes a receiver checks.
const LINE: usize = 64;

/// The header of a frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Head {
    pub(crate) seq: u64,
    pub(crate) stop: bool,
    pub(crate) stamps: HopStamps,
}

fn fill_byte(seq: u64) -> u8 {
    (seq % 251) as u8
}

fn words(h: &Head) -> [u64; 7] {
    let s = &h.stamps;
    [
        h.seq,
        u64::from(h.stop),
        s.plant_send,
        s.attacker_sensor,
        s.controller_recv,
        s.controller_send,
        s.attacker_actuator,
    ]
}

/// Writes `head` and the whole payload into `buf` (at least [`MIN_BYTES`] long) and returns it,
/// every byte initialised.
pub(crate) fn produce<'a>(buf: &'a mut [MaybeUninit<u8>], head: &Head) -> &'a mut [u8] {
    assert!(
        buf.len() >= MIN_BYTES,
        "a frame is at least {MIN_BYTES} bytes"
    );
    let (header, payload) = buf.split_at_mut(HEADER);
    for (chunk, w) in header.chunks_exact_mut(8).zip(words(head)) {
        for (dst, b) in chunk.iter_mut().zip(w.to_le_bytes()) {
            dst.write(b);
        }
    }
    // SAFETY: `payload` is valid for writes of its length; MaybeUninit<u8> is one byte.
    unsafe { std::ptr::write_bytes(payload.as_mut_ptr(), fill_byte(head.seq), payload.len()) };
    // SAFETY: every byte was written above; [MaybeUninit<u8>] and [u8] have the same layout.
    unsafe { &mut *(std::ptr::from_mut(buf) as *mut [u8]) }
}

/// Reads the header of `buf` and checks one payload byte per cache line (and the last).
pub(crate) fn consume(buf: &[u8], bytes: usize) -> Result<Head> {
    if buf.len() != bytes {
        bail!("a frame of {} bytes, expected {bytes}", buf.len());
    }
    let mut w = [0u64; 7];
    for (v, chunk) in w.iter_mut().zip(buf[..HEADER].chunks_exact(8)) {
        let mut b = [0u8; 8];
        b.copy_from_slice(chunk);
        *v = u64::from_le_bytes(b);
    }
    let head = Head {
        seq: w[0],
        stop: w[1] != 0,
        stamps: HopStamps {
            plant_send: w[2],
            attacker_sensor: w[3],
            controller_recv: w[4],
            controller_send: w[5],
            attacker_actuator: w[6],
        },
    };
    let expected = fill_byte(head.seq);
    let payload = &buf[HEADER..];
    let last = payload.len().saturating_sub(1);
    let bad = (0..payload.len())
        .step_by(LINE)
        .chain(std::iter::once(last))
        .find(|&i| payload[i] != expected);
    if let Some(i) = bad {
        bail!(
            "frame {}: payload byte {i} is {}, expected {expected}",
            head.seq,
            payload[i]
        );
    }
    Ok(head)
}

/// A frame size of `--payload`: bytes, or with a K (×1024) or M (×1048576) suffix.
pub fn parse_size(text: &str) -> Result<usize, String> {
    let t = text.trim();
    let (digits, unit) = match t.char_indices().last() {
        Some((i, 'K' | 'k')) => (&t[..i], 1024),
        Some((i, 'M' | 'm')) => (&t[..i], 1024 * 1024),
        _ => (t, 1),
    };
    let n = digits
        .parse::<usize>()
        .ok()
        .and_then(|d| d.checked_mul(unit))
        .ok_or_else(|| format!("{text}: not a size; use e.g. 64, 1K, 16K, 256K, 1M"))?;
    if !(MIN_BYTES..=MAX_BYTES).contains(&n) {
        return Err(format!(
            "{text}: a frame must be {MIN_BYTES} B to {} MiB long",
            MAX_BYTES >> 20
        ));
    }
    Ok(n)
}

/// A size as the sweep names it (64 B, 16 KiB, 1 MiB).
pub(crate) fn size_name(bytes: usize) -> String {
    match bytes {
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MiB", b >> 20),
        b if b >= 1 << 10 && b % (1 << 10) == 0 => format!("{} KiB", b >> 10),
        b => format!("{b} B"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_round_trips_and_a_wrong_payload_byte_is_caught() {
        let head = Head {
            seq: 300,
            stop: false,
            stamps: HopStamps {
                plant_send: 11,
                controller_send: 42,
                ..Default::default()
            },
        };
        let mut buf = vec![MaybeUninit::uninit(); 1000];
        let bytes = produce(&mut buf, &head);
        assert_eq!(consume(bytes, 1000).unwrap(), head);
        bytes[HEADER + 64] ^= 1;
        let e = consume(bytes, 1000).unwrap_err().to_string();
        assert!(e.contains("payload byte 64"), "{e}");
        assert!(consume(&bytes[..999], 1000).is_err());
    }

    #[test]
    fn sizes_parse_with_units_and_bad_ones_say_what_is_allowed() {
        assert_eq!(parse_size("64"), Ok(64));
        assert_eq!(parse_size("16K"), Ok(16 * 1024));
        assert_eq!(parse_size("1M"), Ok(1 << 20));
        assert_eq!(
            parse_size("3X").unwrap_err(),
            "3X: not a size; use e.g. 64, 1K, 16K, 256K, 1M"
        );
        assert!(parse_size("8").unwrap_err().contains("64 B to 64 MiB"));
        assert_eq!(size_name(256 * 1024), "256 KiB");
        assert_eq!(size_name(64), "64 B");
    }
}
