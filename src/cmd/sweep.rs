//! `cpsloop sweep`: run a grid in-process and write DIR/sweep.md and DIR/sweep.csv; with an
//! x(0) option every cell is an ensemble and DIR/sweep.json and DIR/runs.csv are added.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use crate::cli::GainMatchArg;
use anyhow::{Context, Result};
use clap::Args;
use cpsloop_lab::parallel::default_jobs;
use cpsloop_lab::sweep::{
    cell_stats, csv, markdown, parse_controllers, parse_etms, parse_seeds, prepare, run_cells,
    run_grid, runs_csv, split_list, stats_csv, stats_markdown, total_runs, Grid, StatsJson,
    X0Options, X0Spec,
};
use cpsloop_runtime::load::{parse_set, ScenarioOpts};
use cpsloop_runtime::output::{ensure_dir, write_atomic};
use cpsloop_runtime::text::count;
use indicatif::ProgressBar;

#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// ETM strategies, comma-separated (switching,relative,fixed,time); default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub etm: Option<String>,
    /// Attack profiles (built-in names or files), comma-separated; default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub attack: Option<String>,
    /// Controller presets (paper, paper-free, tuned), comma-separated; default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub preset: Option<String>,
    /// Controller kinds (as `--controller` of `sim` accepts), comma-separated; default: the
    /// scenario's.
    #[arg(long, value_name = "LIST")]
    pub controller: Option<String>,
    /// Seeds, comma-separated; default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub seeds: Option<String>,
    #[command(flatten)]
    pub common: CommonArgs,
    /// x(0) box of an ensemble: LO:HI (every axis) or LO1,LO2:HI1,HI2; with --samples N
    /// (uniform draws) or --x0-grid N (N per axis).
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true)]
    pub x0_box: Option<String>,
    /// N evenly spaced values per axis of --x0-box, all combinations.
    #[arg(long, value_name = "N")]
    pub x0_grid: Option<usize>,
    /// Ensemble of the scenario's x(0) and perturbations of it within ±EPS (with --samples).
    #[arg(long, value_name = "EPS")]
    pub perturb: Option<f64>,
    /// Starts per cell drawn in --x0-box or around x(0) with --perturb.
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Seed of the random x(0) draws.
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub mc_seed: u64,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/sweep")]
    pub out: PathBuf,
}

/// Options `sweep` and `basin` share: the scenario, run length, overrides, threads.
#[derive(Debug, Clone, Args)]
pub struct CommonArgs {
    /// Scenario file (TOML) merged over the built-in paper example.
    #[arg(long, value_name = "FILE", value_parser = crate::cli::parse_scenario_path)]
    pub scenario: Option<PathBuf>,
    /// Number of sample steps of every run.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Sample period in seconds.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Override any scenario key in every run, e.g. `--set controller.params.c=[2,5]`
    /// (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, toml::Value)>,
    /// The gain-matched baseline's matching rule: nominal (default; matched once, from the
    /// scenario's x(0)) or per-start (matched again from every start).
    #[arg(long, value_enum, value_name = "RULE")]
    pub gain_match: Option<GainMatchArg>,
    /// Parallel runs (default: the number of CPUs).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// An ensemble's runs with max|x| (t ≥ T/2) at most this count as within the band.
    #[arg(long, value_name = "B", default_value_t = 0.02)]
    pub band_threshold: f64,
}

impl CommonArgs {
    pub fn base(&self) -> ScenarioOpts {
        ScenarioOpts {
            scenario: self.scenario.clone(),
            steps: self.steps,
            dt: self.dt,
            set: self.set.clone(),
            ..ScenarioOpts::default()
        }
        .with_gain_match(self.gain_match.map(Into::into))
    }

    pub fn jobs(&self) -> usize {
        self.jobs.unwrap_or_else(default_jobs).max(1)
    }

    pub fn band_threshold(&self) -> Result<f64> {
        let b = self.band_threshold;
        anyhow::ensure!(
            b.is_finite() && b >= 0.0,
            "--band-threshold {b}: a finite number ≥ 0"
        );
        Ok(b)
    }
}

