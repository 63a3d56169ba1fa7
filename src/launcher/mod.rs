//! `cpsloop run`: launches the three role processes of one loop, waits until they are
//! connected, records their telemetry into the same outputs as `sim`, and supervises them: if
//! one fails it stops the others, names the failed one, writes what it has with
//! `"complete": false` and exits non-zero. Its roles never outlive it (see [`supervisor`]).
//! A lockstep run records every step or fails: the roles' telemetry waits for room in the
//! launcher's queues rather than drop, and any step without a row fails the run.

pub mod lock;
pub mod supervisor;
pub mod writer;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::{AttackerTelemetry, ControllerTelemetry, PlantTelemetry};
use cpsloop_common::metrics::MetricsAccumulator;
use cpsloop_common::naming::{validate_loop_id, Channel};

use crate::ipc::cleanup::{alive_nodes, dead_nodes, remove_dead_nodes};
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::{token_path, RunToken, TokenFile};
use crate::ipc::{create_node, Rx, WaitStrategy};
use crate::load::{Loaded, ScenarioOpts};
use crate::output::ensure_dir;
use crate::proc::{Mode, DEFAULT_WAIT};
use crate::runtime::recorder::{self, stats, Recorder};
use crate::runtime::RoleName;
use crate::summary::{Outage, Summary};
use crate::traj_opts::TrajectoryOpts;
use supervisor::{RoleGroup, STOP_GRACE};
use writer::{DeferredRows, RowSink};

/// Options of `cpsloop run`.
#[derive(Debug, Clone)]
pub struct RunArgs {
    pub scenario: ScenarioOpts,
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
            timeout: crate::runtime::DEFAULT_TIMEOUT_S,
            restart: Vec::new(),
            trajectory: TrajectoryOpts::default(),
        }
    }
}

/// How long the launcher sleeps when no telemetry was queued: long enough that its wake-ups
/// do not steal the loop's core, short enough that the telemetry queues (8192 frames) never
/// fill.
const IDLE_POLL: Duration = Duration::from_millis(2);

/// Most restarts of a role in one run.
const MAX_RESTARTS: u32 = 3;
/// How often the launcher asks iceoryx2 for dead nodes of its loop.
const DEAD_NODE_CHECK: Duration = Duration::from_millis(250);

/// A role that is down and being restarted.
struct PendingOutage {
    role: &'static str,
    since: Instant,
    misses_at_start: u64,
}

impl PendingOutage {
    fn close(&self, misses_now: u64) -> Outage {
        Outage {
            role: self.role.to_string(),
            duration_s: self.since.elapsed().as_secs_f64(),
            steps_without_fresh_data: misses_now.saturating_sub(self.misses_at_start),
        }
    }
}

/// What a finished `run` reports.
pub struct RunOutcome {
    pub summary: Summary,
    pub failure: Option<String>,
}

/// Writes the scenario the roles load, and returns its absolute path and that of its profile
/// file (None for a built-in), so the roles do not depend on the launcher's working folder.
fn write_role_scenario(loaded: &Loaded, dir: &Path) -> Result<(PathBuf, Option<PathBuf>)> {
    let attack = crate::scenario_file::write_scenario(loaded, dir)?;
    Ok((abs(&dir.join("scenario.toml"))?, attack))
}

fn abs(p: &Path) -> Result<PathBuf> {
    std::fs::canonicalize(p).with_context(|| format!("resolving {}", p.display()))
}

/// The launcher's three telemetry subscribers.
struct TelemetryPorts {
    plant: Rx<PlantTelemetry>,
    attacker: Rx<AttackerTelemetry>,
    controller: Rx<ControllerTelemetry>,
}

/// What one drain of the telemetry queues found.
struct Drained {
    any: bool,
    plant: bool,
    attacker: bool,
    controller: bool,
}

