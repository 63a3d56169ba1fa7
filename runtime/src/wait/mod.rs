//! Waiting, written once. Two kinds of wait exist in the loop and its tools, and each is
//! written here only:
//!
//! - a **frame wait** ([`FrameWait`]): poll a channel, and between two polls pause the way the
//!   [`WaitStrategy`] says (`event` blocks on the channel's event source, `spin` busy-polls,
//!   `hybrid` yields, then sleeps), failing after a timeout that names what it waited for and
//!   at once on a termination request. The runner's frame waits, the bench floors' waits and
//!   [`crate::ipc::Waiter`] are this one;
//! - a **readiness poll** ([`poll_until`]): retry something that cannot block (peers
//!   connecting, a pid written into a lock file, a child process's report) at a fixed interval
//!   until it is ready, the timeout passes or termination is requested.
//!
//! The realtime plant's sleep to its next sample deadline is [`crate::rt::deadline`]'s.

use std::time::{Duration, Instant};

use crate::ipc::shutdown::Shutdown;
use crate::ipc::{WaitError, WaitStrategy};

/// Yielding polls before sleeping ones (hybrid, lockstep): enough for a peer's whole step on
/// two cores.
pub const YIELDS: u32 = 2000;
/// Sleep between polls of a hybrid wait once it has yielded its polls (an idle role stops
/// burning a core); in realtime a hybrid wait polls at this interval from the start.
pub const IDLE_SLEEP: Duration = Duration::from_micros(50);
/// Longest block on an event source (or sleep) before the timeout and shutdown are checked.
pub const EVENT_SLICE: Duration = Duration::from_millis(50);
/// Shortest block on an event source (a wait close to its timeout still blocks a little).
const MIN_SLICE: Duration = Duration::from_micros(100);
/// Busy polls between two yields of a spinning wait (a few µs): on a CPU of its own the yield
/// returns at once, and on a shared one (two loops on one machine) it lets the other run
/// instead of waiting for the end of a scheduler slice.
pub const SPINS_PER_YIELD: u32 = 256;
/// Spinning polls between two checks of the timeout and shutdown.
const SPINS_PER_CHECK: u32 = 4096;
/// Yielding polls between two checks of the timeout and shutdown.
const YIELDS_PER_CHECK: u32 = 256;

/// One frame wait in progress: when it began and how many polls it made.
#[derive(Clone)]
pub struct FrameWait<'a> {
    what: &'static str,
    timeout: Duration,
    since: Instant,
    polls: u32,
    /// Yielding polls before sleeping ones (hybrid): [`YIELDS`] in lockstep, 0 in realtime.
    yields: u32,
    shutdown: Option<&'a Shutdown>,
}

impl<'a> FrameWait<'a> {
    /// A wait for `what` that fails after `timeout`, begun now.
    pub fn new(what: &'static str, timeout: Duration, yields: u32) -> Self {
        Self {
            what,
            timeout,
            since: Instant::now(),
            polls: 0,
            yields,
            shutdown: None,
        }
    }

    /// The same wait, also ended by a termination request on `shutdown`.
    pub fn with_shutdown(mut self, shutdown: &'a Shutdown) -> Self {
        self.shutdown = Some(shutdown);
        self
    }

    /// Polls made so far.
    pub fn polls(&self) -> u32 {
        self.polls
    }

    /// One pause between two polls, by `strategy`. `block` blocks until the channel may
    /// have a frame or the slice it is given passed, and returns false when the channel has
    /// no event source (the pause then sleeps [`IDLE_SLEEP`]). Fails when the wait passed
    /// its timeout or termination was requested.
    pub fn pause(
        &mut self,
        strategy: WaitStrategy,
        block: impl FnOnce(Duration) -> anyhow::Result<bool>,
    ) -> Result<(), WaitError> {
        match strategy {
            WaitStrategy::Event => {
                let slice = EVENT_SLICE
                    .min(self.timeout.saturating_sub(self.since.elapsed()))
                    .max(MIN_SLICE);
                if !block(slice)? {
                    // A channel without an event source (a transport that cannot block).
                    std::thread::sleep(IDLE_SLEEP);
                }
                self.check()
            }
            WaitStrategy::Spin => {
                self.spin();
                if self.polls % SPINS_PER_CHECK == 0 {
                    self.check()?;
                }
                Ok(())
            }
            WaitStrategy::Hybrid => {
                if self.polls < self.yields {
                    std::thread::yield_now();
                } else {
                    std::thread::sleep(IDLE_SLEEP);
                }
                self.polls = self.polls.saturating_add(1);
                if self.polls % YIELDS_PER_CHECK == 0 || self.polls > self.yields {
                    self.check()?;
                }
                Ok(())
            }
        }
    }

