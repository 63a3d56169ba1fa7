//! Sequence numbers on an inbound data channel, checked the same way by every runner:
//! lockstep accepts only the next number (a gap breaks the one-frame-per-step protocol);
//! realtime has no per-step delivery guarantee, so the frames of a gap are counted lost, from
//! the first frame on (a restarted role joins at whatever step the loop is at).

use anyhow::{anyhow, Result};

use crate::Mode;

/// Lockstep: `got` must be `expected`, else the error names `what` and both numbers.
pub(super) fn check_seq(mode: Mode, what: &str, expected: u64, got: u64) -> Result<()> {
    if mode == Mode::Lockstep && got != expected {
        anyhow::bail!("{what} out of sequence: expected {expected}, got {got}");
    }
    Ok(())
}

/// The sequence state of one inbound channel.
pub(super) struct Sequence {
    /// What the channel's frames are, for errors ("true-state frame").
    what: &'static str,
    mode: Mode,
    /// The number the next frame should carry.
    expected: u64,
    /// Realtime: a frame has come (gaps after it are lost frames).
    joined: bool,
}

impl Sequence {
    pub(super) fn new(what: &'static str, mode: Mode) -> Self {
        Self {
            what,
            mode,
            expected: 0,
            joined: false,
        }
    }

    /// The number the next frame should carry.
    pub(super) fn expected(&self) -> u64 {
        self.expected
    }

    /// Realtime: the frames missing before `seq` (none before the first frame, none in
    /// lockstep, where [`Sequence::accept`] refuses a gap).
    pub(super) fn gap(&mut self, seq: u64) -> u64 {
        if self.mode != Mode::Realtime {
            return 0;
        }
        let lost = if self.joined {
            seq.saturating_sub(self.expected)
        } else {
            0
        };
        self.joined = true;
        lost
    }

    /// Checks `seq` ([`check_seq`]) and expects the number after it.
    pub(super) fn accept(&mut self, seq: u64) -> Result<()> {
        check_seq(self.mode, self.what, self.expected, seq)?;
        self.expected = seq.checked_add(1).ok_or_else(|| {
            anyhow!(
                "{} with sequence number {seq}: no frame can follow it; stopping",
                self.what
            )
        })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lockstep_refuses_a_gap_and_realtime_counts_it_from_the_first_frame() {
        let mut s = Sequence::new("frame", Mode::Lockstep);
        s.accept(0).unwrap();
        assert_eq!(s.gap(5), 0);
        let e = s.accept(5).unwrap_err().to_string();
        assert_eq!(e, "frame out of sequence: expected 1, got 5");

        let mut s = Sequence::new("frame", Mode::Realtime);
        assert_eq!(
            s.gap(7),
            0,
            "a role that joins late loses nothing before it"
        );
        s.accept(7).unwrap();
        assert_eq!(s.gap(10), 2);
        s.accept(10).unwrap();
        assert_eq!(s.expected(), 11);
        assert!(s
            .accept(u64::MAX)
            .unwrap_err()
            .to_string()
            .contains("no frame can follow"));
    }
}