impl TelemetryPorts {
    fn open(node: &iceoryx2::prelude::Node<crate::ipc::Ipc>, loop_id: &str) -> Result<Self> {
        Ok(Self {
            plant: Rx::new(node, loop_id, Channel::TelemetryPlant, false)?,
            attacker: Rx::new(node, loop_id, Channel::TelemetryAttacker, false)?,
            controller: Rx::new(node, loop_id, Channel::TelemetryController, false)?,
        })
    }

    /// Moves every queued frame into the recorder and joins the rows that are whole.
    fn drain(&self, rec: &mut Recorder<DeferredRows>) -> Result<Drained> {
        let mut d = Drained {
            any: false,
            plant: false,
            attacker: false,
            controller: false,
        };
        while let Some(t) = self.plant.try_recv()? {
            rec.push_plant(t);
            d.any = true;
            d.plant = true;
        }
        while let Some(t) = self.attacker.try_recv()? {
            rec.push_attacker(t);
            d.any = true;
            d.attacker = true;
        }
        while let Some(t) = self.controller.try_recv()? {
            rec.push_controller(t);
            d.any = true;
            d.controller = true;
        }
        rec.join()?;
        Ok(d)
    }
}

/// Checks the loop id is free, after removing what an earlier crash of it left behind.
fn claim_loop_id(loop_id: &str) -> Result<()> {
    let removed = remove_dead_nodes(Some(loop_id))?;
    if !removed.is_empty() {
        tracing::info!(
            ?removed,
            "removed stale resources of an earlier crashed run"
        );
    }
    let alive = alive_nodes(loop_id)?;
    if !alive.is_empty() {
        bail!("--loop {loop_id}: already in use by running nodes {alive:?}; choose another id");
    }
    Ok(())
}

/// How long the launcher waits for the peer a failed role waited on to give up too.
/// Roles waiting on one stalled peer time out within milliseconds of each other.
const STALL_CHAIN_GRACE: Duration = Duration::from_millis(500);

/// Names the role that stopped making progress, given the first role that gave up waiting
/// (`first`). A role waiting on a stalled peer times out within moments of the others, so
/// the launcher follows whom each waited on until it reaches one that does not exit: that one
/// hangs (its kernel state is added, e.g. stopped). A peer that failed on its own is named
/// with its own reason.
fn name_the_stalled(children: &mut RoleGroup, first: usize) -> String {
    let first_why = children[first].failure();
    let mut seen = vec![children[first].role];
    let mut peer = children[first].stalled_peer();
    let until = Instant::now() + STALL_CHAIN_GRACE;
    while let Some(p) = peer {
        let Some(i) = children.iter().position(|c| c.role == p.name()) else {
            break;
        };
        if seen.contains(&children[i].role) {
            break; // they waited on each other: no single culprit
        }
        seen.push(children[i].role);
        // A stopped process will not exit: no need to wait for it.
        while children[i].poll().is_none() && !children[i].is_stopped() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(5));
        }
        let c = &mut children[i];
        match c.poll() {
            None => {
                let state = c
                    .proc_state()
                    .map(|s| format!(" (its process is {s})"))
                    .unwrap_or_default();
                return format!("the {} stopped making progress{state}: {first_why}", c.role);
            }
            Some(st) if !st.success() => match c.stalled_peer() {
                Some(next) => peer = Some(next),
                None => return format!("{}; then {first_why}", c.failure()),
            },
            Some(_) => break,
        }
    }
    first_why
}

