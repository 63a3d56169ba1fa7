//! One plant step (RK4 over one sample period with hysteresis and switching): the paper's
//! native model (n = 2) and a user-expression model of order 3. The plant runs chunks of 1000
//! consecutive steps (reset between chunks, outside the timed part): the steady-state step.

use std::hint::black_box;
use std::time::{Duration, Instant};

use cpsloop_common::scenario::{DisturbanceSpec, PlantModelSpec, PlantSpec, Scenario};
use cpsloop_plant::Plant;
use criterion::{criterion_group, criterion_main, Criterion};

const DT: f64 = 1e-3;
const CHUNK: u64 = 1000;

fn paper() -> PlantSpec {
    Scenario::default_scenario().plant
}

/// The paper's two modes extended by a third state, as expressions.
fn expr3() -> PlantSpec {
    let modes = [
        ["x1*sin(x1)", "x2*cos(x1)", "x3*sin(x2)"],
        ["x1*cos(x1)", "x1*x2 + x2*sin(x1)", "x3*cos(x1) + x2"],
    ];
    PlantSpec {
        order: 3,
        model: PlantModelSpec::Expr {
            modes: modes
                .iter()
                .map(|m| m.iter().map(|f| f.to_string()).collect())
                .collect(),
        },
        disturbance: DisturbanceSpec::Expr {
            d: "0.5*sin(x1*x2)*sin(3*t)".into(),
        },
        x0: vec![0.5, -0.5, 0.1],
        ..paper()
    }
}

fn bench_plant(cr: &mut Criterion, name: &str, spec: &PlantSpec) {
    let mut plant = Plant::new(spec, 1).expect("a valid plant spec");
    for _ in 0..100 {
        plant
            .step(0.1, 0.0, DT)
            .expect("a small command keeps the plant finite");
    }
    let mut check = plant.clone();
    for _ in 0..CHUNK {
        check
            .step(0.1, 0.01, DT)
            .expect("the chunk's steps stay finite");
    }
    cr.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let chunk = left.min(CHUNK);
                let mut p = plant.clone();
                let started = Instant::now();
                for _ in 0..chunk {
                    let _ = black_box(p.step(black_box(0.1), black_box(0.01), DT));
                }
                total += started.elapsed();
                left -= chunk;
            }
            total
        })
    });
}

fn steps(cr: &mut Criterion) {
    bench_plant(cr, "plant_step/paper_n2", &paper());
    bench_plant(cr, "plant_step/expr_n3", &expr3());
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
    targets = steps
}
criterion_main!(benches);
