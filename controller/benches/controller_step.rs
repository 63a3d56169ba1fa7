//! One controller step (resilient scheme + switching ETM) for plant order n = 2..8 and for
//! fuzzy rule counts 5..49. A warmed-up controller runs chunks of 1000 consecutive steps on a
//! smooth input (its state is reset between chunks, outside the timed part), so the measured
//! step is the steady-state one with warm caches.

use std::hint::black_box;
use std::time::{Duration, Instant};

use cpsloop_common::preset::ControllerParams;
use cpsloop_common::scenario::{ControllerKind, EtmKind};
use cpsloop_controller::Controller;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

const DT: f64 = 1e-3;

/// `v` resized to `len` by repeating its last entry.
fn resized(v: &[f64], len: usize) -> Vec<f64> {
    let last = v.last().copied().unwrap_or(0.0);
    let mut out = v.to_vec();
    out.resize(len, last);
    out
}

/// The paper preset stretched to order n (the length rules of controller/src/params.rs:
/// n entries for c, σ, k, Θ̂(0), Φ(0), r1, r2; n − 1 for r3, η0, η1, Λ(0)).
fn params_for(n: usize) -> ControllerParams {
    let mut p = ControllerParams::paper();
    for v in [
        &mut p.c,
        &mut p.sigma,
        &mut p.k,
        &mut p.theta0,
        &mut p.big_phi0,
        &mut p.r1,
        &mut p.r2,
    ] {
        *v = resized(v, n);
    }
    for v in [&mut p.r3, &mut p.eta0, &mut p.eta1, &mut p.lambda0] {
        *v = resized(v, n - 1);
    }
    p
}

/// L rule centres evenly spaced in [-2, 2].
fn centres(rules: usize) -> Vec<f64> {
    (0..rules)
        .map(|l| -2.0 + 4.0 * l as f64 / (rules - 1) as f64)
        .collect()
}

fn state(n: usize, k: u64) -> Vec<f64> {
    (0..n)
        .map(|i| 0.1 * ((k as f64) * DT + i as f64).sin())
        .collect()
}

/// A controller after 100 steps on a small, smooth input.
fn warmed(p: &ControllerParams, n: usize) -> Controller {
    let mut c = Controller::new(p, ControllerKind::Paper, EtmKind::Switching, n, DT)
        .expect("the stretched paper preset is valid");
    for k in 0..100 {
        c.step(k, &state(n, k))
            .expect("a small input keeps the controller finite");
    }
    c
}

const CHUNK: u64 = 1000;

/// Time of `iters` steps, in chunks of [`CHUNK`] steps from the warmed-up state.
fn timed_steps(base: &Controller, xs: &[Vec<f64>], iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let chunk = left.min(CHUNK);
        let mut c = base.clone();
        let started = Instant::now();
        for k in 0..chunk {
            let _ = black_box(c.step(100 + k, black_box(&xs[k as usize])));
        }
        total += started.elapsed();
        left -= chunk;
    }
    total
}

/// The inputs of one chunk; checks outside the timing that every step of it succeeds.
fn inputs(base: &Controller, n: usize) -> Vec<Vec<f64>> {
    let xs: Vec<Vec<f64>> = (0..CHUNK).map(|k| state(n, 100 + k)).collect();
    let mut c = base.clone();
    for (k, x) in xs.iter().enumerate() {
        c.step(100 + k as u64, x)
            .expect("the chunk's steps stay finite");
    }
    xs
}

fn by_order(cr: &mut Criterion) {
    let mut g = cr.benchmark_group("controller_step/order");
    for n in 2..=8 {
        let c = warmed(&params_for(n), n);
        let xs = inputs(&c, n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter_custom(|iters| timed_steps(&c, &xs, iters))
        });
    }
    g.finish();
}

fn by_rules(cr: &mut Criterion) {
    let mut g = cr.benchmark_group("controller_step/rules_n2");
    for rules in [5, 9, 17, 25, 33, 49] {
        let mut p = params_for(2);
        p.fuzzy.centres = centres(rules);
        let c = warmed(&p, 2);
        let xs = inputs(&c, 2);
        g.bench_with_input(BenchmarkId::from_parameter(rules), &rules, |b, _| {
            b.iter_custom(|iters| timed_steps(&c, &xs, iters))
        });
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = by_order, by_rules
}
criterion_main!(benches);