/// Realtime: the attacker or controller whose telemetry stopped for `silence` while the plant
/// (the loop's clock) went on; nobody waits on the controller in realtime (it answers only
/// on events), so its silence is the only sign it hangs.
///
/// The controller hears only from the attacker, so a controller falls silent with a silent
/// attacker: then the attacker is named, unless only the controller's process is stopped.
fn silent_role(
    seen: &[(RoleName, Instant); 3],
    silence: Duration,
    stopped: impl Fn(RoleName) -> bool,
) -> Option<(RoleName, Duration)> {
    let quiet = |role: RoleName| {
        seen.iter()
            .find(|(r, _)| *r == role)
            .map(|(_, t)| t.elapsed())
    };
    if quiet(RoleName::Plant)? > silence {
        return None;
    }
    let attacker = quiet(RoleName::Attacker)?;
    let controller = quiet(RoleName::Controller)?;
    let attacker_silent = attacker > silence / 2 || stopped(RoleName::Attacker);
    if attacker > silence || (controller > silence && attacker_silent) {
        if stopped(RoleName::Controller) && !stopped(RoleName::Attacker) {
            return Some((RoleName::Controller, controller));
        }
        return Some((RoleName::Attacker, attacker));
    }
    (controller > silence).then_some((RoleName::Controller, controller))
}

/// The command line every role gets (`attack`: the profile file, absolute).
fn role_args(
    args: &RunArgs,
    loop_id: &str,
    (scenario, attack): &(PathBuf, Option<PathBuf>),
    wait: WaitStrategy,
    swap_log: &Path,
) -> Vec<String> {
    let mut v = vec![
        "--swap-log".into(),
        swap_log.display().to_string(),
        "--loop".into(),
        loop_id.into(),
        "--scenario".into(),
        scenario.display().to_string(),
        "--mode".into(),
        args.mode.name().into(),
        "--wait".into(),
        wait.name().into(),
        "--record".into(),
        "--timeout".into(),
        args.timeout.to_string(),
    ];
    if let Some(a) = attack {
        v.extend(["--attack".into(), a.display().to_string()]);
    }
    v
}

/// Starts the three roles; if one cannot start, the group drops and stops the others.
fn spawn_roles(
    loop_id: &str,
    token: &RunToken,
    exe: &Path,
    role_args: &[String],
) -> Result<RoleGroup> {
    let mut roles = RoleGroup::new(loop_id, token);
    for role in crate::runtime::RoleName::ALL {
        roles.spawn(role.name(), exe, role_args)?;
    }
    tracing::info!(loop_id, pids = ?roles.pids(), "roles started");
    Ok(roles)
}

/// Why a lockstep run that otherwise ended well still failed: steps without a row.
fn missing_failure(mode: Mode, missing: &recorder::MissingSteps) -> Option<String> {
    (mode == Mode::Lockstep && missing.steps > 0).then(|| {
        format!(
            "{} steps have no row in trajectory.csv (their telemetry was lost; first gaps {:?})",
            missing.steps, missing.ranges
        )
    })
}

/// Which samples the latency histograms hold: a sample counts when the controller's answer
/// to it reached the plant (in realtime the controller answers only on ETM events, the
/// attacker forwarding the held command in between).
fn latency_covers(mode: Mode, count: u64) -> String {
    match mode {
        Mode::Lockstep => format!("{count} steps: every step the controller answered"),
        Mode::Realtime => format!(
            "{count} samples: those the controller answered with an ETM event before the \
             deadline (on the others the attacker forwards the held command)"
        ),
    }
}

/// Runs the loop of `args` (see the module documentation).
pub fn run(args: &RunArgs) -> Result<RunOutcome> {
    run_with(args, &|_, _| {})
}

