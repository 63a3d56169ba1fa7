//! Role wiring from a table: each role declares its data ports (channel, direction, peer) in
//! [`ports_of`], and one start-up ([`Wiring`]) opens the role's node and channels, waits for
//! the peers the table names, holds the roll call and the configuration check, and brings the
//! ports' connections up to date before step 0. The role files only say which frame type each
//! port carries and what runner drives them.

use std::fmt::Debug;

use anyhow::{bail, Result};
use cpsloop_common::frames::TelemetryBatch;
use cpsloop_common::naming::Channel;
use iceoryx2::prelude::{Node, ZeroCopySend};

use super::config_check::{compare_if_by_hand, ConfigExchange};
use super::connect::{join_loop, wait_until};
use super::RoleArgs;
use crate::ipc::roll_call::Port;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::ipc::{create_node, Ipc, Tx};
use crate::runner::{drive, Step};
use crate::transport::data_ports::{DataPorts, DataRx, DataTx};
use crate::{Loaded, RoleName};

/// Which way a role's port faces on its channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    /// The role publishes; its peer subscribes (at least one subscriber connects it).
    Publish,
    /// The role subscribes; its peer publishes (exactly one publisher connects it).
    Subscribe,
}

/// One data port of a role: its channel, which way it faces, and the role at the other end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PortSpec {
    /// The data channel.
    pub channel: Channel,
    /// This role's side of it.
    pub dir: Dir,
    /// The role at the other end.
    pub peer: RoleName,
}

const fn publish(channel: Channel, peer: RoleName) -> PortSpec {
    PortSpec {
        channel,
        dir: Dir::Publish,
        peer,
    }
}

const fn subscribe(channel: Channel, peer: RoleName) -> PortSpec {
    PortSpec {
        channel,
        dir: Dir::Subscribe,
        peer,
    }
}

/// The plant: x to the attacker, u back from it.
const PLANT: [PortSpec; 2] = [
    publish(Channel::SensorTrue, RoleName::Attacker),
    subscribe(Channel::Actuator, RoleName::Attacker),
];

/// The controller: x̌ from the attacker, v to it.
const CONTROLLER: [PortSpec; 2] = [
    subscribe(Channel::SensorAttacked, RoleName::Attacker),
    publish(Channel::Command, RoleName::Attacker),
];

/// The attacker, in the loop path of both. The controller's side comes first: the plant
/// starts its clock once it sees the ports that face it, so those open only when the loop is
/// whole (else a realtime plant misses the deadlines of the controller's start-up).
const ATTACKER: [PortSpec; 4] = [
    publish(Channel::SensorAttacked, RoleName::Controller),
    subscribe(Channel::Command, RoleName::Controller),
    subscribe(Channel::SensorTrue, RoleName::Plant),
    publish(Channel::Actuator, RoleName::Plant),
];

/// The data ports of `role`, in the order they open.
pub fn ports_of(role: RoleName) -> &'static [PortSpec] {
    match role {
        RoleName::Plant => &PLANT,
        RoleName::Controller => &CONTROLLER,
        RoleName::Attacker => &ATTACKER,
    }
}

/// The channel `role` publishes its telemetry on (to the launcher and recorders).
pub fn telemetry_channel(role: RoleName) -> Channel {
    match role {
        RoleName::Plant => Channel::TelemetryPlant,
        RoleName::Controller => Channel::TelemetryController,
        RoleName::Attacker => Channel::TelemetryAttacker,
    }
}

/// An open port's connections, whatever frame type it carries.
pub trait Endpoint {
    /// Connected peers: subscribers of a sending end, publishers of a receiving end.
    fn peers(&self) -> usize;
    /// The ports on its service, for the roll call.
    fn ports(&self) -> Vec<Port>;
    /// Brings the port's connections up to date.
    fn update_connections(&self) -> Result<()>;
}

impl<T> Endpoint for DataTx<T> {
    fn peers(&self) -> usize {
        self.subscribers()
    }
    fn ports(&self) -> Vec<Port> {
        (**self).ports()
    }
    fn update_connections(&self) -> Result<()> {
        (**self).update_connections()
    }
}

