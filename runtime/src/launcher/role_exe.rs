//! Which executable runs a role. `cpsloop-<role>` beside the launcher's executable links the
//! runtime and the shared options only, so it is preferred. It is used only when it reports
//! the launcher's own [`BUILD_ID`] (`cpsloop-plant --build-id`), so a role binary of another
//! build never joins a loop. Otherwise the launcher's own executable runs the role as its
//! subcommand (`cpsloop plant` is the same process; `cargo run` builds only the `cpsloop`
//! binary). A role placed in a network namespace ([`NetnsMap`]) runs under
//! `ip netns exec NAME`, which execs it in place.

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{Context, Result};

use super::netns::NetnsMap;
use crate::RoleName;
use crate::BUILD_ID;

/// How the launcher starts its roles.
#[derive(Debug, Clone)]
pub struct RoleExe {
    launcher: PathBuf,
    /// The CPUs a role may run on, whatever CPU the launcher has pinned itself to since.
    cpus: rustix::thread::CpuSet,
    /// The roles started in a network namespace.
    netns: NetnsMap,
}

impl RoleExe {
    /// Roles started beside (or by) the running executable, on `cpus`.
    pub fn current(cpus: &[usize]) -> Result<Self> {
        let launcher = std::env::current_exe().context("locating the cpsloop executable")?;
        let mut set = rustix::thread::CpuSet::new();
        cpus.iter().for_each(|&c| set.set(c));
        Ok(Self {
            launcher,
            cpus: set,
            netns: NetnsMap::default(),
        })
    }

    /// The same, with the roles of `netns` started in their network namespaces.
    pub fn in_netns(self, netns: NetnsMap) -> Self {
        Self { netns, ..self }
    }

    /// The command that starts `role` (arguments after the role's own ones are the caller's).
    pub fn command(&self, role: &str) -> Command {
        let mut cmd = self.program(role);
        let cpus = self.cpus;
        // SAFETY: the closure runs in the forked child before exec; it makes one
        // async-signal-safe system call (sched_setaffinity) and allocates nothing.
        unsafe {
            cmd.pre_exec(move || Ok(rustix::thread::sched_setaffinity(None, &cpus)?));
        }
        cmd
    }

    fn program(&self, role: &str) -> Command {
        let (bin, sub) = match own_binary(&self.launcher, role) {
            Some(bin) => {
                tracing::debug!(role, bin = %bin.display(), "role binary");
                (bin, None)
            }
            None => {
                tracing::debug!(role, "no up-to-date cpsloop-{role} beside the launcher");
                (self.launcher.clone(), Some(role))
            }
        };
        let ns = role.parse::<RoleName>().ok().and_then(|r| self.netns.of(r));
        let mut cmd = match ns {
            Some(ns) => {
                let mut c = Command::new(IP);
                c.args(["netns", "exec", ns]).arg(bin);
                c
            }
            None => Command::new(bin),
        };
        cmd.args(sub);
        cmd
    }
}

/// The program that enters a network namespace (`ip netns exec NAME PROGRAM ARGS…`).
const IP: &str = "ip";

/// The role that a process runs, from its command line (`/proc/<pid>/cmdline` split at NUL):
/// `cpsloop-<role> …` or `cpsloop <role> …`.
pub fn role_of_cmdline<'a>(args: &[&'a [u8]]) -> Option<&'a str> {
    let exe = std::str::from_utf8(args.first()?).ok()?;
    let file = exe.rsplit('/').next().unwrap_or(exe);
    let role = match file.strip_prefix("cpsloop-") {
        Some(role) => role,
        None => std::str::from_utf8(args.get(1)?).ok()?,
    };
    crate::RoleName::ALL
        .iter()
        .any(|r| r.name() == role)
        .then_some(role)
}

/// The argument with which a role binary prints its build id.
pub const BUILD_ID_FLAG: &str = "--build-id";

/// `cpsloop-<role>` beside `launcher`, if it exists and is of this build.
fn own_binary(launcher: &Path, role: &str) -> Option<PathBuf> {
    let bin = launcher.with_file_name(format!("cpsloop-{role}"));
    if !bin.is_file() {
        return None;
    }
    let probe = Command::new(&bin)
        .arg(BUILD_ID_FLAG)
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output();
    match probe {
        Ok(out) if out.status.success() && out.stdout.trim_ascii() == BUILD_ID.as_bytes() => {
            Some(bin)
        }
        Ok(out) => {
            let theirs = String::from_utf8_lossy(out.stdout.trim_ascii()).into_owned();
            tracing::info!(bin = %bin.display(), theirs, ours = BUILD_ID, "a role binary of another build: not used");
            None
        }
        Err(e) => {
            tracing::info!(bin = %bin.display(), "role binary does not start: {e}");
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_role_is_read_from_either_command_line() {
        let own: [&[u8]; 3] = [b"/x/target/release/cpsloop-attacker", b"--loop", b"a"];
        assert_eq!(role_of_cmdline(&own), Some("attacker"));
        let sub: [&[u8]; 3] = [b"cpsloop", b"plant", b"--loop"];
        assert_eq!(role_of_cmdline(&sub), Some("plant"));
        let other: [&[u8]; 2] = [b"cpsloop", b"run"];
        assert_eq!(role_of_cmdline(&other), None);
        assert_eq!(role_of_cmdline(&[b"cpsloop-bench"]), None);
    }

    #[test]
    fn only_a_role_binary_of_this_build_is_used() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().expect("tempdir");
        let launcher = dir.path().join("cpsloop");
        let plant = dir.path().join("cpsloop-plant");
        let script = |id: &str| {
            std::fs::write(&plant, format!("#!/bin/sh\necho {id}\n")).expect("write");
            std::fs::set_permissions(&plant, std::fs::Permissions::from_mode(0o755))
                .expect("chmod");
        };
        script("0123456789abcdef-another-build");
        assert_eq!(own_binary(&launcher, "plant"), None);
        script(BUILD_ID);
        assert_eq!(own_binary(&launcher, "plant"), Some(plant.clone()));
        assert_eq!(own_binary(&launcher, "attacker"), None);
        let exe = RoleExe::current(&[0]).expect("current exe");
        let sub = RoleExe {
            launcher: launcher.clone(),
            ..exe
        }
        .command("attacker");
        assert_eq!(sub.get_program(), launcher.as_os_str());
        assert_eq!(sub.get_args().collect::<Vec<_>>(), ["attacker"]);
        let netns = NetnsMap::new(&[(RoleName::Attacker, "edge".into())]).expect("placement");
        let placed = RoleExe {
            launcher: launcher.clone(),
            ..RoleExe::current(&[0]).expect("current exe")
        }
        .in_netns(netns);
        let ns = placed.command("attacker");
        assert_eq!(ns.get_program(), "ip");
        let args: Vec<String> = ns
            .get_args()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        let exe = launcher.display().to_string();
        assert_eq!(args, ["netns", "exec", "edge", exe.as_str(), "attacker"]);
        assert_eq!(placed.command("plant").get_program(), plant.as_os_str());
    }
}
