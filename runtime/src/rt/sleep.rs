//! Sleeping to an absolute deadline: `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`, so a
//! late wake-up never shifts the next period, and a timer slack of 1 ns for the step thread
//! (the kernel's default of 50 µs for normal threads would be added to every wake-up).

use std::time::{Duration, Instant};

use rustix::thread::{clock_nanosleep_absolute, ClockId, NanosleepRelativeResult};
use rustix::time::Timespec;

/// The CLOCK_MONOTONIC time of `at` (std's `Instant` is CLOCK_MONOTONIC on Linux, without
/// a public conversion: the offset is taken from one reading of both clocks).
fn monotonic_of(at: Instant) -> Timespec {
    let now_i = Instant::now();
    let now = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    let now_ns = i128::from(now.tv_sec) * 1_000_000_000 + i128::from(now.tv_nsec);
    let delta = match at.checked_duration_since(now_i) {
        Some(d) => d.as_nanos() as i128,
        None => -(now_i.duration_since(at).as_nanos() as i128),
    };
    let t = (now_ns + delta).max(0);
    Timespec {
        tv_sec: (t / 1_000_000_000) as i64,
        tv_nsec: (t % 1_000_000_000) as _,
    }
}

/// Sleeps until `deadline` (returns at once when it has passed). Interrupted by a signal,
/// it returns early: the caller checks the deadline again, and its termination flag.
pub fn sleep_until(deadline: Instant) {
    if deadline <= Instant::now() {
        return;
    }
    let ts = monotonic_of(deadline);
    // EINTR: the caller's loop looks at the clock again; no other error is possible for a
    // valid clock and time.
    let _ = clock_nanosleep_absolute(ClockId::Monotonic, &ts);
}

/// Sleeps for `d` from now (relative, for the polls of a non-event wait).
pub fn sleep_for(d: Duration) {
    let ts = Timespec {
        tv_sec: d.as_secs() as i64,
        tv_nsec: d.subsec_nanos() as _,
    };
    let _ = matches!(
        rustix::thread::clock_nanosleep_relative(ClockId::Monotonic, &ts),
        NanosleepRelativeResult::Ok
    );
}

/// Sets the calling thread's timer slack to 1 ns (PR_SET_TIMERSLACK), so that its sleeps
/// and futex timeouts end when asked, not up to 50 µs later. SCHED_FIFO threads have no
/// slack anyway; this is for a role that runs SCHED_OTHER.
pub fn tight_timer_slack() {
    // SAFETY: prctl(PR_SET_TIMERSLACK, n) takes an integer and changes only this thread.
    let rc = unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0) };
    if rc != 0 {
        tracing::debug!("PR_SET_TIMERSLACK: {}", std::io::Error::last_os_error());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sleep_never_ends_before_its_deadline() {
        for us in [0u64, 50, 2000] {
            let deadline = Instant::now() + Duration::from_micros(us);
            sleep_until(deadline);
            assert!(
                Instant::now() >= deadline,
                "woke before a deadline {us} µs ahead"
            );
        }
    }

    #[test]
    fn the_monotonic_conversion_keeps_the_offset() {
        let now = Instant::now();
        let a = monotonic_of(now);
        let b = monotonic_of(now + Duration::from_secs(1));
        let ns = |t: Timespec| i128::from(t.tv_sec) * 1_000_000_000 + i128::from(t.tv_nsec);
        // Two readings of the clocks apart: within a millisecond of one second.
        assert!(
            (ns(b) - ns(a) - 1_000_000_000).abs() < 1_000_000,
            "{a:?} {b:?}"
        );
    }
}
