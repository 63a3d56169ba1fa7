//! `cpsloop keygen PATH`: writes a fresh frame key file (32 random bytes as 64 hex digits,
//! mode 0600) for roles started by hand on several hosts: each is given `--key-file PATH`
//! (the file copied to every host), and the network channels' frames are sealed with it
//! (docs/security.md). An existing file is never overwritten.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use cpsloop_runtime::transport::key_file;

#[derive(Debug, Clone, Args)]
pub struct KeygenArgs {
    /// The key file to create (refused if it exists).
    #[arg(value_name = "PATH")]
    pub path: PathBuf,
}

pub fn run(args: KeygenArgs) -> Result<ExitCode> {
    key_file::generate(&args.path)?;
    println!(
        "wrote {} (mode 0600): copy it to every host and give each role --key-file {}",
        args.path.display(),
        args.path.display()
    );
    Ok(ExitCode::SUCCESS)
}
