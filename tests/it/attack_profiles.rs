//! Attack profiles end to end: the built-ins do what they say (as the controller receives it,
//! read back from trajectory.csv), the three-process loop reproduces each of them, a scenario's
//! timeline swaps profiles at known steps identically in `sim` and `run`, and bad profiles are
//! refused with a clear message before anything runs.

use std::collections::HashMap;
use std::path::Path;

use crate::support::*;

/// trajectory.csv as columns by name.
struct Csv {
    cols: HashMap<String, usize>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn read(dir: &Path) -> Self {
        let text = String::from_utf8(read(&dir.join("trajectory.csv"))).unwrap();
        let mut lines = text.lines();
        let cols = lines
            .next()
            .unwrap()
            .split(',')
            .enumerate()
            .map(|(i, c)| (c.to_string(), i))
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
            .collect();
        Self { cols, rows }
    }

    fn get(&self, row: usize, col: &str) -> f64 {
        self.rows[row][self.cols[col]]
    }
}

fn sim(dir: &Path, args: &[&str]) -> std::process::Output {
    let mut a = vec!["sim", "--out", dir.to_str().unwrap()];
    a.extend_from_slice(args);
    cpsloop(&a)
}

fn sim_ok(args: &[&str]) -> (tempfile::TempDir, Csv) {
    let dir = tempfile::tempdir().unwrap();
    let out = sim(dir.path(), args);
    assert!(
        out.status.success(),
        "sim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = Csv::read(dir.path());
    (dir, csv)
}

/// x̌ as a closed form of (t, x1, x2).
type Form = fn(f64, f64, f64) -> (f64, f64);

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn list_and_show_cover_every_builtin() {
    let out = cpsloop(&["attack", "list"]);
    assert!(out.status.success());
    let list = String::from_utf8_lossy(&out.stdout).to_string();
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "none",
        "paper",
        "paper-strong",
        "bias",
        "replay",
        "dos",
        "delay",
        "sign-flip",
        "random",
    ] {
        let line = list
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("{name} not listed:\n{list}"));
        assert!(line.len() > name.len() + 10, "{name} has a description");
        let show = cpsloop(&["attack", "show", name]);
        assert!(show.status.success());
        // What `show` prints is a working profile file.
        let file = dir.path().join(format!("{name}.toml"));
        std::fs::write(&file, &show.stdout).unwrap();
        let out = sim(
            &dir.path().join(name),
            &["--steps", "200", "--attack", file.to_str().unwrap()],
        );
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn the_controller_receives_what_each_builtin_says() {
    let n_rows = |c: &Csv| c.rows.len();
    // none, paper, paper-strong, bias, sign-flip: closed forms of x̌ from x and t.
    let forms: [(&str, Form); 5] = [
        ("none", |_, x1, x2| (x1, x2)),
        ("paper", |t, x1, x2| {
            ((1.0 + 0.3 * t.cos()) * x1, (1.2 + 0.5 * t.sin()) * x2)
        }),
        ("paper-strong", |t, x1, x2| {
            (
                (1.0 + 0.8 * (3.0 * t).cos()) * x1,
                (1.2 + 0.7 * (3.0 * t).sin()) * x2,
            )
        }),
        ("bias", |t, x1, x2| {
            let b = if t >= 5.0 {
                0.05 + 0.02 * (2.0 * t).sin()
            } else {
                0.0
            };
            (x1 + b, x2 + b)
        }),
        ("sign-flip", |t, x1, x2| (1.2 * (0.5 * t).cos() * x1, x2)),
    ];
    for (name, f) in forms {
        let (_d, c) = sim_ok(&["--steps", "8000", "--attack", name]);
        assert!(n_rows(&c) > 5000, "{name}");
        for r in 0..n_rows(&c) {
            let (t, x1, x2) = (c.get(r, "t"), c.get(r, "x1"), c.get(r, "x2"));
            let (e1, e2) = f(t, x1, x2);
            assert!(
                close(c.get(r, "xa1"), e1) && close(c.get(r, "xa2"), e2),
                "{name} row {r}"
            );
        }
    }
    // delay: x̌ of k is x of k − 20 from t = 5 s.
    let (_d, c) = sim_ok(&["--steps", "8000", "--attack", "delay"]);
    for r in 0..8000 {
        let src = if r >= 5000 { r - 20 } else { r };
        assert_eq!(c.get(r, "xa1"), c.get(src, "x1"), "delay row {r}");
        assert_eq!(c.get(r, "xa2"), c.get(src, "x2"), "delay row {r}");
    }
    // replay: from 20 s the frames of 10..14 s again, in a loop.
    let (_d, c) = sim_ok(&["--steps", "30000", "--attack", "replay"]);
    for r in 0..30000 {
        let src = if r >= 20000 {
            10000 + (r - 20000) % 4000
        } else {
            r
        };
        assert_eq!(c.get(r, "xa1"), c.get(src, "x1"), "replay row {r}");
    }
    // random: bounded factors in [0.6, 1.6], held 50 steps.
    let (_d, c) = sim_ok(&["--steps", "3000", "--attack", "random"]);
    for r in 0..3000 {
        let f = c.get(r, "xa1") / c.get(r, "x1");
        assert!(
            (0.6 - 1e-9..=1.6 + 1e-9).contains(&f),
            "random row {r}: {f}"
        );
    }
    // dos: during 15..20 s every command is dropped: the plant's input u_s never moves
    // although the controller's command v does.
    let (_d, c) = sim_ok(&["--steps", "20000", "--attack", "dos"]);
    let us: Vec<f64> = (15001..20000).map(|r| c.get(r, "u_s")).collect();
    assert!(
        us.iter().all(|u| *u == us[0]),
        "u_s held during the DoS window"
    );
    let v: Vec<f64> = (15001..20000).map(|r| c.get(r, "v")).collect();
    assert!(v.iter().any(|x| *x != v[0]), "the controller kept sending");
}

#[test]
fn lockstep_loop_reproduces_stateful_and_random_profiles() {
    let _machine = sharing_the_machine();
    for (name, steps) in [
        ("dos", "21000"),
        ("delay", "8000"),
        ("random", "4000"),
        ("replay", "22000"),
    ] {
        let run = LoopUnderTest::new(&format!("profile-{name}"))
            .args(["--steps", steps, "--attack", name])
            .run();
        assert!(run.success(), "{name}: {}", run.stderr());
        let (sim_dir, _) = sim_ok(&["--steps", steps, "--attack", name]);
        assert!(
            read(&run.out().join("trajectory.csv")) == read(&sim_dir.path().join("trajectory.csv")),
            "{name}: run differs from sim"
        );
        assert_eq!(run.summary()["lost_frames"], 0);
    }
}

const TIMELINE: &str = "steps = 12000\nattack = \"none\"\n\
    [[timeline]]\nt = 5.0\nattack = \"paper\"\n\
    [[timeline]]\nt = 8.0\nattack = \"replay\"\n";

#[test]
fn a_timeline_swaps_at_known_steps_in_sim_and_run() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("timeline.toml");
    std::fs::write(&scenario, TIMELINE).unwrap();
    let sc = scenario.to_str().unwrap();
    let (sim_dir, c) = sim_ok(&["--scenario", sc]);
    for r in [0, 4999, 5000, 7999, 8000, 11999] {
        let want = match r {
            0..5000 => 0.0,
            5000..8000 => 1.0,
            _ => 2.0,
        };
        assert_eq!(c.get(r, "profile"), want, "row {r}");
    }
    let s = summary(sim_dir.path());
    assert_eq!(
        s["swaps"],
        serde_json::json!([
            {"step": 5000, "t": 5.0, "profile": "paper", "index": 1, "sender": null},
            {"step": 8000, "t": 8.0, "profile": "replay", "index": 2, "sender": null}
        ])
    );
    let run_dir = dir.path().join("run");
    let run = LoopUnderTest::new("profile-timeline")
        .args(["--scenario", sc])
        .out(&run_dir)
        .run();
    assert!(run.success(), "{}", run.stderr());
    assert!(read(&run_dir.join("trajectory.csv")) == read(&sim_dir.path().join("trajectory.csv")));
    assert_eq!(summary(&run_dir)["swaps"], s["swaps"]);
}

