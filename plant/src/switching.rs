//! The switching signal σ(t) ∈ {1..M} of model (1) (the paper shows it only as Fig. 6):
//! periodic with per-mode dwell times, an explicit schedule, or random with dwell times
//! drawn from the scenario seed. σ of a negative or non-finite time is σ(0).

use cpsloop_common::rng::SplitMix64;
use cpsloop_common::scenario::SwitchingSpec;

use crate::error::PlantError;

/// Mixed into the seed so the switching stream differs from other users of the same seed.
const STREAM: u64 = 0x5357_4954_4348_494E;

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
mod tests {
    use super::*;

    #[test]
    fn periodic_modes_at_given_times() {
        let mut s = Switching::new(
            &SwitchingSpec::Periodic {
                dwell: vec![2.2, 1.8],
            },
            2,
            0,
        )
        .unwrap();
        for (t, m) in [
            (0.0, 1),
            (1.0, 1),
            (2.19, 1),
            (2.2, 2),
            (3.0, 2),
            (3.99, 2),
            (4.0, 1),
            (6.3, 2),
            (39.9, 2),
            (40.0, 1),
        ] {
            assert_eq!(s.mode(t), m, "t = {t}");
        }
        // At the sample times of the paper example (k · 1 ms): σ = 2 from k = 2200 on.
        assert_eq!(s.mode(2199.0 * 0.001), 1);
        assert_eq!(s.mode(2200.0 * 0.001), 2);
        assert_eq!(s.mode(-1.0), 1);
        assert_eq!(s.mode(f64::NAN), 1);
        let mut three = Switching::new(
            &SwitchingSpec::Periodic {
                dwell: vec![1.0, 0.5, 2.0],
            },
            3,
            0,
        )
        .unwrap();
        for (t, m) in [(0.5, 1), (1.2, 2), (1.5, 3), (3.4, 3), (3.5, 1), (4.6, 2)] {
            assert_eq!(three.mode(t), m, "t = {t}");
        }
    }

    #[test]
    fn schedule_modes_at_given_times() {
        let spec = SwitchingSpec::Schedule {
            times: vec![0.0, 1.0, 2.5, 4.0],
            modes: vec![2, 1, 3, 2],
        };
        let mut s = Switching::new(&spec, 3, 0).unwrap();
        for (t, m) in [
            (0.0, 2),
            (0.99, 2),
            (1.0, 1),
            (2.4, 1),
            (2.5, 3),
            (3.9, 3),
            (4.0, 2),
            (1e6, 2),
        ] {
            assert_eq!(s.mode(t), m, "t = {t}");
        }
    }

    /// Switching instants and modes of a random signal seen on a grid of 1 ms up to `t_end`.
    fn trace(seed: u64, min: f64, max: f64, t_end: f64) -> Vec<(f64, u32)> {
        let mut s = Switching::new(
            &SwitchingSpec::Random {
                min_dwell: min,
                max_dwell: max,
            },
            3,
            seed,
        )
        .unwrap();
        let mut out = vec![(0.0, s.mode(0.0))];
        let steps = (t_end / 1e-3) as u64;
        for k in 1..=steps {
            let t = k as f64 * 1e-3;
            let m = s.mode(t);
            if m != out[out.len() - 1].1 {
                out.push((t, m));
            }
        }
        out
    }

    #[test]
    fn random_respects_dwell_bounds_and_seed() {
        let (min, max) = (0.3, 0.8);
        let a = trace(42, min, max, 60.0);
        assert!(a.len() > 60, "{} switches", a.len());
        assert_eq!(a[0].1, 1);
        for w in a.windows(2) {
            let dwell = w[1].0 - w[0].0;
            // The 1 ms grid sees each switching instant up to 1 ms late.
            assert!(
                dwell >= min - 1e-3 - 1e-9 && dwell <= max + 1e-3 + 1e-9,
                "dwell {dwell}"
            );
            assert_ne!(w[0].1, w[1].1);
        }
        assert!(a.iter().all(|(_, m)| (1..=3).contains(m)));
        assert!(
            (1..=3).all(|m| a.iter().any(|(_, x)| *x == m)),
            "every mode appears"
        );
        assert_eq!(a, trace(42, min, max, 60.0));
        assert_ne!(a, trace(43, min, max, 60.0));
    }

    #[test]
    fn random_exact_intervals_and_backward_queries() {
        let mut r = Random::new(4, 0.5, 1.5, 9);
        for _ in 0..1000 {
            let (start, mode) = (r.end, r.mode);
            r.advance();
            assert_eq!(r.start, start);
            assert!((0.5..1.5).contains(&(r.end - r.start)));
            assert_ne!(r.mode, mode);
        }
        let mut s = Switching::new(
            &SwitchingSpec::Random {
                min_dwell: 0.5,
                max_dwell: 1.5,
            },
            4,
            9,
        )
        .unwrap();
        let forward: Vec<u32> = (0..500).map(|k| s.mode(k as f64 * 0.1)).collect();
        let backward: Vec<u32> = (0..500).rev().map(|k| s.mode(k as f64 * 0.1)).collect();
        assert_eq!(forward, backward.into_iter().rev().collect::<Vec<_>>());
        // One mode: never switches; equal bounds: fixed dwell.
        let mut one = Switching::new(
            &SwitchingSpec::Random {
                min_dwell: 0.1,
                max_dwell: 0.2,
            },
            1,
            3,
        )
        .unwrap();
        assert!((0..1000).all(|k| one.mode(k as f64) == 1));
        let mut fixed = Random::new(2, 0.25, 0.25, 1);
        assert_eq!([0.1, 0.3, 0.6, 0.8].map(|t| fixed.mode(t)), [1, 2, 1, 2]);
    }

    #[test]
    fn bad_specs_are_errors() {
        let bad = [
            (SwitchingSpec::Periodic { dwell: vec![1.0] }, 2),
            (
                SwitchingSpec::Periodic {
                    dwell: vec![1.0, 0.0],
                },
                2,
            ),
            (
                SwitchingSpec::Schedule {
                    times: vec![0.0, 1.0],
                    modes: vec![1],
                },
                2,
            ),
            (
                SwitchingSpec::Schedule {
                    times: vec![0.5],
                    modes: vec![1],
                },
                2,
            ),
            (
                SwitchingSpec::Schedule {
                    times: vec![0.0, 0.0],
                    modes: vec![1, 2],
                },
                2,
            ),
            (
                SwitchingSpec::Schedule {
                    times: vec![0.0, 1.0],
                    modes: vec![1, 3],
                },
                2,
            ),
            (
                SwitchingSpec::Random {
                    min_dwell: 0.0,
                    max_dwell: 1.0,
                },
                2,
            ),
            (
                SwitchingSpec::Random {
                    min_dwell: 1.0,
                    max_dwell: 0.5,
                },
                2,
            ),
            (SwitchingSpec::Periodic { dwell: vec![] }, 0),
        ];
        for (spec, m) in bad {
            assert!(
                matches!(Switching::new(&spec, m, 0), Err(PlantError::Switching(_))),
                "{spec:?}"
            );
        }
    }
}
