//! Before step 0 the roles of a loop started by hand compare the scenarios they resolved
//! (a launcher's roles all load the one scenario file it wrote): each publishes its
//! scenario files ([`ScenarioFiles`]: the resolved scenario and its profiles' texts, with
//! their sha256) on `cpsloop/<id>/config/<role>`, kept as history for peers and recorders that
//! connect later ([`super::config_offer`]), and reads its two peers'. Roles started by hand
//! with different options (a controller for n = 3 against a plant with n = 2, another dt,
//! preset or profile text) refuse each other, naming every key and file that differs. A
//! launcher's plant publishes its files too, for recorders.

use std::time::Duration;

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::ConfigFrame;
use cpsloop_common::naming::loop_prefix;
use cpsloop_common::scenario::diff::diff;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;
use sha2::{Digest, Sha256};

use super::config_offer::{offer, ConfigOffer};
use crate::ipc::qos::{require_exact, MAX_NODES};
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::ipc::{Ipc, MAX_SUBSCRIBERS};
use crate::scenario_file::{ScenarioFiles, SCENARIO_FILE};
use crate::wait::{poll_until, PollError};
use crate::RoleName;

/// The configuration service of one role (a history of one frame).
pub type Factory = PortFactory<Ipc, ConfigFrame, ()>;

/// Service name of `role`'s configuration in loop `loop_id`.
pub fn config_service_name(loop_id: &str, role: RoleName) -> String {
    format!("{}config/{}", loop_prefix(Some(loop_id)), role.name())
}

/// Opens (or creates) the configuration service of `role` with its exact settings.
pub fn open(node: &Node<Ipc>, loop_id: &str, role: RoleName) -> Result<Factory> {
    let name = config_service_name(loop_id, role);
    let sname = ServiceName::new(&name).with_context(|| format!("service name {name:?}"))?;
    let service = node
        .service_builder(&sname)
        .publish_subscribe::<ConfigFrame>()
        .max_publishers(1)
        .max_subscribers(MAX_SUBSCRIBERS)
        .max_nodes(MAX_NODES)
        .history_size(1)
        .subscriber_max_buffer_size(1)
        .open_or_create()
        .with_context(|| format!("opening service {name}"))?;
    let c = service.static_config();
    require_exact(
        &name,
        &[
            ("max_publishers", 1, c.max_publishers()),
            ("max_subscribers", MAX_SUBSCRIBERS, c.max_subscribers()),
            ("max_nodes", MAX_NODES, c.max_nodes()),
            ("history_size", 1, c.history_size()),
            (
                "subscriber_max_buffer_size",
                1,
                c.subscriber_max_buffer_size(),
            ),
        ],
    )?;
    Ok(service)
}

/// The sha256 of a resolved scenario's text.
pub fn digest(text: &str) -> [u8; 32] {
    Sha256::digest(text.as_bytes()).into()
}

/// Why two roles' scenario files ([`ScenarioFiles::to_text`]) differ, in words: every key of
/// `scenario.toml` that does, and every profile file whose text does.
pub fn mismatch(peer: RoleName, theirs: &str, me: RoleName, ours: &str) -> String {
    let keys = match (
        ScenarioFiles::from_text(theirs),
        ScenarioFiles::from_text(ours),
    ) {
        (Ok(t), Ok(o)) => differences(&t, &o),
        _ => "(a scenario text does not parse)".into(),
    };
    format!(
        "the {} loaded another scenario than this {} ({keys}; {} vs {}): start every role \
         with the same scenario options",
        peer.name(),
        me.name(),
        peer.name(),
        me.name()
    )
}

/// The keys of `scenario.toml` and the profile files in which `t` and `o` differ.
fn differences(t: &ScenarioFiles, o: &ScenarioFiles) -> String {
    let parse = |f: &ScenarioFiles| toml::from_str::<toml::Value>(f.scenario().unwrap_or(""));
    let mut out: Vec<String> = match (parse(t), parse(o)) {
        (Ok(t), Ok(o)) => diff(&t, &o).iter().map(ToString::to_string).collect(),
        _ => vec!["(a scenario.toml does not parse)".into()],
    };
    let names: std::collections::BTreeSet<&String> = t.0.keys().chain(o.0.keys()).collect();
    for name in names.into_iter().filter(|n| *n != SCENARIO_FILE) {
        if t.0.get(name) != o.0.get(name) {
            out.push(format!("the text of profile file {name}"));
        }
    }
    out.join(", ")
}

/// This role's side of the exchange, held until the run ends (so that a peer or a recorder
/// that connects later still reads it).
pub struct ConfigExchange {
    _services: Vec<Factory>,
    _offer: ConfigOffer,
}

/// A peer's configuration subscriber, and whether its scenario was read and matched.
type Peer = (RoleName, Subscriber<Ipc, ConfigFrame, ()>, bool);

/// The configuration services of `me`'s two peers, each with a subscriber.
fn subscribe_peers(
    node: &Node<Ipc>,
    loop_id: &str,
    me: RoleName,
) -> Result<(Vec<Factory>, Vec<Peer>)> {
    let mut services = Vec::new();
    let mut peers = Vec::new();
    for peer in RoleName::ALL.into_iter().filter(|r| *r != me) {
        let s = open(node, loop_id, peer)?;
        let sub = s
            .subscriber_builder()
            .create()
            .with_context(|| format!("subscriber on {}", config_service_name(loop_id, peer)))?;
        services.push(s);
        peers.push((peer, sub, false));
    }
    Ok((services, peers))
}

