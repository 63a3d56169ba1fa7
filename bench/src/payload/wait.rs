//! How a process of the payload sweep waits for a frame: the runtime's frame wait
//! ([`FrameWait`], the pauses of the runner's waits) around a transport that can only be
//! polled (the payload's iceoryx2 slices and Unix streams have no event source, so the sweep
//! refuses `event`). Every wait has a timeout naming what it waited for and ends early on a
//! termination request.

use std::time::Duration;

use anyhow::Result;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::{WaitError, WaitStrategy};
use cpsloop_runtime::wait::{FrameWait, YIELDS};

/// The wait strategy, timeout and shutdown of one process of the sweep.
#[derive(Clone)]
pub(crate) struct Pace {
    pub(crate) strategy: WaitStrategy,
    pub(crate) timeout: Duration,
    pub(crate) shutdown: Shutdown,
}

impl Pace {
    /// Polls `try_once` until it yields a value, pausing between polls by the strategy.
    pub(crate) fn wait_for<T>(
        &self,
        what: &'static str,
        mut try_once: impl FnMut() -> Result<Option<T>>,
    ) -> Result<T, WaitError> {
        let mut wait = FrameWait::new(what, self.timeout, YIELDS).with_shutdown(&self.shutdown);
        loop {
            if let Some(v) = try_once()? {
                return Ok(v);
            }
            wait.pause(self.strategy, |_| Ok(false))?;
        }
    }
}
