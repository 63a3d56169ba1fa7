//! `cpsloop rtcheck [--rate HZ] [--seconds S] [--load N] [--rt-priority N] [--threads N]
//! [--work-us US] [--json FILE]`: this machine's wake-up floor, measured like `cyclictest` at
//! the loop's policy and priority, optionally beside N CPU-bound hog threads.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;
use cpsloop_runtime::placement::allowed_cpus;
use cpsloop_runtime::rt::load::Load;
use cpsloop_runtime::rt::probe::{self, ProbeOpts, ProbeReport};
use cpsloop_runtime::rt::sched::RtRequest;

#[derive(Debug, Clone, Args)]
pub struct RtcheckArgs {
    /// Wake-ups per second of each probe thread (the loop's step rate).
    #[arg(long, value_name = "HZ", default_value_t = 1000.0)]
    pub rate: f64,
    /// How long to probe.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub seconds: f64,
    /// CPU-bound threads at normal priority beside the probe, on every CPU (0: none).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub load: usize,
    /// SCHED_FIFO priority of the probe threads, 1 to 98, or 0 for SCHED_OTHER (default:
    /// FIFO 49 where allowed, else SCHED_OTHER with a warning, as the loop's roles).
    #[arg(long = "rt-priority", value_name = "N")]
    pub rt_priority: Option<u8>,
    /// Probe threads, unpinned (default: one per CPU, each pinned to its CPU).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// The loop's step path in µs: a wake-up later than period − work is a missed period.
    #[arg(long = "work-us", value_name = "US", default_value_t = 100)]
    pub work_us: u64,
    /// Also write the report as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

impl RtcheckArgs {
    /// The probe's options (checked by [`ProbeOpts::validate`] when it runs).
    fn probe_opts(&self) -> Result<ProbeOpts> {
        Ok(ProbeOpts {
            rate_hz: self.rate,
            seconds: self.seconds,
            rt: RtRequest::from_option(self.rt_priority)?,
            threads: self.threads,
            work: Duration::from_micros(self.work_us),
        })
    }
}

/// The JSON of `--json`: the probe's report and the load beside it.
#[derive(serde::Serialize)]
struct RtcheckJson<'a> {
    #[serde(flatten)]
    report: &'a ProbeReport,
    load_threads: usize,
    load_cpu_s: f64,
}

/// The line about the load: how many hogs and the CPU they burnt.
fn load_line(threads: usize, cpu: Duration, seconds: f64) -> String {
    if threads == 0 {
        return "load: none (--load N runs N CPU-bound threads beside the probe)".into();
    }
    format!(
        "load: {threads} CPU-bound thread(s) at SCHED_OTHER nice 0 on every CPU, {:.2} s of CPU \
         in {seconds} s ({:.2} CPUs)",
        cpu.as_secs_f64(),
        cpu.as_secs_f64() / seconds
    )
}

/// Fails before the probe when `--json FILE`'s folder does not exist (not after it).
fn check_folder(path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        anyhow::bail!("--json {}: no folder {}", path.display(), dir.display());
    }
    Ok(())
}

pub fn run(args: RtcheckArgs) -> Result<ExitCode> {
    let opts = args.probe_opts()?;
    // Checked before the load starts: a bad option fails at once.
    let (_, periods) = opts.validate()?;
    if let Some(path) = &args.json {
        check_folder(path)?;
    }
    // Read while this thread is unpinned: the hogs keep a `taskset` of the process.
    let cpus = allowed_cpus().context("reading the CPUs this process may use")?;
    let mut load = Load::start_on(args.load, &cpus).context("starting the CPU load")?;
    let threads = opts.threads.unwrap_or(cpus.len());
    eprintln!(
        "rtcheck: {threads} thread(s) x {periods} wake-ups at {} Hz ({} s), load {}",
        opts.rate_hz, opts.seconds, args.load
    );
    let report = probe::run(&opts).context("running the wake-up probe");
    load.stop();
    let report = report?;
    let json = RtcheckJson {
        report: &report,
        load_threads: load.threads(),
        load_cpu_s: load.cpu_time().as_secs_f64(),
    };
    print!("{}", report.human());
    println!(
        "{}",
        load_line(load.threads(), load.cpu_time(), opts.seconds)
    );
    if let Some(path) = &args.json {
        let mut bytes = serde_json::to_vec_pretty(&json).context("encoding the report")?;
        bytes.push(b'\n');
        cpsloop_runtime::output::write_atomic(path, &bytes)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: RtcheckArgs,
    }

    fn parse(argv: &[&str]) -> RtcheckArgs {
        Cli::try_parse_from(std::iter::once("rtcheck").chain(argv.iter().copied()))
            .expect("valid arguments")
            .args
    }

    #[test]
    fn defaults_are_the_loops_rate_and_policy() {
        let opts = parse(&[]).probe_opts().expect("defaults");
        assert_eq!(opts, ProbeOpts::default());
        let opts = parse(&["--rt-priority", "0", "--threads", "2", "--work-us", "50"])
            .probe_opts()
            .expect("options");
        assert_eq!(opts.rt, RtRequest::Priority(0));
        assert_eq!(opts.threads, Some(2));
        assert_eq!(opts.work, Duration::from_micros(50));
        let e = parse(&["--rt-priority", "99"])
            .probe_opts()
            .expect_err("99");
        assert!(e.to_string().contains("--rt-priority 99"), "{e}");
    }

    #[test]
    fn a_json_file_needs_an_existing_folder() {
        assert!(check_folder(Path::new("report.json")).is_ok());
        let e = check_folder(Path::new("/nonexistent-rtcheck/r.json")).expect_err("no folder");
        assert!(
            e.to_string().contains("--json /nonexistent-rtcheck/r.json"),
            "{e}"
        );
    }

    #[test]
    fn the_load_line_names_threads_and_cpu() {
        assert!(load_line(0, Duration::ZERO, 2.0).starts_with("load: none"));
        let line = load_line(2, Duration::from_secs(4), 2.0);
        assert!(
            line.contains("2 CPU-bound thread(s)") && line.contains("2.00 CPUs"),
            "{line}"
        );
    }
}
