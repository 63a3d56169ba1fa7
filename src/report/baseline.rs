//! The non-resilient baseline run of Fig. 7: read from another run's folder, or simulated
//! in-process with the same scenario as the run being reported.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use cpsloop_common::scenario::Scenario;
use cpsloop_common::telemetry::TrajectoryRow;

use super::csv::{read_trajectory, Trajectory};
use crate::load::{ControllerArg, EtmArg, ScenarioOpts};
use crate::sim::simulate;
use crate::summary::Summary;

/// A baseline trajectory and what it was.
#[derive(Debug, Clone)]
pub struct Baseline {
    pub traj: Trajectory,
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

/// The options that re-create the run of `info` with the baseline controller. A run of a
/// scenario file needs that file (`scenario`): summary.json names the scenario only.
pub fn baseline_opts(info: &Summary, scenario: Option<&Path>) -> Result<ScenarioOpts> {
    let default_name = Scenario::paper_example().name;
    if scenario.is_none() && info.scenario != default_name {
        bail!(
            "the run used scenario `{}`, not the built-in `{default_name}`: pass its file with \
             --scenario FILE, or a baseline run with --baseline DIR",
            info.scenario
        );
    }
    let etm = EtmArg::from_str(&info.etm, true)
        .map_err(|e| anyhow::anyhow!("summary.json etm `{}`: {e}", info.etm))?;
    Ok(ScenarioOpts {
        scenario: scenario.map(PathBuf::from),
        preset: Some(info.preset.clone()),
        attack: Some(info.attack.clone()),
        etm: Some(etm),
        controller: Some(ControllerArg::Baseline),
        steps: Some(info.steps),
        dt: Some(info.dt),
        seed: Some(info.seed),
        set: Vec::new(),
    })
}

/// Simulates the baseline in-process with the run's scenario.
pub fn simulated(info: &Summary, scenario: Option<&Path>) -> Result<Baseline> {
    let loaded = baseline_opts(info, scenario)?
        .load()
        .context("loading the baseline scenario")?;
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
