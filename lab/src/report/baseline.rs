//! The non-resilient baseline run of Fig. 7: read from another run's folder, or simulated
//! in-process with the same scenario as the run being reported.

use std::path::Path;

use anyhow::{bail, Context, Result};
use cpsloop_common::scenario::Scenario;
use cpsloop_common::telemetry::TrajectoryRow;

use super::csv::{read_trajectory, Trajectory};
use cpsloop_runtime::load::{ControllerKind, EtmKind, ScenarioOpts};
use cpsloop_runtime::sim::simulate;
use cpsloop_runtime::summary::Summary;

/// A baseline trajectory and what it was.
#[derive(Debug, Clone)]
pub struct Baseline {
    /// The baseline run's trajectory.
    pub traj: Trajectory,
    /// When it diverged (None: it did not).
    pub diverged_t: Option<f64>,
    /// Where it came from, for the legend.
    pub source: String,
}

/// Reads the baseline from DIR/trajectory.csv and DIR/summary.json.
pub fn from_dir(dir: &Path) -> Result<Baseline> {
    let info = Summary::read(&dir.join("summary.json"))?;
    let traj = read_trajectory(&dir.join("trajectory.csv"))?;
    Ok(Baseline {
        traj,
        diverged_t: info.metrics.diverged_t.filter(|_| info.metrics.diverged),
        source: if info.controller == "baseline" {
            format!("{} run", info.mode)
        } else {
            format!("{} run, controller {}", info.mode, info.controller)
        },
    })
}

/// The options that re-create the run of `info` (its folder `run_dir`) with the baseline
/// controller. The scenario is `scenario` if given, else the folder's `scenario.toml` (what
/// `sim` and `run` write); only a folder without one (an older run) of a scenario other than
/// the built-in example needs `--scenario`. The profile is the folder's `attack.toml` when it
/// has one (a profile file), else the built-in that summary.json names.
pub fn baseline_opts(
    info: &Summary,
    run_dir: &Path,
    scenario: Option<&Path>,
) -> Result<ScenarioOpts> {
    let written = cpsloop_runtime::scenario_file::read_back(run_dir);
    let attack = written
        .as_ref()
        .and_then(|(_, a)| a.as_ref())
        .map_or_else(|| info.attack.clone(), |a| a.display().to_string());
    let scenario = scenario
        .map(Path::to_path_buf)
        .or_else(|| written.map(|(s, _)| s));
    let default_name = Scenario::default_scenario().name;
    if scenario.is_none() && info.scenario != default_name {
        bail!(
            "the run used scenario `{}`, not the built-in `{default_name}`, and {} has no \
             scenario.toml: pass its file with --scenario FILE, or a baseline run with \
             --baseline DIR",
            info.scenario,
            run_dir.display()
        );
    }
    let etm = info
        .etm
        .parse::<EtmKind>()
        .with_context(|| format!("summary.json etm `{}`", info.etm))?;
    Ok(ScenarioOpts {
        scenario,
        preset: Some(info.preset.clone()),
        attack: Some(attack),
        etm: Some(etm),
        controller: Some(ControllerKind::Baseline),
        steps: Some(info.steps),
        dt: Some(info.dt),
        seed: Some(info.seed),
        set: Vec::new(),
    })
}

/// Simulates the baseline in-process with the scenario of the run in `run_dir`, over at
/// most `max_steps` steps (the rows of the run's trajectory): the work is bounded by the data
/// the run left, not by the step count its summary.json states.
pub fn simulated(
    info: &Summary,
    run_dir: &Path,
    scenario: Option<&Path>,
    max_steps: u64,
) -> Result<Baseline> {
    let mut opts = baseline_opts(info, run_dir, scenario)?;
    opts.steps = opts.steps.map(|s| s.min(max_steps.max(1)));
    let loaded = opts.load().context("loading the baseline scenario")?;
    let n = loaded.scenario.plant.order;
    let mut traj = Trajectory {
        n,
        x: vec![Vec::new(); n],
        xa: vec![Vec::new(); n],
        theta: vec![Vec::new(); n],
        ..Trajectory::default()
    };
    let res = simulate(&loaded, |row| {
        push(&mut traj, row);
        Ok(())
    })
    .context("simulating the baseline")?;
    Ok(Baseline {
        traj,
        diverged_t: res.metrics.diverged_t.filter(|_| res.metrics.diverged),
        source: "simulated in-process".into(),
    })
}

fn push(tr: &mut Trajectory, r: &TrajectoryRow) {
    let (p, a, c) = (&r.plant, &r.attack, &r.controller);
    tr.t.push(p.t);
    tr.sigma.push(p.mode as f64);
    for i in 0..tr.n {
        tr.x[i].push(p.x[i]);
        tr.xa[i].push(a.x_attacked[i]);
        tr.theta[i].push(c.theta[i]);
    }
    tr.v.push(c.v);
    tr.u_s.push(p.u_s);
    tr.event.push(c.event != 0);
    tr.phi_hat1.push(c.phi_hat);
    tr.upsilon1.push(c.upsilon);
    tr.h1.push(c.h1);
}
