//! A role's published configuration, offered for as long as the role runs. iceoryx2 hands a
//! late subscriber the service's history only when the publisher next updates its
//! connections, so a thread with its own node keeps doing that: a recorder that attaches to a
//! running loop receives the scenario within [`SLOW_PERIOD`] (within [`FAST_PERIOD`] during the
//! roles' start-up, when their peers compare configurations).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context, Result};
use cpsloop_common::frames::ConfigFrame;
use iceoryx2::port::update_connections::UpdateConnections;

use super::config_check::{config_service_name, open};
use crate::ipc::create_node;
use crate::ipc::token::RunToken;
use crate::RoleName;

/// Connection updates this often during the first [`FAST_FOR`] (peers comparing).
pub const FAST_PERIOD: Duration = Duration::from_millis(2);
/// How long the updates are [`FAST_PERIOD`] apart.
pub const FAST_FOR: Duration = Duration::from_secs(3);
/// Connection updates this often afterwards (a recorder attaching mid-run).
pub const SLOW_PERIOD: Duration = Duration::from_millis(100);

/// The offering thread; dropping it stops the thread (and removes the publisher).
pub struct ConfigOffer {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// Publishes `frame` on `role`'s configuration service of loop `loop_id` (on a node of the
/// role's name and `token`) and keeps offering it until the returned handle is dropped.
pub fn offer(
    loop_id: &str,
    role: RoleName,
    token: Option<&RunToken>,
    frame: ConfigFrame,
) -> Result<ConfigOffer> {
    let stop = Arc::new(AtomicBool::new(false));
    let (ready_tx, ready_rx) = mpsc::sync_channel::<Result<()>>(1);
    let (id, token, flag) = (loop_id.to_string(), token.cloned(), Arc::clone(&stop));
    let thread = std::thread::Builder::new()
        .name("config-offer".into())
        .spawn(move || {
            let setup = || -> Result<_> {
                let node = create_node(&id, role.name(), token.as_ref())?;
                let service = open(&node, &id, role)?;
                let publisher = service
                    .publisher_builder()
                    .create()
                    .with_context(|| format!("publisher on {}", config_service_name(&id, role)))?;
                publisher
                    .send_copy(frame)
                    .context("publishing the configuration")?;
                Ok((node, service, publisher))
            };
            let (_node, _service, publisher) = match setup() {
                Ok(ports) => {
                    let _ = ready_tx.send(Ok(()));
                    ports
                }
                Err(e) => {
                    let _ = ready_tx.send(Err(e));
                    return;
                }
            };
            let started = Instant::now();
            while !flag.load(Ordering::Acquire) {
                if let Err(e) = publisher.update_connections() {
                    tracing::debug!("offering the configuration: {e:?}");
                }
                let fast = started.elapsed() < FAST_FOR;
                std::thread::park_timeout(if fast { FAST_PERIOD } else { SLOW_PERIOD });
            }
        })
        .context("starting the configuration's thread")?;
    let handle = ConfigOffer {
        stop,
        thread: Some(thread),
    };
    ready_rx
        .recv()
        .map_err(|_| anyhow!("the configuration's thread ended before it published"))??;
    Ok(handle)
}

impl Drop for ConfigOffer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}
