//! The role processes (`cpsloop plant|attacker|controller`): thin wrappers that own iceoryx2
//! ports around the same role adapters the in-process sim uses.

pub mod attacker;
pub mod config_check;
pub mod config_offer;
pub mod connect;
pub mod controller;
mod orphan;
pub mod plant;
pub mod step_thread;
pub mod wiring;

use std::time::Duration;

use anyhow::{Context, Result};

use cpsloop_common::frames::TELEMETRY_BATCH;

use crate::ipc::ports::Delivery;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::ipc::WaitStrategy;
use crate::load::ScenarioOpts;
use crate::placement::{pin_process, placement_here, PinSpec, Process};
use crate::transport::batch::BatchTx;
use crate::{RoleName, DEFAULT_TIMEOUT_S};

pub use crate::Mode;

/// Environment variable through which the launcher tells the roles it starts its pid.
pub const LAUNCHER_PID_ENV: &str = "CPSLOOP_LAUNCHER_PID";

/// The pid of the launcher that started this role (None when started by hand).
pub fn launcher_pid() -> Result<Option<rustix::process::Pid>> {
    let Some(raw) = std::env::var_os(LAUNCHER_PID_ENV) else {
        return Ok(None);
    };
    let text = raw.to_string_lossy();
    let pid = text
        .parse::<i32>()
        .ok()
        .and_then(rustix::process::Pid::from_raw)
        .with_context(|| format!("{LAUNCHER_PID_ENV}={text:?}: not a process id"))?;
    Ok(Some(pid))
}

/// Wait strategy used in lockstep when none is given (measured fastest that does not starve
/// on 2 cores).
pub const DEFAULT_WAIT: WaitStrategy = WaitStrategy::Hybrid;

/// Wait strategy of a realtime loop when none is given: frame waits block on the channel's
/// futex and the plant sleeps to its sample deadline (no busy-wait; docs/PERFORMANCE.md,
/// "Realtime").
pub const DEFAULT_REALTIME_WAIT: WaitStrategy = WaitStrategy::Event;

/// The wait strategy of a loop in `mode` when the user named none.
pub fn default_wait(mode: Mode) -> WaitStrategy {
    match mode {
        Mode::Lockstep => DEFAULT_WAIT,
        Mode::Realtime => DEFAULT_REALTIME_WAIT,
    }
}

/// Shortest wait for the peers before step 0 ([`RoleArgs::connect_timeout`]).
pub const CONNECT_TIMEOUT_MIN: Duration = Duration::from_secs(5);

/// Options of one role process.
#[derive(Debug, Clone)]
pub struct RoleArgs {
    /// The scenario, as the command line chose it.
    pub scenario: ScenarioOpts,
    /// Loop id: names the loop's iceoryx2 services (cpsloop/<ID>/...).
    pub loop_id: String,
    /// Lockstep or realtime.
    pub mode: Mode,
    /// How the role's frame waits wait.
    pub wait: WaitStrategy,
    /// Publish telemetry and wait for its subscriber (the launcher) before step 0.
    pub record: bool,
    /// Longest wait for any one frame or connection, in seconds.
    pub timeout: f64,
    /// Attacker: log accepted hot swaps to FILE, and put back the swaps already in it (a
    /// restarted attacker resumes the profile in force and the pending swaps).
    pub swap_log: Option<std::path::PathBuf>,
    /// Where the role runs (`auto`: its CPU of the best placement for this machine).
    pub pin: PinSpec,
    /// Telemetry frames per send (None: [`RoleArgs::telemetry_batch`]'s default).
    pub telemetry_batch: Option<usize>,
    /// The transport of each data channel (iceoryx2 unless asked).
    pub transport: crate::transport::opts::TransportOpts,
    /// Realtime: the step thread's SCHED_FIFO priority (`--rt-priority`; None: FIFO where
    /// allowed, see [`crate::rt::sched`]). Lockstep roles stay SCHED_OTHER.
    pub rt_priority: Option<u8>,
}

impl RoleArgs {
    /// A role of loop `loop_id` with the command line's defaults: the default scenario,
    /// lockstep, [`DEFAULT_WAIT`], no telemetry, [`DEFAULT_TIMEOUT_S`].
    pub fn new(loop_id: impl Into<String>) -> Self {
        Self {
            scenario: ScenarioOpts::default(),
            loop_id: loop_id.into(),
            mode: Mode::Lockstep,
            wait: DEFAULT_WAIT,
            record: false,
            timeout: DEFAULT_TIMEOUT_S,
            swap_log: None,
            pin: PinSpec::Auto,
            telemetry_batch: None,
            transport: Default::default(),
            rt_priority: None,
        }
    }
}

impl RoleArgs {
    /// Longest wait for any one frame: the `timeout` field, clamped to 1 ms .. 1 day.
    pub fn timeout(&self) -> Duration {
        Duration::from_secs_f64(self.timeout.clamp(0.001, 86_400.0))
    }

