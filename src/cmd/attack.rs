//! `cpsloop attack list|show|check|set|status`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use cpsloop_attacker::windows::windows_in_past;
use cpsloop_attacker::{builtin, builtin_profile, compile_text, parse_profile, CompileContext};
use cpsloop_common::error::Sig;
use cpsloop_common::scenario::Scenario;
use cpsloop_runtime::load::profile_text;
use cpsloop_runtime::swap::client::{load_token, request_status, request_swap, SwapReply};
use cpsloop_runtime::swap::SwapAt;
use cpsloop_runtime::text::count;

#[derive(Debug, Subcommand)]
pub enum AttackAction {
    /// Every built-in profile with a one-line description.
    List,
    /// Print a built-in profile's TOML (a starting point for your own profile files).
    Show { name: String },
    /// Validate a profile offline, for a scenario's order n, dt and horizon T (every error).
    Check(CheckArgs),
    /// Swap the attack profile of a running loop (hot swap; the attacker validates it).
    Set(SetArgs),
    /// Show the profile in force in a running loop and its pending swaps.
    Status(StatusArgs),
}

#[derive(Debug, Args)]
pub struct StatusArgs {
    /// Loop id of the running loop (`cpsloop run --loop ID`).
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: String,
    /// The run's token file (default: the loop's, /tmp/iceoryx2/cpsloop-<ID>.token).
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<PathBuf>,
    /// Longest wait for the attacker's answer, in seconds.
    #[arg(long, default_value_t = 5.0, value_name = "SECONDS",
          value_parser = crate::cli::parse_seconds)]
    pub timeout: f64,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// A profile file (or a built-in name).
    #[arg(value_name = "FILE", value_parser = crate::cli::parse_attack)]
    pub profile: String,
    /// Scenario file whose n, dt, T and seed the profile is checked for (default: the built-in
    /// paper example).
    #[arg(long, value_name = "FILE", value_parser = crate::cli::parse_scenario_path)]
    pub scenario: Option<PathBuf>,
    /// Check it as swapped in at t = T seconds: warn about windows already over by then
    /// (windows count seconds of the run, not of the profile).
    #[arg(long, value_name = "T")]
    pub at_time: Option<f64>,
}

/// Prints a warning for each window of `spec` over when it comes into force at `t`.
fn warn_windows_in_past(spec: &cpsloop_common::profile::AttackProfileSpec, t: f64) -> usize {
    let past = windows_in_past(spec, t);
    for w in &past {
        eprintln!("warning: profile `{}`: {w}", spec.name);
    }
    past.len()
}

#[derive(Debug, Args)]
pub struct SetArgs {
    /// A built-in name (see `cpsloop attack list`) or a profile file.
    #[arg(value_name = "NAME|FILE", value_parser = crate::cli::parse_attack)]
    pub profile: String,
    /// Loop id of the running loop (`cpsloop run --loop ID`).
    #[arg(long = "loop", value_name = "ID")]
    pub loop_id: String,
    /// Take effect exactly at step K (refused if the loop is already past it).
    #[arg(long, value_name = "K", conflicts_with = "at_time")]
    pub at_step: Option<u64>,
    /// Take effect at the first step with t ≥ T seconds.
    #[arg(long, value_name = "T")]
    pub at_time: Option<f64>,
    /// The run's token file (default: the loop's, /tmp/iceoryx2/cpsloop-<ID>.token; the
    /// launcher also writes it as run.token into its output folder).
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<PathBuf>,
    /// Longest wait for the attacker's answer, in seconds.
    #[arg(long, default_value_t = 5.0, value_name = "SECONDS",
          value_parser = crate::cli::parse_seconds)]
    pub timeout: f64,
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
        AttackAction::Check(a) => return check(&a),
        AttackAction::Set(a) => return set(&a),
        AttackAction::Status(a) => {
            let token = load_token(&a.loop_id, a.token_file.as_deref())?;
            let timeout = Duration::from_secs_f64(a.timeout.clamp(0.01, 3600.0));
            println!("{}", request_status(&a.loop_id, &token, timeout)?);
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn check(a: &CheckArgs) -> Result<ExitCode> {
    let scenario = match &a.scenario {
        Some(path) => {
            let text = cpsloop_runtime::input::read_input(path)
                .map_err(|e| anyhow::anyhow!("reading scenario file {e}"))?;
            Scenario::from_toml(&text, &[])
                .with_context(|| format!("scenario file {}", path.display()))?
        }
        None => Scenario::default_scenario(),
    };
    let ctx = CompileContext {
        n: scenario.plant.order,
        dt: scenario.dt,
        horizon: scenario.horizon(),
        seed: scenario.seed,
    };
    let (text, _) = profile_text(&a.profile, None)?;
    match compile_text(&text, &a.profile, &ctx) {
        Ok(p) => {
            println!(
                "ok: {} ({})",
                p.name,
                count(p.components.len() as u64, "component")
            );
            if let Some(t) = a.at_time {
                let spec = parse_profile(&text, &a.profile)?;
                warn_windows_in_past(&spec, t);
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            let errors = e.errors();
            eprintln!("{}: {} error(s):", a.profile, errors.len());
            for err in errors {
                eprintln!("  - {err}");
            }
            Ok(ExitCode::FAILURE)
        }
    }
}

fn set(a: &SetArgs) -> Result<ExitCode> {
    let (text, _) = profile_text(&a.profile, None)?;
    // The client knows the time of an --at-time swap: it says so before it asks the loop
    // (the attacker's answer repeats it for every kind of swap).
    if let (Some(t), Ok(spec)) = (a.at_time, parse_profile(&text, &a.profile)) {
        warn_windows_in_past(&spec, t);
    }
    let at = match (a.at_step, a.at_time) {
        (Some(k), _) => SwapAt::Step(k),
        (None, Some(t)) => SwapAt::Time(t),
        (None, None) => SwapAt::Next,
    };
    let timeout = Duration::from_secs_f64(a.timeout.clamp(0.01, 3600.0));
    let token = load_token(&a.loop_id, a.token_file.as_deref())?;
    match request_swap(&a.loop_id, &token, &text, at, timeout)? {
        SwapReply::Accepted {
            step,
            t,
            index,
            profile,
            replaced,
            warnings,
        } => {
            let t = (t * 1e9).round() / 1e9;
            println!(
                "accepted: profile `{profile}` in force from step {step} (t = {} s), \
                 profile index {index} in trajectory.csv",
                Sig(t)
            );
            if let Some((old, name)) = replaced {
                println!(
                    "it replaces the swap to `{name}` (profile index {old}) that was pending \
                     at the same step: that one never takes effect"
                );
            }
            // The attacker knows the swap's time in every case (--at-step, next step); an
            // --at-time swap was warned about above.
            if a.at_time.is_none() {
                for w in warnings {
                    eprintln!("warning: {w}");
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        SwapReply::Refused(reason) => {
            eprintln!("refused: {reason}\nthe running profile stays in force");
            Ok(ExitCode::FAILURE)
        }
    }
}
