//! Which executable runs a role. `cpsloop-<role>` beside the launcher's executable links the
//! runtime and the shared options only, so it is preferred. It is used only when it is at
//! least as new as the launcher's executable, so a stale binary of an older build never joins
//! a loop. Otherwise the launcher's own executable runs the role as its subcommand
//! (`cpsloop plant` is the same process; `cargo run` builds only the `cpsloop` binary).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result};

/// How the launcher starts its roles.
#[derive(Debug, Clone)]
pub struct RoleExe {
    launcher: PathBuf,
}

impl RoleExe {
    /// Roles started beside (or by) the running executable.
    pub fn current() -> Result<Self> {
        let launcher = std::env::current_exe().context("locating the cpsloop executable")?;
        Ok(Self { launcher })
    }

    /// The command that starts `role` (arguments after the role's own ones are the caller's).
    pub fn command(&self, role: &str) -> Command {
        match own_binary(&self.launcher, role) {
            Some(bin) => {
                tracing::debug!(role, bin = %bin.display(), "role binary");
                Command::new(bin)
            }
            None => {
                tracing::debug!(role, "no up-to-date cpsloop-{role} beside the launcher");
                let mut cmd = Command::new(&self.launcher);
                cmd.arg(role);
                cmd
            }
        }
    }
}

/// The role that a process runs, from its command line (`/proc/<pid>/cmdline` split at NUL):
/// `cpsloop-<role> …` or `cpsloop <role> …`.
pub fn role_of_cmdline<'a>(args: &[&'a [u8]]) -> Option<&'a str> {
    let exe = std::str::from_utf8(args.first()?).ok()?;
    let file = exe.rsplit('/').next().unwrap_or(exe);
    let role = match file.strip_prefix("cpsloop-") {
        Some(role) => role,
        None => std::str::from_utf8(args.get(1)?).ok()?,
    };
    ["plant", "attacker", "controller"]
        .contains(&role)
        .then_some(role)
}

/// `cpsloop-<role>` beside `launcher`, if it exists and is not older than `launcher`.
fn own_binary(launcher: &Path, role: &str) -> Option<PathBuf> {
    let bin = launcher.with_file_name(format!("cpsloop-{role}"));
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    (modified(&bin)? >= modified(launcher)?).then_some(bin)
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
    fn a_role_binary_older_than_the_launcher_is_not_used() {
        let dir = tempfile::tempdir().expect("tempdir");
        let launcher = dir.path().join("cpsloop");
        let plant = dir.path().join("cpsloop-plant");
        std::fs::write(&plant, b"old").expect("write");
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(&launcher, b"new").expect("write");
        assert_eq!(own_binary(&launcher, "plant"), None);
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(&plant, b"newer").expect("write");
        assert_eq!(own_binary(&launcher, "plant"), Some(plant));
        assert_eq!(own_binary(&launcher, "attacker"), None);
        let sub = RoleExe {
            launcher: launcher.clone(),
        }
        .command("attacker");
        assert_eq!(sub.get_program(), launcher.as_os_str());
        assert_eq!(sub.get_args().collect::<Vec<_>>(), ["attacker"]);
    }
}
