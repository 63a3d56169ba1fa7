//! Waiting for something that can only be polled, with the wait strategies of
//! `crate::ipc::wait` (the floors' transports other than the project's own ports use it):
//! `event` blocks in the transport's own wait (≤ 50 ms at a time), `spin` busy-polls,
//! `hybrid` polls with `yield_now`, then with 50 µs sleeps. Every wait has a timeout naming
//! what it waited for and returns early on a termination request.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};

use crate::ipc::shutdown::Shutdown;
use crate::ipc::{WaitError, WaitStrategy, Waiter};

/// Longest block (`event`) before the timeout and shutdown are checked.
pub const EVENT_SLICE: Duration = Duration::from_millis(50);

/// Polls `try_once` until it yields a value. `block` (the `event` strategy) blocks until the
/// transport may have something, at most the slice it is given; without one, `event` spins.
pub fn wait_for<T>(
    waiter: &Waiter,
    timeout: Duration,
    what: &'static str,
    mut try_once: impl FnMut() -> Result<Option<T>>,
    mut block: Option<&mut dyn FnMut(Duration) -> Result<()>>,
) -> Result<T, WaitError> {
    let started = Instant::now();
    let check = || -> Result<(), WaitError> {
        if waiter.shutdown.requested() {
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
    let mut polls: u32 = 0;
    loop {
        if let Some(v) = try_once()? {
            return Ok(v);
        }
        match (waiter.strategy, block.as_mut()) {
            (WaitStrategy::Event, Some(block)) => {
                block(EVENT_SLICE)?;
                check()?;
            }
            (WaitStrategy::Spin, _) | (WaitStrategy::Event, None) => {
                std::hint::spin_loop();
                polls = polls.wrapping_add(1);
                if polls % 4096 == 0 {
                    check()?;
                }
            }
            (WaitStrategy::Hybrid, _) => {
                if polls < waiter.yields {
                    std::thread::yield_now();
                } else {
                    std::thread::sleep(Duration::from_micros(50));
                }
                polls = polls.saturating_add(1);
                if polls % 256 == 0 || polls > waiter.yields {
                    check()?;
                }
            }
        }
    }
}

/// Retries `attempt` every millisecond until it succeeds (`Some`), `timeout` passes or a
/// termination is requested; `what` names the thing waited for in the error.
pub fn retry<T>(
    what: &str,
    timeout: Duration,
    shutdown: &Shutdown,
    mut attempt: impl FnMut() -> Result<Option<T>>,
) -> Result<T> {
    let started = Instant::now();
    loop {
        if let Some(v) = attempt()? {
            return Ok(v);
        }
        if shutdown.requested() {
            bail!("termination requested while waiting for {what}");
        }
        if started.elapsed() > timeout {
            bail!("{what} did not happen within {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}
