//! The floor's three processes: `cpsloop bench-child --role R ...` spawned, supervised and
//! reaped by the bench, each writing a small JSON report (its peak RSS; the plant also the
//! latency) when it exits.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};

use super::report::{ChildReport, LoopResult};
use super::{Role, Transport};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::launcher::supervisor::{describe, RoleChild};
use cpsloop_runtime::placement::{Placement, Process};

/// SIGTERM-to-SIGKILL grace when stopping a floor child.
const STOP_GRACE: Duration = Duration::from_secs(1);

/// One floor measurement to run.
pub struct FloorSpec<'a> {
    pub exe: &'a Path,
    pub transport: Transport,
    pub wait: WaitStrategy,
    pub steps: u64,
    pub loop_id: String,
    /// Folder for the children's reports.
    pub dir: PathBuf,
    /// Folder for the sockets (UDS; short, since socket paths are limited to 107 bytes).
    pub sockets: Option<PathBuf>,
    /// Longest wait of a child for one frame, seconds.
    pub timeout: f64,
    /// Frames padded to this many bytes (the payload sweep); None: the real frame types.
    pub payload: Option<usize>,
    /// Where the floor's processes run (as the real loop's roles of the same name).
    pub placement: Placement,
}

fn report_path(dir: &Path, role: Role) -> PathBuf {
    dir.join(format!("{}.json", role.name()))
}

/// Runs the three children of one floor to the end and gathers their reports.
pub fn run_floor(spec: &FloorSpec, shutdown: &Shutdown) -> Result<LoopResult> {
    cpsloop_runtime::output::ensure_dir(&spec.dir)?;
    for role in Role::ALL {
        let p = report_path(&spec.dir, role);
        if p.exists() {
            std::fs::remove_file(&p).with_context(|| format!("removing {}", p.display()))?;
        }
    }
    let mut running: Vec<RoleChild> = Vec::new();
    for role in [Role::Controller, Role::Attacker, Role::Plant] {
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
        match RoleChild::spawn_command(role.name(), cmd) {
            Ok(child) => running.push(child),
            Err(e) => {
                running.iter_mut().for_each(|c| c.stop(STOP_GRACE));
                return Err(e.context("starting the floor"));
            }
        }
    }
    // Generous: the children time out on their own after `timeout` without a frame.
    let steps = u32::try_from(spec.steps).unwrap_or(u32::MAX);
    let guard = Duration::from_secs(60) + Duration::from_millis(20).saturating_mul(steps);
    let started = Instant::now();
    let failure = loop {
        running.iter_mut().for_each(|r| {
            r.poll();
        });
        if let Some(r) = running
            .iter()
            .find(|r| r.status.is_some_and(|s| !s.success()))
        {
            let st = r.status.map(|s| describe(&s)).unwrap_or_default();
            break Some(format!("the floor {} process {st}", r.role));
        }
        if running.iter().all(|r| r.status.is_some()) {
            break None;
        }
        if shutdown.requested() {
            break Some("interrupted by a termination signal".into());
        }
        if started.elapsed() > guard {
            break Some(format!("the floor did not finish within {guard:?}"));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    running.iter_mut().for_each(|c| c.stop(STOP_GRACE));
    if let Some(f) = failure {
        bail!(
            "{} floor with {}: {f}",
            spec.transport.name(),
            spec.wait.name()
        );
    }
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
