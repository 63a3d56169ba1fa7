//! `cpsloop clean [--loop ID] [--out DIR]`: removes what earlier crashed runs left behind:
//! iceoryx2 resources of dead nodes, the lock and token files of launchers that are gone, and
//! temporaries of writers that died in an output folder.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use cpsloop_runtime::ipc::cleanup::{alive_nodes, loop_services, remove_dead_nodes};
use cpsloop_runtime::launcher::stale_files::remove_stale_loop_files;
use cpsloop_runtime::output::remove_stale_temporaries;

#[derive(Debug, Clone, Args)]
pub struct CleanArgs {
    /// Only this loop (default: every cpsloop loop).
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: Option<String>,
    /// Output folder whose stale `*.<pid>.<n>.tmp` files to remove (repeatable; default:
    /// out/run and out/sim).
    #[arg(long, value_name = "DIR")]
    pub out: Vec<PathBuf>,
}

/// Removes the stale temporaries of every output folder asked for.
fn clean_outputs(dirs: &[PathBuf]) -> Result<()> {
    let default = [PathBuf::from("out/run"), PathBuf::from("out/sim")];
    let dirs = if dirs.is_empty() { &default[..] } else { dirs };
    for dir in dirs {
        for path in remove_stale_temporaries(dir)? {
            println!(
                "removed {} (its writer is no longer running)",
                path.display()
            );
        }
    }
    Ok(())
}

pub fn run(args: CleanArgs) -> Result<ExitCode> {
    if let Some(id) = &args.loop_id {
        cpsloop_common::naming::validate_loop_id(id)?;
    }
    let removed = remove_dead_nodes(args.loop_id.as_deref())?;
    for name in &removed {
        println!("removed the stale resources of dead node {name}");
    }
    // After the dead nodes: a token stays while a node of its loop is alive.
    let files = remove_stale_loop_files(args.loop_id.as_deref())?;
    for path in &files.removed {
        println!("removed {} (its launcher is gone)", path.display());
    }
    for (path, why) in &files.kept {
        println!("left alone: {} ({why})", path.display());
    }
    if removed.is_empty() && files.removed.is_empty() {
        println!("nothing to remove: no dead cpsloop nodes, no stale lock or token files");
    }
    if let Some(id) = &args.loop_id {
        let alive = alive_nodes(id)?;
        if !alive.is_empty() {
            println!("still running (left alone): {}", alive.join(", "));
        }
        let services = loop_services(id)?;
        if alive.is_empty() && !services.is_empty() {
            println!(
                "services without any node (iceoryx2 removes them with their last node): {}",
                services.join(", ")
            );
        }
    }
    clean_outputs(&args.out)?;
    Ok(ExitCode::SUCCESS)
}
