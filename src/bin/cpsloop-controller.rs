//! `cpsloop-controller`: the controller process of one loop (the same as `cpsloop controller`). It links the
//! runtime and the shared options only, not the reports, benches or sweeps of `cpsloop`.

fn main() -> std::process::ExitCode {
    cpsloop_cli::role_binary_main(cpsloop_runtime::RoleName::Controller)
}
