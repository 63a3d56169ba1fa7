//! cpsloop-cli: the command-line options that the `cpsloop` command and the role binaries
//! (`cpsloop-plant`, `cpsloop-attacker`, `cpsloop-controller`) share, as clap definitions, each
//! converted into the runtime's plain option type ([`ScenarioOpts`], [`RunArgs`],
//! [`RoleArgs`]), and the role binaries' `main`. The runtime crate knows no clap: embedding
//! the loop builds the plain types directly.

mod role_record;
mod transport;

use std::path::PathBuf;

use clap::Args;
use cpsloop_common::scenario::{ControllerKind, EtmKind};
use toml::Value;

use cpsloop_common::frames::TELEMETRY_BATCH;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::launcher::RunArgs;
use cpsloop_runtime::load::{parse_set, ScenarioOpts};
use cpsloop_runtime::placement::PinSpec;
use cpsloop_runtime::priority::DEFAULT_RECORDER_NICE;
use cpsloop_runtime::proc::RoleArgs;
use cpsloop_runtime::runtime::{Mode, RoleName, DEFAULT_TIMEOUT_S};
pub use transport::TransportArgs;

/// A clap value enum mirroring a library enum of the same variant names, and its conversion.
#[macro_export]
macro_rules! mirror_enum {
    ($(#[$meta:meta])* $name:ident => $lib:ty { $($(#[$vmeta:meta])* $variant:ident),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
        pub enum $name {
            $($(#[$vmeta])* $variant),+
        }

        impl From<$name> for $lib {
            fn from(a: $name) -> Self {
                match a {
                    $($name::$variant => <$lib>::$variant),+
                }
            }
        }
    };
}

mirror_enum!(EtmArg => EtmKind { Switching, Relative, Fixed, Time, TimeRegime });

mirror_enum!(ControllerArg => ControllerKind {
    /// The paper's resilient scheme.
    #[value(alias = "resilient")]
    Paper,
    /// The non-resilient baseline, its gains matched to the resilient loop's.
    Baseline,
    /// The non-resilient baseline with its own searched parameter set.
    BaselineTuned,
});

mirror_enum!(ModeArg => Mode { Lockstep, Realtime });

mirror_enum!(WaitArg => WaitStrategy { Event, Spin, Hybrid });

// Options that choose and override the scenario (shared by `sim`, `run` and the roles).
#[derive(Debug, Clone, Default, Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML) merged over the built-in paper example.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Controller preset: paper (section IV verbatim), paper-free (every printed number kept,
    /// the unprinted ones searched) or tuned (anything but Φ(0) = 0 searched).
    #[arg(long, value_name = "paper|paper-free|tuned")]
    pub preset: Option<String>,
    /// Attack profile: a built-in name (see `cpsloop attack list`) or a profile file.
    #[arg(long, value_name = "NAME|FILE")]
    pub attack: Option<String>,
    /// Event-trigger strategy.
    #[arg(long, value_enum)]
    pub etm: Option<EtmArg>,
    /// The resilient scheme (paper), the gain-matched baseline, or the searched baseline.
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Number of sample steps.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Sample period in seconds.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Seed of every random choice (random switching, random attacks).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override any scenario key with a TOML value, e.g. `--set controller.params.c=[2,5]`
    /// or `--set plant.x0=[1,-1]` (repeatable; applied after the other options).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, Value)>,
}

impl From<ScenarioArgs> for ScenarioOpts {
    fn from(a: ScenarioArgs) -> Self {
        Self {
            scenario: a.scenario,
            preset: a.preset,
            attack: a.attack,
            etm: a.etm.map(Into::into),
            controller: a.controller.map(Into::into),
            steps: a.steps,
            dt: a.dt,
            seed: a.seed,
            set: a.set,
        }
    }
}

impl ScenarioArgs {
    /// The library's options of these arguments.
    pub fn opts(&self) -> ScenarioOpts {
        self.clone().into()
    }
}

// Options of `cpsloop run`.
#[derive(Debug, Clone, Args)]
pub struct RunCli {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: ModeArg,
    /// Wait strategy of every role (default: hybrid in lockstep, the fastest that does not
    /// starve on 2 cores; event in realtime, which blocks instead of polling).
    #[arg(long, value_enum)]
    pub wait: Option<WaitArg>,
    #[command(flatten)]
    pub realtime: RealtimeArgs,
    /// Loop id (default: run-<pid>, so two plain runs never collide).
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: Option<String>,
    /// Output folder for summary.json and trajectory.csv.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Longest wait of any role for one frame, in seconds.
    #[arg(long, default_value_t = DEFAULT_TIMEOUT_S, value_name = "SECONDS")]
    pub timeout: f64,
    /// Restart this role if it crashes (realtime mode; only `attacker`), up to 3 times.
    #[arg(long, value_name = "ROLE", value_parser = ["attacker"])]
    pub restart: Vec<String>,
    /// Where the processes run: auto (on 2 CPUs the attacker alone on one, the plant, the
    /// controller and the launcher on the other; with 4 or more one each), none, or
    /// process=CPU pairs (plant=0,attacker=1,controller=0,launcher=0).
    #[arg(long, default_value = "auto", value_name = "auto|none|LIST")]
    pub pin: PinSpec,
    #[command(flatten)]
    pub telemetry: TelemetryBatchArg,
    /// Nice value of the launcher's writer threads (trajectory, recording): 0 runs them at
    /// the loop's priority, up to 19 (lowest). The launcher's receive loop keeps its own.
    #[arg(long, default_value_t = DEFAULT_RECORDER_NICE, value_name = "0..19",
          value_parser = clap::value_parser!(i32).range(0..=19))]
    pub recorder_nice: i32,
    #[command(flatten)]
    pub trajectory: TrajectoryArgs,
    #[command(flatten)]
    pub recording: RecordArgs,
    #[command(flatten)]
    pub transport: TransportArgs,
    /// Start ROLE (plant, attacker or controller) in the network namespace NAME, as
    /// `ip netns exec NAME` (repeatable, one per role; needs root). Its iceoryx2 channels
    /// and telemetry still work (shared memory is not network-namespaced); a role apart
    /// from the attacker with channels on Zenoh needs --zenoh-listen and --zenoh-connect.
    #[arg(long, value_name = "ROLE=NAME", value_parser = netns_pair)]
    pub netns: Vec<(RoleName, String)>,
}

