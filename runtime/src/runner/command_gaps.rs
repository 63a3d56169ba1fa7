//! The attacker's count of lost commands: gaps in the controller's wrapping `number`, kept
//! honest against wrapped, reordered, duplicated and forged numbers.
//!
//! Numbers compare in serial-number arithmetic (a 32-bit distance, wrapping): a number ahead
//! of the newest by less than half the space is newer, one behind it is older. The newest
//! [`WINDOW`] numbers are remembered, so a late frame that fills a gap takes its loss back
//! and a duplicate counts nothing. A gap can never count more commands than samples have
//! passed since the newest command (the controller sends at most one per sample), and a
//! number farther from the newest than the window in either direction (a restarted
//! controller counting from 0 again, a forged frame) starts the count afresh.

/// The newest command numbers remembered (a reordered frame older than that is ignored).
pub const WINDOW: u32 = 64;

/// The lost-command count of one command channel.
#[derive(Debug, Default)]
pub struct CommandGaps {
    /// The newest number seen and the sample it answered (None before the first command).
    newest: Option<(u32, u64)>,
    /// Bit i: number `newest - i` has arrived.
    seen: u64,
    /// Commands counted lost so far.
    lost: u64,
}

impl CommandGaps {
    /// The commands counted lost so far.
    pub fn lost(&self) -> u64 {
        self.lost
    }

    /// Counts command `number` answering sample `sample`, with `samples` the number of
    /// samples sent so far (a command answering a later one is forged: it is clamped).
    pub fn arrived(&mut self, number: u32, sample: u64, samples: u64) {
        let sample = sample.min(samples);
        let Some((newest, newest_sample)) = self.newest else {
            self.restart(number, sample);
            return;
        };
        let ahead = number.wrapping_sub(newest);
        let behind = newest.wrapping_sub(number);
        if ahead == 0 {
            // A duplicate of the newest.
        } else if ahead < u32::MAX / 2 {
            // Newer: the numbers between are lost, no more than the samples between allow.
            let passed = sample.saturating_sub(newest_sample);
            let gap = u64::from(ahead - 1).min(passed);
            self.lost = self.lost.saturating_add(gap);
            self.seen = if ahead >= 64 { 0 } else { self.seen << ahead };
            self.seen |= 1;
            self.newest = Some((number, sample.max(newest_sample)));
        } else if behind < WINDOW {
            // Older, within the window: a late frame fills its gap once; a duplicate nothing.
            let bit = 1u64 << behind;
            if self.seen & bit == 0 {
                self.seen |= bit;
                self.lost = self.lost.saturating_sub(1);
            }
        } else {
            // Far behind: a restarted controller (or a forged number before it) counts anew.
            self.restart(number, sample.max(newest_sample));
        }
    }

    fn restart(&mut self, number: u32, sample: u64) {
        self.newest = Some((number, sample));
        self.seen = 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds (number, sample) pairs with `samples` samples sent; returns the count.
    fn count(frames: &[(u32, u64)], samples: u64) -> u64 {
        let mut g = CommandGaps::default();
        for &(n, s) in frames {
            g.arrived(n, s, samples);
        }
        g.lost()
    }

    #[test]
    fn a_gap_counts_the_numbers_between() {
        assert_eq!(count(&[(0, 0), (1, 1), (2, 2)], 10), 0);
        assert_eq!(count(&[(0, 0), (3, 3)], 10), 2);
        assert_eq!(count(&[(5, 5)], 10), 0, "none lost before the first");
    }

    #[test]
    fn wrapping_numbers_count_across_the_wrap() {
        let m = u32::MAX;
        assert_eq!(count(&[(m - 1, 1), (m, 2), (0, 3), (1, 4)], 10), 0);
        assert_eq!(count(&[(m - 1, 1), (1, 4)], 10), 2);
    }

    #[test]
    fn duplicates_count_nothing() {
        assert_eq!(count(&[(0, 0), (1, 1), (1, 1), (1, 1), (2, 2)], 10), 0);
        assert_eq!(count(&[(0, 0), (2, 2), (0, 0), (2, 2)], 10), 1);
    }

    #[test]
    fn a_reordered_frame_takes_its_loss_back_once() {
        assert_eq!(count(&[(0, 0), (2, 2), (1, 1), (3, 3)], 10), 0);
        assert_eq!(count(&[(0, 0), (2, 2), (1, 1), (1, 1), (3, 3)], 10), 0);
        assert_eq!(count(&[(0, 0), (3, 3), (1, 1)], 10), 1);
    }

    #[test]
    fn a_forged_number_counts_no_more_than_the_samples_passed() {
        // The flood's number far ahead, answering a sample never sent.
        let lost = count(
            &[(0, 0), (1, 1), (1_617_096_986, u64::MAX), (2, 2), (3, 3)],
            100,
        );
        assert!(lost <= 100, "{lost}");
        // Forged frames back and forth cannot add up to more than the samples either.
        let mut frames = vec![(0, 0)];
        for i in 1..1000u32 {
            frames.push((i.wrapping_mul(0x9E37_79B9), u64::from(i)));
        }
        assert!(count(&frames, 1000) <= 1000);
    }

    #[test]
    fn a_restarted_controller_counts_afresh() {
        assert_eq!(count(&[(500, 5), (501, 6), (0, 7), (1, 8), (3, 10)], 10), 1);
    }
}
