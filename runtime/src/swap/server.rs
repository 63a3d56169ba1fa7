//! The attacker's side of the hot-swap service, polled once per step between two steps.
//!
//! Nothing slow happens on the step path: a request's run token and timing are checked at
//! once, its profile is compiled in a thread of its own ([`Validator`]), and the swap is
//! scheduled at the first poll after the compilation finished. One request is validated at a
//! time, and at most [`RATE_PER_S`] requests a second are taken from the queue: a flood of
//! requests waits in iceoryx2's queue (or times out at its clients) instead of slowing the loop.

use std::time::Instant;

use anyhow::{Context, Result};
use cpsloop_common::frames::{
    NameBytes, ProfileRequest, ProfileResponse, SWAP_AT_NEXT, SWAP_AT_STEP, SWAP_AT_TIME,
    SWAP_STATUS,
};
use iceoryx2::active_request::ActiveRequest;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::request_response::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;

use super::log::{LoggedSwap, SwapLog};
use super::notices::SwapNotices;
use super::rate::RateLimit;
use super::validator::Validator;
use super::{service_name, SwapAt};
use crate::ipc::qos::{require_exact, MAX_NODES};
use crate::ipc::token::{token_path, RunToken, TokenFile};
use crate::ipc::Ipc;
use crate::role::{AttackerRole, SwapAccepted};
use crate::runner::SwapRequests;
use cpsloop_attacker::windows::windows_in_past;

type Factory = PortFactory<Ipc, ProfileRequest, (), ProfileResponse, ()>;
type Request = ActiveRequest<Ipc, ProfileRequest, (), ProfileResponse, ()>;

/// Clients one loop's swap service takes at once.
pub const MAX_CLIENTS: usize = 4;
/// Requests taken from the queue per second, at most (and at most this many at once).
pub const RATE_PER_S: f64 = 20.0;

/// Opens (or creates) the request-response service of a loop: one server, a few clients, and
/// exactly these settings (a service made by someone else with room for a second server is
/// refused).
pub fn open_service(node: &Node<Ipc>, loop_id: &str) -> Result<Factory> {
    let name = service_name(loop_id);
    let sname = ServiceName::new(&name).with_context(|| format!("service name {name:?}"))?;
    let service = node
        .service_builder(&sname)
        .request_response::<ProfileRequest, ProfileResponse>()
        .max_servers(1)
        .max_clients(MAX_CLIENTS)
        .max_nodes(MAX_NODES)
        .open_or_create()
        .with_context(|| format!("opening service {name}"))?;
    let c = service.static_config();
    require_exact(
        &name,
        &[
            ("max_servers", 1, c.max_servers()),
            ("max_clients", MAX_CLIENTS, c.max_clients()),
            ("max_nodes", MAX_NODES, c.max_nodes()),
        ],
    )?;
    Ok(service)
}

/// A request whose profile is being compiled.
struct Pending {
    request: Request,
    at: SwapAt,
    sender: u128,
    text: String,
}

/// The server port of the attacker.
pub struct SwapServer {
    service: Factory,
    server: Server<Ipc, ProfileRequest, (), ProfileResponse, ()>,
    token: RunToken,
    /// The token file of an attacker started by hand (a launcher writes its own).
    _token_file: Option<TokenFile>,
    validator: Validator,
    pending: Option<Pending>,
    rate: RateLimit,
    /// Where accepted swaps are logged for a restarted attacker.
    log: Option<SwapLog>,
    /// Where accepted swaps are announced to recorders (None: the service could not be made).
    notices: Option<SwapNotices>,
}

impl SwapServer {
    /// The swap server of loop `loop_id`. A request must carry `token` (the launcher's); an
    /// attacker started by hand makes one and writes it to the loop's token file, where
    /// `cpsloop attack set` finds it.
    pub fn new(
        node: &Node<Ipc>,
        loop_id: &str,
        token: Option<&RunToken>,
        log: Option<SwapLog>,
    ) -> Result<Self> {
        let service = open_service(node, loop_id)?;
        let server = service.server_builder().create().with_context(|| {
            format!(
                "hot-swap server on {} (another attacker serves this loop)",
                service_name(loop_id)
            )
        })?;
        let (token, token_file) = match token {
            Some(t) => (t.clone(), None),
            None => {
                let t = RunToken::generate()?;
                let file = TokenFile::write(&token_path(loop_id), &t)?;
                tracing::info!(path = %file.path().display(), "hot-swap token written");
                (t, Some(file))
            }
        };
        // The recorders' copy only: the loop runs without it.
        let notices = SwapNotices::new(node, loop_id)
            .inspect_err(|e| tracing::warn!("swaps are not announced to recorders: {e:#}"))
            .ok();
        Ok(Self {
            service,
            server,
            token,
            _token_file: token_file,
            validator: Validator::spawn()?,
            pending: None,
            rate: RateLimit::new(RATE_PER_S, RATE_PER_S),
            log,
            notices,
        })
    }

