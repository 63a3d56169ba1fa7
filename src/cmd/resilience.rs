//! `cpsloop resilience`: every attack family swept in magnitude (and frequency) × controller ×
//! preset, each cell an ensemble of initial states → DIR/resilience.{md,csv,json} and one
//! figure per family.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::cli::GainMatchArg;
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use cpsloop_attacker::Family;
use cpsloop_lab::ensemble::Starts;
use cpsloop_lab::resilience::{
    all_controllers, controller_name, csv, default_timings, figures, gain_match_text, gain_matches,
    json, markdown, parse_timings, robust_csv, robust_markdown, robust_run_count, run_count,
    run_robustness, run_study, FamilyPlan, RobustPlan, Row, Study, Timing, DEFAULT_SCALES,
};
use cpsloop_runtime::load::{parse_set, ControllerKind, ScenarioOpts};
use cpsloop_runtime::output::{ensure_dir, write_atomic};
use cpsloop_runtime::text::count;
use indicatif::ProgressBar;
use toml::Value;

#[derive(Debug, Clone, Args)]
pub struct ResilienceArgs {
    /// Attack families, comma-separated (default: all): sensor-gain, sensor-fast,
    /// actuator-inject, actuator-state, actuator-gain, bias, replay, dos.
    #[arg(long, value_name = "LIST")]
    pub family: Option<String>,
    /// Magnitudes m for every family, comma-separated (default: each family's own).
    #[arg(long, value_name = "LIST")]
    pub magnitudes: Option<String>,
    /// Frequencies ω in rad/s for every family that has one (default: each family's own).
    #[arg(long, value_name = "LIST")]
    pub omegas: Option<String>,
    /// Controllers, comma-separated (default: paper, baseline, baseline-tuned; `signed`, beyond
    /// the paper, only when named).
    #[arg(long, value_name = "LIST")]
    pub controller: Option<String>,
    /// Controller presets, comma-separated.
    #[arg(long, value_name = "LIST", default_value = "tuned")]
    pub preset: String,
    /// Initial states per cell, drawn uniformly in [−R, R]ⁿ (the same for every cell).
    #[arg(long, default_value_t = 25)]
    pub samples: usize,
    /// R: half-width of the box the initial states are drawn in.
    #[arg(long = "box", value_name = "R", default_value_t = 1.0)]
    pub half_width: f64,
    /// Seed of the initial states.
    #[arg(long, default_value_t = 1)]
    pub starts_seed: u64,
    /// Band threshold of the `frac_band_within` column.
    #[arg(long, default_value_t = 0.05)]
    pub band_threshold: f64,
    /// Scenario file (TOML) merged over the built-in paper example.
    #[arg(long, value_name = "FILE", value_parser = crate::cli::parse_scenario_path)]
    pub scenario: Option<PathBuf>,
    /// Number of sample steps of every run.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Sample period in seconds.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Override any scenario key (repeatable), as for `cpsloop sim`.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, Value)>,
    /// The gain-matched baseline's matching rule: nominal (default; matched once, from the
    /// scenario's x(0)) or per-start (matched again from every start).
    #[arg(long, value_enum, value_name = "RULE")]
    pub gain_match: Option<GainMatchArg>,
    /// Also run the paper attack scaled by each k of LIST (every a_i and ϱ_u × k; default with
    /// --timings: 1,2,3) at every timing, for every controller and preset: the robustness
    /// section of resilience.md and robustness.csv.
    #[arg(long, value_name = "LIST")]
    pub paper_scales: Option<String>,
    /// Timings of the robustness section, DTxSTEPS comma-separated (default with
    /// --paper-scales: the scenario's, 0.0005x40000 (the 20 s reading of 40000 samples),
    /// 0.0005x80000, 0.002x20000).
    #[arg(long, value_name = "LIST")]
    pub timings: Option<String>,
    /// Parallel runs (default: the number of CPUs).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/resilience")]
    pub out: PathBuf,
}

fn items<'a>(option: &str, text: &'a str) -> Result<Vec<&'a str>> {
    let v: Vec<&str> = text.split(',').map(str::trim).collect();
    if v.iter().any(|s| s.is_empty()) {
        bail!("{option} {text:?}: a comma-separated list without empty items");
    }
    Ok(v)
}

fn numbers(option: &str, text: &str) -> Result<Vec<f64>> {
    items(option, text)?
        .into_iter()
        .map(|s| match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(anyhow!("{option}: `{s}` is not a finite number")),
        })
        .collect()
}

fn controllers(text: Option<&str>) -> Result<Vec<ControllerKind>> {
    let Some(text) = text else {
        return Ok(all_controllers());
    };
    let mut out = Vec::new();
    for s in items("--controller", text)? {
        let c = s
            .parse::<ControllerKind>()
            .map_err(|e| anyhow!("--controller: {e}"))?;
        if !out.contains(&c) {
            out.push(c);
        }
    }
    Ok(out)
}

