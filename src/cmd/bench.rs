//! `cpsloop bench` and its hidden floor processes (`cpsloop bench-child`).

use std::process::ExitCode;

use anyhow::Result;

pub use cpsloop::cli::{BenchArgs, BenchChildArgs};

pub fn run(args: BenchArgs) -> Result<ExitCode> {
    let args = cpsloop::bench::BenchArgs::from(args);
    // On a terminal a bar over the measurements, each named as it starts; else one line each.
    let bar = cpsloop::progress::bar(args.measurements(), "measurements");
    let mut started = 0;
    let report = cpsloop::bench::run(&args, &mut |line| {
        if bar.is_hidden() {
            eprintln!("bench: {line}");
        } else {
            bar.set_position(started);
            bar.set_message(line.to_string());
        }
        started += 1;
    });
    bar.finish_and_clear();
    let report = report?;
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
