//! `cpsloop-attacker`: the attacker process of one loop (the same as `cpsloop attacker`). It links the
//! runtime and the shared options only, not the reports, benches or sweeps of `cpsloop`.

fn main() -> std::process::ExitCode {
    cpsloop_cli::role_binary_main(cpsloop_runtime::RoleName::Attacker)
}
