//! Each built-in does what its profile says; bad profiles and swaps are refused.

use super::*;

const DT: f64 = 1e-3;

fn ctx(n: usize) -> CompileContext {
    CompileContext {
        n,
        dt: DT,
        horizon: 40.0,
        seed: 1,
    }
}

fn compiled(name: &str) -> CompiledProfile {
    CompiledProfile::compile(&builtin_profile(name).unwrap(), &ctx(2)).unwrap()
}

fn from_text(text: &str) -> Result<CompiledProfile, AttackError> {
    compile_text(text, "test", &ctx(2))
}

/// A moving true state.
fn x_at(k: u64) -> [f64; 2] {
    let t = k as f64 * DT;
    [0.4 * (0.7 * t).cos() + 0.01, -0.3 * (1.3 * t).sin() - 0.02]
}

/// Runs `steps` steps with command v_k = k (so delays are visible); returns (x̌, out) per step.
fn drive(a: &mut Attacker, steps: u64) -> Vec<([f64; MAX_ORDER], CommandOut)> {
    (0..steps)
        .map(|k| {
            let xa = a.on_sensor(k, k as f64 * DT, &x_at(k));
            (xa, a.on_command(k as f64))
        })
        .collect()
}

#[test]
fn paper_profile_is_what_section_iv_says() {
    let mut a = Attacker::new(compiled("paper"), 2);
    for k in 0..2000u64 {
        let t = k as f64 * 1e-3 * 7.0;
        let x = [0.4 - 0.001 * k as f64, -0.3 + 0.0007 * k as f64];
        let xa = a.on_sensor(k, t, &x);
        assert!((xa[0] - (1.0 + 0.3 * t.cos()) * x[0]).abs() < 1e-12);
        assert!((xa[1] - (1.2 + 0.5 * t.sin()) * x[1]).abs() < 1e-12);
        let out = a.on_command(0.7);
        assert_eq!((out.v, out.dropped), (0.7, false));
        assert!((out.rho_u - t.cos() * x[0] * x[1].sin()).abs() < 1e-12);
    }
}

#[test]
fn paper_strong_is_the_amplified_paper_attack() {
    let mut a = Attacker::new(compiled("paper-strong"), 2);
    for (k, (xa, out)) in drive(&mut a, 5000).into_iter().enumerate() {
        let t = k as f64 * DT;
        let x = x_at(k as u64);
        assert!((xa[0] - (1.0 + 0.8 * (3.0 * t).cos()) * x[0]).abs() < 1e-12);
        assert!((xa[1] - (1.2 + 0.7 * (3.0 * t).sin()) * x[1]).abs() < 1e-12);
        assert!((out.rho_u - 3.0 * t.cos() * x[0] * x[1].sin()).abs() < 1e-12);
    }
}

#[test]
fn none_profile_is_transparent() {
    let mut a = Attacker::new(compiled("none"), 2);
    for (k, (xa, out)) in drive(&mut a, 100).into_iter().enumerate() {
        assert_eq!(&xa[..2], &x_at(k as u64));
        assert_eq!(
            out,
            CommandOut {
                v: k as f64,
                rho_u: 0.0,
                dropped: false
            }
        );
    }
}

#[test]
fn bias_adds_from_five_seconds() {
    let mut a = Attacker::new(compiled("bias"), 2);
    for (k, (xa, _)) in drive(&mut a, 7000).into_iter().enumerate() {
        let t = k as f64 * DT;
        let x = x_at(k as u64);
        let b = if t >= 5.0 {
            0.05 + 0.02 * (2.0 * t).sin()
        } else {
            0.0
        };
        for i in 0..2 {
            assert!((xa[i] - (x[i] + b)).abs() < 1e-12, "k {k}");
        }
    }
}

#[test]
fn replay_sends_the_recorded_frames_again() {
    let mut a = Attacker::new(compiled("replay"), 2);
    let rows = drive(&mut a, 30_000);
    let rec_start = 10_000usize;
    let len = 4000usize;
    for (k, (xa, _)) in rows.iter().enumerate() {
        if k < 20_000 {
            assert_eq!(&xa[..2], &x_at(k as u64), "k {k}: not yet replaying");
        } else {
            let src = rec_start + (k - 20_000) % len;
            assert_eq!(&xa[..2], &x_at(src as u64), "k {k} replays frame {src}");
        }
    }
}

