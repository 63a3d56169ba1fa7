//! `cpsloop attack list|show`.

use std::process::ExitCode;

use anyhow::Result;
use clap::Subcommand;
use cpsloop_attacker::{builtin, builtin_profile};

#[derive(Debug, Subcommand)]
pub enum AttackAction {
    /// Every built-in profile with a one-line description.
    List,
    /// Print a built-in profile's TOML (a starting point for your own profile files).
    Show { name: String },
}

pub fn run(action: AttackAction) -> Result<ExitCode> {
    match action {
        AttackAction::List => {
            for name in builtin::builtin_names() {
                let spec = builtin_profile(name)?;
                println!("{name:<14} {}", spec.description);
            }
        }
        AttackAction::Show { name } => {
            builtin_profile(&name)?;
            print!("{}", builtin::builtin_toml(&name).unwrap_or_default());
        }
    }
    Ok(ExitCode::SUCCESS)
}
