//! One attacker step with the paper profile: the sensor channel (x → x̌), the actuator channel
//! (ϱ_u) and the step's record, as the attacker role does them.

use std::hint::black_box;
use std::time::Duration;

use cpsloop_attacker::{builtin_profile, Attacker, CompileContext, CompiledProfile};
use criterion::{criterion_group, criterion_main, Criterion};

fn step(cr: &mut Criterion) {
    let spec = builtin_profile("paper").expect("the paper profile is built in");
    let ctx = CompileContext {
        n: 2,
        dt: 1e-3,
        horizon: 40.0,
        seed: 1,
    };
    let profile = CompiledProfile::compile(&spec, &ctx).expect("it compiles for n = 2");
    let mut a = Attacker::new(profile, 2);
    let mut k: u64 = 0;
    cr.bench_function("attacker_step/paper", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let t = (k % 40_000) as f64 * 1e-3;
            let xa = a.on_sensor(k, t, black_box(&[0.5, -0.5]));
            let out = a.on_command(black_box(0.3));
            black_box(a.record(xa, out.v, out.rho_u))
        })
    });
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
    targets = step
}
criterion_main!(benches);
