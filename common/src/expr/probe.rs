//! Probe points at which user expressions are checked before a run: t every 10 ms over
//! [0, T], at a few states in [−2, 2]ⁿ.

use crate::MAX_ORDER;

/// Probe values of the states (rotated between neighbouring states).
pub const PROBE_VALUES: [f64; 6] = [0.0, 1.0, -1.0, 2.0, -2.0, 0.5];

/// Spacing of the probe times in seconds.
pub const PROBE_SPACING: f64 = 0.01;

/// Probe times over [0, horizon]: every [`PROBE_SPACING`], at most `max_points + 1` of them.
pub fn probe_times(horizon: f64, max_points: usize) -> impl Iterator<Item = f64> {
    let horizon = if horizon.is_finite() && horizon > 0.0 {
        horizon
    } else {
        0.0
    };
    let points = ((horizon / PROBE_SPACING).ceil() as usize).clamp(1, max_points.max(1));
    (0..=points).map(move |j| horizon * j as f64 / points as f64)
}

/// Probe state number `p` (0..[`PROBE_VALUES`].len()); entries past n are 0. Slot n holds the
/// next value in the rotation (for a further probed variable such as a command).
pub fn probe_state(p: usize, n: usize) -> [f64; MAX_ORDER + 1] {
    let mut x = [0.0; MAX_ORDER + 1];
    for (i, slot) in x.iter_mut().enumerate().take(n.min(MAX_ORDER) + 1) {
        *slot = PROBE_VALUES[(p + i) % PROBE_VALUES.len()];
    }
    x
}
