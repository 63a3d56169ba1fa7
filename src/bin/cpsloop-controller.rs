//! `cpsloop-controller`: the controller process of one loop (the same as `cpsloop controller`).

fn main() -> std::process::ExitCode {
    cpsloop::cli::role_binary_main(cpsloop::runtime::RoleName::Controller)
}
