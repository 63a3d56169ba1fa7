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