#[test]
fn delay_holds_sensor_and_command_frames_back() {
    let mut a = Attacker::new(compiled("delay"), 2);
    for (k, (xa, out)) in drive(&mut a, 8000).into_iter().enumerate() {
        if k < 5000 {
            assert_eq!(&xa[..2], &x_at(k as u64));
            assert_eq!(out.v, k as f64);
        } else {
            assert_eq!(&xa[..2], &x_at(k as u64 - 20), "k {k}");
            assert_eq!(out.v, (k - 10) as f64, "k {k}");
        }
        assert!(!out.dropped);
    }
}

#[test]
fn dos_drops_about_half_and_all_inside_its_window() {
    let mut a = Attacker::new(compiled("dos"), 2);
    let rows = drive(&mut a, 25_000);
    let dropped = |r: std::ops::Range<usize>| rows[r].iter().filter(|(_, o)| o.dropped).count();
    let before = dropped(0..15_000);
    assert!((6_500..8_500).contains(&before), "{before} of 15000");
    assert_eq!(dropped(15_000..20_000), 5_000);
    // The sensor channel is untouched; the same seed gives the same drops.
    assert_eq!(&rows[123].0[..2], &x_at(123));
    let mut b = Attacker::new(compiled("dos"), 2);
    assert_eq!(rows, drive(&mut b, 25_000));
}

#[test]
fn sign_flip_crosses_zero_and_declares_it() {
    let spec = builtin_profile("sign-flip").unwrap();
    assert!(spec.outside_assumption1);
    let mut a = Attacker::new(compiled("sign-flip"), 2);
    for (k, (xa, _)) in drive(&mut a, 8000).into_iter().enumerate() {
        let t = k as f64 * DT;
        let x = x_at(k as u64);
        assert!((xa[0] - 1.2 * (0.5 * t).cos() * x[0]).abs() < 1e-12);
        assert_eq!(xa[1], x[1]);
    }
    let mut strict = spec;
    strict.outside_assumption1 = false;
    assert!(matches!(
        CompiledProfile::compile(&strict, &ctx(2)),
        Err(AttackError::OutsideAssumption1 { state: 1, .. })
    ));
}

#[test]
fn random_scales_are_bounded_held_and_seeded() {
    let mut a = Attacker::new(compiled("random"), 2);
    let rows = drive(&mut a, 2000);
    let factor = |k: usize, i: usize| rows[k].0[i] / x_at(k as u64)[i];
    for k in 0..2000 {
        for i in 0..2 {
            let f = factor(k, i);
            assert!((0.6 - 1e-12..1.6 + 1e-12).contains(&f), "k {k}: {f}");
            if k % 50 != 0 {
                assert!((f - factor(k - 1, i)).abs() < 1e-9, "held for 50 ms");
            }
        }
    }
    assert!((factor(0, 0) - factor(50, 0)).abs() > 1e-6, "redrawn");
    let mut b = Attacker::new(compiled("random"), 2);
    assert_eq!(rows, drive(&mut b, 2000));
    let mut other = ctx(2);
    other.seed = 2;
    let p = CompiledProfile::compile(&builtin_profile("random").unwrap(), &other).unwrap();
    let mut c = Attacker::new(p, 2);
    assert_ne!(rows, drive(&mut c, 2000), "another seed, other draws");
}

#[test]
fn windows_limit_components_and_components_combine() {
    let p = from_text(
        "name = \"w\"\n[[component]]\nkind = \"sensor_bias\"\nb = [\"1\", \"0\"]\nwindow = { start = 1.0, end = 2.0 }\n\
         [[component]]\nkind = \"sensor_scale\"\na = \"1\"\n",
    )
    .unwrap();
    let mut a = Attacker::new(p, 2);
    assert_eq!(a.on_sensor(0, 0.5, &[0.0, 1.0])[..2], [0.0, 2.0]);
    assert_eq!(a.on_sensor(1, 1.5, &[0.0, 1.0])[..2], [2.0, 2.0]);
    assert_eq!(a.on_sensor(2, 2.0, &[0.0, 1.0])[..2], [0.0, 2.0]);
}

