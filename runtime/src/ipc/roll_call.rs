//! Before step 0 a role checks who else is on its services: every publisher and subscriber
//! must belong to a live node of this loop, in the role the loop expects on that side of that
//! channel, and carry this run's token (see [`super::token`]). Anything else is a squatter,
//! and the role refuses to start, so a squatter never makes the plant take a step. A recorder
//! (`cpsloop record --loop`, node role `recorder`) is a member on the telemetry channels only,
//! with this run's token like the roles (docs/recording.md, "Recording a running loop").
//!
//! A publisher that joins later is refused by iceoryx2 itself (every channel has exactly one,
//! and ours is there before the check); a subscriber that joins later can read the loop's
//! frames, as any process of the same user can read its shared memory, but cannot drive it.

use std::collections::HashMap;

use anyhow::{Context, Result};
use cpsloop_common::naming::{node_role, service_name, Channel};
use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;

use super::token::RunToken;
use super::Ipc;

/// Which side of a channel a port is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PortKind {
    /// A publisher (the sending side).
    Publisher,
    /// A subscriber (the receiving side).
    Subscriber,
}

/// One port on a loop's service and the node it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Port {
    /// The channel of the service.
    pub channel: Channel,
    /// The side of the channel the port is on.
    pub kind: PortKind,
    /// The node's unique id.
    pub node: u128,
}

/// What is known of a node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NodeSeen {
    /// A node whose process is alive, by name.
    Alive(String),
    /// A node whose process is gone, by name.
    Dead(String),
    /// Its files belong to another user, or are inconsistent.
    Unreadable,
}

/// The nodes on this machine, by id.
pub fn nodes() -> Result<HashMap<u128, NodeSeen>> {
    let mut out = HashMap::new();
    Node::<Ipc>::list(Config::global_config(), |state| {
        let name = |d: &Option<iceoryx2::node::NodeDetails>| {
            d.as_ref()
                .map(|d| d.name().as_str().to_string())
                .unwrap_or_default()
        };
        let (id, seen) = match &state {
            NodeState::Alive(v) => (v.id().value(), NodeSeen::Alive(name(v.details()))),
            NodeState::Dead(v) => (v.id().value(), NodeSeen::Dead(name(v.details()))),
            NodeState::Inaccessible(id) | NodeState::Undefined(id) => {
                (id.value(), NodeSeen::Unreadable)
            }
        };
        out.insert(id, seen);
        CallbackProgression::Continue
    })
    .context("listing iceoryx2 nodes")?;
    Ok(out)
}

/// A port that does not belong to this loop.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "refusing to start: the {side} on {service} belongs to {who}, not to this loop's {expected}; \
     another process is on the loop's services (stop it, or choose another --loop)"
)]
pub struct Squatter {
    /// The side of the channel the port is on (`publisher`, `subscriber`).
    pub side: &'static str,
    /// The service it is on.
    pub service: String,
    /// Whom it belongs to, as far as is known.
    pub who: String,
    /// The roles the loop expects on that side.
    pub expected: String,
}

/// Checks `ports` of loop `loop_id` against the nodes `seen` (pure: see [`nodes`]).
pub fn check_ports(
    loop_id: &str,
    token: Option<&RunToken>,
    ports: &[Port],
    seen: &HashMap<u128, NodeSeen>,
) -> Result<(), Squatter> {
    for p in ports {
        let publisher = [p.channel.publisher_role()];
        let (side, allowed): (&str, &[&str]) = match p.kind {
            PortKind::Publisher => ("publisher", &publisher),
            PortKind::Subscriber => ("subscriber", p.channel.subscriber_roles()),
        };
        let squatter = |who: String| Squatter {
            side,
            service: service_name(loop_id, p.channel),
            who,
            expected: allowed.join(" or "),
        };
        let name = match seen.get(&p.node) {
            Some(NodeSeen::Alive(name)) => name,
            Some(NodeSeen::Dead(name)) => {
                return Err(squatter(format!("the dead node `{name}`")));
            }
            Some(NodeSeen::Unreadable) | None => {
                return Err(squatter(format!(
                    "node {:x}, which this user cannot see",
                    p.node
                )));
            }
        };
        let member = node_role(loop_id, name).is_some_and(|(role, their)| {
            allowed.contains(&role) && their == token.map(RunToken::as_str)
        });
        if !member {
            let what = match node_role(loop_id, name) {
                Some((_, their)) if their != token.map(RunToken::as_str) => {
                    "not started by this run's launcher (another run token)"
                }
                Some(_) => "in another role",
                None => "not of this loop",
            };
            return Err(squatter(format!("node `{name}` ({what})")));
        }
    }
    Ok(())
}

