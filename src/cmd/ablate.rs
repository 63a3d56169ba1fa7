//! `cpsloop ablate`: a preset against another (by default `tuned` against the paper's
//! printed values), restoring one departing parameter at a time, each variant run on an
//! ensemble of starts x(0) → ablation.md and ablation.csv; with `--mechanisms`, each named
//! part of the scheme switched off at a time under every attack family → mechanisms.md and
//! mechanisms.csv.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::cli::ScenarioArgs;
use anyhow::{Context, Result};
use clap::Args;
use cpsloop_common::metrics::RunMetrics;
use cpsloop_common::preset::ControllerParams;
use cpsloop_lab::ablation::{departures, restore};
use cpsloop_lab::ensemble::{run_states, EnsembleStats, Starts};
use cpsloop_lab::parallel::default_jobs;
use cpsloop_lab::resilience::{
    mechanisms_csv, mechanisms_markdown, mechanisms_run_count, run_mechanisms, MechStudy,
    DIVERGED_SHIFT,
};
use cpsloop_runtime::output::{ensure_dir, write_atomic};
use cpsloop_runtime::sim::simulate;

#[derive(Debug, Clone, Args)]
pub struct AblateArgs {
    /// The preset whose departures are ablated.
    #[arg(long, default_value = "tuned")]
    pub of: String,
    /// The preset whose values are restored one at a time (the paper's printed numbers).
    #[arg(long, default_value = "paper")]
    pub against: String,
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Grid points per axis of x(0) over [-R, R]ⁿ.
    #[arg(long, default_value_t = 9)]
    pub grid: usize,
    /// Half-width R of the x(0) box.
    #[arg(long, default_value_t = 2.0)]
    pub radius: f64,
    /// Band threshold for the "band ≤" column.
    #[arg(long, default_value_t = 0.02)]
    pub band_threshold: f64,
    /// Parallel runs (default: the number of CPUs).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Switch off one named part of the scheme at a time (Nussbaum gain, Λ_i, command filter,
    /// observer, tanh term via γ_1, fuzzy approximator, event trigger) under no attack, the
    /// scenario's attack and every attack family, instead of restoring parameters.
    #[arg(long)]
    pub mechanisms: bool,
    /// With --mechanisms: starts drawn uniformly in [−R, R]ⁿ (R = --radius) instead of the grid.
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Seed of the --samples draws.
    #[arg(long, default_value_t = 1)]
    pub starts_seed: u64,
    #[arg(long, value_name = "DIR", default_value = "out/ablate")]
    pub out: PathBuf,
}

struct Row {
    label: String,
    nominal: RunMetrics,
    stats: EnsembleStats,
}