#[test]
fn bad_profiles_are_refused_before_the_loop_starts() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "syntax",
            "name = \"s\"\n[[component]]\nkind = \"actuator_inject\"\nrho = \"cos(t*x1\"\n",
            &["syntax error", "at character 4", "never closed"],
        ),
        (
            "toml",
            "name = \"s\"\n[[component]\n",
            &["cannot parse", "line 2"],
        ),
        (
            "unknown",
            "name = \"u\"\n[[component]]\nkind = \"sensor_bias\"\nb = [\"w\", \"0\"]\n",
            &["unknown variable `w`", "allowed: t, step, v, x1, x2"],
        ),
        (
            "count",
            "name = \"c\"\n[[component]]\nkind = \"sensor_scale\"\na = [\"0.1\", \"0\", \"0\"]\n",
            &["3 expressions, the plant has 2 states"],
        ),
        (
            "assumption",
            "name = \"a\"\n[[component]]\nkind = \"sensor_scale\"\na = [\"-1.2\", \"0\"]\n",
            &["Assumption 1", "outside_assumption1 = true"],
        ),
        (
            "kind",
            "name = \"k\"\n[[component]]\nkind = \"jam\"\n",
            &["unknown variant `jam`"],
        ),
    ];
    for (tag, text, needles) in cases {
        let file = dir.path().join(format!("{tag}.toml"));
        std::fs::write(&file, text).unwrap();
        let f = file.to_str().unwrap();
        let id = loop_id(&format!("profile-bad-{tag}"));
        let out_dir = dir.path().join(tag);
        for args in [
            vec!["sim", "--attack", f, "--out", out_dir.to_str().unwrap()],
            vec![
                "run",
                "--loop",
                &id,
                "--attack",
                f,
                "--out",
                out_dir.to_str().unwrap(),
            ],
        ] {
            let out = cpsloop(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{tag} {}: accepted", args[0]);
            for n in needles {
                assert!(err.contains(n), "{tag} {}: `{n}` not in\n{err}", args[0]);
            }
            assert!(!out_dir.join("summary.json").exists(), "{tag}: nothing ran");
        }
        assert!(loop_leftovers(&id).is_empty());
    }
    // A bad profile in a timeline is refused too, naming the entry.
    let scenario = dir.path().join("tl.toml");
    std::fs::write(
        &scenario,
        format!(
            "[[timeline]]\nt = 1.0\nattack = \"{}\"\n",
            dir.path().join("assumption.toml").display()
        ),
    )
    .unwrap();
    let out = sim(
        &dir.path().join("tl"),
        &["--scenario", scenario.to_str().unwrap()],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("timeline[0]") && err.contains("Assumption 1"),
        "{err}"
    );
}
