//! `cpsloop resilience`: output files and row counts, cells equal to the single runs they
//! summarise, and a "wins" section that follows from the CSV's own numbers.

use std::collections::BTreeSet;

use cpsloop_attacker::{Family, Point};
use cpsloop_lab::ensemble::{with_x0, EnsembleStats, Starts};
use cpsloop_lab::resilience::{family_context, run_study, FamilyPlan, Study, CSV_HEADER};
use cpsloop_runtime::load::{ControllerKind, ScenarioOpts};
use cpsloop_runtime::sim::simulate;

fn section<'a>(md: &'a str, heading: &str) -> &'a str {
    let start = md.find(heading).unwrap_or_else(|| panic!("no `{heading}`"));
    let rest = &md[start + heading.len()..];
    &rest[..rest.find("\n## ").unwrap_or(rest.len())]
}

/// (family, m) of the data lines of the first table in `text`.
fn table_cells(text: &str) -> BTreeSet<(String, String)> {
    text.lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| family"))
        .map(|l| {
            let f: Vec<&str> = l.split('|').map(str::trim).collect();
            (f[1].to_string(), f[2].to_string())
        })
        .collect()
}

#[test]
fn a_tiny_study_writes_every_output_and_its_wins_follow_from_the_csv() {
    let _machine = crate::support::sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("res");
    let o = crate::support::cpsloop(&[
        "resilience",
        "--family",
        "bias,actuator-gain",
        "--magnitudes",
        "0,0.5",
        "--controller",
        "paper,baseline",
        "--samples",
        "3",
        "--steps",
        "1500",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "resilience.md",
        "resilience.csv",
        "resilience.json",
        "resilience_bias.png",
        "resilience_bias.svg",
        "resilience_actuator-gain.png",
        "resilience_actuator-gain.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }

    // 2 families × 2 magnitudes × 2 controllers, 3 runs each.
    let csv_text = std::fs::read_to_string(out.join("resilience.csv")).unwrap();
    assert_eq!(csv_text.lines().next(), Some(CSV_HEADER));
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let records: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), 8);
    assert!(records.iter().all(|r| &r[col("runs")] == "3"));
    let gain: Vec<&str> = records
        .iter()
        .filter(|r| &r[col("family")] == "actuator-gain")
        .map(|r| &r[col("in_paper_model")])
        .collect();
    assert_eq!(gain, vec!["false"; 4]);

    // The wins recomputed from the CSV: fewer diverged runs than every baseline, or no more
    // and a median band at least 2× smaller.
    let num = |r: &csv::StringRecord, c: &str| r[col(c)].parse::<f64>().ok();
    let mut expected = BTreeSet::new();
    let mut lost = BTreeSet::new();
    for r in records.iter().filter(|r| &r[col("controller")] == "paper") {
        let same = |b: &&csv::StringRecord| {
            &b[col("controller")] != "paper"
                && b[col("family")] == r[col("family")]
                && b[col("m")] == r[col("m")]
        };
        let beats = |a: &csv::StringRecord, b: &csv::StringRecord| {
            let (fa, fb) = (
                num(a, "frac_diverged").unwrap(),
                num(b, "frac_diverged").unwrap(),
            );
            fa < fb
                || match (num(a, "band_median"), num(b, "band_median")) {
                    (Some(x), Some(y)) => fa <= fb && 2.0 * x <= y,
                    _ => false,
                }
        };
        let bases: Vec<&csv::StringRecord> = records.iter().filter(same).collect();
        assert_eq!(bases.len(), 1);
        let m: f64 = r[col("m")].parse().unwrap();
        let key = (r[col("family")].to_string(), format!("{m}"));
        if bases.iter().all(|b| beats(r, b)) {
            expected.insert(key.clone());
        }
        if bases.iter().any(|b| beats(b, r)) {
            lost.insert(key);
        }
    }
    let md = std::fs::read_to_string(out.join("resilience.md")).unwrap();
    let wins = section(&md, "## Where the resilient scheme wins");
    assert_eq!(table_cells(wins), expected, "{wins}");
    if expected.is_empty() {
        assert!(wins.contains("**None.**"), "{wins}");
    }
    let beaten = section(
        &md,
        "## Where a baseline variant beats the resilient scheme",
    );
    assert_eq!(table_cells(beaten), lost, "{beaten}");

    let json: serde_json::Value =
        serde_json::from_slice(&crate::support::read(&out.join("resilience.json"))).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 8);
    let comps = json["comparisons"].as_array().unwrap();
    assert_eq!(comps.len(), 4);
    let from_json: BTreeSet<(String, String)> = comps
        .iter()
        .filter(|c| c["resilient_wins"] == true)
        .map(|c| {
            (
                c["family"].as_str().unwrap().to_string(),
                format!("{}", c["m"].as_f64().unwrap()),
            )
        })
        .collect();
    assert_eq!(from_json, expected);
    assert_eq!(json["study"]["samples"], 3);
}

