//! The attacker's announcements of accepted hot swaps (`cpsloop/<id>/config/swaps`), kept as
//! a history of the last [`NOTICE_HISTORY`] so that a recorder that attaches late
//! (`cpsloop record --loop`) still records the text of each profile swapped in. Published on
//! the attacker's step thread when a swap is accepted (a rare event; the step that accepts it
//! also answers the client), with the publisher's connections updated every
//! [`OFFER_EVERY`] polls so that a late subscriber receives the history.

use anyhow::{Context, Result};
use cpsloop_common::frames::SwapNotice;
use cpsloop_common::naming::loop_prefix;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;

use crate::ipc::qos::{require_exact, MAX_NODES};
use crate::ipc::{Ipc, MAX_SUBSCRIBERS};

/// Swaps a late subscriber receives (the most recent ones).
pub const NOTICE_HISTORY: usize = 16;
/// The attacker updates the notices' connections once every this many polls (steps).
pub const OFFER_EVERY: u32 = 64;

/// The notices' service of a loop.
pub type Factory = PortFactory<Ipc, SwapNotice, ()>;

/// The service name of loop `loop_id`'s swap notices.
pub fn notices_service_name(loop_id: &str) -> String {
    format!("{}config/swaps", loop_prefix(Some(loop_id)))
}

/// Opens (or creates) the notices' service with exactly its settings.
pub fn open(node: &Node<Ipc>, loop_id: &str) -> Result<Factory> {
    let name = notices_service_name(loop_id);
    let sname = ServiceName::new(&name).with_context(|| format!("service name {name:?}"))?;
    let service = node
        .service_builder(&sname)
        .publish_subscribe::<SwapNotice>()
        .max_publishers(1)
        .max_subscribers(MAX_SUBSCRIBERS)
        .max_nodes(MAX_NODES)
        .history_size(NOTICE_HISTORY)
        .subscriber_max_buffer_size(NOTICE_HISTORY)
        .open_or_create()
        .with_context(|| format!("opening service {name}"))?;
    let c = service.static_config();
    require_exact(
        &name,
        &[
            ("max_publishers", 1, c.max_publishers()),
            ("max_subscribers", MAX_SUBSCRIBERS, c.max_subscribers()),
            ("max_nodes", MAX_NODES, c.max_nodes()),
            ("history_size", NOTICE_HISTORY, c.history_size()),
            (
                "subscriber_max_buffer_size",
                NOTICE_HISTORY,
                c.subscriber_max_buffer_size(),
            ),
        ],
    )?;
    Ok(service)
}

/// The attacker's publisher of swap notices.
pub struct SwapNotices {
    _service: Factory,
    publisher: Publisher<Ipc, SwapNotice, ()>,
    polls: u32,
}

impl SwapNotices {
    /// The publisher of loop `loop_id`'s notices, on the attacker's `node`.
    pub fn new(node: &Node<Ipc>, loop_id: &str) -> Result<Self> {
        let service = open(node, loop_id)?;
        let publisher = service
            .publisher_builder()
            .create()
            .with_context(|| format!("publisher on {}", notices_service_name(loop_id)))?;
        Ok(Self {
            _service: service,
            publisher,
            polls: 0,
        })
    }

    /// Announces the swap to profile `text`, in force from `step` with index `index`.
    pub fn announce(&self, index: u32, step: u64, text: &str) -> Result<()> {
        // A request's text is at most as long as a notice holds.
        let Some(notice) = SwapNotice::new(index, step, text) else {
            return Ok(());
        };
        self.publisher
            .send_copy(notice)
            .context("announcing a swap")?;
        Ok(())
    }

    /// Once every [`OFFER_EVERY`] calls, hands the history to subscribers that connected
    /// since.
    pub fn keep_offering(&mut self) {
        self.polls = self.polls.wrapping_add(1);
        if self.polls % OFFER_EVERY == 0 {
            if let Err(e) = self.publisher.update_connections() {
                tracing::debug!("offering the swap notices: {e:?}");
            }
        }
    }
}
