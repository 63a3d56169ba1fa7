//! What `sim` writes and prints, run through the binary as a user would.

mod support;

use support::{cpsloop, summary};

#[test]
fn a_run_diverged_before_half_time_has_no_band() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    // sign-flip leaves Assumption 1 and diverges at t ≈ 19 s, before T/2 = 20 s.
    let o = cpsloop(&["sim", "--attack", "sign-flip", "--out", out]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let s = summary(dir.path());
    assert_eq!(s["diverged"], true, "{s}");
    assert!(s["max_abs_x_last_half"].is_null(), "{s}");
    assert!(stdout.contains("max|x| (t ≥ T/2) = –"), "{stdout}");
}

#[test]
fn summary_reports_the_attack_impact_per_profile() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = cpsloop(&[
        "sim",
        "--steps",
        "3000",
        "--attack",
        "none",
        "--set",
        "timeline=[{t = 1.0, attack = \"paper\"}]",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(dir.path());
    let a = &s["attack_impact"];
    let segs = a["segments"].as_array().expect("segments");
    assert_eq!(segs.len(), 2, "{a}");
    assert_eq!((segs[0]["profile"].as_u64(), segs[0]["steps"].as_u64()), (Some(0), Some(1000)));
    assert_eq!((segs[1]["profile"].as_u64(), segs[1]["from_step"].as_u64()), (Some(1), Some(1000)));
    // No attack before the swap: the residual comes from the paper attack alone.
    assert!(a["residual_max_abs"].as_f64().unwrap() > 0.0, "{a}");
    let iae: f64 = segs.iter().map(|g| g["iae"].as_f64().unwrap()).sum();
    assert!((iae - s["iae"].as_f64().unwrap()).abs() < 1e-9, "{s}");
}
