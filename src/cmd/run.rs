//! `cpsloop run` and the role subcommands it spawns.

use std::net::SocketAddr;
use std::path::Path;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use cpsloop_foxglove::{LiveInfo, Options, Server};
use cpsloop_runtime::launcher::{self, MakeTap, RunArgs};
use cpsloop_runtime::load::Loaded;
use cpsloop_runtime::proc::{self, Mode, RoleArgs};
use cpsloop_runtime::tap::{Fanout, Tap};
use cpsloop_runtime::RoleName;

/// `cpsloop run`: the loop's options and its live view.
#[derive(Debug, clap::Args)]
pub struct RunCmd {
    #[command(flatten)]
    pub run: crate::cli::RunCli,
    #[command(flatten)]
    pub foxglove: FoxgloveArgs,
    /// Write the per-step latencies into DIR/latency.csv (step, hop, ns) without recording
    /// (`--record` writes it too).
    #[arg(long)]
    pub latency_csv: bool,
}

/// The live view of `run` (README: "Watching a loop live in Foxglove").
#[derive(Debug, Clone, clap::Args)]
pub struct FoxgloveArgs {
    /// Serve the loop live to Foxglove at ws://ADDR (default 127.0.0.1:8765): IP:PORT,
    /// localhost:PORT or a PORT alone (on 127.0.0.1). An address beyond loopback lets anyone
    /// on the network watch. Same topics and schemas as --record; docs/foxglove-layout.json
    /// opens both.
    #[arg(long, value_name = "ADDR", num_args = 0..=1,
          default_missing_value = cpsloop_foxglove::DEFAULT_ADDR_TEXT, value_parser = parse_addr)]
    pub foxglove: Option<SocketAddr>,
    /// Show at most HZ steps per second live (and as many ETM events between them; a profile
    /// swap always shows). Display only: the outputs keep every step.
    #[arg(long, value_name = "HZ", default_value_t = 100, requires = "foxglove",
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub foxglove_rate: u32,
    /// Before the loop starts, wait up to SECONDS for a Foxglove client to subscribe (to
    /// watch a short lockstep run from its first step).
    #[arg(long, value_name = "SECONDS", requires = "foxglove", value_parser = parse_wait)]
    pub foxglove_wait: Option<f64>,
}

fn parse_addr(s: &str) -> Result<SocketAddr, String> {
    cpsloop_foxglove::parse_addr(s).map_err(|e| e.to_string())
}

fn parse_wait(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 3600.0 => Ok(v),
        _ => Err(format!("`{s}`: seconds, more than 0 and at most 3600")),
    }
}

/// `cpsloop run` with its recording and live-view options.
pub fn run_cli(cmd: RunCmd) -> Result<ExitCode> {
    let record = cmd.run.recording.record.clone();
    let latency_csv = cmd.latency_csv || record.is_some();
    // Before the live view, the run folder and the roles: a recording that cannot be
    // written is refused with nothing started or created.
    if let Some(path) = &record {
        super::record::check_record_path(path)?;
    }
    let live = start_live(&cmd.foxglove)?;
    let outputs = RunOutputs {
        mcap: record.as_deref(),
        latency_csv,
    };
    run_recorded(&cmd.run.into(), outputs, live)
}

pub fn run(args: &RunArgs) -> Result<ExitCode> {
    run_recorded(args, RunOutputs::default(), None)
}

/// What `run` writes besides its trajectory and summary.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOutputs<'a> {
    /// `--record FILE.mcap`.
    pub mcap: Option<&'a Path>,
    /// `DIR/latency.csv` (with `--record` or `--latency-csv`).
    pub latency_csv: bool,
}

impl RunOutputs<'_> {
    fn any(&self) -> bool {
        self.mcap.is_some() || self.latency_csv
    }
}