/// Checks every port on the services of `ports` against the nodes on this machine.
pub fn check(loop_id: &str, token: Option<&RunToken>, ports: &[Port]) -> Result<()> {
    check_ports(loop_id, token, ports, &nodes()?)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn token() -> RunToken {
        RunToken::parse(&"ab".repeat(16), "test").expect("token")
    }

    fn seen(names: &[(u128, &str)]) -> HashMap<u128, NodeSeen> {
        names
            .iter()
            .map(|(id, n)| (*id, NodeSeen::Alive(n.to_string())))
            .collect()
    }

    #[test]
    fn the_loops_own_nodes_pass() {
        let t = token();
        let plant = format!("cpsloop/v/plant@{}", t.as_str());
        let attacker = format!("cpsloop/v/attacker@{}", t.as_str());
        let nodes = seen(&[(1, &plant), (2, &attacker)]);
        let ports = [
            Port {
                channel: Channel::Actuator,
                kind: PortKind::Publisher,
                node: 2,
            },
            Port {
                channel: Channel::Actuator,
                kind: PortKind::Subscriber,
                node: 1,
            },
        ];
        assert_eq!(check_ports("v", Some(&t), &ports, &nodes), Ok(()));
    }

    #[test]
    fn squatters_are_named() {
        let t = token();
        let nodes = seen(&[
            (1, "rogue"),
            (2, "cpsloop/v/attacker"),
            (3, &format!("cpsloop/v/controller@{}", t.as_str())),
        ]);
        let publisher = |node| Port {
            channel: Channel::Actuator,
            kind: PortKind::Publisher,
            node,
        };
        let e = check_ports("v", Some(&t), &[publisher(1)], &nodes).unwrap_err();
        assert_eq!(e.service, "cpsloop/v/actuator");
        assert!(
            e.to_string().contains("node `rogue` (not of this loop)"),
            "{e}"
        );
        let e = check_ports("v", Some(&t), &[publisher(2)], &nodes).unwrap_err();
        assert!(e.to_string().contains("another run token"), "{e}");
        let e = check_ports("v", Some(&t), &[publisher(3)], &nodes).unwrap_err();
        assert!(e.to_string().contains("in another role"), "{e}");
        let e = check_ports("v", Some(&t), &[publisher(9)], &nodes).unwrap_err();
        assert!(e.to_string().contains("cannot see"), "{e}");
        // Started by hand (no token): names without a token are the loop's.
        assert_eq!(check_ports("v", None, &[publisher(2)], &nodes), Ok(()));
    }

    #[test]
    fn a_recorder_may_read_telemetry_with_the_runs_token_only() {
        let t = token();
        let nodes = seen(&[
            (1, &format!("cpsloop/v/recorder@{}", t.as_str())),
            (2, &format!("cpsloop/v/recorder@{}", "cd".repeat(16))),
            (3, "cpsloop/v/recorder"),
        ]);
        let subscriber = |channel, node| Port {
            channel,
            kind: PortKind::Subscriber,
            node,
        };
        let tel = Channel::TelemetryPlant;
        assert_eq!(
            check_ports("v", Some(&t), &[subscriber(tel, 1)], &nodes),
            Ok(())
        );
        for squatter in [2, 3] {
            let e = check_ports("v", Some(&t), &[subscriber(tel, squatter)], &nodes).unwrap_err();
            assert!(e.to_string().contains("another run token"), "{e}");
        }
        // Never on a data channel, where it would stand in for the peer a role waits for.
        let e = check_ports("v", Some(&t), &[subscriber(Channel::Actuator, 1)], &nodes);
        assert!(e.unwrap_err().to_string().contains("in another role"));
        // By hand: a recorder without a token, as the roles.
        assert_eq!(
            check_ports("v", None, &[subscriber(tel, 3)], &nodes),
            Ok(())
        );
    }
}
