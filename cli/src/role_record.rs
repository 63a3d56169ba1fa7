//! A role process with `--record FILE.mcap`: the role, and beside it a recorder thread of the
//! recording library (`cpsloop_record::live::thread`, at lowered priority) attached to the
//! role's own loop before the role joins it. What it recorded, and every step it missed, is
//! printed when the role ends.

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
            print!("{}: {}", role.name(), r.seen.human());
            if let Some((path, bytes)) = &r.written.mcap {
                println!("  wrote {} ({:.1} MB)", path.display(), *bytes as f64 / 1e6);
            }
        }
        (Ok(()), Err(e)) => return Err(e.context("--record")),
        (Err(_), Err(e)) => eprintln!("error: --record: {e:#}"),
    }
    ran
}
