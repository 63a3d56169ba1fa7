//! `cpsloop-controller`: the controller process of one loop (the same as `cpsloop controller`).

fn main() -> std::process::ExitCode {
    cpsloop::proc::role_binary_main(cpsloop::runtime::RoleName::Controller)
}
