//! `summary.swaps` from the recorded rows: a swap is where the row's profile index changes.
//! Used alike by `sim` and by the launcher of `run`, so both list the same swaps.

use crate::summary::Swap;

/// The attack-profile swaps seen in the recorded rows (`summary.swaps`).
#[derive(Debug, Clone, Default)]
pub struct SwapTracker {
    last: u32,
    /// The swaps, in step order.
    pub swaps: Vec<Swap>,
}

impl SwapTracker {
    /// One recorded row: its step, time and profile index; `name` gives the profile's name
    /// and the node id of its sender (0: none), only asked for when the index changed.
    pub fn observe(
        &mut self,
        step: u64,
        t: f64,
        index: u32,
        name: impl FnOnce() -> (String, u128),
    ) {
        if index != self.last {
            self.last = index;
            let (profile, sender) = name();
            self.swaps.push(Swap {
                step,
                t,
                profile,
                index,
                sender: (sender != 0).then(|| format!("{sender:032x}")),
            });
        }
    }
}
