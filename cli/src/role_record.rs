//! A role process with `--record FILE.mcap`: the role, and beside it a recorder thread of the
//! recording library (`cpsloop_record::live::thread`, at lowered priority) attached to the
//! role's own loop before the role joins it. What it recorded, and every step it missed, is
//! printed when the role ends.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use cpsloop_record::live::thread::{spawn, RoleRecording};
use cpsloop_runtime::ipc::token::RunToken;
use cpsloop_runtime::proc::{run_role, RoleArgs};
use cpsloop_runtime::RoleName;

/// Runs `role` with `args`, recording its loop into `record` when given.
pub fn run_role_recording(role: RoleName, args: &RoleArgs, record: Option<PathBuf>) -> Result<()> {
    let Some(out) = record else {
        return run_role(role, args);
    };
    let recorder = spawn(RoleRecording {
        loop_id: args.loop_id.clone(),
        token: RunToken::from_env()?,
        scenario: args.scenario.clone(),
        mode: args.mode,
        out,
    })?;
    let ran = run_role(role, args);
    let recorded = recorder.finish();
    match (&ran, recorded) {
        (_, Ok(r)) => {
            // Written with errors ignored: the launcher reading the pipe may be gone.
            let mut out = std::io::stdout().lock();
            let _ = write!(out, "{}: {}", role.name(), r.seen.human());
            if let Some((path, bytes)) = &r.written.mcap {
                let mb = *bytes as f64 / 1e6;
                let _ = writeln!(out, "  wrote {} ({mb:.1} MB)", path.display());
            }
        }
        (Ok(()), Err(e)) => return Err(e.context("--record")),
        (Err(_), Err(e)) => {
            let _ = writeln!(std::io::stderr(), "error: --record: {e:#}");
        }
    }
    ran
}
