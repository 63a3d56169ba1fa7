//! Attack impact and stealth over a run, from the trajectory rows (same code for sim and the
//! loop):
//!
//! - `residual_max_abs` = max over i and every recorded step of |x_i − x̌_i|: how far the
//!   state the controller saw was from the true one. A stealthy attack keeps it small (or x̌
//!   ordinary-looking) while the true state drifts.
//! - `segments`: the run cut where the attack profile in force changes (the trajectory's
//!   `profile` column; the first segment is the launch profile). Each has its IAE (∫|x_1| dt
//!   over the segment) and max over i of |x_i| over the segment.

use serde::{Deserialize, Serialize};

use crate::telemetry::TrajectoryRow;

/// One stretch of a run under one attack profile.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Segment {
    /// Index of the profile in force (0: the launch profile, then one per swap).
    pub profile: u32,
    /// The segment's first recorded step.
    pub from_step: u64,
    /// The time t of that step.
    pub from_t: f64,
    /// Recorded steps in the segment.
    pub steps: u64,
    /// ∫|x_1| dt over the segment.
    pub iae: f64,
    /// max over i and the segment of |x_i|.
    pub max_abs_x: f64,
}

/// Impact and stealth metrics of one run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct AttackImpact {
    /// max over i and the recorded steps of |x_i − x̌_i| (None before any row).
    pub residual_max_abs: Option<f64>,
    /// The run per profile in force, in time order.
    pub segments: Vec<Segment>,
}

/// Accumulates [`AttackImpact`] row by row.
#[derive(Debug, Clone)]
pub struct ImpactAccumulator {
    n: usize,
    dt: f64,
    impact: AttackImpact,
}

impl ImpactAccumulator {
    /// Order `n`, sample period `dt`.
    pub fn new(n: usize, dt: f64) -> Self {
        Self {
            n,
            dt,
            impact: AttackImpact::default(),
        }
    }

    /// Adds one recorded row.
    pub fn record(&mut self, row: &TrajectoryRow) {
        let x = &row.plant.x[..self.n];
        let xa = &row.attack.x_attacked[..self.n];
        let residual = x
            .iter()
            .zip(xa)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let r = &mut self.impact.residual_max_abs;
        *r = Some(r.map_or(residual, |m| m.max(residual)));
        let profile = row.attack.profile;
        let segs = &mut self.impact.segments;
        if segs.last().is_none_or(|s| s.profile != profile) {
            segs.push(Segment {
                profile,
                from_step: row.plant.step,
                from_t: row.plant.t,
                ..Segment::default()
            });
        }
        if let Some(s) = segs.last_mut() {
            s.steps += 1;
            s.iae += x[0].abs() * self.dt;
            s.max_abs_x = x.iter().fold(s.max_abs_x, |m, v| m.max(v.abs()));
        }
    }

    /// The metrics of the rows recorded so far.
    pub fn finish(&self) -> AttackImpact {
        self.impact.clone()
    }
}

/// The impact metrics of `rows` (order `n`, sample period `dt`).
pub fn attack_impact<'a>(
    rows: impl IntoIterator<Item = &'a TrajectoryRow>,
    n: usize,
    dt: f64,
) -> AttackImpact {
    let mut acc = ImpactAccumulator::new(n, dt);
    for r in rows {
        acc.record(r);
    }
    acc.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(step: u64, x: [f64; 2], xa: [f64; 2], profile: u32) -> TrajectoryRow {
        let mut r = TrajectoryRow::default();
        r.plant.step = step;
        r.plant.t = step as f64 * 0.5;
        r.plant.x[..2].copy_from_slice(&x);
        r.attack.x_attacked[..2].copy_from_slice(&xa);
        r.attack.profile = profile;
        r
    }

    #[test]
    fn residual_and_segments_by_hand() {
        let rows = [
            row(0, [1.0, -2.0], [1.0, -2.0], 0),
            row(1, [-0.5, 0.25], [0.0, 0.25], 0), // residual 0.5
            row(2, [3.0, 1.0], [3.0, 0.0], 1),    // residual 1.0
            row(3, [-1.0, -4.0], [-1.0, -3.5], 1),
            row(4, [0.5, 0.0], [0.5, 0.0], 2),
        ];
        let m = attack_impact(&rows, 2, 0.5);
        assert_eq!(m.residual_max_abs, Some(1.0));
        let want = [
            (0, 0, 0.0, 2, 0.5 * (1.0 + 0.5), 2.0),
            (1, 2, 1.0, 2, 0.5 * (3.0 + 1.0), 4.0),
            (2, 4, 2.0, 1, 0.5 * 0.5, 0.5),
        ];
        assert_eq!(m.segments.len(), want.len());
        for (s, (profile, from_step, from_t, steps, iae, max)) in m.segments.iter().zip(want) {
            assert_eq!(
                (
                    s.profile,
                    s.from_step,
                    s.from_t,
                    s.steps,
                    s.iae,
                    s.max_abs_x
                ),
                (profile, from_step, from_t, steps, iae, max)
            );
        }
    }

    #[test]
    fn only_the_first_n_states_count_and_no_rows_is_none() {
        let mut r = row(0, [0.0, 0.0], [0.0, 0.0], 0);
        r.plant.x[2] = 9.0; // beyond n = 2
        let m = attack_impact([&r], 2, 0.1);
        assert_eq!(m.residual_max_abs, Some(0.0));
        assert_eq!(m.segments[0].max_abs_x, 0.0);
        assert_eq!(attack_impact([], 2, 0.1), AttackImpact::default());
    }
}
