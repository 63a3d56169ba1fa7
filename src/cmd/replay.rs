//! `cpsloop replay FILE.mcap --role controller`, and without `--role` a republish of the
//! recording on a loop's telemetry services.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use cpsloop_record::replay::{self, Verdict};
use cpsloop_record::{export, Recording};
use toml::Value;

#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// The recording (from `run --record` or `sim --record`).
    #[arg(value_name = "FILE.mcap")]
    pub file: PathBuf,
    /// The role fed with its recorded inputs and compared output by output. Without it the
    /// recording's telemetry is published again on loop `--loop` (for `cpsloop record
    /// --loop ID` or iceoryx2's tools), once a subscriber is on each telemetry channel.
    #[arg(long, value_parser = ["controller", "attacker", "plant"])]
    pub role: Option<String>,
    /// Without --role: the loop id to publish on.
    #[arg(long = "loop", value_name = "ID", required_unless_present = "role")]
    pub loop_id: Option<String>,
    /// Without --role: 1 = the recorded timing (step k at k·dt), 2 = twice as fast, 0 = as
    /// fast as the subscribers take it.
    #[arg(long, default_value_t = 1.0, value_name = "X")]
    pub speed: f64,
    /// Without --role: longest wait for the subscribers, and for room in their queues (s).
    #[arg(long, default_value_t = 10.0, value_name = "SECONDS",
          value_parser = crate::cli::parse_seconds)]
    pub timeout: f64,
    /// Change a key of the recorded scenario for the replayed role (e.g. a controller
    /// parameter, to see where its outputs part from the recording); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = cpsloop_runtime::load::parse_set)]
    pub set: Vec<(String, Value)>,
    /// Read a recording whose writer was killed up to its last complete chunk.
    #[arg(long)]
    pub partial: bool,
}

pub fn run(args: ReplayArgs) -> Result<ExitCode> {
    let rec = Recording::read(&args.file, args.partial)?;
    if let Some(why) = &rec.truncated {
        eprintln!(
            "warning: {} ends early ({why}); replaying what it holds",
            args.file.display()
        );
    }
    let Some(role) = args.role.clone() else {
        return republish(&rec, &args);
    };
    let loaded = export::load_scenario(&rec, &args.set)?;
    let replayed = match role.as_str() {
        "attacker" => cpsloop_record::replay_attacker::attacker(&rec, &loaded),
        "plant" => cpsloop_record::replay_plant::plant(&rec, &loaded),
        _ => replay::controller(&rec, &loaded),
    };
    let verdict = replayed.map_err(|e| {
        // A role replayed across steps never recorded meets a frame out of sequence.
        let end = rec.plant_steps().last().map_or(0, |p| p.step);
        match gaps_text(&rec.unrecorded_before(end)) {
            Some(gaps) => e.context(format!(
                "replaying the {role}: the recording has steps never recorded ({gaps})"
            )),
            None => e,
        }
    })?;
    println!(
        "replay --role {} of {}: {verdict}",
        role,
        args.file.display()
    );
    if let Verdict::Differs { step, .. } = &verdict {
        if let Some(gaps) = gaps_text(&rec.unrecorded_before(*step)) {
            println!(
                "  steps {gaps} before it were never recorded: the replayed {role} did not see \
                 them, so its state may part from the loop's for that reason alone"
            );
        }
    }
    Ok(match verdict {
        Verdict::Identical { .. } => ExitCode::SUCCESS,
        Verdict::Differs { .. } => ExitCode::FAILURE,
    })
}

/// Step ranges as `a..=b, c..=d` (None when there are none).
fn gaps_text(gaps: &[(u64, u64)]) -> Option<String> {
    let ranges: Vec<String> = gaps.iter().map(|(a, b)| format!("{a}..={b}")).collect();
    (!ranges.is_empty()).then(|| ranges.join(", "))
}

/// Publishes the recording's telemetry on loop `--loop`.
fn republish(rec: &Recording, args: &ReplayArgs) -> Result<ExitCode> {
    use cpsloop_record::republish::{republish, Republish};
    let loop_id = args.loop_id.clone().unwrap_or_default();
    let shutdown = cpsloop_runtime::ipc::shutdown::Shutdown::install()?;
    let r = Republish {
        loop_id,
        speed: args.speed,
        timeout: std::time::Duration::from_secs_f64(args.timeout.clamp(0.001, 86_400.0)),
    };
    let steps = republish(rec, &r, &shutdown)
        .with_context(|| format!("replaying {} on loop {}", args.file.display(), r.loop_id))?;
    println!(
        "replayed {steps} steps of {} on loop {}",
        args.file.display(),
        r.loop_id
    );
    Ok(ExitCode::SUCCESS)
}

/// A fresh folder of this process for the files a recording holds.
pub fn scratch_dir() -> Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("cpsloop-recording-{}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .map_err(|e| anyhow::anyhow!("creating {}: {e}", dir.display()))?;
    Ok(dir)
}
