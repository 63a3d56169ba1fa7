//! The options of `cpsloop run` and their conversion into the runtime's [`RunArgs`].

use std::path::PathBuf;

use clap::Args;
use cpsloop_runtime::launcher::RunArgs;
use cpsloop_runtime::placement::PinSpec;
use cpsloop_runtime::priority::DEFAULT_RECORDER_NICE;
use cpsloop_runtime::{RoleName, DEFAULT_TIMEOUT_S};

use crate::{
    ModeArg, RealtimeArgs, RecordArgs, ScenarioArgs, TelemetryBatchArg, TrajectoryArgs,
    TransportArgs, WaitArg,
};

/// The options of `cpsloop run`.
#[derive(Debug, Clone, Args)]
pub struct RunCli {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    // Lockstep or realtime. A doc comment here would become the help of `--mode`, which has
    // none; the field is crate-private instead.
    #[arg(long, value_enum, default_value = "lockstep")]
    pub(crate) mode: ModeArg,
    /// Wait strategy of every role (default: hybrid in lockstep, the fastest that does not
    /// starve on 2 cores; event in realtime, which blocks instead of polling).
    #[arg(long, value_enum)]
    pub wait: Option<WaitArg>,
    /// Realtime scheduling and load.
    #[command(flatten)]
    pub realtime: RealtimeArgs,
    /// Loop id (default: run-<pid>, so two plain runs never collide).
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: Option<String>,
    /// Output folder for summary.json and trajectory.csv.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Longest wait of any role for one frame, in seconds.
    #[arg(long, default_value_t = DEFAULT_TIMEOUT_S, value_name = "SECONDS",
          value_parser = crate::parse_seconds)]
    pub timeout: f64,
    /// Restart this role if it crashes (realtime mode; only `attacker`), up to 3 times.
    #[arg(long, value_name = "ROLE", value_parser = ["attacker"])]
    pub restart: Vec<String>,
    /// Where the processes run: auto (on 2 CPUs the attacker alone on one, the plant, the
    /// controller and the launcher on the other; with 4 or more one each), none, or
    /// process=CPU pairs (plant=0,attacker=1,controller=0,launcher=0).
    #[arg(long, default_value = "auto", value_name = "auto|none|LIST")]
    pub pin: PinSpec,
    /// The roles' telemetry batch.
    #[command(flatten)]
    pub telemetry: TelemetryBatchArg,
    /// Nice value of the launcher's writer threads (trajectory, recording): 0 runs them at
    /// the loop's priority, up to 19 (lowest). The launcher's receive loop keeps its own.
    #[arg(long, default_value_t = DEFAULT_RECORDER_NICE, value_name = "0..19",
          value_parser = clap::value_parser!(i32).range(0..=19))]
    pub recorder_nice: i32,
    /// How much of the trajectory is written.
    #[command(flatten)]
    pub trajectory: TrajectoryArgs,
    /// Whether the run is recorded.
    #[command(flatten)]
    pub recording: RecordArgs,
    /// The transport of the data channels.
    #[command(flatten)]
    pub transport: TransportArgs,
    /// Start ROLE (plant, attacker or controller) in the network namespace NAME, as
    /// `ip netns exec NAME` (repeatable, one per role; needs root). Its iceoryx2 channels
    /// and telemetry still work (shared memory is not network-namespaced); a role apart
    /// from the attacker with channels on Zenoh needs --zenoh-listen and --zenoh-connect.
    #[arg(long, value_name = "ROLE=NAME", value_parser = netns_pair)]
    pub netns: Vec<(RoleName, String)>,
}

/// `--netns ROLE=NAME`.
fn netns_pair(arg: &str) -> Result<(RoleName, String), String> {
    cpsloop_runtime::launcher::netns::parse_netns(arg).map_err(|e| e.to_string())
}

impl From<RunCli> for RunArgs {
    fn from(a: RunCli) -> Self {
        Self {
            scenario: a.scenario.into(),
            mode: a.mode.into(),
            wait: a.wait.map(Into::into),
            loop_id: a.loop_id,
            out: a.out,
            timeout: a.timeout,
            restart: a.restart,
            trajectory: a.trajectory.into(),
            pin: a.pin,
            telemetry_batch: a.telemetry.telemetry_batch,
            recorder_nice: a.recorder_nice,
            transport: a.transport.into(),
            netns: a.netns,
            rt_priority: a.realtime.rt_priority,
            load: usize::from(a.realtime.load),
        }
    }
}