#[test]
fn a_cell_summarises_the_single_runs_of_its_generated_profile() {
    let _machine = crate::support::sharing_the_machine();
    let base = ScenarioOpts {
        steps: Some(1200),
        ..ScenarioOpts::default()
    };
    let starts = Starts::Uniform {
        lo: vec![-1.0, -1.0],
        hi: vec![1.0, 1.0],
        count: 2,
        seed: 3,
    };
    let study = Study {
        families: vec![FamilyPlan {
            family: Family::ActuatorInject,
            magnitudes: vec![0.0, 2.0],
            omegas: vec![3.0],
        }],
        controllers: vec![ControllerKind::Paper, ControllerKind::Baseline],
        presets: vec!["tuned".into()],
        starts: starts.clone(),
        band_threshold: 0.05,
    };
    let cells = run_study(&base, &study, 2, &|| {}).unwrap();
    assert_eq!(cells.len(), 4);
    // Point by point, controllers in the study's order within a point.
    let order: Vec<(f64, &str)> = cells
        .iter()
        .map(|c| (c.point.m, c.controller.as_str()))
        .collect();
    assert_eq!(
        order,
        vec![
            (0.0, "paper"),
            (0.0, "baseline"),
            (2.0, "paper"),
            (2.0, "baseline")
        ]
    );
    let mut loaded = ScenarioOpts {
        controller: Some(ControllerKind::Baseline),
        preset: Some("tuned".into()),
        ..base.clone()
    }
    .load()
    .unwrap();
    loaded.profile = Family::ActuatorInject
        .profile(
            Point {
                m: 2.0,
                omega: Some(3.0),
            },
            &family_context(&loaded),
        )
        .unwrap();
    let runs: Vec<_> = starts
        .states(2)
        .unwrap()
        .iter()
        .map(|x0| simulate(&with_x0(&loaded, x0), |_| Ok(())).unwrap().metrics)
        .collect();
    assert_eq!(cells[3].stats, EnsembleStats::of(&runs, 0.05));
    assert_ne!(cells[3].stats, cells[1].stats);
}

#[test]
fn bad_options_name_the_option_the_value_and_what_is_allowed() {
    for (args, needle) in [
        (vec!["--family", "gain"], "unknown attack family `gain`"),
        (
            vec!["--family", "sensor-gain", "--magnitudes", "1.5"],
            "magnitude m = 1.5: a number in [0, 1)",
        ),
        (
            vec!["--magnitudes", "0,x"],
            "--magnitudes: `x` is not a finite number",
        ),
        (
            vec!["--controller", "pid"],
            "--controller: `pid` is not one of paper",
        ),
        (
            vec!["--family", "bias", "--omegas", "3"],
            "--omegas: none of the chosen",
        ),
        (vec!["--samples", "0"], "--samples 0: from 1 to 1000000"),
        (vec!["--preset", "fast"], "preset"),
    ] {
        let mut all = vec!["resilience", "--steps", "10", "--out", "/nonexistent/never"];
        all.extend(args.iter().copied());
        let o = crate::support::cpsloop(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
