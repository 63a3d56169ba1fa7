//! Running the grid points in-process, on `jobs` std threads; rows come back in grid order
//! whatever order the runs finish in.

use anyhow::{Context, Result};

use super::grid::GridPoint;
use super::table::SweepRow;
use crate::parallel::parallel_map;
use cpsloop_runtime::load::{Loaded, ScenarioOpts};
use cpsloop_runtime::sim::simulate;

/// A grid point named for messages.
pub fn describe(p: &GridPoint) -> String {
    let keep = |v: Option<String>| v.unwrap_or_else(|| "(scenario)".into());
    format!(
        "preset={} controller={} attack={} etm={} seed={}",
        keep(p.preset.clone()),
        keep(p.controller.map(|c| c.name().to_string())),
        keep(p.attack.clone()),
        keep(p.etm.map(|e| e.name().to_string())),
        keep(p.seed.map(|s| s.to_string()))
    )
}

pub(crate) fn load(p: &GridPoint, base: &ScenarioOpts) -> Result<Loaded> {
    p.opts(base)
        .load()
        .with_context(|| format!("grid point {}", describe(p)))
}

/// Runs one point (no trajectory is kept) and returns its row.
pub fn run_point(p: &GridPoint, base: &ScenarioOpts) -> Result<SweepRow> {
    let loaded = load(p, base)?;
    let res = simulate(&loaded, |_| Ok(()))
        .with_context(|| format!("running grid point {}", describe(p)))?;
    let s = &loaded.scenario;
    Ok(SweepRow {
        preset: s.controller.preset.clone(),
        controller: s.controller.kind.name().to_string(),
        attack: s.attack.clone(),
        etm: s.etm.name().to_string(),
        seed: s.seed,
        metrics: res.metrics,
    })
}

/// Runs every point on up to `jobs` threads, calling `done` as each finishes (from the
/// worker threads). Every point is validated before any runs; the first failure stops the
/// sweep. Rows are in the order of `points`.
pub fn run_grid(
    points: &[GridPoint],
    base: &ScenarioOpts,
    jobs: usize,
    done: &(dyn Fn(&SweepRow) + Sync),
) -> Result<Vec<SweepRow>> {
    for p in points {
        load(p, base)?;
    }
    parallel_map(points, jobs, &|p| run_point(p, base), &|_, row| done(row))
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_runtime::load::EtmKind;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn point(etm: EtmKind, seed: u64) -> GridPoint {
        GridPoint {
            preset: Some("paper".into()),
            controller: None,
            attack: Some("paper".into()),
            etm: Some(etm),
            seed: Some(seed),
        }
    }

    #[test]
    fn rows_come_in_grid_order_whatever_the_jobs() {
        let base = ScenarioOpts {
            steps: Some(200),
            ..ScenarioOpts::default()
        };
        let pts = [
            point(EtmKind::Time, 1),
            point(EtmKind::Switching, 1),
            point(EtmKind::Fixed, 2),
        ];
        let count = AtomicUsize::new(0);
        let rows = run_grid(&pts, &base, 3, &|_| {
            count.fetch_add(1, Ordering::Relaxed);
        })
        .unwrap();
        assert_eq!(count.load(Ordering::Relaxed), 3);
        assert_eq!(
            rows.iter().map(|r| r.etm.as_str()).collect::<Vec<_>>(),
            ["time", "switching", "fixed"]
        );
        assert_eq!(rows[0].metrics.transmissions, 200);
        assert_eq!(rows, run_grid(&pts, &base, 1, &|_| {}).unwrap());
    }

    #[test]
    fn a_bad_point_is_refused_before_anything_runs() {
        let mut bad = point(EtmKind::Time, 1);
        bad.attack = Some("no-such-attack".into());
        let e = run_grid(
            &[point(EtmKind::Time, 1), bad],
            &ScenarioOpts::default(),
            2,
            &|_| panic!("nothing may run"),
        )
        .unwrap_err();
        let msg = format!("{e:#}");
        assert!(msg.contains("attack=no-such-attack"), "{msg}");
    }
}
