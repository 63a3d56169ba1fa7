//! Decimation for display: at most N admitted samples per second of a clock given as values.

/// Admits a sample when at least `1/N` s passed since the last one admitted.
#[derive(Debug, Clone)]
pub struct Decimator {
    period_ns: u64,
    next_ns: Option<u64>,
}

impl Decimator {
    /// At most `hz` samples per second (`hz` 0 is taken as 1).
    pub fn per_second(hz: u32) -> Self {
        Self {
            period_ns: 1_000_000_000 / u64::from(hz.max(1)),
            next_ns: None,
        }
    }

    /// Whether the sample at `now_ns` is shown (the first one always is).
    pub fn admit(&mut self, now_ns: u64) -> bool {
        match self.next_ns {
            Some(next) if now_ns < next => false,
            _ => {
                self.next_ns = Some(now_ns.saturating_add(self.period_ns));
                true
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fast_loop_is_cut_to_the_rate_and_a_slow_one_passes_whole() {
        // 100k steps/s for one second at 100 Hz: 100 samples.
        let mut d = Decimator::per_second(100);
        let admitted = (0..100_000u64).filter(|i| d.admit(i * 10_000)).count();
        assert_eq!(admitted, 100);
        // 50 steps/s under a 100 Hz limit: every step.
        let mut d = Decimator::per_second(100);
        assert!((0..50u64).all(|i| d.admit(i * 20_000_000)));
    }

    #[test]
    fn the_first_sample_is_shown_and_the_next_waits_a_period() {
        let mut d = Decimator::per_second(10);
        assert!(d.admit(5));
        assert!(!d.admit(5 + 99_999_999));
        assert!(d.admit(5 + 100_000_000));
        assert!(Decimator::per_second(0).admit(0));
    }
}
