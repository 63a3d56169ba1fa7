//! `cpsloop run` and the role subcommands it spawns.

use std::process::ExitCode;

use std::path::Path;

use anyhow::{Context, Result};
use cpsloop::launcher::{self, MakeTap, RunArgs};
use cpsloop::load::Loaded;
use cpsloop::proc::{self, RoleArgs};
use cpsloop::runtime::tap::Tap;
use cpsloop::runtime::RoleName;

/// `cpsloop run` with its recording options.
pub fn run_cli(cli: cpsloop::cli::RunCli) -> Result<ExitCode> {
    let record = cli.recording.record.clone();
    run_recorded(&cli.into(), record.as_deref())
}

pub fn run(args: &RunArgs) -> Result<ExitCode> {
    run_recorded(args, None)
}

/// `run`, recording into `record` when given.
fn run_recorded(args: &RunArgs, record: Option<&Path>) -> Result<ExitCode> {
    // The length is known once the scenario is loaded.
    let bar = cpsloop::progress::bar(0, "steps");
    let mut recording = None;
    let mut make_tap = |loaded: &Loaded, dir: &Path| -> Result<Box<dyn Tap>> {
        let path = record.context("no recording asked for")?;
        let (r, tap) = super::record::start_run(args, loaded, dir, path)?;
        recording = Some(r);
        Ok(tap)
    };
    let outcome = launcher::run_tapped(
        args,
        &|rows, steps| {
            bar.set_length(steps);
            bar.set_position(rows);
        },
        record.is_some().then_some(&mut make_tap as MakeTap),
    );
    bar.finish_and_clear();
    let outcome = outcome?;
    println!("{}", outcome.summary.human());
    let dir = args.out.clone().unwrap_or_else(|| "out/run".into());
    println!("  {}", outcome.summary.written(&dir));
    if let Some(r) = recording {
        super::record::finish(r, &dir)?;
    }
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
