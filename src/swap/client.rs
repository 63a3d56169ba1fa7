//! `cpsloop attack set`: sends a profile to a running loop's attacker and reports its answer.

use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use cpsloop_common::frames::{
    ProfileRequest, ProfileResponse, PROFILE_TEXT_BYTES, SWAP_AT_NEXT, SWAP_AT_STEP, SWAP_AT_TIME,
};
use iceoryx2::prelude::*;

use super::{service_name, SwapAt};
use crate::ipc::Ipc;

/// The attacker's answer.
#[derive(Debug, Clone, PartialEq)]
pub enum SwapReply {
    /// In force from `step` (t = `t`); `index` is its value in the trajectory's `profile` column.
    Accepted {
        step: u64,
        t: f64,
        index: u32,
        profile: String,
    },
    Refused(String),
}

/// Sends `text` to the attacker of `loop_id` and waits for its answer at most `timeout`.
pub fn request_swap(loop_id: &str, text: &str, at: SwapAt, timeout: Duration) -> Result<SwapReply> {
    let (kind, step, t) = match at {
        SwapAt::Next => (SWAP_AT_NEXT, 0, 0.0),
        SwapAt::Step(k) => (SWAP_AT_STEP, k, 0.0),
        SwapAt::Time(t) => (SWAP_AT_TIME, 0, t),
    };
    let req = ProfileRequest::new(text, kind, step, t).ok_or_else(|| {
        anyhow!(
            "the profile is {} bytes long: at most {PROFILE_TEXT_BYTES}",
            text.len()
        )
    })?;
    let node = client_node(loop_id)?;
    let name = service_name(loop_id);
    let sname = ServiceName::new(&name).with_context(|| format!("service name {name:?}"))?;
    let service = node
        .service_builder(&sname)
        .request_response::<ProfileRequest, ProfileResponse>()
        .open()
        .with_context(|| {
            format!("no attacker serves loop {loop_id:?} ({name}); is the loop running?")
        })?;
    let client = service
        .client_builder()
        .create()
        .with_context(|| format!("hot-swap client on {name}"))?;
    let pending = client
        .send_copy(req)
        .with_context(|| format!("sending the request on {name}"))?;
    let started = Instant::now();
    loop {
        if let Some(resp) = pending
            .receive()
            .with_context(|| format!("receiving the answer on {name}"))?
        {
            let r = resp.payload();
            return Ok(if r.accepted != 0 {
                SwapReply::Accepted {
                    step: r.step,
                    t: r.t,
                    index: r.index,
                    profile: r.message().to_string(),
                }
            } else {
                SwapReply::Refused(r.message().to_string())
            });
        }
        if started.elapsed() > timeout {
            bail!(
                "no answer from the attacker of loop {loop_id:?} within {timeout:?} \
                 (servers connected: {}); the loop may have ended",
                pending.number_of_server_connections()
            );
        }
        std::thread::sleep(Duration::from_micros(200));
    }
}

/// The client's node, named outside the loop's `cpsloop/<id>/` prefix: a launcher refuses a
/// loop id that has live nodes, and a client waiting for a loop must not block its start.
fn client_node(loop_id: &str) -> Result<Node<Ipc>> {
    let name = cpsloop_common::naming::swap_client_node_name(loop_id, std::process::id());
    let node_name = NodeName::new(&name).with_context(|| format!("node name {name:?}"))?;
    NodeBuilder::new()
        .name(&node_name)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .with_context(|| format!("creating iceoryx2 node {name:?}"))
}
