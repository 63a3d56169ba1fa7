//! The `cpsloop` command: thin edges around the libraries (argument parsing, logging, exit codes).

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
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| {
                tracing_subscriber::EnvFilter::new("warn,iceoryx2_bb_loggers=error")
            }),
        )
        .with_writer(std::io::stderr)
        .init();
    match cmd::dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