/// [`run`], telling `progress` the rows recorded so far and the steps planned, as they come
/// (for a progress bar).
pub fn run_with(args: &RunArgs, progress: &dyn Fn(u64, u64)) -> Result<RunOutcome> {
    let started = Instant::now();
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let loop_id = args
        .loop_id
        .clone()
        .unwrap_or_else(|| format!("run-{}", std::process::id()));
    validate_loop_id(&loop_id)?;
    let wait = args.wait.unwrap_or(DEFAULT_WAIT);
    if !args.restart.is_empty() && args.mode != Mode::Realtime {
        bail!(
            "--restart {}: only in --mode realtime (a lockstep loop cannot skip steps)",
            args.restart.join(",")
        );
    }
    let shutdown = Shutdown::install()?;
    // Before anything of the loop is touched (a second launcher would remove the first's
    // resources or fight over its services); released after the roles are reaped.
    let _lock = lock::LoopLock::acquire(&loop_id)?;
    claim_loop_id(&loop_id)?;
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out/run"));
    ensure_dir(&dir)?;
    let role_scenario = write_role_scenario(&loaded, &dir)?;
    // The roles' proof of membership and the key to the swap service; `attack set` finds it
    // in the loop's token file, a user also in the run folder.
    let token = RunToken::generate()?;
    let _token_files = (
        TokenFile::write(&token_path(&loop_id), &token)?,
        TokenFile::write(&dir.join("run.token"), &token)?,
    );

    let node = create_node(&loop_id, "launcher", Some(&token))?;
    let ports = TelemetryPorts::open(&node, &loop_id)?;
    let n = s.plant.order;
    args.trajectory.warn_if_large(s.steps, n);
    loaded.warn_windows_in_past();
    let writer = args
        .trajectory
        .writer(&dir, n)?
        .map(RowSink::spawn)
        .transpose()?;
    let mut rec = Recorder::new(
        DeferredRows::new(writer),
        MetricsAccumulator::new(n, s.dt, s.steps, s.divergence_bound),
    );

    let exe = std::env::current_exe().context("locating the cpsloop executable")?;
    // A fresh log of accepted hot swaps, for an attacker that is restarted.
    let swap_log = dir.join("swaps.jsonl");
    crate::output::write_atomic(&swap_log, b"")?;
    let role_args = role_args(args, &loop_id, &role_scenario, wait, &abs(&swap_log)?);
    // Declared last, so dropped first: any early return stops and reaps the roles before the
    // ports and the node go.
    let mut children = spawn_roles(&loop_id, &token, &exe, &role_args)?;

    let progress_timeout = Duration::from_secs_f64(args.timeout.max(0.1)) + Duration::from_secs(2);
    // Before the first telemetry the roles are still connecting (at least 5 s allowed).
    let startup_timeout =
        progress_timeout.max(crate::proc::CONNECT_TIMEOUT_MIN + Duration::from_secs(2));
    let mut last_progress = Instant::now();
    let mut last_dead_check = Instant::now();
    let mut failure: Option<String> = None;
    let mut finished_at: Option<Instant> = None;
    let mut outage: Option<PendingOutage> = None;
    let mut outages: Vec<Outage> = Vec::new();
    let mut restarts = 0u32;
    let silence = Duration::from_secs_f64(args.timeout.max(0.1));
    // When each role's telemetry last arrived (from the loop's first telemetry on).
    let mut seen: Option<[(RoleName, Instant); 3]> = None;
    loop {
        let drained = ports.drain(&mut rec)?;
        progress(rec.rows, s.steps);
        let got = drained.any;
        if got {
            last_progress = Instant::now();
            let now = last_progress;
            let s = seen.get_or_insert_with(|| RoleName::ALL.map(|r| (r, now)));
            for (role, at) in s.iter_mut() {
                let this = match role {
                    RoleName::Plant => drained.plant,
                    RoleName::Attacker => drained.attacker,
                    RoleName::Controller => drained.controller,
                };
                if this {
                    *at = now;
                }
            }
        }
        if let (true, Some(o)) = (drained.attacker, outage.as_ref()) {
            let misses = rec.counters().deadline_misses;
            outages.push(o.close(misses));
            tracing::info!(outage = ?outages.last(), "attacker is back");
            outage = None;
            // Silence during the outage was the outage's, not a hang.
            if let Some(s) = seen.as_mut() {
                s.iter_mut().for_each(|(_, at)| *at = Instant::now());
            }
        }
        if shutdown.requested() {
            let cause = shutdown.cause().unwrap_or("a termination signal");
            failure = Some(format!("interrupted by {cause}"));
            break;
        }
        for c in children.iter_mut() {
            c.poll();
        }
        if let Some(idx) = children
            .iter()
            .position(|c| c.status.is_some_and(|st| !st.success()))
        {
            let c = &mut children[idx];
            let why = c.failure();
            if args.restart.iter().any(|r| r == c.role) && !rec.finished && restarts < MAX_RESTARTS
            {
                restarts += 1;
                tracing::warn!("{why}; restarting it ({restarts}/{MAX_RESTARTS})");
                let removed = remove_dead_nodes(Some(&loop_id))?;
                tracing::info!(?removed, "removed the dead role's resources");
                outage.get_or_insert(PendingOutage {
                    role: c.role,
                    since: Instant::now(),
                    misses_at_start: rec.counters().deadline_misses,
                });
                match children.respawn(idx, &exe, &role_args) {
                    Ok(()) => {}
                    Err(e) => {
                        failure = Some(format!("{why}; restarting it failed: {e:#}"));
                        break;
                    }
                }
                last_progress = Instant::now();
                seen = None;
                continue;
            }
            failure = Some(if c.stalled_peer().is_some() {
                name_the_stalled(&mut children, idx)
            } else {
                why
            });
            break;
        }
        if let (Mode::Realtime, false, None, Some(s)) =
            (args.mode, rec.finished, outage.as_ref(), seen.as_ref())
        {
            let stopped = |role: RoleName| {
                children
                    .iter()
                    .any(|c| c.role == role.name() && c.is_stopped())
            };
            if let Some((role, quiet)) = silent_role(s, silence, stopped) {
                let state = children
                    .iter()
                    .find(|c| c.role == role.name())
                    .and_then(|c| c.proc_state())
                    .map(|s| format!(" (its process is {s})"))
                    .unwrap_or_default();
                failure = Some(format!(
                    "the {} stopped making progress{state}: no telemetry from it for {quiet:.1?} \
                     while the plant ran on",
                    role.name()
                ));
                break;
            }
        }
        if last_dead_check.elapsed() > DEAD_NODE_CHECK {
            last_dead_check = Instant::now();
            // A role whose node iceoryx2 reports dead (its process is gone without us seeing
            // the exit, e.g. a grandchild) is a failure too.
            let dead = dead_nodes(&loop_id)?;
            if let Some(name) = dead
                .iter()
                .find(|n| outage.is_none() || !n.ends_with("/attacker"))
            {
                // Usually the role's process just exited: let the next round name it with
                // its exit status; a node dead without its process having exited fails now.
                std::thread::sleep(Duration::from_millis(20));
                if !children.iter_mut().any(|c| c.poll().is_some()) {
                    failure = Some(format!("iceoryx2 reports the node {name} dead"));
                    break;
                }
                continue;
            }
        }
        let all_done = children.iter_mut().all(|c| c.poll().is_some());
        if rec.finished && all_done {
            break;
        }
        if rec.finished {
            let at = *finished_at.get_or_insert_with(Instant::now);
            if at.elapsed() > Duration::from_secs(2) {
                let running: Vec<_> = children
                    .iter()
                    .filter(|c| c.status.is_none())
                    .map(|c| c.role)
                    .collect();
                failure = Some(format!(
                    "{running:?} did not exit within 2 s after the last step"
                ));
                break;
            }
        } else if all_done {
            // The plant's last telemetry may have arrived after this round's drain, just
            // before the roles exited: look once more before calling it a failure.
            ports.drain(&mut rec)?;
            if !rec.finished {
                failure = Some("every role exited before the plant reported its last step".into());
                break;
            }
            continue;
        }
        let allowed = if seen.is_none() {
            startup_timeout
        } else {
            progress_timeout
        };
        if last_progress.elapsed() > allowed {
            failure = Some(format!("no telemetry from the loop for {allowed:?}"));
            break;
        }
        if !got {
            std::thread::sleep(IDLE_POLL);
        }
    }
    if let Some(o) = outage.take() {
        outages.push(o.close(rec.counters().deadline_misses));
    }
    children.stop_all(STOP_GRACE);
    // Whatever is still queued belongs to the outputs.
    ports.drain(&mut rec)?;
    drop((ports, node));
    let removed = remove_dead_nodes(Some(&loop_id))?;
    if !removed.is_empty() {
        tracing::info!(?removed, "removed stale resources of crashed roles");
    }
    if failure.is_none() {
        rec.close_tail();
        failure = missing_failure(args.mode, &rec.missing);
    }

    let counters = rec.counters();
    let missing = std::mem::take(&mut rec.missing);
    let swaps = std::mem::take(&mut rec.swaps.swaps);
    let (rows, metrics, latency) = rec.finish();
    let sha = rows.finish()?;
    let m = metrics.finish();
    let mut summary = Summary::new(args.mode.name(), s, &loaded.profile.name, &m);
    summary.complete = failure.is_none();
    summary.failure = failure.clone();
    // Realtime runs skip samples by design (deadline misses, outages); only lockstep has a
    // frame-per-step protocol in which a step without its row is a lost frame.
    summary.lost_frames = match args.mode {
        Mode::Lockstep => counters.lost_frames + missing.steps,
        Mode::Realtime => counters.lost_frames,
    };
    summary.missing_steps = Some(missing.steps);
    summary.missing_ranges = missing.ranges;
    summary.outages = outages;
    summary.rejected_frames = counters.rejected_frames;
    summary.deadline_misses = (args.mode == Mode::Realtime).then_some(counters.deadline_misses);
    let loop_rt = stats(&latency.loop_rt);
    summary.latency_covers = Some(latency_covers(args.mode, loop_rt.count));
    summary.latency_ns = Some(loop_rt);
    summary.hops_ns = Some(latency.hops_ns());
    summary.swaps = swaps;
    summary.trajectory_sha256 = sha;
    summary.decimate = args.trajectory.decimate;
    summary.wall_s = started.elapsed().as_secs_f64();
    summary.wait = Some(wait.name().into());
    summary.loop_id = Some(loop_id);
    summary.write(&dir)?;
    Ok(RunOutcome { summary, failure })
}

