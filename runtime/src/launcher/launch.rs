//! What a run holds while its roles run, set up in the order the loop needs it: the loop's
//! lock, its outputs, the run token, the telemetry ports and recorder, then the roles.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use cpsloop_common::metrics::MetricsAccumulator;
use cpsloop_common::naming::validate_loop_id;
use iceoryx2::prelude::Node;

use super::lock::LoopLock;
use super::netns::NetnsMap;
use super::role_exe::RoleExe;
use super::supervisor::RoleGroup;
use super::telemetry::TelemetryPorts;
use super::writer::{DeferredRows, RowSink};
use super::RunArgs;
use crate::ipc::cleanup::{alive_nodes, remove_dead_nodes};
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::{token_path, RunToken, TokenFile};
use crate::ipc::{create_node, Ipc, WaitStrategy};
use crate::load::Loaded;
use crate::output::ensure_dir;
use crate::placement::{allowed_cpus, pin_process, PinSpec, PinnedThread, Placement, Process};
use crate::proc::Mode;
use crate::recorder::Recorder;
use crate::transport::local_hub::LocalHub;
use crate::RoleName;

/// A running loop. Fields drop in declaration order: the roles are stopped and reaped first,
/// then the outputs, ports and node go, and the lock is released last.
pub(super) struct Launch {
    pub children: RoleGroup,
    pub rec: Recorder<DeferredRows>,
    pub ports: TelemetryPorts,
    pub node: Node<Ipc>,
    pub loaded: Loaded,
    pub loop_id: String,
    /// The wait strategy asked for (None: each role's from the placement).
    pub wait: Option<WaitStrategy>,
    pub dir: PathBuf,
    pub exe: RoleExe,
    pub role_args: Vec<String>,
    pub placement: Placement,
    pub shutdown: Shutdown,
    /// Held for the run, removed when it ends.
    pub _token_files: (TokenFile, TokenFile),
    /// Held for the run, released last.
    pub _lock: LoopLock,
    /// The launcher's thread pinned for the run (its CPUs back when the run ends).
    pub _pinned: Option<PinnedThread>,
    /// Each role's transport options (the Zenoh endpoints differ per role).
    pub transport: Box<dyn Fn(RoleName) -> Vec<String>>,
    /// The roles started in a network namespace.
    pub netns: NetnsMap,
}

impl Launch {
    /// The command line of `role` (to restart it).
    pub fn args_of(&self, role: RoleName) -> Vec<String> {
        [
            args_of(&self.role_args, &self.placement, self.wait, role),
            (self.transport)(role),
        ]
        .concat()
    }
}

/// The command line of `role`: the roles' common one and its own wait strategy.
fn args_of(
    common: &[String],
    placement: &Placement,
    wait: Option<WaitStrategy>,
    role: RoleName,
) -> Vec<String> {
    let w = placement.wait_for(role, wait);
    [common, &["--wait".into(), w.name().into()]].concat()
}

/// Checks the options, claims the loop id, prepares the outputs and starts the three roles.
pub(super) fn start(args: &RunArgs) -> Result<Launch> {
    // Start-up phases at debug level (`RUST_LOG=cpsloop_runtime=debug` shows their times).
    tracing::debug!("start-up: loading the scenario");
    let loaded = args.scenario.load()?;
    let loop_id = args
        .loop_id
        .clone()
        .unwrap_or_else(|| format!("run-{}", std::process::id()));
    validate_loop_id(&loop_id)?;
    let (wait, rt_priority) = check_mode(args, &loaded)?;
    let netns = NetnsMap::new(&args.netns)?;
    let hub = LocalHub::pick(&args.transport)?;
    check_reachable(&hub, args, &netns)?;
    // Files, ports and peers: refused here, before any folder or role exists.
    super::preflight::check(args, &netns)?;
    netns.check_exist()?;
    let cpus = allowed_cpus().context("reading this process's CPUs")?;
    let events = wait.is_some_and(|w| w.uses_events());
    let pin = run_pin(args, rt_priority, &cpus);
    let placement = Placement::resolve(&pin, &cpus, events)?;
    // Before the launcher's threads start; the roles get `cpus` back (see RoleExe).
    let pinned = pin_process(&placement, Process::Launcher, &pin)?;
    let exe = RoleExe::current(&cpus)?.in_netns(netns.clone());
    let shutdown = Shutdown::install()?;
    // Before anything of the loop is touched (a second launcher would remove the first's
    // resources or fight over its services); released after the roles are reaped.
    tracing::debug!("start-up: locking and claiming the loop id");
    let lock = LoopLock::acquire(&loop_id)?;
    claim_loop_id(&loop_id)?;
    tracing::debug!("start-up: writing the role scenario and the run token");
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out/run"));
    ensure_dir(&dir)?;
    let role_scenario = write_role_scenario(&loaded, &dir)?;
    // The roles' proof of membership and the key to the swap service; `attack set` finds it
    // in the loop's token file, a user also in the run folder.
    let (token, token_files) = write_token(&loop_id, &dir)?;
    tracing::debug!("start-up: creating the launcher's node and telemetry ports");
    let node = create_node(&loop_id, "launcher", Some(&token))?;
    let ports = TelemetryPorts::open(&node, &loop_id)?;
    let rec = recorder(args, &loaded, &dir)?;
    // A fresh log of accepted hot swaps, for an attacker that is restarted.
    let swap_log = dir.join("swaps.jsonl");
    crate::output::write_atomic(&swap_log, b"")?;
    tracing::debug!("start-up: starting the roles");
    let mut role_args = role_args(args, &loop_id, &role_scenario, &abs(&swap_log)?);
    if let Some(p) = rt_priority {
        role_args.extend(["--rt-priority".into(), p.to_string()]);
    }
    role_args.extend(["--pin".into(), placement.describe()]);
    let opts = args.transport.clone();
    let near = netns.clone();
    let transport: Box<dyn Fn(RoleName) -> Vec<String>> =
        Box::new(move |role| hub.role_args(&opts, role.name(), near.shares_attackers_net(role)));
    let children = spawn_roles(&loop_id, &token, &exe, &|role| {
        [args_of(&role_args, &placement, wait, role), transport(role)].concat()
    })?;
    Ok(Launch {
        children,
        rec,
        ports,
        node,
        loaded,
        loop_id,
        wait,
        dir,
        exe,
        role_args,
        placement,
        shutdown,
        _token_files: token_files,
        _lock: lock,
        _pinned: pinned,
        transport,
        netns,
    })
}

