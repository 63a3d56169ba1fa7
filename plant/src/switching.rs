//! The switching signal σ(t) ∈ {1..M} of model (1) (the paper shows it only as Fig. 6):
//! periodic with per-mode dwell times, an explicit schedule, or random with dwell times
//! drawn from the scenario seed. σ of a negative or non-finite time is σ(0).

use cpsloop_common::rng::SplitMix64;
use cpsloop_common::scenario::SwitchingSpec;

use crate::error::PlantError;

/// Mixed into the seed so the switching stream differs from other users of the same seed.
const STREAM: u64 = 0x5357_4954_4348_494E;

/// The switching signal σ(t) of model (1), built from its spec.
#[derive(Debug, Clone)]
pub struct Switching {
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    /// Mode s + 1 on [ends[s−1], ends[s]) modulo the period ends[M−1] (ends[−1] = 0).
    Periodic {
        ends: Vec<f64>,
    },
    Schedule {
        times: Vec<f64>,
        modes: Vec<u32>,
    },
    Random(Random),
}

/// Random switching, generated lazily: the current interval [start, end) and its mode.
#[derive(Debug, Clone)]
struct Random {
    modes: u32,
    min_dwell: f64,
    max_dwell: f64,
    seed: u64,
    rng: SplitMix64,
    start: f64,
    end: f64,
    mode: u32,
}

impl Random {
    fn new(modes: u32, min_dwell: f64, max_dwell: f64, seed: u64) -> Self {
        let mut r = Self {
            modes,
            min_dwell,
            max_dwell,
            seed,
            rng: SplitMix64::new(seed ^ STREAM),
            start: 0.0,
            end: 0.0,
            mode: 1,
        };
        r.reset();
        r
    }

    /// Back to t = 0: mode 1 for the first drawn dwell.
    fn reset(&mut self) {
        self.rng = SplitMix64::new(self.seed ^ STREAM);
        self.start = 0.0;
        self.mode = 1;
        self.end = if self.modes > 1 {
            self.draw_dwell()
        } else {
            f64::INFINITY
        };
    }

    fn draw_dwell(&mut self) -> f64 {
        if self.max_dwell > self.min_dwell {
            self.rng.uniform(self.min_dwell, self.max_dwell)
        } else {
            self.min_dwell
        }
    }

    /// The next interval: a different mode, uniformly among the other M − 1, then its dwell.
    fn advance(&mut self) {
        let k = self.rng.below(u64::from(self.modes - 1)) as u32 + 1;
        self.mode = (self.mode - 1 + k) % self.modes + 1;
        self.start = self.end;
        self.end = self.start + self.draw_dwell();
    }

    fn mode(&mut self, t: f64) -> u32 {
        if t < self.start {
            self.reset();
        }
        while t >= self.end {
            self.advance();
        }
        self.mode
    }
}

impl Switching {
    /// `modes` is M; `seed` is the scenario seed (used by random switching only).
    pub fn new(spec: &SwitchingSpec, modes: usize, seed: u64) -> Result<Self, PlantError> {
        let err = |m: String| Err(PlantError::Switching(m));
        let m = match u32::try_from(modes) {
            Ok(m) if m >= 1 => m,
            _ => return err(format!("{modes} modes: at least 1")),
        };
        let kind = match spec {
            SwitchingSpec::Periodic { dwell } => {
                if dwell.len() != modes {
                    return err(format!(
                        "periodic: {} dwell times for {modes} modes",
                        dwell.len()
                    ));
                }
                let mut ends = Vec::with_capacity(modes);
                let mut acc = 0.0;
                for (s, d) in dwell.iter().enumerate() {
                    if !(d.is_finite() && *d > 0.0) {
                        return err(format!("periodic: dwell[{s}] = {d}, a finite number > 0"));
                    }
                    acc += d;
                    ends.push(acc);
                }
                if !acc.is_finite() {
                    return err("periodic: the period is not finite".into());
                }
                Kind::Periodic { ends }
            }
            SwitchingSpec::Schedule {
                times,
                modes: sched,
            } => {
                if times.is_empty() || times.len() != sched.len() {
                    return err(format!(
                        "schedule: {} times and {} modes",
                        times.len(),
                        sched.len()
                    ));
                }
                if times[0] != 0.0 {
                    return err(format!("schedule: times[0] = {}, must be 0", times[0]));
                }
                for (j, w) in times.windows(2).enumerate() {
                    if !(w[1] > w[0] && w[1].is_finite()) {
                        return err(format!(
                            "schedule: times[{}] = {}, strictly increasing and finite",
                            j + 1,
                            w[1]
                        ));
                    }
                }
                if let Some((j, s)) = sched.iter().enumerate().find(|(_, s)| **s == 0 || **s > m) {
                    return err(format!("schedule: modes[{j}] = {s}, a mode in 1..={m}"));
                }
                Kind::Schedule {
                    times: times.clone(),
                    modes: sched.clone(),
                }
            }
            SwitchingSpec::Random {
                min_dwell,
                max_dwell,
            } => {
                if !(min_dwell.is_finite() && *min_dwell > 0.0) {
                    return err(format!(
                        "random: min_dwell = {min_dwell}, a finite number > 0"
                    ));
                }
                if !(max_dwell.is_finite() && max_dwell >= min_dwell) {
                    return err(format!(
                        "random: max_dwell = {max_dwell}, a finite number ≥ min_dwell"
                    ));
                }
                Kind::Random(Random::new(m, *min_dwell, *max_dwell, seed))
            }
        };
        Ok(Self { kind })
    }

    /// σ(t). Random switching generates its switching times lazily as t advances (a query
    /// before the current interval regenerates from the seed), so the answer is a
    /// deterministic function of t and the seed alone; `&mut` only for that cache.
    pub fn mode(&mut self, t: f64) -> u32 {
        let t = if t.is_finite() && t > 0.0 { t } else { 0.0 };
        match &mut self.kind {
            Kind::Periodic { ends } => {
                let period = ends[ends.len() - 1];
                let tau = t.rem_euclid(period);
                let idx = ends.partition_point(|&e| e <= tau).min(ends.len() - 1);
                idx as u32 + 1
            }
            Kind::Schedule { times, modes } => {
                let idx = times.partition_point(|&s| s <= t);
                modes[idx.saturating_sub(1)]
            }
            Kind::Random(r) => r.mode(t),
        }
    }
}

#[cfg(test)]
mod tests;
