//! `cpsloop sweep`: one row per grid point, equal to the single runs.

use cpsloop::load::{EtmArg, ScenarioOpts};
use cpsloop::sim::simulate;
use cpsloop::sweep::{csv, markdown, parse_etms, run_grid, split_list, Grid, CSV_HEADER};

fn field<'a>(line: &'a str, name: &str) -> &'a str {
    let i = CSV_HEADER
        .split(',')
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    line.split(',').nth(i).unwrap()
}

#[test]
fn one_row_per_point_equal_to_the_single_run() {
    let grid = Grid {
        presets: split_list("preset", "paper").unwrap(),
        attacks: split_list("attack", "none,paper").unwrap(),
        etms: parse_etms("switching,time").unwrap(),
        seeds: vec![1, 2],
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
            etm: Some(EtmArg::Switching),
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
        num("max_abs_x_last_half"),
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
