//! Realtime primitives of a role's step thread, written once for the roles, the probe and
//! the bench: sleeping to absolute deadlines ([`sleep`], with its pure arithmetic in
//! [`deadline`]), the scheduling policy ([`sched`]: SCHED_FIFO where allowed, what each
//! process got), locked and pre-faulted memory ([`memory`]), a reproducible CPU load
//! ([`load`]) and the wake-up floor of this machine ([`probe`], `cpsloop rtcheck`).
//! docs/PERFORMANCE.md ("Realtime") has the measurements behind the choices.

pub mod cpu;
pub mod deadline;
pub mod load;
pub mod memory;
pub mod probe;
pub mod sched;
pub mod sleep;