    /// The node of the client that sent `req`, by its client port (0 if it already left).
    fn sender_of(&self, req: &Request) -> u128 {
        let origin = req.origin();
        let mut node = 0;
        self.service.dynamic_config().list_clients(|c| {
            if c.client_id == origin {
                node = c.node_id.value();
                CallbackProgression::Stop
            } else {
                CallbackProgression::Continue
            }
        });
        node
    }

    /// Answers the request whose profile finished compiling, if one did.
    fn finish_pending(&mut self, role: &mut AttackerRole) -> Result<()> {
        let Some(compiled) = self.validator.try_result() else {
            return Ok(());
        };
        let Some(p) = self.pending.take() else {
            return Ok(());
        };
        let mut warnings = Vec::new();
        let answer = compiled.and_then(|(profile, spec)| {
            let a = role.schedule_swap(p.at, profile, p.sender)?;
            // Windows count seconds of the run: say which of them are over at the swap.
            warnings = windows_in_past(&spec, a.t)
                .iter()
                .map(ToString::to_string)
                .collect();
            Ok(a)
        });
        if let (Ok(a), Some(log)) = (&answer, self.log.as_mut()) {
            log.append(&LoggedSwap {
                index: a.index,
                step: a.step,
                sender: p.sender,
                text: p.text.clone(),
            })?;
        }
        if let (Ok(a), Some(n)) = (&answer, self.notices.as_ref()) {
            if let Err(e) = n.announce(a.index, a.step, &p.text) {
                tracing::warn!("swap {} not announced to recorders: {e:#}", a.index);
            }
        }
        for w in &warnings {
            tracing::warn!("hot-swapped profile: {w}");
        }
        let answer = answer.map(|mut a| {
            for w in warnings {
                a.profile.push('\n');
                a.profile.push_str(&w);
            }
            a
        });
        respond(p.request, answer, p.sender)
    }

    /// Takes one request from the queue, if the rate allows and none is being validated.
    fn take_request(&mut self, role: &AttackerRole) -> Result<()> {
        if self.pending.is_some() || !self.rate.try_take(Instant::now()) {
            return Ok(());
        }
        let Some(req) = self.server.receive().context("hot-swap receive")? else {
            self.rate.refund();
            return Ok(());
        };
        let sender = self.sender_of(&req);
        let r = req.payload();
        if !self.token.matches(&r.token) {
            tracing::warn!(sender = %format!("{sender:x}"), "hot-swap request without this run's token refused");
            return respond(
                req,
                Err(
                    "the request does not carry this run's token (see the README's \
                     \"Security model\")"
                        .into(),
                ),
                sender,
            );
        }
        if r.at_kind == SWAP_STATUS {
            let status = role.status();
            return req
                .send_copy(ProfileResponse::new(true, 0, 0.0, 0, &status))
                .context("hot-swap answer");
        }
        let parsed = parse(r).and_then(|(at, text)| {
            role.swap_step(at)?;
            Ok((at, text))
        });
        match parsed {
            Err(reason) => respond(req, Err(reason), sender),
            Ok((at, text)) => {
                self.validator
                    .submit(text.clone(), role.compile_context())?;
                self.pending = Some(Pending {
                    request: req,
                    at,
                    sender,
                    text,
                });
                Ok(())
            }
        }
    }
}

impl SwapRequests for SwapServer {
    /// Cheap when nothing happens (about 150 ns): call it after sensor frame k arrived and
    /// before it is processed, so that "next" means step k.
    fn poll(&mut self, role: &mut AttackerRole) -> Result<()> {
        if let Some(n) = self.notices.as_mut() {
            n.keep_offering();
        }
        self.finish_pending(role)?;
        self.take_request(role)
    }
}

/// When and what a request asks for.
fn parse(req: &ProfileRequest) -> Result<(SwapAt, String), String> {
    let text = req
        .text()
        .map_err(|e| format!("profile text is not UTF-8: {e}"))?;
    let at = match req.at_kind {
        SWAP_AT_NEXT => SwapAt::Next,
        SWAP_AT_STEP => SwapAt::Step(req.at_step),
        SWAP_AT_TIME => SwapAt::Time(req.at_t),
        k => return Err(format!("unknown request kind {k}")),
    };
    Ok((at, text.to_string()))
}

/// Sends the answer to `req` and logs it.
fn respond(req: Request, answer: Result<SwapAccepted, String>, sender: u128) -> Result<()> {
    let sender = format!("{sender:x}");
    let resp = match &answer {
        Ok(a) => {
            tracing::info!(
                step = a.step,
                profile = a.profile,
                index = a.index,
                sender,
                "hot swap accepted"
            );
            let mut r = ProfileResponse::new(true, a.step, a.t, a.index, &a.profile);
            if let Some((index, name)) = &a.replaced {
                r.replaced = *index;
                r.replaced_name = NameBytes::new(name);
            }
            r
        }
        Err(reason) => {
            tracing::warn!(reason, sender, "hot swap refused");
            ProfileResponse::new(false, 0, 0.0, 0, reason)
        }
    };
    req.send_copy(resp).context("hot-swap answer")
}
