//! `cpsloop bench` and its hidden floor processes (`cpsloop bench-child`).

use std::process::ExitCode;

use anyhow::Result;

pub use crate::cli::{BenchArgs, BenchChildArgs};

pub fn run(cli: BenchArgs) -> Result<ExitCode> {
    let args = cpsloop_bench::BenchArgs::from(&cli);
    // The baseline is read first: a bad --check FILE fails before minutes of measuring.
    let baseline = match &cli.check {
        Some(path) => Some((path, cpsloop_bench::load_report(path)?)),
        None => None,
    };
    // On a terminal a bar over the measurements, each named as it starts; else one line each.
    let bar = cpsloop_lab::progress::bar(args.measurements(), "measurements");
    let mut started = 0;
    let report = cpsloop_bench::run(&args, &mut |line| {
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
    println!("{}", cpsloop_bench::table::markdown(&report));
    print!(
        "{}",
        cpsloop_bench::zenoh::markdown(&report.zenoh, &report.lockstep)
    );
    println!("wrote {0}/bench.json and {0}/bench.md", args.out.display());
    let Some((path, before)) = baseline else {
        return Ok(ExitCode::SUCCESS);
    };
    let rows = cpsloop_bench::check::compare(&before, &report, cli.tolerance);
    let md = cpsloop_bench::check::markdown(&rows, &path.display().to_string(), cli.tolerance);
    println!("{md}");
    let check_md = args.out.join("check.md");
    cpsloop_runtime::output::write_atomic(&check_md, md.as_bytes())?;
    println!("wrote {}", check_md.display());
    let regressed = cpsloop_bench::check::regressions(&rows);
    if regressed > 0 {
        eprintln!(
            "bench --check: {regressed} ratio(s) regressed beyond {:.0} % against {}",
            cli.tolerance * 100.0,
            path.display()
        );
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

pub fn child(args: BenchChildArgs) -> Result<ExitCode> {
    let args = cpsloop_bench::BenchChildArgs::from(args);
    let role = args.role.name();
    cpsloop_bench::child(&args).map_err(|e| e.context(format!("bench-child {role}")))?;
    Ok(ExitCode::SUCCESS)
}
