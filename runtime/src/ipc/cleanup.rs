//! Stale resources: nodes of a loop whose process died (SIGKILL) leave files in /dev/shm and
//! /tmp/iceoryx2; iceoryx2 reports them as dead and can remove them.

use anyhow::{Context, Result};
use cpsloop_common::naming::loop_prefix;
use iceoryx2::node::{DeadNodeView, NodeView};
use iceoryx2::prelude::*;

use super::Ipc;

/// The nodes of one loop (`cpsloop/<loop_id>/…`, every loop when `loop_id` is None).
struct LoopNodes {
    alive: Vec<String>,
    dead: Vec<(String, DeadNodeView<Ipc>)>,
}

fn loop_nodes(loop_id: Option<&str>) -> Result<LoopNodes> {
    let prefix = loop_prefix(loop_id);
    let mut nodes = LoopNodes {
        alive: Vec::new(),
        dead: Vec::new(),
    };
    Node::<Ipc>::list(Config::global_config(), |state| {
        match state {
            NodeState::Alive(view) => {
                if let Some(name) = view
                    .details()
                    .as_ref()
                    .map(|d| d.name().as_str().to_string())
                {
                    if name.starts_with(&prefix) {
                        nodes.alive.push(name);
                    }
                }
            }
            NodeState::Dead(view) => {
                let name = view
                    .details()
                    .as_ref()
                    .map(|d| d.name().as_str().to_string())
                    .unwrap_or_default();
                if name.starts_with(&prefix) {
                    nodes.dead.push((name, view));
                }
            }
            _ => {}
        }
        CallbackProgression::Continue
    })
    .context("listing iceoryx2 nodes")?;
    Ok(nodes)
}

/// Removes the resources of dead nodes of a loop (every cpsloop loop when `loop_id` is None).
/// Returns the names of the nodes cleaned.
pub fn remove_dead_nodes(loop_id: Option<&str>) -> Result<Vec<String>> {
    let mut removed = Vec::new();
    for (name, view) in loop_nodes(loop_id)?.dead {
        match view.try_remove_stale_resources() {
            Ok(()) => removed.push(name),
            Err(e) => tracing::warn!(node = %name, error = ?e, "could not remove stale resources"),
        }
    }
    Ok(removed)
}

/// Names of the live nodes of a loop.
pub fn alive_nodes(loop_id: &str) -> Result<Vec<String>> {
    Ok(loop_nodes(Some(loop_id))?.alive)
}

/// Names of the dead nodes of a loop (resources not yet removed).
pub fn dead_nodes(loop_id: &str) -> Result<Vec<String>> {
    Ok(loop_nodes(Some(loop_id))?
        .dead
        .into_iter()
        .map(|(n, _)| n)
        .collect())
}

/// Names of the services of a loop that exist now.
pub fn loop_services(loop_id: &str) -> Result<Vec<String>> {
    let prefix = loop_prefix(Some(loop_id));
    let mut names = Vec::new();
    Ipc::list(Config::global_config(), |s| {
        let name = s.static_details.name().as_str().to_string();
        if name.starts_with(&prefix) {
            names.push(name);
        }
        CallbackProgression::Continue
    })
    .context("listing iceoryx2 services")?;
    Ok(names)
}