/// How a realtime loop is scheduled, and the load beside it (`run`, `bench`).
#[derive(Debug, Clone, Default, Args)]
pub struct RealtimeArgs {
    /// Realtime: the roles' step threads run SCHED_FIFO at priority N (1 to 98), or
    /// SCHED_OTHER with 0. Default: FIFO at 49 where the process may use it (root,
    /// CAP_SYS_NICE or RLIMIT_RTPRIO), else SCHED_OTHER with one warning.
    #[arg(long, value_name = "0..98", value_parser = clap::value_parser!(u8).range(0..=98))]
    pub rt_priority: Option<u8>,
    /// Start N CPU-bound threads at normal priority beside the loop for its duration (what a
    /// build or a notebook does to a shared machine), so "under load" is reproducible.
    #[arg(long, value_name = "N", default_value_t = 0,
          value_parser = clap::value_parser!(u16).range(0..=256))]
    pub load: u16,
}

/// `--netns ROLE=NAME`.
fn netns_pair(arg: &str) -> Result<(RoleName, String), String> {
    cpsloop_runtime::launcher::netns::parse_netns(arg).map_err(|e| e.to_string())
}

/// Whether `sim` and `run` record the loop (an MCAP file; `run` also writes `latency.csv`).
#[derive(Debug, Clone, Default, Args)]
pub struct RecordArgs {
    /// Record every frame, the telemetry, the profile swaps, the scenario and the build into
    /// this MCAP file (JSON messages; Foxglove opens it). `run` also writes latency.csv
    /// (step, hop, ns) beside its trajectory.
    #[arg(long, value_name = "FILE.mcap", value_parser = parse_mcap_path)]
    pub record: Option<PathBuf>,
}

/// `--record FILE`: a file name ending in `.mcap`.
pub fn parse_mcap_path(arg: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(arg);
    match p.extension() {
        Some(e) if e == "mcap" && p.file_stem().is_some() => Ok(p),
        _ => Err(format!(
            "`{arg}`: a file name ending in .mcap (e.g. run.mcap)"
        )),
    }
}

/// How much of the trajectory `sim` and `run` write.
#[derive(Debug, Clone, Args)]
pub struct TrajectoryArgs {
    /// Do not write trajectory.csv (summary.json only; its trajectory_sha256 is null).
    #[arg(long, conflicts_with = "decimate")]
    pub no_trajectory: bool,
    /// Write only the rows of steps that are multiples of N (the SHA-256 in summary.json is
    /// over the file as written; the metrics still use every step).
    #[arg(long, value_name = "N", default_value_t = 1,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub decimate: u64,
}

impl Default for TrajectoryArgs {
    fn default() -> Self {
        Self {
            no_trajectory: false,
            decimate: 1,
        }
    }
}

