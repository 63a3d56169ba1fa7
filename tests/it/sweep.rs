//! `cpsloop sweep`: one row per grid point, equal to the single runs. Each test runs a study
//! on every CPU (two jobs, or the default of one per CPU): they share the machine as the tests
//! that start loops do.

use cpsloop_lab::sweep::{csv, markdown, parse_etms, run_grid, split_list, Grid, CSV_HEADER};
use cpsloop_runtime::load::{EtmKind, ScenarioOpts};
use cpsloop_runtime::sim::simulate;

fn field<'a>(line: &'a str, name: &str) -> &'a str {
    let i = CSV_HEADER
        .split(',')
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    line.split(',').nth(i).unwrap()
}

#[test]
fn one_row_per_point_equal_to_the_single_run() {
    let _machine = crate::support::sharing_the_machine();
    let grid = Grid {
        presets: split_list("preset", "paper").unwrap(),
        attacks: split_list("attack", "none,paper").unwrap(),
        etms: parse_etms("switching,time").unwrap(),
        seeds: vec![1, 2],
        ..Grid::default()
    };
    let base = ScenarioOpts {
        steps: Some(1500),
        ..ScenarioOpts::default()
    };
    let points = grid.points();
    assert_eq!(points.len(), 8);
    let rows = run_grid(&points, &base, 2, &|_| {}).unwrap();
    assert_eq!(rows.len(), 8);

    // Point 5 in grid order: preset paper, attack paper, etm switching, seed 2.
    let r = &rows[5];
    assert_eq!(
        (r.preset.as_str(), r.attack.as_str(), r.etm.as_str(), r.seed),
        ("paper", "paper", "switching", 2)
    );
    let single = simulate(
        &ScenarioOpts {
            preset: Some("paper".into()),
            attack: Some("paper".into()),
            etm: Some(EtmKind::Switching),
            seed: Some(2),
            steps: Some(1500),
            ..ScenarioOpts::default()
        }
        .load()
        .unwrap(),
        |_| Ok(()),
    )
    .unwrap();
    assert_eq!(r.metrics, single.metrics);
    assert!(single.metrics.transmissions > 0);

    // The CSV holds the same numbers, exactly.
    let text = csv(&rows);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 8);
    let line = lines[1 + 5];
    let num = |name| field(line, name).parse::<f64>().unwrap();
    assert_eq!(num("transmissions") as u64, single.metrics.transmissions);
    assert_eq!(num("iae"), single.metrics.iae);
    assert_eq!(num("ise"), single.metrics.ise);
    assert_eq!(num("control_effort"), single.metrics.control_effort);
    assert_eq!(
        Some(num("max_abs_x_last_half")),
        single.metrics.max_abs_x_last_half
    );
    assert_eq!(
        Some(num("mean_inter_event_s")),
        single.metrics.mean_inter_event_s
    );
    assert_eq!(field(line, "diverged"), single.metrics.diverged.to_string());

    // The time-triggered rows transmit at every step they ran.
    for r in rows.iter().filter(|r| r.etm == "time") {
        assert_eq!(r.metrics.transmissions, r.metrics.steps_run);
    }
    // The Markdown table: header, rule, one line per point.
    assert_eq!(markdown(&rows).lines().count(), 2 + 8);
}

