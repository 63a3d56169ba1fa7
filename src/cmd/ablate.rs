//! `cpsloop ablate`: a preset against another (by default `tuned` against the paper's
//! printed values), restoring one departing parameter at a time, each variant run on an
//! ensemble of starts x(0) → ablation.md and ablation.csv.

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
    #[arg(long)]
    pub jobs: Option<usize>,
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
    let preset = |name: &str| {
        ControllerParams::preset(name).with_context(|| format!("preset `{name}`: unknown"))
    };
    let (ours, theirs) = (preset(&args.of)?, preset(&args.against)?);
    let mut opts = args.scenario.opts();
    opts.preset = Some(args.of.clone());
    let loaded = opts.load()?;
    let n = loaded.scenario.plant.order;
    let r = args.radius;
    let states = Starts::cube_grid(n, args.grid, r)?;
    let jobs = args.jobs.unwrap_or_else(default_jobs).max(1);
    let deps = departures(&ours, &theirs);
    let mut variants = vec![(format!("`{}` as it is", args.of), ours.clone())];
    for d in &deps {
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
        states.len(),
        g = args.grid
    )?;
    writeln!(
        md,
        "| variant | nominal tx | nominal band | diverged | tx median [p10, p90] | band median [p10, p90] | band ≤ {} |\n|---|---:|---:|---:|---|---|---:|",
        args.band_threshold
    )?;
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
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
    ])?;
    for row in &rows {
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
        writeln!(
            md,
            "| {} | {} | {} | {}/{} | {} | {} | {:.0} % |",
            row.label.replace('|', "\\|"),
            m.transmissions,
            band,
            st.diverged,
            st.runs,
            d(st.transmissions, 0),
            d(st.band, 4),
            100.0 * st.frac_band_within
        )?;
        let o = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
        w.write_record([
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
        ])?;
    }
    ensure_dir(&args.out)?;
    write_atomic(&args.out.join("ablation.md"), md.as_bytes())?;
    write_atomic(&args.out.join("ablation.csv"), &w.into_inner()?)?;
    print!("{md}");
    println!("wrote {0}/ablation.md and ablation.csv", args.out.display());
    Ok(ExitCode::SUCCESS)
}
