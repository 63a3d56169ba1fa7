//! The `cpsloop` command: thin edges around the libraries (argument parsing, logging, exit codes).

mod cli;
mod cmd;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = cmd::Cli::parse();
    if cli.prints_only() {
        // Like other command-line tools, end quietly when the reader of stdout goes away
        // (`cpsloop attack list | head`) instead of panicking on a broken pipe. Not for the
        // loop's processes, whose iceoryx2 sockets must keep Rust's "ignore SIGPIPE".
        // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
        unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    }
    // A role started by hand says what it waits for; one started by `run` stays quiet.
    cpsloop_runtime::logging::init(!cli.started_by_hand());
    match cmd::dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
