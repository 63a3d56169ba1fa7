//! Deadline arithmetic of a realtime period, pure (the clock is an argument): where period k
//! ends, and what a waiting thread does until a deadline.

use std::time::{Duration, Instant};

/// The end of period `k` of a run that started at `started`: `started + (k + 1)·period`,
/// exact in nanoseconds for any k, and the latest representable instant rather than an
/// overflow for a run too long to end.
pub fn period_end(started: Instant, period: Duration, k: u64) -> Instant {
    let total = period.as_nanos().saturating_mul(u128::from(k) + 1);
    let secs = u64::try_from(total / 1_000_000_000).unwrap_or(u64::MAX);
    // The remainder is below 1e9, so it fits.
    let nanos = (total % 1_000_000_000) as u32;
    started
        .checked_add(Duration::new(secs, nanos))
        .unwrap_or_else(|| far_future(started))
}

/// An instant about a century after `from` (or as late as the clock can represent).
pub fn far_future(from: Instant) -> Instant {
    let mut step = Duration::from_secs(100 * 365 * 86_400);
    loop {
        if let Some(t) = from.checked_add(step) {
            return t;
        }
        step /= 2;
    }
}

/// What a thread waiting for `deadline` does next, at `now`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pause {
    /// The deadline has passed: go on.
    Due,
    /// Sleep (or block on a frame) for at most this long, then look again.
    Sleep(Duration),
    /// Closer than the spin margin: poll without sleeping.
    Spin,
}

/// The pause before `deadline` at `now`: sleep until `spin_margin` before it (never longer
/// than `slice`, so that timeouts and termination requests are checked), then spin.
pub fn pause(now: Instant, deadline: Instant, spin_margin: Duration, slice: Duration) -> Pause {
    let Some(left) = deadline
        .checked_duration_since(now)
        .filter(|d| !d.is_zero())
    else {
        return Pause::Due;
    };
    if left <= spin_margin {
        return Pause::Spin;
    }
    Pause::Sleep((left - spin_margin).min(slice))
}

/// How late a wake-up at `woke` is for a deadline at `deadline` (zero when early).
pub fn lateness(deadline: Instant, woke: Instant) -> Duration {
    woke.saturating_duration_since(deadline)
}

/// Whether a thread that woke `late` after the start of a period of length `period` still
/// had `work` left of the period for its step: false is a period a loop could not meet.
pub fn meets_period(late: Duration, work: Duration, period: Duration) -> bool {
    late.saturating_add(work) <= period
}

#[cfg(test)]
mod tests {
    use super::*;

    const US: Duration = Duration::from_micros(1);

    #[test]
    fn period_ends_are_exact_multiples_of_the_period() {
        let t0 = Instant::now();
        let p = Duration::from_micros(1000);
        assert_eq!(period_end(t0, p, 0), t0 + p);
        assert_eq!(period_end(t0, p, 2999), t0 + Duration::from_secs(3));
        // Beyond u32 steps (49 days at 1 kHz) a `k as u32` would wrap around.
        let k = u64::from(u32::MAX) + 10;
        assert_eq!(
            period_end(t0, p, k) - t0,
            Duration::from_micros(1000 * (k + 1))
        );
    }

    #[test]
    fn a_run_too_long_to_end_does_not_overflow() {
        let t0 = Instant::now();
        let end = period_end(t0, Duration::from_secs(u64::MAX / 4), u64::MAX);
        assert!(end > t0 + Duration::from_secs(86_400 * 365));
    }

    #[test]
    fn a_wait_sleeps_to_the_margin_then_spins_then_is_due() {
        // An injected clock: instants relative to one origin, nothing sleeps.
        let t0 = Instant::now();
        let deadline = t0 + 1000 * US;
        let slice = Duration::from_millis(50);
        assert_eq!(pause(t0, deadline, 20 * US, slice), Pause::Sleep(980 * US));
        assert_eq!(
            pause(t0, deadline, Duration::ZERO, slice),
            Pause::Sleep(1000 * US)
        );
        assert_eq!(pause(t0 + 985 * US, deadline, 20 * US, slice), Pause::Spin);
        assert_eq!(pause(t0 + 980 * US, deadline, 20 * US, slice), Pause::Spin);
        assert_eq!(pause(deadline, deadline, 20 * US, slice), Pause::Due);
        assert_eq!(pause(deadline + US, deadline, 20 * US, slice), Pause::Due);
        // A long wait is cut into slices.
        let far = t0 + Duration::from_secs(2);
        assert_eq!(pause(t0, far, Duration::ZERO, slice), Pause::Sleep(slice));
    }

    #[test]
    fn lateness_and_the_period_budget() {
        let t0 = Instant::now();
        assert_eq!(lateness(t0 + 5 * US, t0), Duration::ZERO);
        assert_eq!(lateness(t0, t0 + 13 * US), 13 * US);
        let p = 1000 * US;
        assert!(meets_period(13 * US, 50 * US, p));
        assert!(meets_period(950 * US, 50 * US, p));
        assert!(!meets_period(951 * US, 50 * US, p));
        assert!(!meets_period(Duration::from_millis(2), Duration::ZERO, p));
    }
}