#[test]
fn the_command_writes_both_tables() {
    let _machine = crate::support::sharing_the_machine();
    let tmp = tempfile::TempDir::new().unwrap();
    let out = tmp.path().join("sw");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_cpsloop"))
        .args([
            "sweep",
            "--etm",
            "switching,fixed",
            "--attack",
            "paper",
            "--steps",
            "300",
        ])
        .args(["--seeds", "3", "--jobs", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3);
    assert!(csv.lines().nth(2).unwrap().contains(",paper,fixed,3,300,"));
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert_eq!(md.lines().count(), 4);

    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_cpsloop"))
        .args(["sweep", "--etm", "switching,never", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--etm: `never`"));
}

/// The quantile of three sorted values by hand: p10 = a + 0.2 (b − a), p90 = b + 0.8 (c − b).
fn by_hand(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let (a, b, c) = (v[0], v[1], v[2]);
    (b, a + 0.2 * (b - a), b + 0.8 * (c - b))
}

fn sweep(args: &[&str], out: &std::path::Path) -> String {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_cpsloop"))
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// Rows of a CSV as maps from column name to field.
fn table(path: &std::path::Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            header
                .iter()
                .map(|h| h.to_string())
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::HashMap<String, String>, k: &str) -> f64 {
    row[k]
        .parse()
        .unwrap_or_else(|_| panic!("{k} = {:?}", row[k]))
}

#[test]
fn a_three_start_ensemble_has_the_quantiles_of_its_runs() {
    let _machine = crate::support::sharing_the_machine();
    let tmp = tempfile::TempDir::new().unwrap();
    let out = tmp.path().join("mc");
    let args = [
        "--preset",
        "tuned",
        "--attack",
        "paper",
        "--steps",
        "2000",
        "--perturb",
        "1e-3",
        "--samples",
        "3",
        "--mc-seed",
        "4",
        "--jobs",
        "2",
    ];
    sweep(&args, &out);
    let runs = table(&out.join("runs.csv"));
    assert_eq!(runs.len(), 3);
    assert_eq!((num(&runs[0], "x0_1"), num(&runs[0], "x0_2")), (0.5, -0.5));
    // Every run equals the single run from its x(0).
    for r in &runs {
        let x0 = format!("plant.x0=[{},{}]", r["x0_1"], r["x0_2"]);
        let single = simulate(
            &ScenarioOpts {
                preset: Some("tuned".into()),
                attack: Some("paper".into()),
                steps: Some(2000),
                set: vec![cpsloop_runtime::load::parse_set(&x0).unwrap()],
                ..ScenarioOpts::default()
            }
            .load()
            .unwrap(),
            |_| Ok(()),
        )
        .unwrap()
        .metrics;
        assert_eq!(num(r, "transmissions") as u64, single.transmissions);
        assert_eq!(
            Some(num(r, "max_abs_x_last_half")),
            single.max_abs_x_last_half
        );
        assert_eq!(r["diverged"], "false");
    }
    let stats = table(&out.join("sweep.csv"));
    assert_eq!(stats.len(), 1);
    let s = &stats[0];
    assert_eq!((num(s, "runs"), num(s, "diverged")), (3.0, 0.0));
    for (metric, col) in [
        ("transmissions", "transmissions"),
        ("band", "max_abs_x_last_half"),
        ("iae", "iae"),
    ] {
        let (median, p10, p90) = by_hand(runs.iter().map(|r| num(r, col)).collect());
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(
            close(num(s, &format!("{metric}_median")), median),
            "{metric}"
        );
        assert!(close(num(s, &format!("{metric}_p10")), p10), "{metric}");
        assert!(close(num(s, &format!("{metric}_p90")), p90), "{metric}");
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(json["cells"][0]["stats"]["runs"], 3);
    assert_eq!(
        json["cells"][0]["stats"]["band"]["median"]
            .as_f64()
            .unwrap(),
        num(s, "band_median")
    );
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(
        md.contains("| tuned | paper | paper | switching | 1 | 3 | 0 (0.000) |"),
        "{md}"
    );
}

#[test]
fn diverged_starts_count_in_the_fraction_and_not_in_the_distributions() {
    let _machine = crate::support::sharing_the_machine();
    let tmp = tempfile::TempDir::new().unwrap();
    let out = tmp.path().join("mc");
    // Corners (0.5, −0.5), (0.5, 0), (2, −0.5), (2, 0): with the paper's gains the two at
    // x1 = 2 diverge (t ≈ 0.15 s and 0.58 s).
    let args = [
        "--preset",
        "paper",
        "--attack",
        "paper",
        "--steps",
        "5000",
        "--x0-box",
        "0.5,-0.5:2,0",
        "--x0-grid",
        "2",
        "--controller",
        "paper",
        "--band-threshold",
        "0.2",
    ];
    sweep(&args, &out);
    let runs = table(&out.join("runs.csv"));
    assert_eq!(runs.len(), 4);
    let at = |x1: f64, x2: f64| {
        runs.iter()
            .find(|r| num(r, "x0_1") == x1 && num(r, "x0_2") == x2)
            .unwrap()
    };
    assert_eq!(at(2.0, 0.0)["diverged"], "true");
    // A diverged run has no band: an empty cell, not a 0 that reads as perfect regulation.
    assert_eq!(at(2.0, 0.0)["max_abs_x_last_half"], "");
    assert_eq!(at(0.5, -0.5)["diverged"], "false");
    let kept: Vec<_> = runs.iter().filter(|r| r["diverged"] == "false").collect();
    let s = &table(&out.join("sweep.csv"))[0];
    let diverged = 4 - kept.len();
    assert_eq!(num(s, "diverged") as usize, diverged);
    assert_eq!(num(s, "frac_diverged"), diverged as f64 / 4.0);
    let within = kept
        .iter()
        .filter(|r| num(r, "max_abs_x_last_half") <= 0.2)
        .count();
    assert_eq!(num(s, "frac_band_within"), within as f64 / 4.0);
    let mut tx: Vec<f64> = kept.iter().map(|r| num(r, "transmissions")).collect();
    tx.sort_by(f64::total_cmp);
    assert_eq!(
        kept.len(),
        2,
        "the two starts at x1 = 0.5 stay bounded for 5 s"
    );
    assert_eq!(num(s, "transmissions_median"), 0.5 * (tx[0] + tx[1]));
}

#[test]
fn set_overrides_every_run_and_all_diverged_leaves_statistics_empty() {
    let _machine = crate::support::sharing_the_machine();
    let tmp = tempfile::TempDir::new().unwrap();
    let out = tmp.path().join("mc");
    let args = [
        "--preset",
        "paper",
        "--attack",
        "paper",
        "--steps",
        "5000",
        "--set",
        "plant.x0=[2,0]",
        "--perturb",
        "0",
        "--samples",
        "2",
    ];
    let stdout = sweep(&args, &out);
    let s = &table(&out.join("sweep.csv"))[0];
    assert_eq!(num(s, "frac_diverged"), 1.0);
    assert_eq!(s["transmissions_median"], "");
    assert_eq!(s["band_p90"], "");
    assert!(
        stdout.contains("| 2 | 2 (1.000) | – | – | – | 0.000 |"),
        "{stdout}"
    );
}

#[test]
fn controllers_are_a_sweep_axis_and_bad_x0_options_are_named() {
    let _machine = crate::support::sharing_the_machine();
    let tmp = tempfile::TempDir::new().unwrap();
    let out = tmp.path().join("ctl");
    sweep(&["--controller", "paper,baseline", "--steps", "300"], &out);
    let rows = table(&out.join("sweep.csv"));
    let kinds: Vec<&str> = rows.iter().map(|r| r["controller"].as_str()).collect();
    assert_eq!(kinds, ["paper", "baseline"]);
    assert!(!out.join("runs.csv").exists());

    for (args, needle) in [
        (
            &["--controller", "paper,nope"][..],
            "--controller: `nope` is not one of paper",
        ),
        (&["--x0-box", "-2:2"][..], "--x0-box needs --samples N"),
        (
            &["--x0-box", "2:-2", "--samples", "3"][..],
            "LO1 = 2 is above HI1 = -2",
        ),
        (
            &["--x0-box", "-1,-1,-1:1,1,1", "--samples", "3"][..],
            "3 values for a plant of order 2",
        ),
        (&["--samples", "3"][..], "--samples N needs"),
        (&["--set", "plant.x0"][..], "expected KEY=VALUE"),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_cpsloop"))
            .arg("sweep")
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// `cpsloop search`'s best.toml is a scenario that runs as searched: the attack it was
/// searched under and the best candidate's controller.
#[test]
fn search_writes_a_best_scenario_with_its_attack() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("search");
    crate::support::ok(&crate::support::cpsloop(&[
        "search",
        "--space",
        "tuned",
        "--budget",
        "2",
        "--grid",
        "2",
        "--steps",
        "500",
        "--attack",
        "sign-flip",
        "--jobs",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]));
    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    let t: toml::Table = toml::from_str(&best).unwrap();
    assert_eq!(t["attack"].as_str(), Some("sign-flip"), "{best}");
    assert_eq!(t["controller"]["preset"].as_str(), Some("tuned"), "{best}");
    let sim = dir.path().join("sim");
    crate::support::ok(&crate::support::cpsloop(&[
        "sim",
        "--scenario",
        out.join("best.toml").to_str().unwrap(),
        "--steps",
        "100",
        "--no-trajectory",
        "--out",
        sim.to_str().unwrap(),
    ]));
    let summary = std::fs::read_to_string(sim.join("summary.json")).unwrap();
    assert!(summary.contains("\"attack\": \"sign-flip\""), "{summary}");
}