fn fmt_value(v: &toml::Value) -> String {
    v.to_string()
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

pub fn run(args: AblateArgs) -> Result<ExitCode> {
    if args.mechanisms {
        return mechanisms(&args);
    }
    let preset = |name: &str| {
        ControllerParams::preset(name).with_context(|| format!("preset `{name}`: unknown"))
    };
    let (ours, theirs) = (preset(&args.of)?, preset(&args.against)?);
    let mut opts = args.scenario.opts();
    opts.preset = Some(args.of.clone());
    let loaded = opts.load()?;
    let n = loaded.scenario.plant.order;
    let states = Starts::cube_grid(n, args.grid, args.radius)?;
    let jobs = args.jobs.unwrap_or_else(default_jobs).max(1);
    let mut variants = vec![(format!("`{}` as it is", args.of), ours.clone())];
    for d in &departures(&ours, &theirs) {
        let label = format!(
            "`{}` = {} → {}",
            d.key,
            fmt_value(&d.ours),
            fmt_value(&d.theirs)
        );
        variants.push((label, restore(&ours, d)?));
    }
    variants.push((
        format!("all restored (`{}`'s values)", args.against),
        theirs.clone(),
    ));
    let mut rows = Vec::new();
    for (label, params) in variants {
        let mut l = loaded.clone();
        l.scenario.controller.params = params;
        let nominal = simulate(&l, |_| Ok(()))
            .with_context(|| format!("ablation {label}"))?
            .metrics;
        let runs = run_states(&l, &states, jobs, &|_| {})?;
        tracing::info!("{label} done");
        rows.push(Row {
            label,
            nominal,
            stats: EnsembleStats::of(&runs, args.band_threshold),
        });
    }
    let (md, csv) = tables(&args, &loaded, states.len(), &rows)?;
    ensure_dir(&args.out)?;
    write_atomic(&args.out.join("ablation.md"), md.as_bytes())?;
    write_atomic(&args.out.join("ablation.csv"), &csv)?;
    print!("{md}");
    println!("wrote {0}/ablation.md and ablation.csv", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// ablation.md and ablation.csv of the parameter ablation.
fn tables(
    args: &AblateArgs,
    loaded: &cpsloop_runtime::load::Loaded,
    starts: usize,
    rows: &[Row],
) -> Result<(String, Vec<u8>)> {
    let r = args.radius;
    let s = &loaded.scenario;
    let mut md = String::new();
    writeln!(
        md,
        "Ablation of `{}` against `{}`: controller {}, attack `{}`, ETM {}, {} steps of {} s. \
         Nominal: x(0) = {:?}. Ensemble: {g}ⁿ grid over [−{r}, {r}]ⁿ ({} starts); tx and band \
         are median [p10, p90] over the starts that did not diverge.\n",
        args.of,
        args.against,
        s.controller.kind.name(),
        s.attack,
        s.etm.name(),
        s.steps,
        s.dt,
        s.plant.x0,
        starts,
        g = args.grid
    )?;
    writeln!(
        md,
        "| variant | nominal tx | nominal band | diverged | tx median [p10, p90] | band median [p10, p90] | band ≤ {} |\n|---|---:|---:|---:|---|---|---:|",
        args.band_threshold
    )?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(CSV_HEADER)?;
    for row in rows {
        writeln!(md, "{}", md_row(row))?;
        w.write_record(csv_row(row))?;
    }
    Ok((md, w.into_inner()?))
}

const CSV_HEADER: [&str; 13] = [
    "variant",
    "nominal_tx",
    "nominal_band",
    "nominal_diverged",
    "runs",
    "diverged",
    "tx_median",
    "tx_p10",
    "tx_p90",
    "band_median",
    "band_p10",
    "band_p90",
    "frac_band_within",
];

fn md_row(row: &Row) -> String {
    let (m, st) = (&row.nominal, &row.stats);
    let band = match m.max_abs_x_last_half {
        _ if m.diverged => "diverged".to_string(),
        Some(b) => format!("{b:.4}"),
        None => "–".to_string(),
    };
    let d = |v: Option<cpsloop_lab::ensemble::Dist>, k| {
        v.map_or("–".into(), |d| {
            format!(
                "{} [{}, {}]",
                cell(Some(d.median), k),
                cell(Some(d.p10), k),
                cell(Some(d.p90), k)
            )
        })
    };
    format!(
        "| {} | {} | {} | {}/{} | {} | {} | {:.0} % |",
        row.label.replace('|', "\\|"),
        m.transmissions,
        band,
        st.diverged,
        st.runs,
        d(st.transmissions, 0),
        d(st.band, 4),
        100.0 * st.frac_band_within
    )
}

fn csv_row(row: &Row) -> [String; 13] {
    let (m, st) = (&row.nominal, &row.stats);
    let o = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    [
        row.label.clone(),
        m.transmissions.to_string(),
        o(m.max_abs_x_last_half),
        m.diverged.to_string(),
        st.runs.to_string(),
        st.diverged.to_string(),
        o(st.transmissions.map(|d| d.median)),
        o(st.transmissions.map(|d| d.p10)),
        o(st.transmissions.map(|d| d.p90)),
        o(st.band.map(|d| d.median)),
        o(st.band.map(|d| d.p10)),
        o(st.band.map(|d| d.p90)),
        st.frac_band_within.to_string(),
    ]
}

/// `--mechanisms`: every named part of the scheme switched off alone, under every attack.
fn mechanisms(args: &AblateArgs) -> Result<ExitCode> {
    let mut opts = args.scenario.opts();
    opts.preset = Some(args.of.clone());
    let n = opts.load()?.scenario.plant.order;
    let r = args.radius;
    let (starts, how) = match args.samples {
        Some(count) => (
            Starts::Uniform {
                lo: vec![-r; n],
                hi: vec![r; n],
                count,
                seed: args.starts_seed,
            }
            .states(n)?,
            format!(
                "{count} starts uniform in [−{r}, {r}]ⁿ (seed {})",
                args.starts_seed
            ),
        ),
        None => (
            Starts::cube_grid(n, args.grid, r)?,
            format!("{g}ⁿ grid over [−{r}, {r}]ⁿ", g = args.grid),
        ),
    };
    let study = MechStudy {
        base: opts,
        states: starts,
        band_threshold: args.band_threshold,
    };
    let jobs = args.jobs.unwrap_or_else(default_jobs).max(1);
    let total = mechanisms_run_count(&study)?;
    let bar = cpsloop_lab::progress::bar(total as u64, "runs");
    let started = std::time::Instant::now();
    let cells = run_mechanisms(&study, jobs, &|| bar.inc(1));
    bar.finish_and_clear();
    let cells = cells?;
    let intro = format!(
        "`{}`\n\nPreset `{}`, {total} runs in {:.1} s; {how} ({} starts), the same in every \
         cell. Each variant switches one part off (or moves γ_1) and is compared with the \
         scheme as it is, start by start: the paired ratio variant/reference of the band \
         max|x| (t ≥ T/2) and of the transmissions, median [p10, p90] over the starts where \
         neither run diverged. A change counts as beyond the ensemble's spread when at least \
         90 % of the pairs move the same way (p10 > 1 or p90 < 1), or the fraction diverged \
         moves by ≥ {:.0} points; within band: band ≤ {}.",
        std::env::args().collect::<Vec<_>>().join(" "),
        args.of,
        started.elapsed().as_secs_f64(),
        study.states.len(),
        100.0 * DIVERGED_SHIFT,
        args.band_threshold
    );
    let md = mechanisms_markdown(&intro, &cells);
    ensure_dir(&args.out)?;
    write_atomic(&args.out.join("mechanisms.md"), md.as_bytes())?;
    write_atomic(
        &args.out.join("mechanisms.csv"),
        mechanisms_csv(&cells).as_bytes(),
    )?;
    print!("{md}");
    println!(
        "wrote {0}/mechanisms.md and mechanisms.csv",
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
