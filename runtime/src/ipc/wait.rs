//! Wait strategies for a frame on one channel. Every wait has a timeout that names what it was
//! waiting for, and returns early on a termination request.
//!
//! - `event`: the sender notifies an event service of the same name after each send; the
//!   receiver drains its queue, then blocks on the listener (≤ 50 ms at a time).
//! - `spin`: busy-poll the queue. With three processes on two cores it starves.
//! - `hybrid`: up to `yields` polls with `yield_now` between them (the CPU goes to whichever
//!   process has work; on two cores a busy poll is CPU the peer needs), then poll every 50 µs
//!   with a sleep (an idle role stops burning a core).

use std::fmt::Debug;
use std::time::{Duration, Instant};

use anyhow::Context;

use iceoryx2::prelude::ZeroCopySend;

use super::ports::Rx;
use super::shutdown::Shutdown;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WaitStrategy {
    Event,
    Spin,
    Hybrid,
}

impl WaitStrategy {
    pub fn name(self) -> &'static str {
        match self {
            Self::Event => "event",
            Self::Spin => "spin",
            Self::Hybrid => "hybrid",
        }
    }
    /// Whether senders must notify (event services exist).
    pub fn uses_events(self) -> bool {
        self == Self::Event
    }
}

#[derive(Debug, thiserror::Error)]
pub enum WaitError {
    #[error("termination requested")]
    Shutdown,
    #[error("nothing arrived on {what} for {after:?}")]
    Timeout { what: &'static str, after: Duration },
    #[error(transparent)]
    Transport(#[from] anyhow::Error),
}

/// How this process waits.
#[derive(Clone)]
pub struct Waiter {
    pub strategy: WaitStrategy,
    /// Yielding polls before sleeping ones (hybrid).
    pub yields: u32,
    pub shutdown: Shutdown,
}

const EVENT_SLICE: Duration = Duration::from_millis(50);

impl Waiter {
    pub fn new(strategy: WaitStrategy, shutdown: Shutdown) -> Self {
        Self {
            strategy,
            yields: 2000,
            shutdown,
        }
    }

    /// The next frame on `rx`, waiting at most `timeout`.
    pub fn recv<T: Debug + ZeroCopySend + Copy + 'static>(
        &self,
        rx: &Rx<T>,
        what: &'static str,
        timeout: Duration,
    ) -> Result<T, WaitError> {
        // Checked before every frame, not only when a wait gets long: a loop that never waits
        // (lockstep at full speed) still stops at once on SIGTERM.
        if self.shutdown.requested() {
            return Err(WaitError::Shutdown);
        }
        if let Some(f) = rx.try_recv()? {
            return Ok(f);
        }
        let started = Instant::now();
        let check = |started: Instant| -> Result<(), WaitError> {
            if self.shutdown.requested() {
                return Err(WaitError::Shutdown);
            }
            if started.elapsed() > timeout {
                return Err(WaitError::Timeout {
                    what,
                    after: timeout,
                });
            }
            Ok(())
        };
        match (self.strategy, rx.listener.as_ref()) {
            (WaitStrategy::Event, Some(listener)) => loop {
                let slice = EVENT_SLICE
                    .min(timeout.saturating_sub(started.elapsed()))
                    .max(Duration::from_micros(100));
                listener
                    .timed_wait(|_| {}, slice)
                    .with_context(|| format!("waiting on {what}"))?;
                if let Some(f) = rx.try_recv()? {
                    return Ok(f);
                }
                check(started)?;
            },
            (WaitStrategy::Spin, _) | (WaitStrategy::Event, None) => {
                let mut polls: u32 = 0;
                loop {
                    if let Some(f) = rx.try_recv()? {
                        return Ok(f);
                    }
                    std::hint::spin_loop();
                    polls = polls.wrapping_add(1);
                    if polls % 4096 == 0 {
                        check(started)?;
                    }
                }
            }
            (WaitStrategy::Hybrid, _) => {
                let mut polls: u32 = 0;
                loop {
                    if let Some(f) = rx.try_recv()? {
                        return Ok(f);
                    }
                    if polls < self.yields {
                        std::thread::yield_now();
                    } else {
                        std::thread::sleep(Duration::from_micros(50));
                    }
                    polls = polls.saturating_add(1);
                    if polls % 256 == 0 || polls > self.yields {
                        check(started)?;
                    }
                }
            }
        }
    }
}
