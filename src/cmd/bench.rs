//! `cpsloop bench` and its hidden floor processes (`cpsloop bench-child`).

use std::process::ExitCode;

use anyhow::Result;

pub use cpsloop::cli::{BenchArgs, BenchChildArgs};

pub fn run(args: BenchArgs) -> Result<ExitCode> {
    let args = cpsloop::bench::BenchArgs::from(args);
    let report = cpsloop::bench::run(&args, &mut |line| eprintln!("bench: {line}"))?;
    println!("{}", cpsloop::bench::table::markdown(&report));
    println!("wrote {0}/bench.json and {0}/bench.md", args.out.display());
    Ok(ExitCode::SUCCESS)
}

pub fn child(args: BenchChildArgs) -> Result<ExitCode> {
    let args = cpsloop::bench::BenchChildArgs::from(args);
    let role = args.role.name();
    cpsloop::bench::child(&args).map_err(|e| e.context(format!("bench-child {role}")))?;
    Ok(ExitCode::SUCCESS)
}
