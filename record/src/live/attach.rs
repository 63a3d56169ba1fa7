//! Attaching a recorder to a running loop (the process side of [`super`]): waiting until the
//! loop has a node, choosing the run token ([`super::membership`]), creating the `recorder`
//! node and its three telemetry subscribers, and reading the scenario the roles published.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use cpsloop_common::frames::{
    AttackerTelemetryBatch, ControllerTelemetryBatch, PlantTelemetryBatch,
};
use cpsloop_common::frames::{ConfigFrame, SwapNotice};
use cpsloop_common::naming::{Channel, RECORDER_ROLE};
use cpsloop_runtime::ipc::roll_call::{nodes, NodeSeen};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::token::{read_token_file, RunToken};
use cpsloop_runtime::ipc::{create_node, Ipc, Rx, MAX_SUBSCRIBERS};
use cpsloop_runtime::proc::config_check;
use cpsloop_runtime::swap::notices;
use cpsloop_runtime::wait::{poll_until, PollError};
use cpsloop_runtime::RoleName;
use iceoryx2::port::subscriber::{Subscriber, SubscriberCreateError};
use iceoryx2::prelude::Node;

use super::membership::{join_token, JoinError};

/// Where the recorder's run token comes from.
pub enum TokenSource {
    /// The loop's token file (`record --loop`): used when the loop's nodes carry a token.
    File(PathBuf),
    /// The token of the role process the recorder runs in (None: started by hand).
    Given(Option<RunToken>),
}

/// A recorder's ports on a loop.
pub struct Attached {
    /// The loop recorded.
    pub loop_id: String,
    /// The scenario files the loop's plant published, as text (read by `record --loop`).
    pub scenario: Option<String>,
    /// Subscriber of the plant's telemetry.
    pub plant: Rx<PlantTelemetryBatch>,
    /// Subscriber of the attacker's telemetry.
    pub attacker: Rx<AttackerTelemetryBatch>,
    /// Subscriber of the controller's telemetry.
    pub controller: Rx<ControllerTelemetryBatch>,
    /// The attacker's announcements of accepted swaps (`record --loop` only; None when the
    /// service has no room for another subscriber).
    pub swaps: Option<SwapNoticeRx>,
    /// The texts of the swaps announced so far, by profile index (shared with the recording's
    /// writer, which looks them up).
    pub announced: Announced,
    /// The recorder's node, which the subscribers live on (kept for as long as they are used).
    pub node: Node<Ipc>,
}

/// Profile texts by index, as the attacker announced them.
pub type Announced = std::sync::Arc<std::sync::Mutex<std::collections::BTreeMap<u32, String>>>;

/// A subscriber on the attacker's swap notices, with its service.
pub struct SwapNoticeRx {
    _service: notices::Factory,
    sub: Subscriber<Ipc, SwapNotice, ()>,
}

/// The subscriber on loop `loop_id`'s swap notices (None, with a warning, when it cannot be
/// made: the recording then lacks the texts of swapped-in profiles, not the swaps).
fn subscribe_notices(node: &Node<Ipc>, loop_id: &str) -> Option<SwapNoticeRx> {
    let made = notices::open(node, loop_id).and_then(|service| {
        let sub = service
            .subscriber_builder()
            .create()
            .context("subscriber on the swap notices")?;
        Ok(SwapNoticeRx {
            _service: service,
            sub,
        })
    });
    made.inspect_err(|e| {
        tracing::warn!("the texts of profiles swapped in are not recorded: {e:#}");
    })
    .ok()
}

/// The names of the live nodes on this machine.
fn alive_names() -> Result<Vec<String>> {
    Ok(nodes()?
        .into_values()
        .filter_map(|n| match n {
            NodeSeen::Alive(name) => Some(name),
            _ => None,
        })
        .collect())
}

