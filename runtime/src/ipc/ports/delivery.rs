//! What a telemetry publisher does when its subscriber's queue is full, and which
//! subscribers it waits for (the launcher's).

use std::collections::HashSet;
use std::fmt::Debug;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::Result;
use cpsloop_common::naming::Channel;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use crate::ipc::shutdown::Shutdown;
use crate::ipc::Ipc;

/// What a telemetry publisher does when its subscriber's queue is full.
#[derive(Clone)]
pub enum Delivery {
    /// Drop the frame; the launcher reports the missing steps. Realtime: a stalled launcher
    /// must never hold up the plant's clock.
    Discard,
    /// Wait until the subscriber takes frames, at most `timeout` and only until shutdown is
    /// requested, then fail the send. Lockstep: every step is recorded or the run fails.
    Wait {
        /// How long to wait for room before the send fails.
        timeout: Duration,
        /// Ends the wait when termination is requested.
        shutdown: Shutdown,
    },
    /// Never wait: a frame the launcher's full queue cannot take fails the send with
    /// [`QueueFull`], and the sender keeps it to offer again after its next step
    /// ([`crate::transport::batch::BatchTx`]'s backlog). Realtime: a starved
    /// launcher neither holds up the plant's clock nor loses a row. Other subscribers (a
    /// recorder) are dropped to, as under [`Delivery::Wait`].
    Backlog,
    /// As [`Delivery::Wait`], for every subscriber: a replay of a recording
    /// (`replay FILE.mcap` without `--role`), which no loop waits on.
    WaitForAll {
        /// How long to wait for room before the send fails.
        timeout: Duration,
        /// Ends the wait when termination is requested.
        shutdown: Shutdown,
    },
}

/// Subscriber ports a [`Delivery::Wait`] publisher waits for: the launcher's. Any other
/// subscriber (a recorder, see docs/recording.md "Recording a running loop") is dropped to
/// when its queue is full, so a slow or stopped recorder never holds up the loop.
pub(super) type Waited = Arc<Mutex<HashSet<u128>>>;

/// The publisher's answer to a full subscriber queue under [`Delivery::Wait`]. iceoryx2 calls
/// it only while the queue is full, so a role whose launcher keeps up never runs it.
pub(super) fn wait_for_room(
    timeout: Duration,
    shutdown: Shutdown,
    waited: Option<Waited>,
) -> impl Fn(&BackpressureInfo) -> BackpressureAction + Send + 'static {
    move |info| {
        let launcher = waited.as_ref().is_none_or(|w| {
            w.lock()
                .map(|w| w.contains(&info.receiver_port_id))
                .unwrap_or(false)
        });
        if !launcher {
            BackpressureAction::DiscardData
        } else if shutdown.requested() || info.elapsed_time > timeout {
            BackpressureAction::DiscardDataAndFail
        } else {
            BackpressureAction::Retry
        }
    }
}

/// The answer of a [`Delivery::Backlog`] publisher to a full queue: the launcher's fails the
/// send at once (the frame is kept by the sender), any other subscriber's is dropped to.
pub(super) fn fail_at_once(
    waited: Waited,
) -> impl Fn(&BackpressureInfo) -> BackpressureAction + Send + 'static {
    move |info| {
        let launcher = waited
            .lock()
            .map(|w| w.contains(&info.receiver_port_id))
            .unwrap_or(false);
        if launcher {
            BackpressureAction::DiscardDataAndFail
        } else {
            BackpressureAction::DiscardData
        }
    }
}

/// A [`Delivery::Backlog`] send the launcher's full queue could not take (the frame was not
/// delivered to it; the sender keeps it).
#[derive(Debug, thiserror::Error)]
#[error("the launcher's {0:?} queue is full")]
pub struct QueueFull(pub Channel);

/// The subscriber ports of `service` whose node is a loop's launcher.
pub(super) fn launcher_subscribers<T: Debug + ZeroCopySend + Copy + 'static>(
    service: &PubSubFactory<Ipc, T, ()>,
) -> Result<HashSet<u128>> {
    let nodes = crate::ipc::roll_call::nodes()?;
    let mut out = HashSet::new();
    service.dynamic_config().list_subscribers(|s| {
        if let Some(crate::ipc::roll_call::NodeSeen::Alive(name)) = nodes.get(&s.node_id.value()) {
            if cpsloop_common::naming::is_launcher_node(name) {
                out.insert(s.subscriber_id.value());
            }
        }
        CallbackProgression::Continue
    });
    Ok(out)
}