/// The frame of `ours` (a role's scenario files as text).
fn frame_of(ours: &str) -> Result<ConfigFrame> {
    ConfigFrame::new(ours, digest(ours)).with_context(|| {
        format!(
            "the resolved scenario and its profiles are {} bytes long, above the {} a \
             configuration frame holds",
            ours.len(),
            cpsloop_common::frames::CONFIG_TEXT_BYTES
        )
    })
}

/// Publishes `ours` (the scenario files of role `me`, as text) and compares it with both
/// peers'.
pub fn exchange(
    node: &Node<Ipc>,
    who: (&str, RoleName, Option<&RunToken>),
    ours: &str,
    timeout: Duration,
    shutdown: &Shutdown,
) -> Result<ConfigExchange> {
    let (loop_id, me, token) = who;
    // Subscribe before publishing: a peer that reads our frame has seen our subscriber.
    let (services, mut peers) = subscribe_peers(node, loop_id, me)?;
    let offer = offer(loop_id, me, token, frame_of(ours)?)?;
    let mine = digest(ours);
    let mut compare = || -> Result<Option<()>> {
        for (peer, sub, seen) in peers.iter_mut().filter(|(_, _, s)| !s) {
            let Some(sample) = sub
                .receive()
                .with_context(|| format!("receiving the {} configuration", peer.name()))?
            else {
                continue;
            };
            if sample.digest != mine {
                bail!(mismatch(*peer, sample.text(), me, ours));
            }
            *seen = true;
        }
        Ok(peers.iter().all(|(_, _, seen)| *seen).then_some(()))
    };
    let compared = poll_until(
        "the peers' scenarios",
        timeout,
        Duration::from_millis(1),
        Some(shutdown),
        &mut compare,
    );
    match compared {
        Ok(()) => {}
        Err(PollError::Shutdown { .. }) => {
            bail!("termination requested while comparing scenarios with the peers")
        }
        Err(PollError::Timeout { .. }) => {
            let missing: Vec<&str> = peers
                .iter()
                .filter(|(_, _, s)| !s)
                .map(|(p, _, _)| p.name())
                .collect();
            bail!("no scenario from the {missing:?} within {timeout:?}");
        }
        Err(PollError::Failed(e)) => return Err(e),
    }
    Ok(ConfigExchange {
        _services: services,
        _offer: offer,
    })
}

/// What a role does with its configuration before step 0. Started by hand (no launcher
/// token) it may have been given other options than its peers: [`exchange`]. A launcher gives
/// its roles one scenario file, and a restarted role joins a loop already running: no
/// comparison, but the plant still offers its scenario files to recorders (`record --loop`).
pub fn compare_if_by_hand(
    node: &Node<Ipc>,
    args: &super::RoleArgs,
    me: RoleName,
    loaded: &crate::Loaded,
    token: Option<&RunToken>,
    shutdown: &Shutdown,
) -> Result<Option<ConfigExchange>> {
    let ours = ScenarioFiles::of(loaded)?.to_text()?;
    if token.is_some() {
        if me != RoleName::Plant {
            return Ok(None);
        }
        // The recorders' copy only: a loop runs without it (a recorder then says so).
        return match offer(&args.loop_id, me, token, frame_of(&ours)?) {
            Ok(offer) => Ok(Some(ConfigExchange {
                _services: Vec::new(),
                _offer: offer,
            })),
            Err(e) => {
                tracing::warn!("the scenario is not offered to recorders: {e:#}");
                Ok(None)
            }
        };
    }
    if args
        .transport
        .any_on_zenoh(&crate::transport::opts::DATA_CHANNELS)
    {
        // The exchange is iceoryx2's, which peers on other hosts do not share
        // (docs/zenoh.md).
        tracing::warn!(
            "over zenoh the roles' scenarios are not compared: give every role the same options"
        );
        return Ok(None);
    }
    exchange(
        node,
        (&args.loop_id, me, token),
        &ours,
        args.connect_timeout(),
        shutdown,
    )
    .map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mismatch_names_the_keys_and_the_roles() {
        let files = |scenario: &str, attack: &str| {
            let mut f = std::collections::BTreeMap::new();
            f.insert(SCENARIO_FILE.to_string(), scenario.to_string());
            f.insert("attack.toml".to_string(), attack.to_string());
            ScenarioFiles(f).to_text().unwrap()
        };
        let plant = files("steps = 10\n[plant]\norder = 2\n", "a");
        let ctrl = files("steps = 10\n[plant]\norder = 3\n", "b");
        let m = mismatch(RoleName::Controller, &ctrl, RoleName::Plant, &plant);
        assert!(
            m.contains(
                "the controller loaded another scenario than this plant (`plant.order` = 3 vs 2"
            ),
            "{m}"
        );
        assert!(m.contains("the text of profile file attack.toml;"), "{m}");
        assert_ne!(digest(&plant), digest(&ctrl));
    }
}
