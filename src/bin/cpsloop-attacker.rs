//! `cpsloop-attacker`: the attacker process of one loop (the same as `cpsloop attacker`).

fn main() -> std::process::ExitCode {
    cpsloop::cli::role_binary_main(cpsloop::runtime::RoleName::Attacker)
}
