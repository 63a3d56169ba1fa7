//! The integration tests, one test binary (`cargo test --release --test it`; one module with
//! `cargo test --release --test it zenoh::`). They share one process: see the shared test
//! library in `tests/support/` for what that asks of them (loop ids, the machine lock).
//!
//! Modules that need Zenoh (its transport, `--transport zenoh`, `--zenoh-channels`,
//! `--link-fault`) are compiled with the `zenoh` feature only, so that
//! `cargo test -p cpsloop --no-default-features` builds the rest.

#[path = "../support/mod.rs"]
mod support;

mod attack_check;
mod attack_profiles;
mod bad_options;
mod basin;
mod by_hand;
mod claims;
mod doc_commands;
mod examples;
mod fault_injection;
mod foxglove;
mod foxglove_budget;
mod frame_layout;
mod full_disk;
mod fuzz_parsing;
mod held_commands;
mod hostile_files;
#[cfg(feature = "zenoh")]
mod hostile_peers;
mod hot_swap;
mod launcher_death;
mod layering;
#[cfg(feature = "zenoh")]
mod link_faults;
mod loop_ipc;
mod no_alloc;
mod outputs;
mod realtime;
mod record_loop;
mod record_loop_profiles;
mod record_loop_replay;
mod record_loop_roles;
mod recording;
mod reliability;
mod report;
mod resilience;
mod sim;
mod squatters;
mod sweep;
mod uds_transport;
#[cfg(feature = "zenoh")]
mod zenoh;
#[cfg(feature = "zenoh")]
mod zenoh_netns;