/// The roles' wait strategy (None: each role's from the placement) and `--rt-priority`, once
/// the options are checked against the mode.
fn check_mode(args: &RunArgs, loaded: &Loaded) -> Result<(Option<WaitStrategy>, Option<u8>)> {
    // Realtime roles block on events unless told otherwise: no busy-wait by default.
    let wait = args
        .wait
        .or((args.mode == Mode::Realtime).then_some(crate::proc::DEFAULT_REALTIME_WAIT));
    let rt_priority = roles_rt_priority(args, wait)?;
    if args.mode == Mode::Realtime {
        check_realtime_period(loaded.scenario.dt)?;
    }
    if !args.restart.is_empty() && args.mode != Mode::Realtime {
        bail!(
            "--restart {}: only in --mode realtime (a lockstep loop cannot skip steps)",
            args.restart.join(",")
        );
    }
    args.transport
        .check_faults_in(args.mode == Mode::Realtime)?;
    Ok((wait, rt_priority))
}

/// A fresh run token, written to the loop's token file and to the run folder `dir` (both
/// removed when the returned files drop).
fn write_token(loop_id: &str, dir: &Path) -> Result<(RunToken, (TokenFile, TokenFile))> {
    let token = RunToken::generate()?;
    let files = (
        TokenFile::write(&token_path(loop_id), &token)?,
        TokenFile::write(&dir.join("run.token"), &token)?,
    );
    Ok((token, files))
}

/// The `--rt-priority` the roles get: none in lockstep (its roles stay SCHED_OTHER; the
/// option is refused there); in realtime the priority asked for, FIFO where this machine
/// allows it (tried once here, so the fallback warns once, not once per role), else 0
/// (SCHED_OTHER).
fn roles_rt_priority(args: &RunArgs, wait: Option<WaitStrategy>) -> Result<Option<u8>> {
    use crate::rt::sched::{fallback_warning, fifo_allowed, RtRequest, SchedError};
    if args.mode == Mode::Lockstep {
        if let Some(p) = args.rt_priority {
            bail!(
                "--rt-priority {p}: only in --mode realtime (lockstep roles hand the CPU to each \
                 other every step and stay SCHED_OTHER)"
            );
        }
        return Ok(None);
    }
    let wait = wait.unwrap_or(crate::proc::DEFAULT_REALTIME_WAIT);
    let Some(request) = crate::proc::step_thread::request_for(args.mode, wait, args.rt_priority)?
    else {
        return Ok(None);
    };
    let Some(priority) = request.fifo_priority() else {
        return Ok(Some(0));
    };
    match (fifo_allowed(priority), request) {
        (Ok(()), _) => Ok(Some(priority)),
        (Err(e), RtRequest::Auto) => {
            tracing::warn!("{}", fallback_warning(&e));
            Ok(Some(0))
        }
        (Err(source), RtRequest::Priority(_)) => {
            Err(SchedError::Refused { priority, source }.into())
        }
    }
}