fn families(args: &ResilienceArgs, dt: f64) -> Result<Vec<FamilyPlan>> {
    let chosen: Vec<Family> = match &args.family {
        None => Family::ALL.to_vec(),
        Some(text) => {
            let mut v = Vec::new();
            for s in items("--family", text)? {
                let f = Family::parse(s).context("--family")?;
                if !v.contains(&f) {
                    v.push(f);
                }
            }
            v
        }
    };
    let magnitudes = args
        .magnitudes
        .as_deref()
        .map(|t| numbers("--magnitudes", t))
        .transpose()?;
    let omegas = args
        .omegas
        .as_deref()
        .map(|t| numbers("--omegas", t))
        .transpose()?;
    if omegas.is_some() && chosen.iter().all(|f| f.default_omega().is_none()) {
        bail!("--omegas: none of the chosen families has a frequency");
    }
    Ok(chosen
        .into_iter()
        .map(|f| {
            let mut p = FamilyPlan::default_for(f, dt);
            if let Some(m) = &magnitudes {
                p.magnitudes = m.clone();
            }
            if let (Some(w), Some(_)) = (&omegas, f.default_omega()) {
                p.omegas = w.clone();
            }
            p
        })
        .collect())
}

/// n as superscript digits (the exponent of a box [−R, R]ⁿ).
fn superscript(n: usize) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    n.to_string()
        .chars()
        .filter_map(|c| c.to_digit(10).map(|d| DIGITS[d as usize]))
        .collect()
}

fn progress(total: usize) -> ProgressBar {
    cpsloop_lab::progress::bar(total as u64, "runs")
}

fn check_args(args: &ResilienceArgs) -> Result<()> {
    if args.samples == 0 || args.samples > cpsloop_lab::ensemble::MAX_STARTS {
        bail!("--samples {}: from 1 to 1000000", args.samples);
    }
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(anyhow!("{name} {v}: a finite number > 0"))
        }
    };
    positive("--box", args.half_width)?;
    positive("--band-threshold", args.band_threshold)
}

/// The robustness grid of `--paper-scales` / `--timings` (None when neither is given).
fn robust_plan(args: &ResilienceArgs, study: &Study, own: Timing) -> Result<Option<RobustPlan>> {
    if args.paper_scales.is_none() && args.timings.is_none() {
        return Ok(None);
    }
    let scales = match &args.paper_scales {
        Some(t) => numbers("--paper-scales", t)?,
        None => DEFAULT_SCALES.to_vec(),
    };
    let timings = match &args.timings {
        Some(t) => parse_timings(t)?,
        None => default_timings(own),
    };
    Ok(Some(RobustPlan {
        scales,
        timings,
        controllers: study.controllers.clone(),
        presets: study.presets.clone(),
        starts: study.starts.clone(),
        band_threshold: study.band_threshold,
    }))
}

fn study_of(args: &ResilienceArgs, n: usize, dt: f64) -> Result<Study> {
    let r = args.half_width;
    Ok(Study {
        families: families(args, dt)?,
        controllers: controllers(args.controller.as_deref())?,
        presets: items("--preset", &args.preset)?
            .into_iter()
            .map(String::from)
            .collect(),
        starts: Starts::Uniform {
            lo: vec![-r; n],
            hi: vec![r; n],
            count: args.samples,
            seed: args.starts_seed,
        },
        band_threshold: args.band_threshold,
    })
}

/// The settings line of the page and the figures.
fn setting(study: &Study, args: &ResilienceArgs, n: usize, steps: u64, dt: f64) -> String {
    let r = args.half_width;
    format!(
        "preset {} · {} starts uniform in [−{r}, {r}]{} (seed {}) · {steps} steps of {dt} s",
        study.presets.join(", "),
        args.samples,
        superscript(n),
        args.starts_seed,
    )
}

fn study_json(args: &ResilienceArgs, study: &Study, extra: serde_json::Value) -> serde_json::Value {
    let mut v = serde_json::json!({
        "command": std::env::args().collect::<Vec<_>>(),
        "families": study.families.iter().map(|p| serde_json::json!({
            "name": p.family.name(),
            "form": p.family.form(),
            "in_paper_model": p.family.in_paper_model(),
            "magnitudes": p.magnitudes,
            "omegas": p.omegas,
        })).collect::<Vec<_>>(),
        "controllers": names(study),
        "presets": study.presets,
        "samples": args.samples,
        "box_half_width": args.half_width,
        "starts_seed": args.starts_seed,
        "band_threshold": args.band_threshold,
    });
    if let (Some(obj), serde_json::Value::Object(more)) = (v.as_object_mut(), extra) {
        obj.extend(more);
    }
    v
}