impl<T> Endpoint for DataRx<T> {
    fn peers(&self) -> usize {
        self.publishers()
    }
    fn ports(&self) -> Vec<Port> {
        (**self).ports()
    }
    fn update_connections(&self) -> Result<()> {
        (**self).update_connections()
    }
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Endpoint for Tx<T> {
    fn peers(&self) -> usize {
        self.subscribers()
    }
    fn ports(&self) -> Vec<Port> {
        Tx::ports(self)
    }
    fn update_connections(&self) -> Result<()> {
        Tx::update_connections(self)
    }
}

impl PortSpec {
    /// True when `end`, this port opened, has its peer.
    fn connected(&self, end: &dyn Endpoint) -> bool {
        match self.dir {
            Dir::Publish => end.peers() >= 1,
            Dir::Subscribe => end.peers() == 1,
        }
    }

    /// The peer's end of the channel, as a person would look for it: "actuator publisher".
    fn peer_end(&self) -> String {
        let end = match self.dir {
            Dir::Publish => "subscriber",
            Dir::Subscribe => "publisher",
        };
        format!("{} {end}", self.channel.suffix())
    }
}

/// What a role waits for when its ports are `specs`: "the attacker (sensor/true subscriber,
/// actuator publisher)".
pub fn describe(specs: &[PortSpec]) -> String {
    let mut peers: Vec<&str> = Vec::new();
    for s in specs {
        if !peers.contains(&s.peer.name()) {
            peers.push(s.peer.name());
        }
    }
    let ends: Vec<String> = specs.iter().map(PortSpec::peer_end).collect();
    format!("the {} ({})", peers.join(" and the "), ends.join(", "))
}

/// One role's start-up: its scenario and node, then its channels from the table.
pub struct Wiring<'a> {
    role: RoleName,
    args: &'a RoleArgs,
    shutdown: &'a Shutdown,
    token: Option<&'a RunToken>,
    /// The role's scenario, as its command line loads it.
    pub loaded: Loaded,
    node: Node<Ipc>,
}

impl<'a> Wiring<'a> {
    /// Loads the role's scenario and creates its node (named for `token`'s run, if any).
    pub fn new(
        role: RoleName,
        args: &'a RoleArgs,
        shutdown: &'a Shutdown,
        token: Option<&'a RunToken>,
    ) -> Result<Self> {
        let loaded = args.scenario.load()?;
        let node = create_node(&args.loop_id, role.name(), token)?;
        Ok(Self {
            role,
            args,
            shutdown,
            token,
            loaded,
            node,
        })
    }

    /// The role's iceoryx2 node (the attacker's hot-swap server lives on it too).
    pub fn node(&self) -> &Node<Ipc> {
        &self.node
    }

