//! `cpsloop replay FILE.mcap --role controller`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use cpsloop::record::replay::{self, Verdict};
use cpsloop::record::{export, Recording};
use toml::Value;

#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// The recording (from `run --record` or `sim --record`).
    #[arg(value_name = "FILE.mcap")]
    pub file: PathBuf,
    /// The role fed with its recorded inputs and compared output by output.
    #[arg(long, value_parser = ["controller", "attacker", "plant"])]
    pub role: String,
    /// Change a key of the recorded scenario for the replayed role (e.g. a controller
    /// parameter, to see where its outputs part from the recording); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = cpsloop::load::parse_set)]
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
    let dir = scratch_dir()?;
    let loaded = export::load_scenario(&rec, &dir, args.set);
    let _ = std::fs::remove_dir_all(&dir);
    let loaded = loaded?;
    let verdict = match args.role.as_str() {
        "attacker" => cpsloop::record::replay_attacker::attacker(&rec, &loaded)?,
        "plant" => cpsloop::record::replay_plant::plant(&rec, &loaded)?,
        _ => replay::controller(&rec, &loaded)?,
    };
    println!(
        "replay --role {} of {}: {verdict}",
        args.role,
        args.file.display()
    );
    Ok(match verdict {
        Verdict::Identical { .. } => ExitCode::SUCCESS,
        Verdict::Differs { .. } => ExitCode::FAILURE,
    })
}

/// A fresh folder of this process for the files a recording holds.
pub fn scratch_dir() -> Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("cpsloop-recording-{}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .map_err(|e| anyhow::anyhow!("creating {}: {e}", dir.display()))?;
    Ok(dir)
}