/// The live view of `f`, started (and its first client waited for) before the loop.
pub fn start_live(f: &FoxgloveArgs) -> Result<Option<Server>> {
    let Some(addr) = f.foxglove else {
        return Ok(None);
    };
    let opts = Options {
        rate_hz: f.foxglove_rate,
        ..Options::default()
    };
    // The server's error already ends with its cause: `{e}` alone says it once.
    let server = Server::start(addr, opts).map_err(|e| {
        anyhow::anyhow!("--foxglove {addr}: {e}; allowed: a free port (or a PORT alone)")
    })?;
    println!(
        "  foxglove: ws://{} (at most {} steps/s shown)",
        server.local_addr(),
        f.foxglove_rate
    );
    if let Some(secs) = f.foxglove_wait {
        if !server.wait_for_subscriber(Duration::from_secs_f64(secs)) {
            tracing::warn!("--foxglove-wait {secs}: no client subscribed; starting the loop");
        }
    }
    Ok(Some(server))
}

/// Stops the live view (its tap was dropped) and says what it served and dropped.
pub fn finish_live(server: Server) {
    let s = server.finish();
    println!(
        "  foxglove: {} clients; {} frames and {} messages dropped for display",
        s.clients, s.dropped_frames, s.dropped_messages
    );
}

/// `run`, writing `outputs` and serving `live` when given.
fn run_recorded(
    args: &RunArgs,
    outputs: RunOutputs<'_>,
    mut live: Option<Server>,
) -> Result<ExitCode> {
    // The length is known once the scenario is loaded.
    let bar = cpsloop_lab::progress::bar(0, "steps");
    let mut recording = None;
    let tapped = outputs.any() || live.is_some();
    let mut make_tap = |loaded: &Loaded, dir: &Path| -> Result<Box<dyn Tap>> {
        let mut taps: Vec<Box<dyn Tap>> = Vec::new();
        if outputs.any() {
            let (r, tap) = super::record::start_run(args, loaded, dir, outputs)?;
            recording = Some(r);
            taps.push(tap);
        }
        if let Some(server) = live.as_mut() {
            let lockstep = args.mode == Mode::Lockstep;
            let info = LiveInfo::now(lockstep, loaded, Some(dir.join("swaps.jsonl")));
            let tap = server.tap(info).context("--foxglove")?;
            taps.push(Box::new(tap));
        }
        Ok(Fanout::of(taps))
    };
    let outcome = launcher::run_tapped(
        args,
        &|rows, steps| {
            bar.set_length(steps);
            bar.set_position(rows);
        },
        tapped.then_some(&mut make_tap as MakeTap),
    );
    bar.finish_and_clear();
    let mut outcome = outcome?;
    println!("{}", outcome.summary.human());
    let dir = args.out.clone().unwrap_or_else(|| "out/run".into());
    println!("  {}", outcome.summary.written(&dir));
    if let Some(r) = recording {
        if let Err(e) = super::record::finish(r, &dir) {
            recording_failed(&mut outcome, &outputs, &dir, &e);
        }
    }
    if let Some(server) = live {
        finish_live(server);
    }
    match outcome.failure {
        None => Ok(ExitCode::SUCCESS),
        Some(f) => {
            eprintln!("error: loop failed: {f}");
            Ok(ExitCode::FAILURE)
        }
    }
}

/// The recording (`--record`, `--latency-csv`) could not be written (a full disk): the run
/// is incomplete, and summary.json says so, naming the file, if it can still be written.
fn recording_failed(
    outcome: &mut launcher::RunOutcome,
    outputs: &RunOutputs<'_>,
    dir: &Path,
    e: &anyhow::Error,
) {
    let file = outputs
        .mcap
        .map_or_else(|| dir.join("latency.csv"), Path::to_path_buf);
    outcome.summary.output_failed(&file, e);
    outcome.failure.clone_from(&outcome.summary.failure);
    if let Err(w) = outcome.summary.rewrite(dir) {
        eprintln!("error: summary.json could not say the run is incomplete: {w:#}");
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
