//! The in-process loop: determinism, the n = 3 expression example, the tuned preset's targets.

use cpsloop_common::telemetry::{csv_header, write_csv_row};
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::sim::simulate;

fn csv_of(opts: &ScenarioOpts) -> (String, cpsloop_common::metrics::RunMetrics) {
    let loaded = opts.load().expect("scenario loads");
    let n = loaded.scenario.plant.order;
    let mut csv = csv_header(n);
    csv.push('\n');
    let res = simulate(&loaded, |row| {
        write_csv_row(&mut csv, n, row);
        Ok(())
    })
    .expect("sim runs");
    (csv, res.metrics)
}

fn scenario_file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

#[test]
fn same_seed_gives_identical_trajectory_bytes() {
    // Random switching makes the seed matter.
    let (_d, path) = scenario_file(
        "steps = 6000\n[plant.switching]\nkind = \"random\"\nmin_dwell = 0.2\nmax_dwell = 1.0\n",
    );
    let opts = |seed| ScenarioOpts {
        scenario: Some(path.clone()),
        seed: Some(seed),
        ..Default::default()
    };
    let (a, ma) = csv_of(&opts(11));
    let (b, mb) = csv_of(&opts(11));
    let (c, _) = csv_of(&opts(12));
    assert_eq!(a.lines().count(), 6001);
    assert!(a == b, "same seed, different bytes");
    assert_eq!(ma, mb);
    assert!(
        a != c,
        "a different seed must give a different switching signal"
    );
}

#[test]
fn order3_expression_example_stays_bounded_under_attack() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/order3.toml");
    let opts = ScenarioOpts {
        scenario: Some(path),
        ..Default::default()
    };
    let loaded = opts.load().unwrap();
    assert_eq!(loaded.scenario.plant.order, 3);
    assert!(
        !loaded.profile.components.is_empty(),
        "runs under a sensor and actuator attack"
    );
    let (csv, m) = csv_of(&opts);
    assert!(!m.diverged, "n = 3 example diverged at {:?}", m.diverged_t);
    assert_eq!(m.steps_run, loaded.scenario.steps);
    assert!(
        m.max_abs_x_last_half.is_some_and(|b| b < 0.05),
        "max |x| over the last half = {:?}",
        m.max_abs_x_last_half
    );
    assert!(
        csv.lines().next().unwrap().contains("x3"),
        "three states recorded"
    );
    assert!(
        m.transmissions < loaded.scenario.steps / 10,
        "the event trigger saves transmissions"
    );
}

#[test]
fn tuned_preset_meets_the_issue_targets_on_the_paper_example() {
    let (_, m) = csv_of(&ScenarioOpts {
        preset: Some("tuned".into()),
        attack: Some("paper".into()),
        ..Default::default()
    });
    assert!(!m.diverged);
    assert!(
        m.max_abs_x_last_half.is_some_and(|b| b <= 0.02),
        "max |x| = {:?}",
        m.max_abs_x_last_half
    );
    assert!(
        m.transmissions <= 800,
        "transmissions = {}",
        m.transmissions
    );
}

#[test]
fn time_triggered_transmits_every_step_and_only_an_under_gained_baseline_fails() {
    let (_, time) = csv_of(&ScenarioOpts {
        etm: Some(cpsloop_runtime::load::EtmKind::Time),
        steps: Some(5000),
        ..Default::default()
    });
    assert_eq!(time.transmissions, 5000);
    let (_, resilient) = csv_of(&ScenarioOpts::default());
    let baseline = |set: Vec<(String, toml::Value)>| {
        csv_of(&ScenarioOpts {
            controller: Some(cpsloop_runtime::load::ControllerKind::Baseline),
            set,
            ..Default::default()
        })
        .1
    };
    // With the resilient loop's c but without its Nussbaum factor, the baseline has about a
    // fifth of the gain, and it does not regulate.
    let c = toml::Value::try_from(vec![0.75, 0.25]).unwrap();
    let under = baseline(vec![("controller.params.baseline.c".into(), c)]);
    assert!(
        under.diverged || under.max_abs_x_last_half.is_some_and(|b| b > 1.0),
        "{under:?}"
    );
    // Gain-matched, it regulates within a factor 3 of the resilient scheme.
    let matched = baseline(Vec::new());
    assert!(!matched.diverged && !resilient.diverged);
    let (matched, resilient) = (
        matched.max_abs_x_last_half.unwrap(),
        resilient.max_abs_x_last_half.unwrap(),
    );
    assert!(
        matched < 3.0 * resilient,
        "matched baseline {matched} vs resilient {resilient}"
    );
}
