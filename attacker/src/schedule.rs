//! Profiles waiting to take effect at a given step (a scenario's timeline and hot swaps), in
//! step order. Only touched when a swap is scheduled or due: nothing is allocated per step.

use crate::profile::CompiledProfile;

/// A profile and the step from which it is in force.
#[derive(Debug, Clone)]
pub struct ScheduledSwap {
    pub step: u64,
    pub profile: CompiledProfile,
}

/// Pending swaps, sorted by step (equal steps keep their scheduling order: the last wins).
#[derive(Debug, Clone, Default)]
pub struct Schedule {
    pending: Vec<ScheduledSwap>,
}

impl Schedule {
    pub fn insert(&mut self, step: u64, profile: CompiledProfile) {
        let at = self.pending.partition_point(|s| s.step <= step);
        self.pending.insert(at, ScheduledSwap { step, profile });
    }

    /// The next swap due at or before `step`, removed from the schedule.
    pub fn pop_due(&mut self, step: u64) -> Option<ScheduledSwap> {
        if self.pending.first().is_some_and(|s| s.step <= step) {
            Some(self.pending.remove(0))
        } else {
            None
        }
    }

    /// Number of pending swaps due at or before `step`.
    pub fn due_by(&self, step: u64) -> usize {
        self.pending.partition_point(|s| s.step <= step)
    }

    pub fn len(&self) -> usize {
        self.pending.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }
}
