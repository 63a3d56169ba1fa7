//! The log subscriber of every cpsloop process: stderr, `RUST_LOG` if set, colour only on a
//! terminal (no escape codes in redirected logs).

use std::io::IsTerminal;

/// Installs the subscriber. `quiet = false` (a role started by hand) also shows cpsloop's
/// info lines by default, such as which peers the role is waiting for.
pub fn init(quiet: bool) {
    let default = if quiet {
        "warn,iceoryx2_bb_loggers=error"
    } else {
        "warn,cpsloop=info,iceoryx2_bb_loggers=error"
    };
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default)),
        )
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr)
        .init();
}

/// Whether this role process was started by hand rather than by `cpsloop run` (which passes
/// its pid in the environment).
pub fn role_started_by_hand() -> bool {
    std::env::var_os(crate::proc::LAUNCHER_PID_ENV).is_none()
}
