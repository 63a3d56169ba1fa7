//! Waiting for something that can only be polled (the floors' transports other than the
//! project's own ports), with the runner's own pauses ([`cpsloop_runtime::wait`]): `event`
//! blocks in the transport's own wait (≤ 50 ms at a time), `spin` busy-polls, `hybrid` polls
//! with `yield_now`, then with 50 µs sleeps. Every wait has a timeout naming what it waited
//! for and returns early on a termination request.

use std::time::Duration;

use anyhow::Result;

use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::{WaitError, Waiter};
use cpsloop_runtime::wait::{poll_until, FrameWait};

/// Polls `try_once` until it yields a value. `block` (the `event` strategy) blocks until the
/// transport may have something, at most the slice it is given; without one, `event` sleeps
/// between polls.
pub fn wait_for<T>(
    waiter: &Waiter,
    timeout: Duration,
    what: &'static str,
    mut try_once: impl FnMut() -> Result<Option<T>>,
    mut block: Option<&mut dyn FnMut(Duration) -> Result<()>>,
) -> Result<T, WaitError> {
    let mut wait = FrameWait::new(what, timeout, waiter.yields).with_shutdown(&waiter.shutdown);
    loop {
        if let Some(v) = try_once()? {
            return Ok(v);
        }
        wait.pause(waiter.strategy, |slice| match block.as_mut() {
            Some(block) => block(slice).map(|()| true),
            None => Ok(false),
        })?;
    }
}

/// Retries `attempt` every millisecond until it succeeds (`Some`), `timeout` passes or a
/// termination is requested; `what` names the thing waited for in the error.
pub fn retry<T>(
    what: &str,
    timeout: Duration,
    shutdown: &Shutdown,
    attempt: impl FnMut() -> Result<Option<T>>,
) -> Result<T> {
    Ok(poll_until(
        what,
        timeout,
        Duration::from_millis(1),
        Some(shutdown),
        attempt,
    )?)
}
