//! `cpsloop attack check`: a profile validated offline, every error listed, exit status.

use crate::support::*;

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn check_says_ok_or_lists_every_error() {
    let dir = std::env::temp_dir().join(format!("cpsloop-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = write(
        &dir,
        "good.toml",
        "name = \"good\"\n[[component]]\nkind = \"sensor_bias\"\nb = \"0.1\"\n\
         [[component]]\nkind = \"actuator_inject\"\nrho = \"-0.5*v\"\n",
    );
    let out = cpsloop(&["attack", "check", &good]);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        "ok: good (2 components)"
    );

    let bad = write(
        &dir,
        "bad.toml",
        "name = \"bad\"\n[[component]]\nkind = \"sensor_bias\"\nb = [\"v\", \"0/0\", \"x3\"]\n\
         [[component]]\nkind = \"dos\"\nprobability = 3.0\n",
    );
    let out = cpsloop(&["attack", "check", &bad]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    // n = 2 by default: three expressions are one error; with n = 3 each is checked.
    assert!(
        err.contains("3 expressions, the plant has 2 states"),
        "{err}"
    );
    assert!(err.contains("probability = 3"), "{err}");
    let order3 = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/order3.toml");
    let out = cpsloop(&["attack", "check", &bad, "--scenario", order3]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(": 3 error(s):"), "{err}");
    for needle in ["b[0] = `v`", "b[1] = `0/0` is NaN", "probability = 3"] {
        assert!(err.contains(needle), "{needle}: {err}");
    }

    let help = cpsloop(&["attack", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    for sub in ["list", "show", "check", "set"] {
        assert!(
            help.lines().any(|l| l.trim_start().starts_with(sub)),
            "{sub}: {help}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_at_time_warns_about_windows_already_over() {
    // The built-in replay records 10..14 s: swapped in at 70 s it has nothing to record.
    let out = cpsloop(&["attack", "check", "replay", "--at-time", "70"]);
    assert!(out.status.success(), "{out:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: profile `replay`: component 1 (replay): record = [10, 14) s is over at t = 70 s"),
        "{err}"
    );
    let out = cpsloop(&["attack", "check", "replay", "--at-time", "8"]);
    assert!(String::from_utf8_lossy(&out.stderr).is_empty(), "{out:?}");
    // `attack set --at-time` says so before it asks the loop.
    let out = cpsloop(&[
        "attack",
        "set",
        "replay",
        "--loop",
        &loop_id("check-past"),
        "--at-time",
        "70",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("record = [10, 14) s is over at t = 70 s"),
        "{err}"
    );
}

#[test]
fn profile_size_limits_name_the_key_and_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let mut many = String::from("name = \"many\"\n");
    for _ in 0..300 {
        many += "[[component]]\nkind = \"sensor_bias\"\nb = \"0\"\n";
    }
    let long = format!(
        "name = \"long\"\n[[component]]\nkind = \"sensor_bias\"\nb = \"{}\"\n",
        vec!["x1"; 3000].join("+")
    );
    for (name, text, needle) in [
        ("many.toml", many, "300 components: at most 256"),
        (
            "long.toml",
            long,
            "b: expression of 8999 characters: at most 4096",
        ),
    ] {
        let out = cpsloop(&["attack", "check", &write(dir.path(), name, &text)]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{needle}: {err}");
    }
}

#[test]
fn a_timeline_profile_whose_window_is_over_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = cpsloop(&[
        "sim",
        "--steps",
        "16000",
        "--attack",
        "none",
        "--set",
        "timeline=[{t = 15.0, attack = \"replay\"}]",
        "--no-trajectory",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("timeline[0]: profile `replay`: component 1 (replay): record = [10, 14) s is over at t = 15 s"),
        "{err}"
    );
}