/// Waits (at most `timeout`) until loop `loop_id` has a node, then the token to join it with.
fn wait_for_loop(
    loop_id: &str,
    path: &std::path::Path,
    timeout: Duration,
    shutdown: &Shutdown,
) -> Result<Option<RunToken>> {
    let mut said = false;
    let what = format!("a process of loop `{loop_id}`");
    poll_until(
        &what,
        timeout,
        Duration::from_millis(5),
        Some(shutdown),
        || {
            let file = read_token_file(path).map_err(|e| format!("{e:#}"));
            match join_token(loop_id, &alive_names()?, file) {
                Ok(token) => Ok(Some(token)),
                Err(JoinError::NoLoop(_)) => {
                    if !said {
                        tracing::info!(loop_id, "waiting for the loop's processes");
                        said = true;
                    }
                    Ok(None)
                }
                Err(e) => Err(e.into()),
            }
        },
    )
    .map_err(|e| match e {
        PollError::Timeout { after, .. } => {
            anyhow!("no process of loop `{loop_id}` appeared within {after:?}")
        }
        PollError::Shutdown { .. } => {
            anyhow!("termination requested while waiting for loop `{loop_id}`")
        }
        PollError::Failed(e) => e,
    })
}

/// Attaches to loop `loop_id` as a `recorder` node (waiting at most `timeout` for the loop).
pub fn attach(
    loop_id: &str,
    source: TokenSource,
    timeout: Duration,
    shutdown: &Shutdown,
) -> Result<Attached> {
    cpsloop_common::naming::validate_loop_id(loop_id)?;
    let (token, read_scenario) = match source {
        TokenSource::File(path) => (wait_for_loop(loop_id, &path, timeout, shutdown)?, true),
        TokenSource::Given(t) => (t, false),
    };
    let node = create_node(loop_id, RECORDER_ROLE, token.as_ref())?;
    // Subscribed first, so that the plant's configuration exchange before step 0 offers it.
    // (Only `record --loop`: the service allows few subscribers, and a role knows its own.)
    let config = if read_scenario {
        Some(config_check::open(&node, loop_id, RoleName::Plant)?)
    } else {
        None
    };
    let ((plant, attacker, controller), config_sub) =
        open_subscribers(&node, loop_id, config.as_ref(), timeout, shutdown)?;
    let swaps = read_scenario
        .then(|| subscribe_notices(&node, loop_id))
        .flatten();
    let mut att = Attached {
        loop_id: loop_id.into(),
        scenario: None,
        plant,
        attacker,
        controller,
        swaps,
        announced: Announced::default(),
        node,
    };
    if let Some(sub) = &config_sub {
        att.scenario = published_scenario(sub, SCENARIO_WAIT)?;
    }
    Ok(att)
}

/// The recorder's telemetry subscribers on loop `loop_id` (and, first, its subscriber on the
/// plant's configuration `config` when given), retried while the loop's processes create the
/// services or another recorder leaves its slot (at least [`RETRY_OPEN`]).
fn open_subscribers(
    node: &Node<Ipc>,
    loop_id: &str,
    config: Option<&config_check::Factory>,
    timeout: Duration,
    shutdown: &Shutdown,
) -> Result<(Subscribers, Option<ConfigSubscriber>)> {
    let mut config_sub = None;
    let retry_for = timeout.max(RETRY_OPEN);
    let mut said_full = false;
    let mut last_error = None;
    // The loop's processes may be creating the services right now, or another recorder may
    // leave its subscriber slot: retried until `retry_for`.
    let subscribed = poll_until(
        "the loop's telemetry subscribers",
        retry_for,
        Duration::from_millis(10),
        Some(shutdown),
        || {
            // The configuration first (see above), then the telemetry.
            let subscribed = match (config, &config_sub) {
                (Some(c), None) => c
                    .subscriber_builder()
                    .create()
                    .context("subscriber on the plant's configuration")
                    .map(|s| config_sub = Some(s)),
                _ => Ok(()),
            }
            .and_then(|()| subscribe(node, loop_id));
            match subscribed {
                Ok(subs) => Ok(Some(subs)),
                Err(e) => {
                    if is_full(&e) && !said_full {
                        said_full = true;
                        tracing::warn!(
                            loop_id,
                            "{}; waiting up to {retry_for:?} (--timeout) for one to leave",
                            full_message(loop_id)
                        );
                    }
                    tracing::debug!("retrying the telemetry subscribers: {e:#}");
                    last_error = Some(e);
                    Ok(None)
                }
            }
        },
    );
    match subscribed {
        Ok(subs) => Ok((subs, config_sub)),
        Err(PollError::Failed(e)) => Err(e),
        Err(gave_up) => {
            let e = last_error.unwrap_or_else(|| anyhow!("{gave_up}"));
            if is_full(&e) {
                return Err(e.context(format!(
                    "{}: stop one of them (a `cpsloop record --loop {loop_id}` or a role's \
                     --record) and try again",
                    full_message(loop_id)
                )));
            }
            Err(e)
        }
    }
}

