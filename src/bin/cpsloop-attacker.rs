//! `cpsloop-attacker`: the attacker process of one loop (the same as `cpsloop attacker`).

fn main() -> std::process::ExitCode {
    cpsloop::proc::role_binary_main(cpsloop::runtime::RoleName::Attacker)
}
