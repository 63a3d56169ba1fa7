//! Waiting until every port of a role is connected before step 0, so no first sample is lost.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};

use crate::ipc::shutdown::Shutdown;

/// Polls `ready` every millisecond until it holds; fails after `timeout` naming `what`.
pub fn wait_until(
    what: &str,
    timeout: Duration,
    shutdown: &Shutdown,
    mut ready: impl FnMut() -> bool,
) -> Result<()> {
    let started = Instant::now();
    if !ready() {
        tracing::info!("waiting for {what} to connect (timeout {timeout:?})");
    }
    while !ready() {
        if shutdown.requested() {
            bail!("termination requested while waiting for {what}");
        }
        if started.elapsed() > timeout {
            bail!("{what} did not connect within {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    tracing::info!("{what}: connected");
    Ok(())
}
