//! `cpsloop attack set|status`: sends a profile (or a status query) to a running loop's
//! attacker, with the run's token, and reports its answer.

use std::time::{Duration, Instant};

use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use cpsloop_common::frames::{
    ProfileRequest, ProfileResponse, PROFILE_TEXT_BYTES, SWAP_AT_NEXT, SWAP_AT_STEP, SWAP_AT_TIME,
    SWAP_STATUS,
};
use cpsloop_common::naming::node_role;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::request_response::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;

use super::server::MAX_CLIENTS;
use super::{service_name, SwapAt};
use crate::ipc::qos::{require_exact, MAX_NODES};
use crate::ipc::roll_call::{nodes, NodeSeen};
use crate::ipc::token::{read_token_file, token_path, RunToken};
use crate::ipc::Ipc;
use crate::wait::{poll_until, PollError};

/// The attacker's answer.
#[derive(Debug, Clone, PartialEq)]
pub enum SwapReply {
    /// In force from `step` (t = `t`); `index` is its value in the trajectory's `profile` column.
    Accepted {
        /// The step from which it is in force.
        step: u64,
        /// Its time, t = step · dt.
        t: f64,
        /// Its value in the trajectory's `profile` column.
        index: u32,
        /// The profile's name.
        profile: String,
        /// The swap pending at the same step that this one replaced: (index, profile name).
        replaced: Option<(u32, String)>,
        /// The profile's windows that are already over at its step (they never act).
        warnings: Vec<String>,
    },
    /// Refused, with the attacker's reason.
    Refused(String),
}

/// Where a client finds the run's token: `file`, or the loop's token file.
pub fn load_token(loop_id: &str, file: Option<&Path>) -> Result<RunToken> {
    let path = file.map_or_else(|| token_path(loop_id), Path::to_path_buf);
    read_token_file(&path).with_context(|| {
        format!(
            "the run token of loop {loop_id:?} (written by its launcher, or by an attacker \
             started by hand); is the loop running?"
        )
    })
}

/// Sends `text` to the attacker of `loop_id` and waits for its answer at most `timeout`.
pub fn request_swap(
    loop_id: &str,
    token: &RunToken,
    text: &str,
    at: SwapAt,
    timeout: Duration,
) -> Result<SwapReply> {
    let (kind, step, t) = match at {
        SwapAt::Next => (SWAP_AT_NEXT, 0, 0.0),
        SwapAt::Step(k) => (SWAP_AT_STEP, k, 0.0),
        SwapAt::Time(t) => (SWAP_AT_TIME, 0, t),
    };
    let req = ProfileRequest::new(text, kind, step, t, token.to_bytes()).ok_or_else(|| {
        anyhow!(
            "the profile is {} bytes long: at most {PROFILE_TEXT_BYTES}",
            text.len()
        )
    })?;
    let r = exchange(loop_id, token, req, timeout)?;
    Ok(if r.accepted != 0 {
        // The message is the profile's name, then one line per window already over.
        let mut lines = r.message().lines().map(str::to_string);
        SwapReply::Accepted {
            step: r.step,
            t: r.t,
            index: r.index,
            profile: lines.next().unwrap_or_default(),
            warnings: lines.collect(),
            replaced: (r.replaced != 0).then(|| (r.replaced, r.replaced_name.as_str().to_string())),
        }
    } else {
        SwapReply::Refused(r.message().to_string())
    })
}

/// The profile in force and the pending swaps of loop `loop_id`, in words.
pub fn request_status(loop_id: &str, token: &RunToken, timeout: Duration) -> Result<String> {
    let req = ProfileRequest::new("", SWAP_STATUS, 0, 0.0, token.to_bytes())
        .context("an empty status request")?;
    let r = exchange(loop_id, token, req, timeout)?;
    if r.accepted == 0 {
        bail!("refused: {}", r.message());
    }
    Ok(r.message().to_string())
}

/// Sends one request to the loop's attacker, after checking that the server is it.
fn exchange(
    loop_id: &str,
    token: &RunToken,
    req: ProfileRequest,
    timeout: Duration,
) -> Result<ProfileResponse> {
    let node = client_node(loop_id)?;
    let name = service_name(loop_id);
    let sname = ServiceName::new(&name).with_context(|| format!("service name {name:?}"))?;
    // A loop whose token file exists may still be starting: wait for its attacker's server.
    let mut last_error = None;
    let service = poll_until(
        "the attacker's hot-swap server",
        timeout,
        Duration::from_millis(20),
        None,
        || match node
            .service_builder(&sname)
            .request_response::<ProfileRequest, ProfileResponse>()
            .open()
        {
            Ok(s) => {
                let mut served = false;
                s.dynamic_config().list_servers(|_| {
                    served = true;
                    CallbackProgression::Stop
                });
                Ok(served.then_some(s))
            }
            Err(e) => {
                last_error = Some(format!("{e:?}"));
                Ok(None)
            }
        },
    )
    .map_err(|e| match e {
        PollError::Failed(e) => e,
        _ => anyhow!(
            "no attacker serves loop {loop_id:?} ({name}) within {timeout:?}{}; is the loop \
             running?",
            last_error
                .as_ref()
                .map_or(String::new(), |e| format!(" ({e})"))
        ),
    })?;
    let c = service.static_config();
    require_exact(
        &name,
        &[
            ("max_servers", 1, c.max_servers()),
            ("max_clients", MAX_CLIENTS, c.max_clients()),
            ("max_nodes", MAX_NODES, c.max_nodes()),
        ],
    )?;
    check_server(loop_id, token, &service)?;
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
            return Ok(*resp.payload());
        }
        if started.elapsed() > timeout {
            bail!(
                "no answer from the attacker of loop {loop_id:?} within {timeout:?} \
                 (servers connected: {}); the loop may have ended, or the attacker is busy \
                 with other requests (it answers at most {} a second)",
                pending.number_of_server_connections(),
                super::server::RATE_PER_S
            );
        }
        std::thread::sleep(Duration::from_micros(200));
    }
}

/// The service's one server must be the loop's attacker: started by the launcher whose token
/// we hold, or by hand (no token in its name).
fn check_server(
    loop_id: &str,
    token: &RunToken,
    service: &PortFactory<Ipc, ProfileRequest, (), ProfileResponse, ()>,
) -> Result<()> {
    let mut servers = Vec::new();
    service.dynamic_config().list_servers(|s| {
        servers.push(s.node_id.value());
        CallbackProgression::Continue
    });
    let seen = nodes()?;
    for id in servers {
        let ok = match seen.get(&id) {
            Some(NodeSeen::Alive(n)) => node_role(loop_id, n).is_some_and(|(role, t)| {
                role == "attacker" && t.is_none_or(|t| t == token.as_str())
            }),
            _ => false,
        };
        if !ok {
            bail!(
                "the server of {} is not this loop's attacker ({:?}): refusing to send it \
                 anything",
                service_name(loop_id),
                seen.get(&id)
            );
        }
    }
    Ok(())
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