/// The shortest sample period a realtime loop is started with: 200 µs (5 kHz). Measured, not
/// guessed: on the 2-vCPU machine of docs/PERFORMANCE.md ("Realtime") the loop's round trip
/// is ≈ 50–90 µs at the median and up to ≈ 130 µs at p99, so 5 kHz runs with a handful of
/// misses in 4000 periods and 10 kHz (100 µs) misses one period in seven.
/// `cpsloop bench --steps 0 --realtime-rates …` measures another machine.
pub const MIN_REALTIME_PERIOD_S: f64 = 200e-6;

/// Refuses a realtime period the step path cannot meet ([`MIN_REALTIME_PERIOD_S`]).
pub fn check_realtime_period(dt: f64) -> Result<()> {
    if dt < MIN_REALTIME_PERIOD_S {
        bail!(
            "dt = {dt} s ({:.0} Hz): too short for --mode realtime; allowed at least {} s \
             ({:.0} Hz): the loop's measured round trip (≈ 50–130 µs, docs/PERFORMANCE.md \
             \"Realtime\") leaves a shorter period no time to answer. Use lockstep, which \
             has no wall-clock period",
            1.0 / dt,
            MIN_REALTIME_PERIOD_S,
            1.0 / MIN_REALTIME_PERIOD_S
        );
    }
    Ok(())
}

/// Where a run's processes are placed: `--pin auto` in realtime is chosen from what is free
/// ([`super::realtime_placement`]: FIFO roles together on the least busy CPU, SCHED_OTHER
/// roles unpinned); lockstep keeps the measured placement, and a list is always the user's.
fn run_pin(args: &RunArgs, rt_priority: Option<u8>, cpus: &[usize]) -> PinSpec {
    match (&args.pin, args.mode) {
        (PinSpec::Auto, Mode::Realtime) => {
            super::realtime_placement::choose_now(rt_priority.is_some_and(|p| p > 0), cpus)
        }
        (pin, _) => pin.clone(),
    }
}

/// Fails when a role outside the attacker's network namespace has Zenoh channels and no
/// endpoint that reaches the attacker (the launcher's hub is on loopback).
fn check_reachable(hub: &LocalHub, args: &RunArgs, netns: &NetnsMap) -> Result<()> {
    for role in RoleName::ALL {
        let near = netns.shares_attackers_net(role);
        // The option that put the role apart: its own, or the attacker's.
        let by = [role, RoleName::Attacker]
            .into_iter()
            .find_map(|r| netns.of(r).map(|n| format!("{}={n}", r.name())))
            .unwrap_or_default();
        hub.check_reachable(&args.transport, role.name(), &by, near)?;
    }
    Ok(())
}

/// The recorder of the run's rows and metrics, writing the trajectory the options ask for.
fn recorder(args: &RunArgs, loaded: &Loaded, dir: &Path) -> Result<Recorder<DeferredRows>> {
    let s = &loaded.scenario;
    let n = s.plant.order;
    args.trajectory.warn_if_large(s.steps, n);
    loaded.warn_windows_in_past();
    let writer = args
        .trajectory
        .writer(dir, n)?
        .map(|w| RowSink::spawn(w, args.recorder_nice))
        .transpose()?;
    Ok(Recorder::new(
        DeferredRows::new(writer),
        MetricsAccumulator::new(n, s.dt, s.steps, s.divergence_bound),
    ))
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

/// Writes the scenario the roles load, and returns its absolute path and that of its profile
/// file (None for a built-in), so the roles do not depend on the launcher's working folder.
fn write_role_scenario(loaded: &Loaded, dir: &Path) -> Result<(PathBuf, Option<PathBuf>)> {
    let attack = crate::scenario_file::write_scenario(loaded, dir)?;
    Ok((abs(&dir.join("scenario.toml"))?, attack))
}

fn abs(p: &Path) -> Result<PathBuf> {
    std::fs::canonicalize(p).with_context(|| format!("resolving {}", p.display()))
}

/// The command line every role gets (`attack`: the profile file, absolute).
fn role_args(
    args: &RunArgs,
    loop_id: &str,
    (scenario, attack): &(PathBuf, Option<PathBuf>),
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
        "--record".into(),
        "--timeout".into(),
        args.timeout.to_string(),
    ];
    if let Some(a) = attack {
        v.extend(["--attack".into(), a.display().to_string()]);
    }
    if let Some(n) = args.telemetry_batch {
        v.extend(["--telemetry-batch".into(), n.to_string()]);
    }
    v
}

/// Starts the three roles; if one cannot start, the group drops and stops the others.
fn spawn_roles(
    loop_id: &str,
    token: &RunToken,
    exe: &RoleExe,
    role_args: &dyn Fn(RoleName) -> Vec<String>,
) -> Result<RoleGroup> {
    let mut roles = RoleGroup::new(loop_id, token);
    for role in RoleName::ALL {
        roles.spawn(role.name(), exe, &role_args(role))?;
    }
    tracing::info!(loop_id, pids = ?roles.pids(), "roles started");
    Ok(roles)
}