/// Whether `e` says a channel has all the subscribers it allows.
fn is_full(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        matches!(
            c.downcast_ref::<SubscriberCreateError>(),
            Some(SubscriberCreateError::ExceedsMaxSupportedSubscribers)
        )
    })
}

fn full_message(loop_id: &str) -> String {
    format!(
        "a channel of loop {loop_id} has all the {MAX_SUBSCRIBERS} subscribers it allows (the \
         launcher's or the roles', and other recorders')"
    )
}

/// Least time a recorder retries opening services that another process is creating.
const RETRY_OPEN: Duration = Duration::from_secs(2);

/// A subscriber on the plant's published configuration.
type ConfigSubscriber = Subscriber<Ipc, ConfigFrame, ()>;

type Subscribers = (
    Rx<PlantTelemetryBatch>,
    Rx<AttackerTelemetryBatch>,
    Rx<ControllerTelemetryBatch>,
);

fn subscribe(node: &Node<Ipc>, loop_id: &str) -> Result<Subscribers> {
    Ok((
        Rx::new(node, loop_id, Channel::TelemetryPlant, false)?,
        Rx::new(node, loop_id, Channel::TelemetryAttacker, false)?,
        Rx::new(node, loop_id, Channel::TelemetryController, false)?,
    ))
}

/// How long `record --loop` waits for the plant's published scenario files (a running plant
/// offers them at least every 100 ms).
pub const SCENARIO_WAIT: Duration = Duration::from_millis(500);

/// The scenario files the loop's plant publishes (as text), if they arrive within `wait`
/// (None: a plant of a cpsloop that did not publish them).
fn published_scenario(sub: &ConfigSubscriber, wait: Duration) -> Result<Option<String>> {
    let polled = poll_until(
        "the plant's scenario",
        wait,
        Duration::from_millis(2),
        None,
        || {
            Ok(sub
                .receive()
                .context("receiving the plant's configuration")?
                .map(|s| Some(s.text().to_string())))
        },
    );
    match polled {
        Ok(text) => Ok(text),
        Err(PollError::Failed(e)) => Err(e),
        Err(_) => Ok(None),
    }
}

impl Attached {
    /// Whether a process of the loop other than a recorder is alive (a role killed without
    /// deregistering its ports leaves them in the services' configuration).
    pub fn loop_alive(&self) -> Result<bool> {
        Ok(alive_names()?.iter().any(|n| {
            cpsloop_common::naming::node_role(&self.loop_id, n)
                .is_some_and(|(role, _)| role != RECORDER_ROLE)
        }))
    }

    /// Moves the swap notices that arrived into [`Attached::announced`] (call it before the
    /// telemetry is drained: the attacker announces a swap before it takes effect).
    pub fn drain_swaps(&self) -> Result<()> {
        let Some(rx) = &self.swaps else {
            return Ok(());
        };
        while let Some(n) = rx.sub.receive().context("receiving a swap notice")? {
            match n.text() {
                Ok(text) => {
                    let mut map = self.announced.lock().unwrap_or_else(|e| e.into_inner());
                    map.insert(n.index, text.to_string());
                }
                Err(_) => tracing::warn!(index = n.index, "a swap notice that is not UTF-8"),
            }
        }
        Ok(())
    }

    /// How many telemetry publishers are connected (3 while the loop's roles run).
    pub fn publishers(&self) -> usize {
        self.plant.publishers() + self.attacker.publishers() + self.controller.publishers()
    }
}
