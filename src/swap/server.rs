//! The attacker's side of the hot-swap service: polled once per step, between two steps.

use anyhow::{Context, Result};
use cpsloop_common::frames::{
    ProfileRequest, ProfileResponse, SWAP_AT_NEXT, SWAP_AT_STEP, SWAP_AT_TIME,
};
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::request_response::PortFactory;

use super::{service_name, SwapAt};
use crate::ipc::Ipc;
use crate::runtime::role::{AttackerRole, SwapAccepted};
use crate::runtime::runner::SwapRequests;

type Factory = PortFactory<Ipc, ProfileRequest, (), ProfileResponse, ()>;

/// Opens (or creates) the request-response service of a loop: one server, a few clients.
pub fn open_service(node: &Node<Ipc>, loop_id: &str) -> Result<Factory> {
    let name = service_name(loop_id);
    let sname = ServiceName::new(&name).with_context(|| format!("service name {name:?}"))?;
    node.service_builder(&sname)
        .request_response::<ProfileRequest, ProfileResponse>()
        .max_servers(1)
        .max_clients(4)
        .open_or_create()
        .with_context(|| format!("opening service {name}"))
}

/// The server port of the attacker.
pub struct SwapServer {
    _service: Factory,
    server: Server<Ipc, ProfileRequest, (), ProfileResponse, ()>,
}

impl SwapServer {
    pub fn new(node: &Node<Ipc>, loop_id: &str) -> Result<Self> {
        let service = open_service(node, loop_id)?;
        let server = service.server_builder().create().with_context(|| {
            format!(
                "hot-swap server on {} (another attacker serves this loop)",
                service_name(loop_id)
            )
        })?;
        Ok(Self {
            _service: service,
            server,
        })
    }

    /// Answers every queued request (non-blocking; about 150 ns when there is none). Call it
    /// after sensor frame k arrived and before it is processed: "next" then means step k.
    fn poll_requests(&self, role: &mut AttackerRole) -> Result<()> {
        while let Some(req) = self.server.receive().context("hot-swap receive")? {
            let answer = answer(role, req.payload());
            match &answer {
                Ok(a) => tracing::info!(step = a.step, profile = a.profile, "hot swap accepted"),
                Err(reason) => tracing::warn!(reason, "hot swap refused"),
            }
            let resp = match answer {
                Ok(a) => ProfileResponse::new(true, a.step, a.t, a.index, &a.profile),
                Err(reason) => ProfileResponse::new(false, 0, 0.0, 0, &reason),
            };
            req.send_copy(resp).context("hot-swap answer")?;
        }
        Ok(())
    }
}

impl SwapRequests for SwapServer {
    fn poll(&self, role: &mut AttackerRole) -> Result<()> {
        self.poll_requests(role)
    }
}

fn answer(role: &mut AttackerRole, req: &ProfileRequest) -> Result<SwapAccepted, String> {
    let text = req
        .text()
        .map_err(|e| format!("profile text is not UTF-8: {e}"))?;
    let at = match req.at_kind {
        SWAP_AT_NEXT => SwapAt::Next,
        SWAP_AT_STEP => SwapAt::Step(req.at_step),
        SWAP_AT_TIME => SwapAt::Time(req.at_t),
        k => return Err(format!("unknown request kind {k}")),
    };
    role.request_swap(text, at)
}
