//! Run metrics of `summary.json`, accumulated row by row (same code for sim and the loop).
//!
//! Definitions (regulation to the origin, output y = x_1):
//! IAE = ∫|x_1| dt, ISE = ∫x_1² dt, control effort = ∫v² dt (v the transmitted command),
//! `max_abs_x_last_half` = max over i and t ≥ T/2 of |x_i| (undefined, None, when the run
//! diverged or recorded no row at t ≥ T/2), inter-event times between successive
//! transmissions (the first is counted from t = 0's transmission), and the attack's impact
//! ([`crate::impact`]).

use serde::{Deserialize, Serialize};

use crate::impact::{AttackImpact, ImpactAccumulator};
use crate::telemetry::TrajectoryRow;

/// True when some |x_i| exceeds `bound` or is not finite: the loop stops before step k.
pub fn beyond_bound(x: &[f64], bound: f64) -> bool {
    x.iter().any(|v| !v.is_finite() || v.abs() > bound)
}

/// The metrics of one run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct RunMetrics {
    /// Rows recorded.
    pub steps_run: u64,
    /// ETM events: samples at which a new command v was transmitted (the first sample always is).
    pub transmissions: u64,
    /// IAE = ∫|x_1| dt over the recorded rows.
    pub iae: f64,
    /// ISE = ∫x_1² dt over the recorded rows.
    pub ise: f64,
    /// Control effort ∫v² dt of the command in force.
    pub control_effort: f64,
    /// None when the run diverged or recorded no row at t ≥ T/2 (it never measured the
    /// second half): 0 would read as perfect regulation.
    pub max_abs_x_last_half: Option<f64>,
    /// Shortest time between successive transmissions; None when fewer than two happened.
    pub min_inter_event_s: Option<f64>,
    /// Mean time between successive transmissions; None when fewer than two happened.
    pub mean_inter_event_s: Option<f64>,
    /// True when the state left the divergence bound (or stopped being finite).
    pub diverged: bool,
    /// The step at which it diverged.
    pub diverged_step: Option<u64>,
    /// The time t at which it diverged.
    pub diverged_t: Option<f64>,
    /// Residual |x − x̌| and the run per attack profile in force.
    pub attack_impact: AttackImpact,
}

/// Accumulates [`RunMetrics`] over the rows of a run.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    n: usize,
    dt: f64,
    half_t: f64,
    bound: f64,
    m: RunMetrics,
    impact: ImpactAccumulator,
    last_event_t: Option<f64>,
    inter_sum: f64,
    inter_count: u64,
}

impl MetricsAccumulator {
    /// `steps` planned rows of period `dt`; divergence when some |x_i| > `bound`.
    pub fn new(n: usize, dt: f64, steps: u64, bound: f64) -> Self {
        Self {
            n,
            dt,
            half_t: 0.5 * steps as f64 * dt,
            bound,
            m: RunMetrics::default(),
            impact: ImpactAccumulator::new(n, dt),
            last_event_t: None,
            inter_sum: 0.0,
            inter_count: 0,
        }
    }

    /// Adds one row. Returns false when the row's state is beyond the divergence bound (or
    /// not finite): the run should stop; the row is not counted.
    pub fn record(&mut self, row: &TrajectoryRow) -> bool {
        let p = &row.plant;
        let x = &p.x[..self.n];
        if beyond_bound(x, self.bound) {
            self.m.diverged = true;
            self.m.diverged_step = Some(p.step);
            self.m.diverged_t = Some(p.t);
            return false;
        }
        let m = &mut self.m;
        m.steps_run += 1;
        m.iae += x[0].abs() * self.dt;
        m.ise += x[0] * x[0] * self.dt;
        let v = row.controller.v;
        m.control_effort += v * v * self.dt;
        if p.t >= self.half_t {
            let mx = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            m.max_abs_x_last_half = Some(m.max_abs_x_last_half.map_or(mx, |b| b.max(mx)));
        }
        self.impact.record(row);
        if row.controller.event != 0 {
            m.transmissions += 1;
            if let Some(last) = self.last_event_t {
                let gap = p.t - last;
                self.inter_sum += gap;
                self.inter_count += 1;
                m.min_inter_event_s = Some(m.min_inter_event_s.map_or(gap, |g| g.min(gap)));
            }
            self.last_event_t = Some(p.t);
        }
        true
    }

    /// Marks divergence found outside [`MetricsAccumulator::record`] (e.g. a non-finite
    /// integration) at step k, time t.
    pub fn mark_diverged(&mut self, step: u64, t: f64) {
        self.m.diverged = true;
        self.m.diverged_step = Some(step);
        self.m.diverged_t = Some(t);
    }

    /// The metrics of the rows recorded so far (the last-half maximum dropped if the run diverged).
    pub fn finish(&self) -> RunMetrics {
        let mut m = self.m.clone();
        if m.diverged {
            m.max_abs_x_last_half = None;
        }
        m.attack_impact = self.impact.finish();
        if self.inter_count > 0 {
            m.mean_inter_event_s = Some(self.inter_sum / self.inter_count as f64);
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(step: u64, dt: f64, x1: f64, event: bool) -> TrajectoryRow {
        let mut r = TrajectoryRow::default();
        r.plant.step = step;
        r.plant.t = step as f64 * dt;
        r.plant.x[0] = x1;
        r.controller.event = event as u32;
        r.controller.v = 2.0;
        r
    }

    #[test]
    fn integrals_inter_events_and_divergence() {
        let mut acc = MetricsAccumulator::new(2, 0.5, 4, 10.0);
        assert!(acc.record(&row(0, 0.5, 1.0, true)));
        assert!(acc.record(&row(1, 0.5, -2.0, false)));
        assert!(acc.record(&row(2, 0.5, 3.0, true)));
        assert!(acc.record(&row(3, 0.5, 0.5, true)));
        let m = acc.finish();
        assert_eq!(m.transmissions, 3);
        assert_eq!(m.iae, 0.5 * (1.0 + 2.0 + 3.0 + 0.5));
        assert_eq!(m.ise, 0.5 * (1.0 + 4.0 + 9.0 + 0.25));
        assert_eq!(m.control_effort, 4.0 * 4.0 * 0.5);
        assert_eq!(m.max_abs_x_last_half, Some(3.0)); // t >= 1.0: rows 2 and 3
        assert_eq!(m.min_inter_event_s, Some(0.5));
        assert_eq!(m.mean_inter_event_s, Some(0.75));
        assert!(!acc.record(&row(4, 0.5, 11.0, false)));
        let m = acc.finish();
        assert!(m.diverged);
        assert_eq!(m.diverged_step, Some(4));
        assert_eq!(m.steps_run, 4);
        assert_eq!(m.max_abs_x_last_half, None, "a diverged run has no band");
        assert_eq!(m.attack_impact.segments[0].steps, 4);
    }

    #[test]
    fn a_run_stopped_before_half_time_has_no_band() {
        let mut acc = MetricsAccumulator::new(2, 0.5, 4, 10.0);
        assert!(acc.record(&row(0, 0.5, 1.0, true)));
        assert!(acc.record(&row(1, 0.5, 0.0, false)));
        let m = acc.finish();
        assert!(!m.diverged);
        assert_eq!(m.max_abs_x_last_half, None);
        let json = serde_json::to_value(&m).expect("serialise");
        assert!(json["max_abs_x_last_half"].is_null());
    }
}
