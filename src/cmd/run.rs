//! `cpsloop run` and the role subcommands it spawns.

use std::process::ExitCode;

use anyhow::Result;
use cpsloop::launcher::{self, RunArgs};
use cpsloop::proc::{self, RoleArgs};
use cpsloop::runtime::RoleName;

pub fn run(args: &RunArgs) -> Result<ExitCode> {
    // The length is known once the scenario is loaded.
    let bar = cpsloop::progress::bar(0, "steps");
    let outcome = launcher::run_with(args, &|rows, steps| {
        bar.set_length(steps);
        bar.set_position(rows);
    });
    bar.finish_and_clear();
    let outcome = outcome?;
    println!("{}", outcome.summary.human());
    let dir = args.out.clone().unwrap_or_else(|| "out/run".into());
    println!("  {}", outcome.summary.written(&dir));
    match outcome.failure {
        None => Ok(ExitCode::SUCCESS),
        Some(f) => {
            eprintln!("error: loop failed: {f}");
            Ok(ExitCode::FAILURE)
        }
    }
}

pub fn role(role: RoleName, args: &RoleArgs) -> Result<ExitCode> {
    match proc::run_role(role, args) {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) => {
            eprintln!("error: {e:#}");
            Ok(proc::exit_code(&e))
        }
    }
}