fn names(study: &Study) -> Vec<String> {
    study
        .controllers
        .iter()
        .map(|&c| controller_name(c))
        .collect()
}

pub fn run(args: ResilienceArgs) -> Result<ExitCode> {
    check_args(&args)?;
    let base = ScenarioOpts {
        scenario: args.scenario.clone(),
        steps: args.steps,
        dt: args.dt,
        set: args.set.clone(),
        ..ScenarioOpts::default()
    }
    .with_gain_match(args.gain_match.map(Into::into));
    let nominal = base.load()?;
    let s = &nominal.scenario;
    let n = s.plant.order;
    let study = study_of(&args, n, s.dt)?;
    let own = Timing {
        dt: s.dt,
        steps: s.steps,
    };
    let robust = robust_plan(&args, &study, own)?;
    let jobs = args
        .jobs
        .unwrap_or_else(cpsloop_lab::parallel::default_jobs)
        .max(1);
    let mut total = run_count(&base, &study)?;
    if let Some(plan) = &robust {
        total += robust_run_count(&base, plan)?;
    }
    let bar = progress(total);
    let started = std::time::Instant::now();
    let cells = run_study(&base, &study, jobs, &|| bar.inc(1));
    let robust_rows = robust
        .as_ref()
        .map(|plan| run_robustness(&base, plan, jobs, &|| bar.inc(1)))
        .transpose();
    bar.finish_and_clear();
    let rows: Vec<Row> = cells?.iter().map(Row::of).collect();
    let robust_rows = robust_rows?;
    let wall = started.elapsed().as_secs_f64();
    let matches = gain_matches(&base, &study.presets, &study.controllers)?;
    let setting = setting(&study, &args, n, s.steps, s.dt);
    let intro = format!(
        "`{}`\n\n{total} runs on {jobs} threads in {wall:.1} s. Controllers: {}. {setting}; \
         scenario seed {}. Band = max_i max_(t ≥ T/2) |x_i|, over the runs that did not \
         diverge (|x_i| > {}); transmissions likewise. Every cell is the same set of initial \
         states; the m = 0 rows of all families are the same runs (no attack).{}",
        std::env::args().collect::<Vec<_>>().join(" "),
        names(&study).join(", "),
        s.seed,
        s.divergence_bound,
        gain_match_text(&matches),
    );
    let extra = serde_json::json!({
        "scenario_seed": s.seed,
        "steps": s.steps,
        "dt": s.dt,
        "runs": total,
        "jobs": jobs,
        "wall_s": wall,
        "gain_match": matches.iter().map(|(p, g)| serde_json::json!({"preset": p, "rule": g}))
            .collect::<Vec<_>>(),
        "robustness": robust_rows,
    });
    let out = Outputs {
        md: markdown(&intro, &rows),
        json: json(&study_json(&args, &study, extra), &rows)?,
        robust: robust_rows
            .as_ref()
            .zip(robust.as_ref())
            .map(|(rr, plan)| (robust_markdown(rr, &plan.scales), robust_csv(rr))),
    };
    write_outputs(&args, &rows, &out, &setting, total, jobs, wall)
}

/// The texts a study writes.
struct Outputs {
    md: String,
    json: String,
    /// The robustness section and robustness.csv.
    robust: Option<(String, String)>,
}

fn write_outputs(
    args: &ResilienceArgs,
    rows: &[Row],
    out: &Outputs,
    setting: &str,
    total: usize,
    jobs: usize,
    wall: f64,
) -> Result<ExitCode> {
    ensure_dir(&args.out)?;
    let mut md = out.md.clone();
    if let Some((section, robust_csv)) = &out.robust {
        md = format!("{md}\n{section}");
        write_atomic(&args.out.join("robustness.csv"), robust_csv.as_bytes())?;
    }
    write_atomic(&args.out.join("resilience.md"), md.as_bytes())?;
    write_atomic(&args.out.join("resilience.csv"), csv(rows)?.as_bytes())?;
    write_atomic(&args.out.join("resilience.json"), out.json.as_bytes())?;
    let figs = figures(rows, setting, &args.out)?;
    if let Some(at) = md.find("## Where the resilient scheme wins") {
        print!("{}", &md[at..]);
    }
    println!(
        "{} on {jobs} threads in {wall:.1} s; wrote {}/resilience.md, .csv, .json{} and {} \
         figure files",
        count(total as u64, "run"),
        args.out.display(),
        if out.robust.is_some() {
            ", robustness.csv"
        } else {
            ""
        },
        figs.len()
    );
    Ok(ExitCode::SUCCESS)
}