#[test]
fn swaps_take_effect_exactly_at_their_step() {
    let mut a = Attacker::new(compiled("none"), 2);
    for k in 0..10 {
        a.on_sensor(k, k as f64 * DT, &[1.0, 1.0]);
    }
    assert!(matches!(
        a.schedule(5, compiled("bias")),
        Err(AttackError::SwapInPast {
            requested: 5,
            next: 10
        })
    ));
    // Indices follow the order of scheduling, not of taking effect: the index a request is
    // answered with is the one the records carry.
    assert_eq!(a.schedule(12, compiled("paper")).unwrap().index, 1);
    assert_eq!(a.schedule(10, compiled("bias")).unwrap().index, 2);
    assert_eq!(a.pending_swaps(), 2);
    let mut seen = Vec::new();
    for k in 10..14 {
        a.on_sensor(k, k as f64 * DT, &[1.0, 1.0]);
        seen.push((
            a.profile_index(),
            a.profile_name().to_string(),
            a.last_swap().cloned(),
        ));
        assert_eq!(
            a.record([0.0; MAX_ORDER], 0.0, 0.0).profile,
            a.profile_index()
        );
    }
    assert_eq!(seen[0].0, 2);
    assert_eq!(seen[0].1, "bias");
    assert_eq!(seen[0].2.as_ref().map(|s| s.step), Some(10));
    assert_eq!(seen[1].2, None);
    assert_eq!(seen[2].1, "paper");
    assert_eq!(seen[2].2.as_ref().map(|s| s.index), Some(1));
    assert_eq!(a.profile_names(), &["none", "paper", "bias"]);
}

#[test]
fn a_second_swap_at_the_same_step_replaces_the_first() {
    let mut a = Attacker::new(compiled("none"), 2);
    let first = a.schedule(5, compiled("bias")).unwrap();
    assert_eq!(first.replaced, None);
    let second = a.schedule(5, compiled("paper")).unwrap();
    assert_eq!(second.index, 2);
    assert_eq!(second.replaced, Some((1, "bias".to_string())));
    assert_eq!(a.pending_swaps(), 1);
    assert_eq!(a.pending().collect::<Vec<_>>(), vec![(5, 2, "paper")]);
    let mut changes = Vec::new();
    for k in 0..8 {
        a.on_sensor(k, k as f64 * DT, &[1.0, 1.0]);
        if let Some(s) = a.last_swap() {
            changes.push((s.step, s.index, a.profile_name().to_string()));
        }
    }
    // One swap took effect, with the index its request was answered with.
    assert_eq!(changes, vec![(5, 2, "paper".to_string())]);
}

