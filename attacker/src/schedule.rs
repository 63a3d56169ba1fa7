//! Profiles waiting to take effect at a given step (a scenario's timeline and hot swaps), in
//! step order. Only touched when a swap is scheduled or due: nothing is allocated per step.

use crate::profile::CompiledProfile;

/// A profile and the step from which it is in force.
#[derive(Debug, Clone)]
pub struct ScheduledSwap {
    /// The step from which the profile is in force.
    pub(crate) step: u64,
    /// Its index in the records' `profile` column, given when it was scheduled.
    pub(crate) index: u32,
    /// The profile.
    pub(crate) profile: CompiledProfile,
}

/// Pending swaps, sorted by step, at most one per step (a later one at the same step replaces
/// the earlier).
#[derive(Debug, Clone, Default)]
pub struct Schedule {
    pending: Vec<ScheduledSwap>,
}

impl Schedule {
    /// Schedules `profile` at `step`; returns the swap it replaced there, if any.
    pub fn insert(
        &mut self,
        step: u64,
        index: u32,
        profile: CompiledProfile,
    ) -> Option<ScheduledSwap> {
        let new = ScheduledSwap {
            step,
            index,
            profile,
        };
        let at = self.pending.partition_point(|s| s.step < step);
        match self.pending.get_mut(at) {
            Some(old) if old.step == step => Some(std::mem::replace(old, new)),
            _ => {
                self.pending.insert(at, new);
                None
            }
        }
    }

    /// The pending swaps, in step order.
    pub fn iter(&self) -> impl Iterator<Item = &ScheduledSwap> {
        self.pending.iter()
    }

    /// The next swap due at or before `step`, removed from the schedule.
    pub fn pop_due(&mut self, step: u64) -> Option<ScheduledSwap> {
        if self.pending.first().is_some_and(|s| s.step <= step) {
            Some(self.pending.remove(0))
        } else {
            None
        }
    }

    /// Swaps pending.
    pub fn len(&self) -> usize {
        self.pending.len()
    }

    /// True when no swap is pending.
    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }
}
