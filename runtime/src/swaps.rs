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

/// The steps the attacker applied its hot swaps at (`applied`: profile index and step, from
/// the swap log it keeps), over the steps the telemetry showed them at: equal in lockstep; in
/// realtime a swap whose first rows were lost is seen later. A swap the log does not hold (the
/// scenario's timeline) keeps the step of its row.
pub fn applied_steps(swaps: &mut [Swap], applied: &[(u32, u64)], dt: f64) {
    for s in swaps.iter_mut() {
        if let Some(&(_, step)) = applied.iter().find(|&&(i, k)| i == s.index && k <= s.step) {
            s.step = step;
            s.t = step as f64 * dt;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn swap(step: u64, index: u32) -> Swap {
        Swap {
            step,
            t: step as f64 * 1e-3,
            profile: "p".into(),
            index,
            sender: None,
        }
    }

    #[test]
    fn a_swap_seen_late_gets_the_step_the_attacker_applied_it_at() {
        let mut swaps = vec![swap(2000, 1), swap(5023, 2)];
        applied_steps(&mut swaps, &[(2, 5000)], 1e-3);
        // The timeline's swap (not in the log) is untouched; the hot swap moves to 5000.
        assert_eq!((swaps[0].step, swaps[1].step), (2000, 5000));
        assert!((swaps[1].t - 5.0).abs() < 1e-12);
    }
}