#[test]
fn rejects_bad_profiles_clearly() {
    let bad_count =
        from_text("name = \"b\"\n[[component]]\nkind = \"sensor_scale\"\na = [\"0.1\"]\n");
    assert!(matches!(
        bad_count,
        Err(AttackError::WrongStateCount { got: 1, n: 2, .. })
    ));
    let unknown =
        from_text("name = \"u\"\n[[component]]\nkind = \"actuator_inject\"\nrho = \"x3 + w\"\n")
            .unwrap_err();
    assert!(
        unknown.to_string().contains("unknown variable"),
        "{unknown}"
    );
    let syntax =
        from_text("name = \"s\"\n[[component]]\nkind = \"actuator_inject\"\nrho = \"cos(t*x1\"\n")
            .unwrap_err();
    assert!(syntax.to_string().contains("at character 4"), "{syntax}");
    let toml = from_text("name = \"s\"\n[[component]\n").unwrap_err();
    assert!(toml.to_string().contains("line 2"), "{toml}");
    let flip =
        "name = \"f\"\n[[component]]\nkind = \"sensor_scale\"\na = [\"-1.5*sin(t)\", \"0\"]\n";
    assert!(matches!(
        from_text(flip),
        Err(AttackError::OutsideAssumption1 { state: 1, .. })
    ));
    assert!(from_text(&format!("outside_assumption1 = true\n{flip}")).is_ok());
    let rnd = "name = \"r\"\n[[component]]\nkind = \"random_scale\"\nlo = -1.2\nhi = 0.1\n";
    assert!(matches!(
        from_text(rnd),
        Err(AttackError::OutsideAssumption1 { .. })
    ));
    for (text, needle) in [
        ("kind = \"dos\"\nprobability = 1.5\n", "probability"),
        ("kind = \"delay\"\nsteps = 0\n", "steps"),
        ("kind = \"replay\"\nrecord = { start = 1.0 }\nplay = { start = 2.0 }\n", "end"),
        ("kind = \"replay\"\nrecord = { start = 1.0, end = 3.0 }\nplay = { start = 2.0 }\n", "play"),
        ("kind = \"replay\"\nrecord = { start = 0.0, end = 1000.0 }\nplay = { start = 2000.0 }\n", "at most"),
        ("kind = \"dos\"\nwindow = { start = 2.0, end = 1.0 }\n", "window"),
    ] {
        let err = from_text(&format!("name = \"p\"\n[[component]]\n{text}")).unwrap_err();
        assert!(matches!(err, AttackError::Invalid { .. }), "{err}");
        assert!(err.to_string().contains(needle), "{err}");
    }
    let long = format!("name = \"{}\"\n", "n".repeat(65));
    assert!(matches!(from_text(&long), Err(AttackError::BadName { .. })));
    assert!(matches!(
        builtin_profile("nope"),
        Err(AttackError::UnknownProfile(..))
    ));
}

#[test]
fn every_builtin_compiles_and_describes_itself() {
    for name in builtin::builtin_names() {
        let spec = builtin_profile(name).unwrap();
        assert_eq!(spec.name, name);
        assert!(!spec.description.is_empty(), "{name}");
        compiled(name);
    }
}

#[test]
fn minus_square_is_minus_the_square_for_assumption1() {
    // 1 − x1² ≤ 0 at the probe x1 = 2, written either way.
    for a in ["-x1^2", "-x1*x1"] {
        let text = format!(
            "name = \"sq\"\n[[component]]\nkind = \"sensor_scale\"\na = [\"{a}\", \"0\"]\n"
        );
        assert!(
            matches!(
                from_text(&text),
                Err(AttackError::OutsideAssumption1 { state: 1, .. })
            ),
            "{a}"
        );
    }
}

fn component(body: &str) -> String {
    format!("name = \"p\"\n[[component]]\n{body}")
}

#[test]
fn sensor_components_cannot_read_the_command() {
    for (body, key) in [
        ("kind = \"sensor_bias\"\nb = [\"0\", \"0.1*v\"]\n", "b[1]"),
        ("kind = \"sensor_scale\"\na = \"v\"\n", "a"),
    ] {
        let err = from_text(&component(body)).unwrap_err();
        assert!(
            matches!(err, AttackError::SensorUsesCommand { .. }),
            "{err}"
        );
        let msg = err.to_string();
        for needle in ["component 0", key, "`v`", "allowed here: t, step, x1, x2"] {
            assert!(msg.contains(needle), "{needle}: {msg}");
        }
    }
    assert!(from_text(&component("kind = \"actuator_inject\"\nrho = \"-0.5*v\"\n")).is_ok());
}

#[test]
fn non_finite_expressions_are_refused_with_the_point() {
    let err = from_text(&component("kind = \"actuator_inject\"\nrho = \"0/0\"\n")).unwrap_err();
    let msg = err.to_string();
    for needle in [
        "component 0 (actuator_inject)",
        "rho = `0/0`",
        "NaN",
        "t = 0",
        "x = (0, 1)",
        "v = -1",
    ] {
        assert!(msg.contains(needle), "{needle}: {msg}");
    }
    // sqrt(x2 - 1) is NaN at the probe x2 = 0.5.
    let err = from_text(&component(
        "kind = \"sensor_bias\"\nb = [\"0\", \"sqrt(x2 - 1)\"]\n",
    ))
    .unwrap_err();
    assert!(
        matches!(&err, AttackError::NonFinite { component: 0, key, .. } if key == "b[1]"),
        "{err}"
    );
    // Probed only where the component acts: 1/(t - 5) is finite from t = 6 on.
    let windowed = "kind = \"sensor_bias\"\nb = \"1/(t - 5)\"\nwindow = { start = 6.0 }\n";
    assert!(from_text(&component(windowed)).is_ok());
    let err = from_text(&component("kind = \"sensor_bias\"\nb = \"1/(t - 5)\"\n")).unwrap_err();
    assert!(err.to_string().contains("inf at t = 5,"), "{err}");
}

