//! `cpsloop report`: real images from a short sim run, of the size asked for, and clear
//! errors on bad input.

use std::path::Path;

use cpsloop_lab::report::{render, BaselineSource, ReportOptions};
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::sim::run_sim;

const FIGURES: [&str; 7] = [
    "fig1_states",
    "fig2_attacked_states",
    "fig3_adaptive_laws",
    "fig4_control_and_events",
    "fig5_observer",
    "fig6_switching_signal",
    "fig7_resilient_vs_baseline",
];

/// Width and height from a PNG's signature and IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(b.len() > 33, "{}: too short for a PNG", path.display());
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: not a PNG",
        path.display()
    );
    assert_eq!(
        &b[12..16],
        b"IHDR",
        "{}: first chunk is not IHDR",
        path.display()
    );
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

fn sim_run(dir: &Path, steps: u64) {
    let loaded = ScenarioOpts {
        steps: Some(steps),
        ..ScenarioOpts::default()
    }
    .load()
    .unwrap();
    run_sim(
        &loaded,
        dir,
        &cpsloop_runtime::traj_opts::TrajectoryOpts::default(),
        &cpsloop_runtime::sim::SimControl::none(),
    )
    .unwrap();
}

#[test]
fn draws_every_figure_as_png_and_svg_of_the_stated_size() {
    let tmp = tempfile::TempDir::new().unwrap();
    let run = tmp.path().join("run");
    sim_run(&run, 2000);
    let out = tmp.path().join("figs");
    let size = (640, 420);
    let opts = ReportOptions {
        size,
        baseline: BaselineSource::Simulate { scenario: None },
    };
    let files = render(&run, &out, &opts).unwrap();
    assert_eq!(files.len(), 2 * FIGURES.len(), "{files:?}");
    for name in FIGURES {
        let png = out.join(format!("{name}.png"));
        assert_eq!(png_size(&png), size, "{}", png.display());
        // A drawn figure compresses far worse than a blank canvas (≈ 2 KB).
        let len = std::fs::metadata(&png).unwrap().len();
        assert!(len > 15_000, "{}: only {len} bytes", png.display());
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("</svg>"), "{name}.svg");
        assert!(
            svg.contains("<polyline") || svg.contains("<path"),
            "{name}.svg has no lines"
        );
        assert!(
            svg.contains("time t [s]"),
            "{name}.svg has no time axis label"
        );
    }
    // No temporary is left behind, and no latency chart for a sim run.
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
    assert!(!out.join("latency.png").exists());
}

#[test]
fn a_baseline_folder_and_latency_percentiles_are_drawn_too() {
    let tmp = tempfile::TempDir::new().unwrap();
    let run = tmp.path().join("run");
    sim_run(&run, 300);
    // Pretend this was a multi-process run: add the percentiles `run` stores.
    let path = run.join("summary.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let p = serde_json::json!({"count": 300, "p50": 74000, "p90": 81000, "p99": 107000,
        "p999": 150000, "max": 2100000});
    json["latency_ns"] = p.clone();
    json["hops_ns"] = serde_json::json!({"plant_to_attacker": p, "attacker_to_controller": p,
        "controller_to_attacker": p, "attacker_to_plant": p});
    std::fs::write(&path, json.to_string()).unwrap();
    let out = tmp.path().join("figs");
    let opts = ReportOptions {
        size: (500, 320),
        baseline: BaselineSource::Dir(run.clone()),
    };
    let files = render(&run, &out, &opts).unwrap();
    assert_eq!(files.len(), 2 * (FIGURES.len() + 1));
    assert_eq!(png_size(&out.join("latency.png")), (500, 320));
    let svg = std::fs::read_to_string(out.join("latency.svg")).unwrap();
    assert!(svg.contains("attacker → controller") && svg.contains("p99.9"));
}

#[test]
fn bad_input_names_the_file_and_the_column() {
    let tmp = tempfile::TempDir::new().unwrap();
    let opts = ReportOptions {
        baseline: BaselineSource::Skip,
        ..ReportOptions::default()
    };
    let missing = tmp.path().join("nothing-here");
    let e = format!("{:#}", render(&missing, tmp.path(), &opts).unwrap_err());
    assert!(e.contains("nothing-here/summary.json"), "{e}");

    let run = tmp.path().join("run");
    sim_run(&run, 50);
    let csv = run.join("trajectory.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::write(&csv, text.replacen(",upsilon1,", ",upsilonX,", 1)).unwrap();
    let e = format!(
        "{:#}",
        render(&run, &tmp.path().join("f"), &opts).unwrap_err()
    );
    assert!(
        e.contains("trajectory.csv") && e.contains("`upsilon1`"),
        "{e}"
    );

    std::fs::write(&csv, text.replacen("\n0,0,1,", "\n0,abc,1,", 1)).unwrap();
    let e = format!(
        "{:#}",
        render(&run, &tmp.path().join("f"), &opts).unwrap_err()
    );
    assert!(e.contains("line 2, column `t`"), "{e}");
}

#[test]
fn a_custom_scenario_and_profile_are_read_back_from_the_run_folder() {
    let tmp = tempfile::TempDir::new().unwrap();
    let scenario = tmp.path().join("custom.toml");
    std::fs::write(
        &scenario,
        "name = \"custom\"\nsteps = 1500\nattack = \"mine.toml\"\n",
    )
    .unwrap();
    std::fs::write(
        tmp.path().join("mine.toml"),
        "name = \"mine\"\n[[component]]\nkind = \"sensor_bias\"\nb = \"0.01\"\n",
    )
    .unwrap();
    let run = tmp.path().join("run");
    let loaded = ScenarioOpts {
        scenario: Some(scenario),
        ..ScenarioOpts::default()
    }
    .load()
    .unwrap();
    let summary = run_sim(
        &loaded,
        &run,
        &cpsloop_runtime::traj_opts::TrajectoryOpts::default(),
        &cpsloop_runtime::sim::SimControl::none(),
    )
    .unwrap();
    // The summary and the written scenario name the profile, not a path.
    assert_eq!(summary.attack, "mine");
    let written = std::fs::read_to_string(run.join("scenario.toml")).unwrap();
    assert!(written.contains("attack = \"attack.toml\""), "{written}");
    // No --scenario: the baseline is simulated from the folder's scenario.toml.
    let opts = ReportOptions {
        size: (400, 300),
        baseline: BaselineSource::Simulate { scenario: None },
    };
    let files = render(&run, &tmp.path().join("figs"), &opts).unwrap();
    assert!(files
        .iter()
        .any(|f| f.to_string_lossy().contains("fig7_resilient_vs_baseline")));
}