    /// Longest wait for the peers to connect and agree on the scenario, before step 0: the
    /// frame timeout, but at least [`CONNECT_TIMEOUT_MIN`] (three processes starting on a
    /// loaded machine take longer than a short frame timeout that detects a hang).
    pub fn connect_timeout(&self) -> Duration {
        self.timeout().max(CONNECT_TIMEOUT_MIN)
    }

    /// How the runner waits.
    pub fn timing(&self) -> crate::runner::Timing {
        crate::runner::Timing {
            mode: self.mode,
            wait: self.wait,
            timeout: self.timeout(),
        }
    }

    /// Telemetry frames per send at sample period `dt` ([`telemetry_batch`]).
    pub fn telemetry_batch(&self, dt: f64) -> usize {
        telemetry_batch(self.mode, self.telemetry_batch, dt)
    }

    /// What this role's telemetry does when the launcher's queue is full: lockstep waits (at
    /// most the role's timeout) so no step goes unrecorded; realtime never waits on the step
    /// path and keeps what the queue refuses ([`Delivery::Backlog`]), so a starved launcher
    /// loses no row either.
    pub fn telemetry_delivery(&self, shutdown: &Shutdown) -> Delivery {
        match self.mode {
            Mode::Lockstep => Delivery::Wait {
                timeout: self.timeout(),
                shutdown: shutdown.clone(),
            },
            Mode::Realtime => Delivery::Backlog,
        }
    }

    /// This role's telemetry channel over `tx` at sample period `dt`: batched, and in
    /// realtime with a backlog for what the launcher's full queue refuses.
    pub fn telemetry<B, X>(&self, tx: X, dt: f64, shutdown: &Shutdown) -> BatchTx<B, X>
    where
        B: cpsloop_common::frames::TelemetryBatch,
        X: crate::transport::FrameTx<B>,
    {
        let len = self.telemetry_batch(dt);
        match self.mode {
            Mode::Lockstep => BatchTx::new(tx, len),
            Mode::Realtime => BatchTx::with_backlog(tx, len, self.timeout(), shutdown.clone()),
        }
    }
}

/// Realtime telemetry covers at most this much of the run per send when no batch is given:
/// the launcher hears from each role at least this often (it watches for silent roles).
pub const REALTIME_BATCH_SPAN_S: f64 = 0.02;

/// Telemetry frames per send: `given` (clamped to 1..=[`TELEMETRY_BATCH`]), else
/// [`TELEMETRY_BATCH`] in lockstep and in realtime as many as [`REALTIME_BATCH_SPAN_S`] of
/// samples at period `dt` (16 at 1 kHz; 1 at 50 Hz and slower).
pub fn telemetry_batch(mode: Mode, given: Option<usize>, dt: f64) -> usize {
    given
        .unwrap_or(match mode {
            Mode::Lockstep => TELEMETRY_BATCH,
            Mode::Realtime if dt.is_finite() && dt > 0.0 => (REALTIME_BATCH_SPAN_S / dt)
                .floor()
                .min(TELEMETRY_BATCH as f64)
                as usize,
            Mode::Realtime => 1,
        })
        .clamp(1, TELEMETRY_BATCH)
}

/// One role process to its end: installs the termination handlers, watches the launcher
/// that started it (if any), and runs the role.
pub fn run_role(role: RoleName, args: &RoleArgs) -> Result<()> {
    cpsloop_common::naming::validate_loop_id(&args.loop_id)?;
    args.transport
        .check_faults_in(args.mode == Mode::Realtime)?;
    // Before any thread starts, so that every thread of the role runs where it is placed.
    let placement = placement_here(&args.pin, args.wait.uses_events())?;
    // Held until the role ends (its CPUs back only matter to an embedding program).
    let _pinned = pin_process(&placement, Process::Role(role), &args.pin)?;
    let shutdown = Shutdown::install()?;
    // Ended by a signal or its launcher's death, the role syncs nothing on its way out.
    shutdown.mark_role();
    if let Some(launcher) = launcher_pid()? {
        shutdown.watch_parent(launcher)?;
    }
    let token = RunToken::from_env()?;
    let token = token.as_ref();
    match role {
        RoleName::Plant => plant::run(args, shutdown, token),
        RoleName::Attacker => attacker::run(args, shutdown, token),
        RoleName::Controller => controller::run(args, shutdown, token),
    }
    .with_context(|| format!("{} process (loop {})", role.name(), args.loop_id))
}

/// The exit code of a role that failed with `e`: [`Stalled::exit_code`] when it gave up
/// waiting on a peer, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> std::process::ExitCode {
    match crate::runner::Stalled::find(e) {
        Some(s) => std::process::ExitCode::from(s.exit_code()),
        None => std::process::ExitCode::FAILURE,
    }
}
