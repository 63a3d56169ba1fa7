//! The options of one role process and their conversion into the runtime's [`RoleArgs`], and the
//! role binaries' `main`.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use cpsloop_runtime::placement::PinSpec;
use cpsloop_runtime::proc::RoleArgs;
use cpsloop_runtime::{RoleName, DEFAULT_TIMEOUT_S};

use crate::options::parse_mcap_path;
use crate::{role_record, ModeArg, ScenarioArgs, TelemetryBatchArg, TransportArgs, WaitArg};

/// The options of one role process (`cpsloop-<role>` and `cpsloop <role>`).
#[derive(Debug, Clone, Args)]
pub struct RoleCli {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Loop id: names the loop's iceoryx2 services (cpsloop/<ID>/...).
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: String,
    // Lockstep or realtime. A doc comment here would become the help of `--mode`, which has
    // none; the field is crate-private instead.
    #[arg(long, value_enum, default_value = "lockstep")]
    pub(crate) mode: ModeArg,
    /// Wait strategy (default: hybrid in lockstep, event in realtime).
    #[arg(long, value_enum)]
    pub wait: Option<WaitArg>,
    /// Realtime: SCHED_FIFO priority of the step thread (1 to 98; 0: SCHED_OTHER). Default:
    /// FIFO at 49 where allowed, else SCHED_OTHER with a warning.
    #[arg(long, value_name = "0..98", value_parser = clap::value_parser!(u8).range(0..=98))]
    pub rt_priority: Option<u8>,
    /// `--record FILE.mcap`: record the role's loop into FILE on a low-priority thread of
    /// this process (the same topics as `run --record`; missed steps are counted). A bare
    /// `--record` (what `run` passes): wait for the launcher's telemetry subscriber before
    /// step 0.
    #[arg(long, value_name = "FILE.mcap", num_args = 0..=1, value_parser = parse_mcap_path)]
    pub record: Option<Option<PathBuf>>,
    /// Longest wait for any one frame or connection, in seconds (the connection waits before
    /// step 0 take at least 5 s).
    #[arg(long, default_value_t = DEFAULT_TIMEOUT_S, value_name = "SECONDS",
          value_parser = crate::parse_seconds)]
    pub timeout: f64,
    /// Attacker: log accepted hot swaps to FILE, and put back the swaps already in it (a
    /// restarted attacker resumes the profile in force and the pending swaps).
    #[arg(long, value_name = "FILE")]
    pub swap_log: Option<PathBuf>,
    /// Where this role runs: auto (its CPU of the automatic placement, see `cpsloop run
    /// --help`), none, or process=CPU pairs of which this role takes its own.
    #[arg(long, default_value = "auto", value_name = "auto|none|LIST")]
    pub pin: PinSpec,
    /// The role's telemetry batch.
    #[command(flatten)]
    pub telemetry: TelemetryBatchArg,
    /// The transport of the data channels.
    #[command(flatten)]
    pub transport: TransportArgs,
}

impl From<RoleCli> for RoleArgs {
    fn from(a: RoleCli) -> Self {
        Self {
            scenario: a.scenario.into(),
            loop_id: a.loop_id,
            mode: a.mode.into(),
            wait: a.wait.map_or_else(
                || cpsloop_runtime::proc::default_wait(a.mode.into()),
                Into::into,
            ),
            record: matches!(a.record, Some(None)),
            timeout: a.timeout,
            swap_log: a.swap_log,
            pin: a.pin,
            telemetry_batch: a.telemetry.telemetry_batch,
            transport: a.transport.into(),
            rt_priority: a.rt_priority,
        }
    }
}

/// One role process of a loop (the same options as `cpsloop plant|attacker|controller`).
#[derive(Debug, clap::Parser)]
struct RoleBinary {
    #[command(flatten)]
    args: RoleCli,
}

/// The only argument with which a role binary prints its build id and exits.
pub const BUILD_ID_FLAG: &str = cpsloop_runtime::launcher::role_exe::BUILD_ID_FLAG;

/// `main` of a role binary: parses its options, logs to stderr (`RUST_LOG`), runs the role.
pub fn role_binary_main(role: RoleName) -> std::process::ExitCode {
    use clap::Parser;
    // The launcher's probe: is this binary of its own build?
    let mut args = std::env::args_os().skip(1);
    if let (Some(flag), None) = (args.next(), args.next()) {
        if flag == BUILD_ID_FLAG {
            println!("{}", cpsloop_runtime::BUILD_ID);
            return std::process::ExitCode::SUCCESS;
        }
    }
    let cli = RoleBinary::parse();
    init_logging();
    role_main(role, cli.args)
}

/// One role process (`cpsloop-<role>` and `cpsloop <role>`): runs it, with its own recorder
/// under `--record FILE.mcap`; the exit code says how it ended.
pub fn role_main(role: RoleName, cli: RoleCli) -> std::process::ExitCode {
    let record = cli.record.clone().flatten();
    match role_record::run_role_recording(role, &cli.into(), record) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // Never a panic on a closed stderr (the launcher that read it died): a panic
            // would symbolise a backtrace from the binary on its way out.
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            cpsloop_runtime::proc::exit_code(&e)
        }
    }
}

/// Logs to stderr, filtered by `RUST_LOG` (default: warnings, iceoryx2's own logger quiet).
pub fn init_logging() {
    cpsloop_runtime::logging::init(!cpsloop_runtime::logging::role_started_by_hand());
}
