//! `cpsloop basin`: basin-of-attraction maps over x(0) = (x1, x2) for each preset and
//! controller, run with the sweep's ensemble code; heatmaps (PNG, SVG), basin.csv, basin.md.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use crate::cli::EtmArg;
use anyhow::{Context, Result};
use clap::Args;
use cpsloop_lab::basin::figures::heatmaps;
use cpsloop_lab::basin::table::{basin_csv, basin_md};
use cpsloop_lab::basin::{parse_range, BasinGrid, BasinMap};
use cpsloop_lab::report::plot;
use cpsloop_lab::sweep::{parse_controllers, prepare, run_cells, split_list, total_runs, Grid};
use cpsloop_runtime::text::count;

use super::sweep::{progress, write_all, CommonArgs};

/// Image size of the heatmaps (pixels).
const SIZE: (u32, u32) = (1000, 860);

#[derive(Debug, Clone, Args)]
pub struct BasinArgs {
    /// Controller presets (paper, paper-free, tuned), comma-separated; default: the scenario's.
    #[arg(long, value_name = "LIST")]
    pub preset: Option<String>,
    /// Controller kinds (as `--controller` of `sim` accepts), comma-separated; default: the
    /// scenario's.
    #[arg(long, value_name = "LIST")]
    pub controller: Option<String>,
    /// Attack profile: a built-in name or a profile file; default: the scenario's.
    #[arg(long, value_name = "NAME|FILE")]
    pub attack: Option<String>,
    /// Event-trigger strategy; default: the scenario's.
    #[arg(long, value_enum)]
    pub etm: Option<EtmArg>,
    /// Seed of every random choice; default: the scenario's.
    #[arg(long)]
    pub seed: Option<u64>,
    #[command(flatten)]
    pub common: CommonArgs,
    /// Points per axis of the x(0) grid.
    #[arg(long, value_name = "N", default_value_t = 9)]
    pub grid: usize,
    /// Range of x1(0).
    #[arg(
        long,
        value_name = "LO:HI",
        default_value = "-2:2",
        allow_hyphen_values = true
    )]
    pub x1: String,
    /// Range of x2(0).
    #[arg(
        long,
        value_name = "LO:HI",
        default_value = "-2:2",
        allow_hyphen_values = true
    )]
    pub x2: String,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/basin")]
    pub out: PathBuf,
}

pub fn run(args: BasinArgs) -> Result<ExitCode> {
    let grid = BasinGrid::new(
        parse_range("x1", &args.x1)?,
        parse_range("x2", &args.x2)?,
        args.grid,
    )?;
    let cells_grid = Grid {
        presets: args
            .preset
            .as_deref()
            .map(|l| split_list("preset", l))
            .transpose()?
            .unwrap_or_default(),
        controllers: args
            .controller
            .as_deref()
            .map(parse_controllers)
            .transpose()?
            .unwrap_or_default(),
        ..Grid::default()
    };
    let threshold = args.common.band_threshold()?;
    let mut base = args.common.base();
    base.attack = args.attack.clone();
    base.etm = args.etm.map(Into::into);
    base.seed = args.seed;
    let points = cells_grid.points();
    let first = points[0].opts(&base).load().context("scenario")?;
    BasinGrid::check_order(first.scenario.plant.order)?;
    let horizon = first.scenario.horizon();

    let started = Instant::now();
    let cells = prepare(&points, &base, &grid.x0_spec())?;
    let total = total_runs(&cells);
    let jobs = args.common.jobs();
    let bar = progress(total);
    let runs = run_cells(&cells, jobs, &|k| {
        bar.set_message(format!("{} {}", k.preset, k.controller));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let runs = runs?;
    let ran = started.elapsed().as_secs_f64();

    let maps: Vec<BasinMap> = runs
        .iter()
        .map(|c| BasinMap::of(c, &grid, threshold))
        .collect();
    let csv = basin_csv(&maps);
    write_all(&args.out, &[("basin.csv", &csv)])?;
    let mut figures = Vec::new();
    for map in &maps {
        let mut files = Vec::new();
        for fig in heatmaps(map, &grid, horizon) {
            for path in plot::save(&fig, &args.out, SIZE)? {
                files.extend(path.file_name().map(|f| f.to_string_lossy().into_owned()));
            }
        }
        figures.push(files);
    }
    let md = basin_md(&maps, &grid, &figures);
    write_all(&args.out, &[("basin.md", &md)])?;
    print!("{md}");
    println!(
        "{} on {jobs} threads in {ran:.1} s ({:.1} s with the figures); wrote {}/basin.md, \
         basin.csv and {} figures",
        count(total as u64, "run"),
        started.elapsed().as_secs_f64(),
        args.out.display(),
        figures.iter().map(Vec::len).sum::<usize>()
    );
    Ok(ExitCode::SUCCESS)
}
