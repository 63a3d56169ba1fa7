//! Wait strategies for a frame on one channel. Every wait has a timeout that names what it was
//! waiting for, and returns early on a termination request.
//!
//! - `event`: the sender notifies an event service of the same name after each send; the
//!   receiver drains its queue, then blocks on the listener (≤ 50 ms at a time).
//! - `spin`: busy-poll the queue. With three processes on two cores it starves.
//! - `hybrid`: up to `yields` polls with `yield_now` between them (the CPU goes to whichever
//!   process has work; on two cores a busy poll is CPU the peer needs), then poll every 50 µs
//!   with a sleep (an idle role stops burning a core).
//!
//! The pauses themselves are [`crate::wait::FrameWait`]'s, the same as the runner's.

use std::fmt::Debug;
use std::time::Duration;

use anyhow::Context;

use iceoryx2::prelude::ZeroCopySend;

use super::ports::Rx;
use super::shutdown::Shutdown;
use crate::wait::FrameWait;

/// How a role waits for its next frame (`--wait`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WaitStrategy {
    /// Block on the channel's event service until the sender notifies.
    Event,
    /// Poll without pause (for a role with a CPU of its own).
    Spin,
    /// Poll, yielding the CPU between polls, then sleep between them.
    Hybrid,
}

impl WaitStrategy {
    /// The name in `--wait` (`event`, `spin`, `hybrid`).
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

/// Why a [`Waiter`] stopped waiting for a frame.
#[derive(Debug, thiserror::Error)]
pub enum WaitError {
    /// Termination was requested.
    #[error("termination requested")]
    Shutdown,
    /// Nothing arrived in time.
    #[error("nothing arrived on {what} for {after:?}")]
    Timeout {
        /// The channel waited on.
        what: &'static str,
        /// How long nothing arrived.
        after: Duration,
    },
    /// The transport failed.
    #[error(transparent)]
    Transport(#[from] anyhow::Error),
}

/// How this process waits.
#[derive(Clone)]
pub struct Waiter {
    /// The wait strategy.
    pub strategy: WaitStrategy,
    /// Yielding polls before sleeping ones (hybrid).
    pub yields: u32,
    /// Ends a wait when termination is requested.
    pub shutdown: Shutdown,
}

impl Waiter {
    /// A waiter with `strategy` and the default number of yielding polls.
    pub fn new(strategy: WaitStrategy, shutdown: Shutdown) -> Self {
        Self {
            strategy,
            yields: crate::wait::YIELDS,
            shutdown,
        }
    }

    /// The next frame on `rx`, waiting at most `timeout` ([`crate::wait::FrameWait`]).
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
        let mut wait = FrameWait::new(what, timeout, self.yields).with_shutdown(&self.shutdown);
        loop {
            if let Some(f) = rx.try_recv()? {
                return Ok(f);
            }
            wait.pause(self.strategy, |slice| match rx.listener.as_ref() {
                Some(listener) => listener
                    .timed_wait(|_| {}, slice)
                    .map(|_| true)
                    .with_context(|| format!("waiting on {what}")),
                None => Ok(false),
            })?;
        }
    }
}