#[cfg(test)]
mod silent_role_tests {
    use super::*;

    fn seen(attacker_ms: u64, controller_ms: u64) -> [(RoleName, Instant); 3] {
        let now = Instant::now();
        let ago = |ms| now.checked_sub(Duration::from_millis(ms)).unwrap_or(now);
        [
            (RoleName::Plant, now),
            (RoleName::Attacker, ago(attacker_ms)),
            (RoleName::Controller, ago(controller_ms)),
        ]
    }

    #[test]
    fn a_silent_attacker_is_named_before_the_controller_it_silences() {
        let s = Duration::from_millis(1000);
        let none = |_| false;
        let name = |r: Option<(RoleName, Duration)>| r.map(|(role, _)| role);
        assert_eq!(name(silent_role(&seen(10, 10), s, none)), None);
        assert_eq!(
            name(silent_role(&seen(10, 1500), s, none)),
            Some(RoleName::Controller)
        );
        // The controller went quiet a moment before the attacker: it only echoes the attacker.
        assert_eq!(
            name(silent_role(&seen(900, 1100), s, none)),
            Some(RoleName::Attacker)
        );
        assert_eq!(
            name(silent_role(&seen(1500, 1500), s, none)),
            Some(RoleName::Attacker)
        );
        // Unless it is the controller whose process is stopped.
        let controller_stopped = |r| r == RoleName::Controller;
        assert_eq!(
            name(silent_role(&seen(1500, 1500), s, controller_stopped)),
            Some(RoleName::Controller)
        );
    }
}
