//! `cpsloop run` and the role subcommands it spawns.

use std::process::ExitCode;

use anyhow::Result;
use cpsloop::ipc::shutdown::Shutdown;
use cpsloop::launcher::{self, RunArgs};
use cpsloop::proc::{self, RoleArgs};

pub fn run(args: &RunArgs) -> Result<ExitCode> {
    let outcome = launcher::run(args)?;
    println!("{}", outcome.summary.human());
    let dir = args.out.clone().unwrap_or_else(|| "out/run".into());
    println!("  wrote {}/summary.json and trajectory.csv", dir.display());
    match outcome.failure {
        None => Ok(ExitCode::SUCCESS),
        Some(f) => {
            eprintln!("error: loop failed: {f}");
            Ok(ExitCode::FAILURE)
        }
    }
}

pub fn role(name: &str, args: &RoleArgs) -> Result<ExitCode> {
    cpsloop_common::naming::validate_loop_id(&args.loop_id)?;
    let shutdown = Shutdown::install()?;
    if let Some(launcher) = proc::launcher_pid()? {
        shutdown.watch_parent(launcher)?;
    }
    let r = match name {
        "plant" => proc::plant::run(args, shutdown),
        "attacker" => proc::attacker::run(args, shutdown),
        _ => proc::controller::run(args, shutdown),
    };
    r.map_err(|e| e.context(format!("{name} process (loop {})", args.loop_id)))?;
    Ok(ExitCode::SUCCESS)
}