    /// One busy poll, yielding every [`SPINS_PER_YIELD`].
    pub fn spin(&mut self) {
        std::hint::spin_loop();
        self.polls = self.polls.wrapping_add(1);
        if self.polls % SPINS_PER_YIELD == 0 {
            std::thread::yield_now();
        }
    }

    /// Fails when termination was requested or the wait passed its timeout.
    pub fn check(&self) -> Result<(), WaitError> {
        if self.shutdown.is_some_and(|s| s.requested()) {
            return Err(WaitError::Shutdown);
        }
        if self.since.elapsed() > self.timeout {
            return Err(WaitError::Timeout {
                what: self.what,
                after: self.timeout,
            });
        }
        Ok(())
    }
}

/// Why [`poll_until`] gave up.
#[derive(Debug, thiserror::Error)]
pub enum PollError {
    /// The condition did not hold in time.
    #[error("{what} did not happen within {after:?}")]
    Timeout {
        /// What was waited for.
        what: String,
        /// How long.
        after: Duration,
    },
    /// Termination was requested.
    #[error("termination requested while waiting for {what}")]
    Shutdown {
        /// What was waited for.
        what: String,
    },
    /// The check itself failed.
    #[error(transparent)]
    Failed(#[from] anyhow::Error),
}

/// Retries `ready` every `every` until it yields a value, `timeout` passes (then once more,
/// so a thing that became ready during the last sleep is seen) or termination is requested
/// on `shutdown`. `what` names the thing waited for in the error.
pub fn poll_until<T>(
    what: &str,
    timeout: Duration,
    every: Duration,
    shutdown: Option<&Shutdown>,
    mut ready: impl FnMut() -> anyhow::Result<Option<T>>,
) -> Result<T, PollError> {
    let started = Instant::now();
    loop {
        if let Some(v) = ready()? {
            return Ok(v);
        }
        if shutdown.is_some_and(|s| s.requested()) {
            return Err(PollError::Shutdown { what: what.into() });
        }
        if started.elapsed() > timeout {
            return Err(PollError::Timeout {
                what: what.into(),
                after: timeout,
            });
        }
        std::thread::sleep(every);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_wait_fails_after_its_timeout_naming_what_it_waited_for() {
        let mut w = FrameWait::new("the command", Duration::ZERO, 0);
        std::thread::sleep(Duration::from_millis(1));
        let e = w.pause(WaitStrategy::Hybrid, |_| Ok(false)).unwrap_err();
        assert!(
            matches!(
                e,
                WaitError::Timeout {
                    what: "the command",
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn an_event_pause_blocks_on_the_channel_with_a_bounded_slice() {
        let mut w = FrameWait::new("x", Duration::from_secs(10), 0);
        let mut asked = None;
        w.pause(WaitStrategy::Event, |slice| {
            asked = Some(slice);
            Ok(true)
        })
        .unwrap();
        assert_eq!(asked, Some(EVENT_SLICE));
    }

    #[test]
    fn hybrid_yields_its_polls_then_sleeps_and_spin_never_blocks() {
        let mut w = FrameWait::new("x", Duration::from_secs(10), 3);
        for _ in 0..5 {
            w.pause(WaitStrategy::Hybrid, |_| panic!("hybrid never blocks"))
                .unwrap();
        }
        assert_eq!(w.polls(), 5);
        let mut s = FrameWait::new("x", Duration::from_secs(10), 0);
        for _ in 0..10 {
            s.pause(WaitStrategy::Spin, |_| panic!("spin never blocks"))
                .unwrap();
        }
        assert_eq!(s.polls(), 10);
    }

    #[test]
    fn poll_until_returns_what_became_ready_and_names_what_never_did() {
        let mut n = 0;
        let got = poll_until(
            "three polls",
            Duration::from_secs(5),
            Duration::ZERO,
            None,
            || {
                n += 1;
                Ok((n == 3).then_some(n))
            },
        )
        .unwrap();
        assert_eq!(got, 3);
        let e = poll_until::<()>("never", Duration::ZERO, Duration::ZERO, None, || Ok(None))
            .unwrap_err();
        assert_eq!(e.to_string(), "never did not happen within 0ns");
    }
}