#[test]
fn every_bad_expression_is_reported_once() {
    let text = "name = \"many\"\n\
        [[component]]\nkind = \"sensor_bias\"\nb = \"x1 +\"\n\
        [[component]]\nkind = \"sensor_scale\"\na = [\"cos(t\", \"y\"]\n\
        [[component]]\nkind = \"actuator_inject\"\nrho = \"1e400\"\n\
        [[component]]\nkind = \"dos\"\nprobability = 2.0\nwindow = { start = 5.0, end = 1.0 }\n";
    let err = from_text(text).unwrap_err();
    let all = err.errors();
    assert_eq!(all.len(), 6, "{err}");
    let msg = err.to_string();
    for needle in [
        "component 0 (sensor_bias), b:",
        "component 1 (sensor_scale), a[0]:",
        "component 1 (sensor_scale), a[1]: unknown variable `y`",
        "component 2 (actuator_inject), rho:",
        "`1e400` is out of range",
        "probability = 2: a number in [0, 1]",
        "window = { start = 5, end = 1 }",
    ] {
        assert_eq!(msg.matches(needle).count(), 1, "{needle}: {msg}");
    }
    assert!(!msg.contains("Some("), "{msg}");
    assert_eq!(msg.lines().count(), 7, "{msg}");
    assert_eq!(msg.matches("profile `many`").count(), 1, "{msg}");
}

#[test]
fn assumption1_times_are_rounded_and_profiles_are_bounded() {
    let w = "kind = \"sensor_scale\"\na = [\"-2\", \"0\"]\nwindow = { start = 15.2 }\n";
    let msg = from_text(&component(w)).unwrap_err().to_string();
    assert!(msg.contains("at t = 15.2 "), "{msg}");
    let many = "[[component]]\nkind = \"dos\"\nprobability = 0.0\n".repeat(257);
    assert!(matches!(
        from_text(&format!("name = \"big\"\n{many}")),
        Err(AttackError::TooManyComponents { count: 257, .. })
    ));
}

/// Adds 1 to x̌1 and drops every command of an odd step.
#[derive(Debug, Clone, Default)]
struct OddDrops;

impl CustomComponent for OddDrops {
    fn on_sensor(&mut self, step: &StepView<'_>, out: &mut [f64]) {
        assert_eq!(step.x.len(), out.len());
        out[0] += 1.0;
    }
    fn on_command(&mut self, step: &StepView<'_>, out: &mut CommandOut) {
        out.dropped |= step.step % 2 == 1;
    }
    fn clone_box(&self) -> Box<dyn CustomComponent> {
        Box::new(self.clone())
    }
}

#[test]
fn a_custom_component_runs_after_the_built_in_ones() {
    // The bias profile adds its b first; the custom component then adds 1 to x̌1.
    let mut p = compiled("bias");
    let mut plain = Attacker::new(p.clone(), 2);
    p.push_custom(Box::new(OddDrops));
    let mut a = Attacker::new(p, 2);
    for k in 0..4 {
        let t = k as f64 * DT;
        let x = x_at(k);
        let (xa, xb) = (a.on_sensor(k, t, &x), plain.on_sensor(k, t, &x));
        assert!((xa[0] - (xb[0] + 1.0)).abs() < 1e-12, "step {k}");
        assert_eq!(xa[1], xb[1]);
        let out = a.on_command(0.5);
        assert_eq!(out.dropped, k % 2 == 1, "step {k}");
        assert_eq!(out.v, plain.on_command(0.5).v);
    }
}
