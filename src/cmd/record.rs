//! Starting and finishing the recording of `sim --record` and `run --record`, and
//! `cpsloop record --loop ID` (a recorder attached to a running loop).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use cpsloop_foxglove::LiveInfo;
use cpsloop_record::info::{wall_offset, RunInfo};
use cpsloop_record::latency_csv;
use cpsloop_record::profiles::ProfileTexts;
use cpsloop_record::sink::Recording;
use cpsloop_record::Outputs;
use cpsloop_runtime::launcher::RunArgs;
use cpsloop_runtime::load::Loaded;
use cpsloop_runtime::tap::Tap;

/// Fails, in one line naming `--record`, the file and what is allowed, unless the folder of
/// `path` exists and this user may create files in it: checked before a run starts, so that
/// a recording that could not be written leaves no run folder and starts no role.
pub fn check_record_path(path: &Path) -> Result<()> {
    use rustix::fs::{access, Access};
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let why = match std::fs::metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            format!("the folder {} does not exist", dir.display())
        }
        Err(e) => format!("the folder {}: {e}", dir.display()),
        Ok(m) if !m.is_dir() => format!("{} is not a folder", dir.display()),
        Ok(_) => match access(dir, Access::WRITE_OK | Access::EXEC_OK) {
            Ok(()) => return Ok(()),
            Err(e) => format!(
                "the folder {} is not writable ({})",
                dir.display(),
                std::io::Error::from(e)
            ),
        },
    };
    anyhow::bail!(
        "--record {:?}: {why}; allowed: a file in an existing folder this user may write",
        path.display().to_string()
    )
}

/// The recording of a sim into `path` (no latency: the in-process loop has no transport).
pub fn start_sim(loaded: &Loaded, path: &Path) -> Result<(Recording, Box<dyn Tap>)> {
    let info = RunInfo::new(
        "sim",
        "lockstep",
        None,
        loaded,
        ProfileTexts::of(loaded, None),
        wall_offset(),
    )?;
    let outputs = Outputs {
        mcap: Some(path.to_path_buf()),
        latency_csv: None,
        // The sim runs in this one thread: nothing to give way to.
        writer_nice: 0,
    };
    Recording::start(outputs, info).with_context(|| format!("--record {}", path.display()))
}

/// The recording of a `run` into `out.mcap`, and (`out.latency_csv`) `latency.csv` in its
/// folder `dir`.
pub fn start_run(
    args: &RunArgs,
    loaded: &Loaded,
    dir: &Path,
    out: super::run::RunOutputs<'_>,
) -> Result<(Recording, Box<dyn Tap>)> {
    let what = match out.mcap {
        Some(path) => format!("--record {}", path.display()),
        None => format!("--latency-csv {}", dir.join(latency_csv::FILE).display()),
    };
    cpsloop_record::launched::start("run", args, loaded, dir, out.mcap, out.latency_csv)
        .context(what)
}

/// Finishes a recording with the run's summary (DIR/summary.json) and says what it wrote.
pub fn finish(r: Recording, dir: &Path) -> Result<()> {
    let summary = std::fs::read_to_string(dir.join("summary.json")).ok();
    let written = r.finish(summary).context("finishing the recording")?;
    if let Some((path, bytes)) = &written.mcap {
        println!(
            "  recorded {} messages into {} ({:.1} MB)",
            written.messages,
            path.display(),
            *bytes as f64 / 1e6
        );
    }
    if let Some(p) = &written.latency_csv {
        println!("  per-step latency: {}", p.display());
    }
    Ok(())
}

/// Options of `cpsloop record`.
#[derive(Debug, clap::Args)]
pub struct RecordLoopArgs {
    /// The loop to record (its roles may have been started by `run` or by hand).
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: String,
    /// The MCAP file to write (the same topics as `run --record`).
    #[arg(long, value_name = "FILE.mcap", value_parser = crate::cli::parse_mcap_path)]
    pub out: PathBuf,
    /// Stop after this many seconds (default: at the loop's end or on Ctrl-C).
    #[arg(long, value_name = "S", value_parser = parse_duration)]
    pub duration: Option<f64>,
    /// The loop's mode (as its roles were given it).
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: crate::cli::ModeArg,
    /// The loop's token file (default /tmp/iceoryx2/cpsloop-<ID>.token; read only when the
    /// loop's roles were started by a launcher).
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<PathBuf>,
    /// Longest wait for the loop's processes to appear, in seconds.
    #[arg(long, default_value_t = 10.0, value_name = "SECONDS",
          value_parser = crate::cli::parse_seconds)]
    pub timeout: f64,
    /// The scenario recorded when the loop's plant publishes none (a launcher's loop, or one
    /// joined after step 0).
    #[command(flatten)]
    pub scenario: crate::cli::ScenarioArgs,
    #[command(flatten)]
    pub live: super::run::FoxgloveArgs,
}

/// `--duration S`: a positive, finite number of seconds.
fn parse_duration(arg: &str) -> Result<f64, String> {
    match arg.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => Err(format!("`{arg}`: a positive number of seconds (e.g. 2.5)")),
    }
}

/// `cpsloop record --loop ID --out FILE.mcap`: attaches, records, reports what it missed.
pub fn record_loop(a: RecordLoopArgs) -> Result<ExitCode> {
    use cpsloop_record::live::{self, StopWhen, TokenSource};
    // Served (and, with --foxglove-wait, waited for) before the loop is attached to.
    let mut server = super::run::start_live(&a.live)?;
    let shutdown = cpsloop_runtime::ipc::shutdown::Shutdown::install()?;
    let token_file = a
        .token_file
        .clone()
        .unwrap_or_else(|| cpsloop_runtime::ipc::token::token_path(&a.loop_id));
    let timeout = Duration::from_secs_f64(a.timeout.clamp(0.001, 86_400.0));
    let att = live::attach(
        &a.loop_id,
        TokenSource::File(token_file),
        timeout,
        &shutdown,
    )?;
    let loaded = live::scenario::loop_loaded(&att, &a.scenario.opts())?;
    let when = StopWhen {
        shutdown,
        duration: a.duration.map(Duration::from_secs_f64),
        role_ended: None,
    };
    let mode: cpsloop_runtime::Mode = a.mode.into();
    let live_tap = match server.as_mut() {
        Some(s) => {
            let info = LiveInfo::now(mode == cpsloop_runtime::Mode::Lockstep, &loaded, None);
            Some(Box::new(s.tap(info).context("--foxglove")?) as Box<dyn Tap>)
        }
        None => None,
    };
    let r = live::record(&att, &loaded, mode, a.out.clone(), &when, live_tap)
        .with_context(|| format!("recording loop {} into {}", a.loop_id, a.out.display()))?;
    if let Some(server) = server {
        super::run::finish_live(server);
    }
    print!("{}", r.seen.human());
    if let Some((path, bytes)) = &r.written.mcap {
        println!(
            "  wrote {} messages into {} ({:.1} MB)",
            r.written.messages,
            path.display(),
            *bytes as f64 / 1e6
        );
    }
    Ok(ExitCode::SUCCESS)
}
