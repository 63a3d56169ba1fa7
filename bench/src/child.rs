//! One floor process, `cpsloop bench-child` (spawned by the bench, never by hand): its options,
//! the roles and transports a floor has, and its body, which runs one role of a floor
//! ([`crate::floor`]) or of the payload sweep ([`crate::payload`]) and writes a small JSON
//! report when it ends.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result};
use cpsloop_common::naming::validate_loop_id;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::output::write_atomic;

use crate::report::ChildReport;
use crate::{floor, memory, payload};

/// The transport of a floor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    /// The project's iceoryx2 ports (the real loop's).
    Iceoryx2,
    /// Unix domain sockets: datagrams for the floors, a stream for the payload sweep.
    Uds,
}

impl Transport {
    /// The transport's name on the command line (`--transport`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Iceoryx2 => "iceoryx2",
            Self::Uds => "uds",
        }
    }
}

/// A role of a floor loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Sends the samples and measures the round trips.
    Plant,
    /// Forwards the samples and the commands.
    Attacker,
    /// Answers each sample with a command.
    Controller,
}

impl Role {
    /// The three roles.
    pub const ALL: [Role; 3] = [Role::Plant, Role::Attacker, Role::Controller];

    /// The loop's role of the same name.
    pub fn role_name(self) -> cpsloop_runtime::RoleName {
        match self {
            Self::Plant => cpsloop_runtime::RoleName::Plant,
            Self::Attacker => cpsloop_runtime::RoleName::Attacker,
            Self::Controller => cpsloop_runtime::RoleName::Controller,
        }
    }

    /// The role's name (`--role`, and its node's role).
    pub fn name(self) -> &'static str {
        self.role_name().name()
    }
}

/// Options of one floor process (`cpsloop bench-child`, spawned by the bench).
#[derive(Debug, Clone)]
pub struct BenchChildArgs {
    /// The floor's transport.
    pub transport: Transport,
    /// The role this process runs.
    pub role: Role,
    /// Loop id: names the floor's iceoryx2 services.
    pub loop_id: String,
    /// How the process waits for a frame.
    pub wait: WaitStrategy,
    /// Lockstep round trips.
    pub steps: u64,
    /// Longest wait for one frame, seconds.
    pub timeout: f64,
    /// Socket folder (uds).
    pub sockets: Option<PathBuf>,
    /// Where to write this process's report (JSON).
    pub report: PathBuf,
    /// Frames padded to this many bytes (the payload sweep).
    pub payload: Option<usize>,
    /// The CPU this process runs on (None: unpinned).
    pub cpu: Option<usize>,
}

/// Body of `cpsloop bench-child`: runs one floor role, then reports its peak RSS (and, for the
/// plant, the latency).
pub fn child(args: &BenchChildArgs) -> Result<()> {
    validate_loop_id(&args.loop_id)?;
    if let Some(cpu) = args.cpu {
        cpsloop_runtime::placement::pin_this_thread(cpu)
            .with_context(|| format!("--cpu {cpu}: pinning the floor's {}", args.role.name()))?;
    }
    let shutdown = Shutdown::install()?;
    let timeout = Duration::from_secs_f64(args.timeout.clamp(0.001, 3600.0));
    let sockets = args.sockets.as_deref();
    let outcome = match args.payload {
        Some(bytes) => payload::run_role(&payload::RoleSpec {
            transport: args.transport,
            role: args.role,
            loop_id: &args.loop_id,
            sockets,
            wait: args.wait,
            steps: args.steps,
            bytes,
            timeout,
            shutdown,
        })?,
        None => floor::run_role(
            args.transport,
            args.role,
            &args.loop_id,
            sockets,
            &floor::timing(args.wait, timeout),
            args.steps,
            &shutdown,
        )?,
    };
    let report = ChildReport {
        role: args.role.name().into(),
        vm_hwm_kib: memory::status_kib(None, "VmHWM")?,
        latency: outcome.as_ref().map(|o| o.latency),
        hops: outcome.as_ref().map(|o| o.hops),
        wall_s: outcome.as_ref().map(|o| o.wall_s),
    };
    let json = serde_json::to_string_pretty(&report).context("serialising the child report")?;
    write_atomic(&args.report, json.as_bytes())
}
