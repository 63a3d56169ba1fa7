//! `cpsloop-plant`: the plant process of one loop (the same as `cpsloop plant`).

fn main() -> std::process::ExitCode {
    cpsloop::cli::role_binary_main(cpsloop::runtime::RoleName::Plant)
}