    /// The role's data channels, on the transport each is configured for.
    pub fn data_ports(&self) -> Result<DataPorts<'_>> {
        let channels: Vec<Channel> = ports_of(self.role).iter().map(|s| s.channel).collect();
        DataPorts::new(
            &self.node,
            &self.args.loop_id,
            self.role.name(),
            self.args.wait.uses_events(),
            &self.args.transport,
            &channels,
        )
    }

    /// The role's telemetry publisher ([`telemetry_channel`]).
    pub fn telemetry<B: TelemetryBatch + Debug + ZeroCopySend + Copy + 'static>(
        &self,
    ) -> Result<Tx<B>> {
        Tx::<B>::telemetry(
            &self.node,
            &self.args.loop_id,
            telemetry_channel(self.role),
            self.args.telemetry_delivery(self.shutdown),
        )
    }

    /// Waits until the ports facing `peer` — `ends`, in the table's order — have it.
    pub fn wait_for(&self, data: &DataPorts, peer: RoleName, ends: &[&dyn Endpoint]) -> Result<()> {
        let specs: Vec<PortSpec> = ports_of(self.role)
            .iter()
            .filter(|s| s.peer == peer)
            .copied()
            .collect();
        check_arity(self.role, &specs, ends)?;
        wait_until(
            &describe(&specs),
            self.args.connect_timeout(),
            self.shutdown,
            || data.duplicate() || connected(&specs, ends),
        )
    }

    /// Joins the loop with every data port of the table (`ends`, in its order) and the
    /// telemetry port `telemetry`: waits for every peer (and for the launcher's telemetry
    /// subscriber when recording), holds the roll call, checks the network channels and, for
    /// a role started by hand, the scenario against its peers'; then brings every port's
    /// connections up to date. The returned exchange must live as long as the role runs.
    pub fn join(
        &self,
        data: &DataPorts,
        ends: &[&dyn Endpoint],
        telemetry: &dyn Endpoint,
    ) -> Result<Option<ConfigExchange>> {
        let specs = ports_of(self.role);
        check_arity(self.role, specs, ends)?;
        let record = self.args.record;
        join_loop(
            &describe(specs),
            self.args.connect_timeout(),
            self.shutdown,
            &self.args.loop_id,
            self.token,
            || data.duplicate() || (connected(specs, ends) && (!record || telemetry.peers() >= 1)),
            || {
                ends.iter()
                    .chain([&telemetry])
                    .flat_map(|e| e.ports())
                    .collect()
            },
        )?;
        data.check()?;
        let config = compare_if_by_hand(
            &self.node,
            self.args,
            self.role,
            &self.loaded,
            self.token,
            self.shutdown,
        )?;
        for end in ends.iter().chain([&telemetry]) {
            end.update_connections()?;
        }
        Ok(config)
    }

    /// Runs `runner` to the end on the role's step thread (SCHED_FIFO where realtime asks
    /// for it and it is allowed). A role whose launcher died exits right there
    /// ([`super::orphan`]).
    pub fn drive(&self, runner: &mut impl Step) -> Result<()> {
        let _sched = super::step_thread::enter(self.args)?;
        let done = drive(runner, &self.args.timing(), self.shutdown);
        super::orphan::exit_if_orphaned(&done);
        done
    }
}

/// True when every port of `specs` (opened as `ends`) has its peer.
fn connected(specs: &[PortSpec], ends: &[&dyn Endpoint]) -> bool {
    specs.iter().zip(ends).all(|(s, e)| s.connected(*e))
}

/// A role's code passing fewer or more ports than its table names is a bug of the role file.
fn check_arity(role: RoleName, specs: &[PortSpec], ends: &[&dyn Endpoint]) -> Result<()> {
    if specs.len() != ends.len() {
        bail!(
            "the {} role opened {} ports where its table names {}",
            role.name(),
            ends.len(),
            specs.len()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_agrees_with_the_channels_publishers_and_subscribers() {
        for role in [RoleName::Plant, RoleName::Attacker, RoleName::Controller] {
            for s in ports_of(role) {
                let (publisher, subscriber) = match s.dir {
                    Dir::Publish => (role, s.peer),
                    Dir::Subscribe => (s.peer, role),
                };
                assert_eq!(s.channel.publisher_role(), publisher.name(), "{s:?}");
                assert!(
                    s.channel.subscriber_roles().contains(&subscriber.name()),
                    "{s:?}"
                );
            }
        }
        // Every data channel has both of its ends in the table, once each.
        let all: Vec<_> = [RoleName::Plant, RoleName::Attacker, RoleName::Controller]
            .iter()
            .flat_map(|r| ports_of(*r))
            .collect();
        for c in &Channel::ALL[..4] {
            let ends: Vec<_> = all
                .iter()
                .filter(|s| s.channel == *c)
                .map(|s| s.dir)
                .collect();
            assert_eq!(ends.len(), 2, "{c:?}");
            assert!(
                ends.contains(&Dir::Publish) && ends.contains(&Dir::Subscribe),
                "{c:?}"
            );
        }
    }

    #[test]
    fn waits_are_described_by_the_peers_end() {
        assert_eq!(
            describe(ports_of(RoleName::Plant)),
            "the attacker (sensor/true subscriber, actuator publisher)"
        );
        assert_eq!(
            describe(ports_of(RoleName::Attacker)),
            "the controller and the plant (sensor/attacked subscriber, command publisher, \
             sensor/true publisher, actuator subscriber)"
        );
    }
}
