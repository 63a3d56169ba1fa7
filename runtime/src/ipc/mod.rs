//! iceoryx2 transport of one loop: services with their QoS, send/receive ports, wait
//! strategies, clock stamps, shutdown on SIGINT/SIGTERM, and cleanup of stale resources.

pub mod cleanup;
pub mod clock;
pub mod ports;
pub mod qos;
pub mod roll_call;
pub mod shutdown;
pub mod token;
pub mod wait;

pub use ports::{Rx, Tx, MAX_SUBSCRIBERS};
pub use wait::{WaitError, WaitStrategy, Waiter};

/// The iceoryx2 service flavour used everywhere (inter-process, shared memory).
pub type Ipc = iceoryx2::prelude::ipc::Service;

pub use cpsloop_common::naming::node_name;

/// Folder of a loop's lock and token files (iceoryx2's own default folder).
pub const RUN_DIR: &str = "/tmp/iceoryx2";

/// Creates this process's node with iceoryx2's own signal handling off (we install ours, see
/// [`shutdown`]). With the launcher's run token its name ends in `@<token>`, which is how its
/// peers tell it from other processes ([`roll_call`]).
pub fn create_node(
    loop_id: &str,
    role: &str,
    token: Option<&token::RunToken>,
) -> anyhow::Result<iceoryx2::prelude::Node<Ipc>> {
    use anyhow::Context;
    use iceoryx2::prelude::*;
    let name = node_name(loop_id, role, token.map(token::RunToken::as_str));
    let node_name = NodeName::new(&name).with_context(|| format!("node name {name:?}"))?;
    NodeBuilder::new()
        .name(&node_name)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .with_context(|| format!("creating iceoryx2 node {name:?}"))
}