/// A progress bar with ETA on a terminal's stderr; hidden otherwise.
pub fn progress(len: usize) -> ProgressBar {
    cpsloop_lab::progress::bar(len as u64, "runs")
}

/// Writes each (name, text) into `dir` atomically.
pub fn write_all(dir: &Path, files: &[(&str, &str)]) -> Result<()> {
    ensure_dir(dir)?;
    for (name, text) in files {
        write_atomic(&dir.join(name), text.as_bytes())
            .with_context(|| format!("writing {}", dir.join(name).display()))?;
    }
    Ok(())
}

impl SweepArgs {
    fn grid(&self) -> Result<Grid> {
        let list = |v: &Option<String>, name| v.as_deref().map(|l| split_list(name, l)).transpose();
        let parsed = |v: &Option<String>, f: fn(&str) -> _| v.as_deref().map(f).transpose();
        Ok(Grid {
            presets: list(&self.preset, "preset")?.unwrap_or_default(),
            controllers: parsed(&self.controller, parse_controllers)?.unwrap_or_default(),
            attacks: list(&self.attack, "attack")?.unwrap_or_default(),
            etms: self
                .etm
                .as_deref()
                .map(parse_etms)
                .transpose()?
                .unwrap_or_default(),
            seeds: self
                .seeds
                .as_deref()
                .map(parse_seeds)
                .transpose()?
                .unwrap_or_default(),
        })
    }

    fn x0(&self) -> Result<Option<X0Spec>> {
        Ok(X0Options {
            x0_box: self.x0_box.clone(),
            x0_grid: self.x0_grid,
            perturb: self.perturb,
            samples: self.samples,
            mc_seed: self.mc_seed,
        }
        .spec()?)
    }
}

pub fn run(args: SweepArgs) -> Result<ExitCode> {
    let grid = args.grid()?;
    let spec = args.x0()?;
    let threshold = args.common.band_threshold()?;
    let base = args.common.base();
    let points = grid.points();
    let jobs = args.common.jobs();
    let started = Instant::now();
    let Some(spec) = spec else {
        let bar = progress(points.len());
        let rows = run_grid(&points, &base, jobs, &|row| {
            bar.set_message(format!(
                "{} {} {} {} seed {}",
                row.preset, row.controller, row.attack, row.etm, row.seed
            ));
            bar.inc(1);
        });
        bar.finish_and_clear();
        let rows = rows?;
        let md = markdown(&rows);
        write_all(&args.out, &[("sweep.md", &md), ("sweep.csv", &csv(&rows))])?;
        print!("{md}");
        println!(
            "{} on {jobs} threads in {:.1} s; wrote {}/sweep.md and sweep.csv",
            count(rows.len() as u64, "run"),
            started.elapsed().as_secs_f64(),
            args.out.display()
        );
        return Ok(ExitCode::SUCCESS);
    };
    let cells = prepare(&points, &base, &spec)?;
    let total = total_runs(&cells);
    let bar = progress(total);
    let runs = run_cells(&cells, jobs, &|k| {
        bar.set_message(format!(
            "{} {} {} {}",
            k.preset, k.controller, k.attack, k.etm
        ));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let runs = runs?;
    let stats = cell_stats(&runs, threshold);
    let title = spec.describe();
    let md = stats_markdown(&stats, &title);
    let json = serde_json::to_string_pretty(&StatsJson {
        x0: &title,
        band_threshold: threshold,
        cells: &stats,
    })?;
    write_all(
        &args.out,
        &[
            ("sweep.md", &md),
            ("sweep.csv", &stats_csv(&stats)),
            ("sweep.json", &json),
            ("runs.csv", &runs_csv(&runs)),
        ],
    )?;
    print!("{md}");
    println!(
        "{} ({}) on {jobs} threads in {:.1} s; wrote {}/sweep.md, sweep.csv, sweep.json and \
         runs.csv",
        count(total as u64, "run"),
        count(cells.len() as u64, "cell"),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
