//! What a network channel's receiver accepts: a message of the sealed length whose tag
//! verifies ([`super::auth`]), whose wire sequence number is newer than the last accepted on
//! the channel, and whose frame decodes. Anything else is dropped and counted, never applied
//! and never fatal by itself; [`FORGED_IN_A_ROW_LIMIT`] dropped in a row (no genuine frame
//! between them) fail the channel, naming it.
//!
//! The senders number their frames from the wall clock's nanoseconds at their start, one up
//! per frame ([`wire_seq_origin`]), so a sender restarted in a realtime run continues above
//! the numbers its predecessor used and a frame captured earlier in the run is never newer.

use std::cell::Cell;

use anyhow::{bail, Result};

use super::auth::{ChannelMac, Rejected};
use super::wire::WireFrame;

/// Frames dropped in a row on one channel after which the channel fails: far more than a
/// glitch, so only a peer that keeps sending frames it cannot seal stops the loop.
pub const FORGED_IN_A_ROW_LIMIT: u32 = 1000;

/// The first wire sequence number of a sender: the wall clock in ns since 1970 (0 for a clock
/// before it).
pub fn wire_seq_origin() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX / 2))
}

/// The acceptance state of one received channel.
pub struct Guard {
    mac: ChannelMac,
    last: Cell<Option<u64>>,
    forged: Cell<u64>,
    in_a_row: Cell<u32>,
}

impl Guard {
    /// The guard of a channel whose tags `mac` checks.
    pub fn new(mac: ChannelMac) -> Self {
        Self {
            mac,
            last: Cell::new(None),
            forged: Cell::new(0),
            in_a_row: Cell::new(0),
        }
    }

    /// Messages dropped so far (forged, replayed or malformed).
    pub fn forged(&self) -> u64 {
        self.forged.get()
    }

    /// The frame `sealed` carries when it is accepted; None when it is dropped (counted);
    /// an error naming `key` (the channel) once [`FORGED_IN_A_ROW_LIMIT`] were in a row.
    pub fn admit<T: WireFrame>(&self, sealed: &[u8], key: &str) -> Result<Option<T>> {
        match self.check::<T>(sealed) {
            Ok((frame, seq)) => {
                self.last.set(Some(seq));
                self.in_a_row.set(0);
                Ok(Some(frame))
            }
            Err(why) => {
                let n = self.forged.get() + 1;
                self.forged.set(n);
                let row = self.in_a_row.get() + 1;
                self.in_a_row.set(row);
                if n == 1 {
                    tracing::warn!(channel = key, frame = T::NAME, "dropped a message: {why}");
                } else {
                    tracing::debug!(
                        channel = key,
                        frame = T::NAME,
                        dropped = n,
                        "dropped a message: {why}"
                    );
                }
                if row >= FORGED_IN_A_ROW_LIMIT {
                    bail!(
                        "{key}: {row} frames in a row dropped as forged, replayed or malformed \
                         (the last: {why}); refusing a channel that another peer floods"
                    );
                }
                Ok(None)
            }
        }
    }

    fn check<T: WireFrame>(&self, sealed: &[u8]) -> Result<(T, u64), Rejected> {
        let (frame, seq) = self.mac.open(sealed, T::LEN)?;
        if let Some(last) = self.last.get() {
            if seq <= last {
                return Err(Rejected::Old { got: seq, last });
            }
        }
        Ok((T::decode(frame)?, seq))
    }
}