impl From<TrajectoryArgs> for cpsloop_runtime::traj_opts::TrajectoryOpts {
    fn from(a: TrajectoryArgs) -> Self {
        Self {
            no_trajectory: a.no_trajectory,
            decimate: a.decimate,
        }
    }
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

// Options of one role process.
#[derive(Debug, Clone, Args)]
pub struct RoleCli {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Loop id: names the loop's iceoryx2 services (cpsloop/<ID>/...).
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: String,
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: ModeArg,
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
    #[arg(long, default_value_t = DEFAULT_TIMEOUT_S, value_name = "SECONDS")]
    pub timeout: f64,
    /// Attacker: log accepted hot swaps to FILE, and put back the swaps already in it (a
    /// restarted attacker resumes the profile in force and the pending swaps).
    #[arg(long, value_name = "FILE")]
    pub swap_log: Option<PathBuf>,
    /// Where this role runs: auto (its CPU of the automatic placement, see `cpsloop run
    /// --help`), none, or process=CPU pairs of which this role takes its own.
    #[arg(long, default_value = "auto", value_name = "auto|none|LIST")]
    pub pin: PinSpec,
    #[command(flatten)]
    pub telemetry: TelemetryBatchArg,
    #[command(flatten)]
    pub transport: TransportArgs,
}

/// How many telemetry frames a role sends at once (`run` and the roles).
#[derive(Debug, Clone, Default, Args)]
pub struct TelemetryBatchArg {
    /// Telemetry frames per send, 1 to 16 (default: 16 in lockstep, 1 in realtime, whose
    /// launcher watches every frame). Fewer sends take less of the loop's CPU.
    #[arg(long, value_name = "N", value_parser = parse_telemetry_batch)]
    pub telemetry_batch: Option<usize>,
}

/// `--telemetry-batch N`: 1 to [`TELEMETRY_BATCH`].
fn parse_telemetry_batch(arg: &str) -> Result<usize, String> {
    match arg.parse::<usize>() {
        Ok(n) if (1..=TELEMETRY_BATCH).contains(&n) => Ok(n),
        _ => Err(format!(
            "`{arg}`: a whole number of frames from 1 to {TELEMETRY_BATCH}"
        )),
    }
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
            eprintln!("error: {e:#}");
            cpsloop_runtime::proc::exit_code(&e)
        }
    }
}

/// Logs to stderr, filtered by `RUST_LOG` (default: warnings, iceoryx2's own logger quiet).
pub fn init_logging() {
    cpsloop_runtime::logging::init(!cpsloop_runtime::logging::role_started_by_hand());
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Parser)]
    struct Run {
        #[command(flatten)]
        run: RunCli,
    }

    #[test]
    fn run_without_options_is_the_library_default() {
        let parsed: RunArgs = Run::parse_from(["run"]).run.into();
        let default = RunArgs::default();
        assert_eq!(format!("{parsed:?}"), format!("{default:?}"));
    }

    #[test]
    fn options_reach_the_library_types() {
        let parsed: RunArgs = Run::parse_from([
            "run",
            "--mode",
            "realtime",
            "--wait",
            "spin",
            "--controller",
            "resilient",
            "--etm",
            "time-regime",
            "--set",
            "plant.x0=[1,-1]",
        ])
        .run
        .into();
        assert_eq!(parsed.mode, Mode::Realtime);
        assert_eq!(parsed.wait, Some(WaitStrategy::Spin));
        assert_eq!(parsed.scenario.controller, Some(ControllerKind::Paper));
        assert_eq!(parsed.scenario.etm, Some(EtmKind::TimeRegime));
        assert_eq!(parsed.scenario.set.len(), 1);
    }

    #[test]
    fn netns_placements_reach_the_library_and_bad_ones_are_refused() {
        let run: RunArgs = Run::parse_from(["run", "--netns", "controller=edge"])
            .run
            .into();
        assert_eq!(run.netns, [(RoleName::Controller, "edge".to_string())]);
        for (bad, says) in [
            (
                "launcher=edge",
                "ROLE is one of plant, attacker, controller",
            ),
            ("controller=a/b", "NAME is 1 to 255 letters"),
            ("controller", "ROLE=NAME"),
        ] {
            let text = Run::try_parse_from(["run", "--netns", bad])
                .err()
                .expect("refused")
                .to_string();
            assert!(text.contains(&format!("--netns {bad:?}")), "{text}");
            assert!(text.contains(says), "{text}");
        }
    }

    #[derive(Parser)]
    struct Role {
        #[command(flatten)]
        role: RoleCli,
    }

    #[test]
    fn telemetry_batch_and_recorder_nice_reach_the_library_types() {
        let run: RunArgs =
            Run::parse_from(["run", "--telemetry-batch", "4", "--recorder-nice", "0"])
                .run
                .into();
        assert_eq!(run.telemetry_batch, Some(4));
        assert_eq!(run.recorder_nice, 0);
        let role: RoleArgs = Role::parse_from(["plant", "--loop", "x", "--telemetry-batch", "1"])
            .role
            .into();
        assert_eq!(role.telemetry_batch(0.001), 1);
    }

    #[test]
    fn out_of_range_batches_and_nice_values_are_refused() {
        for bad in ["0", "17", "x"] {
            let e = Run::try_parse_from(["run", "--telemetry-batch", bad])
                .err()
                .expect("refused");
            let text = e.to_string();
            assert!(text.contains("--telemetry-batch"), "{text}");
            assert!(text.contains("from 1 to 16"), "{text}");
        }
        assert!(Run::try_parse_from(["run", "--recorder-nice", "20"]).is_err());
        assert!(Run::try_parse_from(["run", "--recorder-nice", "-1"]).is_err());
    }

    #[test]
    fn a_role_without_options_is_the_library_default() {
        let parsed: RoleArgs = Role::parse_from(["plant", "--loop", "x"]).role.into();
        let default = RoleArgs::new("x");
        assert_eq!(format!("{parsed:?}"), format!("{default:?}"));
    }
}
