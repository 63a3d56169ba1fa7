//! Joining the loop before step 0: waiting until every port of a role is connected, so no
//! first sample is lost, then checking that every port on its services is this loop's.

use std::time::Duration;

use anyhow::{anyhow, Result};

use crate::ipc::roll_call::{self, Port};
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::wait::{poll_until, PollError};

/// Polls `ready` every millisecond until it holds; fails after `timeout` naming `what`
/// ([`poll_until`]).
pub fn wait_until(
    what: &str,
    timeout: Duration,
    shutdown: &Shutdown,
    mut ready: impl FnMut() -> bool,
) -> Result<()> {
    if !ready() {
        tracing::info!("waiting for {what} to connect (timeout {timeout:?})");
    }
    poll_until(
        what,
        timeout,
        Duration::from_millis(1),
        Some(shutdown),
        || Ok(ready().then_some(())),
    )
    .map_err(|e| match e {
        PollError::Timeout { .. } => anyhow!("{what} did not connect within {timeout:?}"),
        e => e.into(),
    })?;
    tracing::info!("{what}: connected");
    Ok(())
}

/// Waits until `ready` holds (see [`wait_until`]), then checks that every port on the role's
/// services (`ports`) belongs to this loop ([`roll_call`]).
pub fn join_loop(
    what: &str,
    timeout: Duration,
    shutdown: &Shutdown,
    loop_id: &str,
    token: Option<&RunToken>,
    ready: impl FnMut() -> bool,
    ports: impl FnOnce() -> Vec<Port>,
) -> Result<()> {
    tracing::info!(loop_id, "waiting for {what}");
    wait_until(what, timeout, shutdown, ready)?;
    roll_call::check(loop_id, token, &ports())
}
