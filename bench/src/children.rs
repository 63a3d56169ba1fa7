//! A floor's three processes: `cpsloop bench-child --role R ...` spawned, supervised and
//! reaped by the bench, each writing a small JSON report (its peak RSS; the plant also the
//! latency) when it exits.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use anyhow::{bail, Context, Result};

use crate::child::{Role, Transport};
use crate::report::{ChildReport, LoopResult};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::launcher::supervisor::{describe, RoleChild};
use cpsloop_runtime::placement::{Placement, Process};
use cpsloop_runtime::wait::{poll_until, PollError};

/// SIGTERM-to-SIGKILL grace when stopping a floor child.
const STOP_GRACE: Duration = Duration::from_secs(1);
/// How often the bench looks at its floor children.
const WATCH_EVERY: Duration = Duration::from_millis(5);

/// One floor measurement to run.
pub(crate) struct FloorSpec<'a> {
    /// The `cpsloop` executable (`cpsloop bench-child`).
    pub(crate) exe: &'a Path,
    pub(crate) transport: Transport,
    pub(crate) wait: WaitStrategy,
    pub(crate) steps: u64,
    pub(crate) loop_id: String,
    /// Folder for the children's reports.
    pub(crate) dir: PathBuf,
    /// Folder for the sockets (UDS; short, since socket paths are limited to 107 bytes).
    pub(crate) sockets: Option<PathBuf>,
    /// Longest wait of a child for one frame, seconds.
    pub(crate) timeout: f64,
    /// Frames padded to this many bytes (the payload sweep); None: the real frame types.
    pub(crate) payload: Option<usize>,
    /// Where the floor's processes run (as the real loop's roles of the same name).
    pub(crate) placement: Placement,
}

fn report_path(dir: &Path, role: Role) -> PathBuf {
    dir.join(format!("{}.json", role.name()))
}

/// Runs the three children of one floor to the end and gathers their reports.
pub(crate) fn run_floor(spec: &FloorSpec, shutdown: &Shutdown) -> Result<LoopResult> {
    cpsloop_runtime::output::ensure_dir(&spec.dir)?;
    for role in Role::ALL {
        let p = report_path(&spec.dir, role);
        if p.exists() {
            std::fs::remove_file(&p).with_context(|| format!("removing {}", p.display()))?;
        }
    }
    let mut running = spawn(spec)?;
    let failure = watch(spec, &mut running, shutdown);
    running.iter_mut().for_each(|c| c.stop(STOP_GRACE));
    if let Some(f) = failure {
        bail!(
            "{} floor with {}: {f}",
            spec.transport.name(),
            spec.wait.name()
        );
    }
    gather(spec)
}

/// The command line of `role`'s child.
fn command(spec: &FloorSpec, role: Role) -> Command {
    let mut cmd = Command::new(spec.exe);
    cmd.arg("bench-child")
        .args(["--transport", spec.transport.name()])
        .args(["--role", role.name()])
        .args(["--loop", &spec.loop_id])
        .args(["--wait", spec.wait.name()])
        .args(["--steps", &spec.steps.to_string()])
        .args(["--timeout", &spec.timeout.to_string()])
        .arg("--report")
        .arg(report_path(&spec.dir, role));
    if let Some(s) = &spec.sockets {
        cmd.arg("--sockets").arg(s);
    }
    if let Some(b) = spec.payload {
        cmd.args(["--payload", &b.to_string()]);
    }
    if let Some(cpu) = spec.placement.cpu(Process::Role(role.role_name())) {
        cmd.args(["--cpu", &cpu.to_string()]);
    }
    cmd
}

/// Starts the children (controller, attacker, then plant); none left running on failure.
fn spawn(spec: &FloorSpec) -> Result<Vec<RoleChild>> {
    let mut running: Vec<RoleChild> = Vec::new();
    for role in [Role::Controller, Role::Attacker, Role::Plant] {
        match RoleChild::spawn_command(role.name(), command(spec, role)) {
            Ok(child) => running.push(child),
            Err(e) => {
                running.iter_mut().for_each(|c| c.stop(STOP_GRACE));
                return Err(e.context("starting the floor"));
            }
        }
    }
    Ok(running)
}

/// Waits until every child exited, one failed, the floor overran its time or termination was
/// requested; why the floor failed, if it did.
fn watch(spec: &FloorSpec, running: &mut [RoleChild], shutdown: &Shutdown) -> Option<String> {
    // Generous: the children time out on their own after `timeout` without a frame.
    let steps = u32::try_from(spec.steps).unwrap_or(u32::MAX);
    let guard = Duration::from_secs(60) + Duration::from_millis(20).saturating_mul(steps);
    let ended = poll_until(
        "the floor's end",
        guard,
        WATCH_EVERY,
        Some(shutdown),
        || {
            running.iter_mut().for_each(|r| {
                r.poll();
            });
            if let Some(r) = running
                .iter()
                .find(|r| r.status.is_some_and(|s| !s.success()))
            {
                let st = r.status.map(|s| describe(&s)).unwrap_or_default();
                return Ok(Some(Some(format!("the floor {} process {st}", r.role))));
            }
            Ok(running.iter().all(|r| r.status.is_some()).then_some(None))
        },
    );
    match ended {
        Ok(failure) => failure,
        Err(PollError::Shutdown { .. }) => Some("interrupted by a termination signal".into()),
        Err(PollError::Timeout { .. }) => {
            Some(format!("the floor did not finish within {guard:?}"))
        }
        Err(PollError::Failed(e)) => Some(format!("{e:#}")),
    }
}

/// The children's reports as one result: every process's peak RSS, the plant's latency.
fn gather(spec: &FloorSpec) -> Result<LoopResult> {
    let mut result = LoopResult {
        steps: spec.steps,
        ..Default::default()
    };
    for role in Role::ALL {
        let path = report_path(&spec.dir, role);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading the floor report {}", path.display()))?;
        let rep: ChildReport = serde_json::from_str(&text)
            .with_context(|| format!("parsing the floor report {}", path.display()))?;
        result.vm_hwm_kib.push((rep.role.clone(), rep.vm_hwm_kib));
        if role == Role::Plant {
            result.latency = rep.latency;
            result.hops = rep.hops;
            result.wall_s = rep.wall_s.unwrap_or_default();
        }
    }
    Ok(result)
}
