//! `cpsloop run`: launches the three role processes of one loop, waits until they are
//! connected, records their telemetry into the same outputs as `sim`, and supervises them: if
//! one fails it stops the others, names the failed one, writes what it has with
//! `"complete": false` and exits non-zero. Its roles never outlive it (see [`supervisor`]).
//! A lockstep run records every step or fails: the roles' telemetry waits for room in the
//! launcher's queues rather than drop, and any step without a row fails the run.

mod finish;
mod launch;
pub mod lock;
pub mod netns;
pub mod preflight;
pub mod realtime_placement;
pub mod role_exe;
pub mod stale_files;
mod stall;
pub mod supervisor;
mod telemetry;
mod threads;
mod watch;
pub mod writer;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;

use crate::ipc::WaitStrategy;
use crate::load::{Loaded, ScenarioOpts};
use crate::placement::PinSpec;
use crate::proc::Mode;
use crate::summary::Summary;
use crate::tap::Tap;
use crate::traj_opts::TrajectoryOpts;

/// Options of `cpsloop run`.
#[derive(Debug, Clone)]
pub struct RunArgs {
    /// The scenario (every field `None` keeps the default scenario's).
    pub scenario: ScenarioOpts,
    /// Lockstep or realtime.
    pub mode: Mode,
    /// Wait strategy of every role (None: [`DEFAULT_WAIT`]).
    pub wait: Option<WaitStrategy>,
    /// Loop id (None: run-<pid>, so two plain runs never collide).
    pub loop_id: Option<String>,
    /// Output folder for summary.json and trajectory.csv (None: `out/run`).
    pub out: Option<PathBuf>,
    /// Longest wait of any role for one frame, in seconds.
    pub timeout: f64,
    /// Roles restarted if they crash (realtime mode; only `attacker`), up to 3 times.
    pub restart: Vec<String>,
    /// How much of the trajectory to write.
    pub trajectory: TrajectoryOpts,
    /// Where the roles and the launcher run (see [`crate::placement`]).
    pub pin: PinSpec,
    /// Telemetry frames per send of every role (None: the mode's default, see
    /// [`crate::proc::RoleArgs::telemetry_batch`]).
    pub telemetry_batch: Option<usize>,
    /// Nice value of the launcher's writer threads (see [`crate::priority`]).
    pub recorder_nice: i32,
    /// The transport of the data channels (telemetry stays on iceoryx2).
    pub transport: crate::transport::opts::TransportOpts,
    /// Roles started in a network namespace (`--netns ROLE=NAME`, see [`netns`]).
    pub netns: Vec<(crate::RoleName, String)>,
    /// Realtime: the roles' SCHED_FIFO priority (None: FIFO where allowed, else SCHED_OTHER
    /// with one warning; 0: SCHED_OTHER), see [`crate::rt::sched`].
    pub rt_priority: Option<u8>,
    /// CPU-bound threads at normal priority started beside the loop for its duration
    /// (`--load N`, see [`crate::rt::load`]): "under load", reproducibly.
    pub load: usize,
}

impl Default for RunArgs {
    /// What `cpsloop run` does without options.
    fn default() -> Self {
        Self {
            scenario: ScenarioOpts::default(),
            mode: Mode::Lockstep,
            wait: None,
            loop_id: None,
            out: None,
            timeout: crate::DEFAULT_TIMEOUT_S,
            restart: Vec::new(),
            trajectory: TrajectoryOpts::default(),
            pin: PinSpec::Auto,
            telemetry_batch: None,
            recorder_nice: crate::priority::DEFAULT_RECORDER_NICE,
            transport: Default::default(),
            netns: Vec::new(),
            rt_priority: None,
            load: 0,
        }
    }
}

/// What a finished `run` reports.
pub struct RunOutcome {
    /// The run's summary (what `summary.json` holds).
    pub summary: Summary,
    /// Why the run failed, in words, if it did.
    pub failure: Option<String>,
}

/// Makes the [`Tap`] of a run once its scenario is loaded (given the run's folder).
pub type MakeTap<'a> = &'a mut dyn FnMut(&Loaded, &Path) -> Result<Box<dyn Tap>>;

/// Runs the loop of `args` (see the module documentation).
pub fn run(args: &RunArgs) -> Result<RunOutcome> {
    run_with(args, &|_, _| {})
}

/// [`run`], telling `progress` the rows recorded so far and the steps planned, as they come
/// (for a progress bar).
pub fn run_with(args: &RunArgs, progress: &dyn Fn(u64, u64)) -> Result<RunOutcome> {
    run_tapped(args, progress, None)
}

/// [`run_with`], the joined telemetry also handed to the tap `make_tap` makes (a recording).
pub fn run_tapped(
    args: &RunArgs,
    progress: &dyn Fn(u64, u64),
    make_tap: Option<MakeTap>,
) -> Result<RunOutcome> {
    let started = Instant::now();
    let cpu = crate::rt::cpu::CpuMark::now();
    // Before the roles start, so that they start under the load too.
    let load = crate::rt::load::Load::start(args.load)?;
    let mut launch = launch::start(args)?;
    if let Some(make) = make_tap {
        // No telemetry is drained before supervision starts: the tap sees every step.
        launch.rec.set_tap(make(&launch.loaded, &launch.dir)?);
    }
    let mut watch = watch::Watch::new(args);
    let failure = watch.supervise(&mut launch, progress)?;
    let scheduling = watch.scheduling.take();
    finish::finish(
        launch,
        args,
        failure,
        finish::Ended {
            outages: watch.outages,
            started,
            cpu,
            load: &load,
            scheduling,
        },
    )
}
