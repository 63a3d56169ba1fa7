//! `cpsloop search`: tunes a preset's parameters on an ensemble of starts and writes every
//! candidate (search.csv), the best one as a scenario file (best.toml) and a summary
//! (search.md).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use crate::cli::ScenarioArgs;
use anyhow::{Context, Result};
use clap::Args;
use cpsloop_lab::ensemble::Starts;
use cpsloop_lab::parallel::default_jobs;
use cpsloop_lab::search::{best, search, Bench, Candidate, SearchConfig, Space, Targets};
use cpsloop_runtime::load::ControllerKind;
use cpsloop_runtime::output::{ensure_dir, write_atomic};
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Debug, Clone, Args)]
pub struct SearchArgs {
    /// Search space: a built-in name (paper-free, tuned, baseline) or a TOML file.
    #[arg(long, value_name = "NAME|FILE")]
    pub space: String,
    /// Candidates to evaluate (the first is the space's starting point).
    #[arg(long, default_value_t = 200)]
    pub budget: usize,
    /// Seed of the search's random draws.
    #[arg(long, default_value_t = 1)]
    pub search_seed: u64,
    /// Fraction of the budget spent on uniform exploration before local refinement.
    #[arg(long, default_value_t = 0.5)]
    pub explore: f64,
    /// Grid points per axis of x(0) over [-R, R]² (the starts every candidate is run from).
    #[arg(long, default_value_t = 9)]
    pub grid: usize,
    /// Half-width R of the x(0) box.
    #[arg(long, default_value_t = 2.0)]
    pub radius: f64,
    /// Run every start of every candidate (by default a candidate whose corner, edge-midpoint
    /// or centre start diverges is scored on those 9 starts alone).
    #[arg(long)]
    pub no_screen: bool,
    /// Target median transmissions.
    #[arg(long, default_value_t = 264.0)]
    pub tx_target: f64,
    /// Target band max|x| (t ≥ T/2).
    #[arg(long, default_value_t = 0.02)]
    pub band_target: f64,
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Threads (default: the number of CPUs).
    #[arg(long)]
    pub jobs: Option<usize>,
    #[arg(long, value_name = "DIR", default_value = "out/search")]
    pub out: PathBuf,
}

fn load_space(name: &str) -> Result<Space> {
    if let Ok(s) = Space::builtin(name) {
        return Ok(s);
    }
    let text = std::fs::read_to_string(name).with_context(|| {
        format!(
            "--space {name}: neither a built-in space ({}) nor a readable file",
            cpsloop_lab::search::builtin_names().join(", ")
        )
    })?;
    Space::parse(&text).with_context(|| format!("--space {name}"))
}

fn bar(len: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} candidates  {elapsed} (eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b.enable_steady_tick(Duration::from_millis(200));
    b
}

fn csv_text(space: &Space, cands: &[Candidate]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "index",
        "score",
        "met",
        "screened_out",
        "runs",
        "frac_diverged",
        "tx_median",
        "tx_p10",
        "tx_p90",
        "band_median",
        "band_p10",
        "band_p90",
        "frac_band_within",
        "error",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(space.params.iter().map(|p| p.key.clone()));
    w.write_record(&header)?;
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for c in cands {
        let s = c.stats.as_ref();
        let tx = s.and_then(|s| s.transmissions);
        let band = s.and_then(|s| s.band);
        let mut rec = vec![
            c.index.to_string(),
            c.score.to_string(),
            c.met.to_string(),
            c.screened_out.to_string(),
            s.map_or(String::new(), |s| s.runs.to_string()),
            opt(s.map(|s| s.frac_diverged)),
            opt(tx.map(|d| d.median)),
            opt(tx.map(|d| d.p10)),
            opt(tx.map(|d| d.p90)),
            opt(band.map(|d| d.median)),
            opt(band.map(|d| d.p10)),
            opt(band.map(|d| d.p90)),
            opt(s.map(|s| s.frac_band_within)),
            c.error.clone().unwrap_or_default(),
        ];
        rec.extend(c.values.iter().map(|v| v.to_string()));
        w.write_record(&rec)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

fn describe(c: &Candidate) -> String {
    match &c.stats {
        None => format!("refused: {}", c.error.as_deref().unwrap_or("?")),
        Some(s) => format!(
            "{}{} of {} diverged; median tx {}; band ≤ target in {:.0} %; median band {}",
            if c.screened_out { "screened out: " } else { "" },
            s.diverged,
            s.runs,
            s.transmissions
                .map_or("–".into(), |d| format!("{:.0}", d.median)),
            100.0 * s.frac_band_within,
            s.band.map_or("–".into(), |d| format!("{:.4}", d.median)),
        ),
    }
}

/// The best candidate as a scenario file: the attack it was searched under and its controller.
fn best_toml(space: &Space, args: &SearchArgs, attack: &str, c: &Candidate) -> Result<String> {
    let mut t = toml::Table::new();
    t.insert("attack".into(), toml::Value::String(attack.to_string()));
    let mut controller = toml::Table::new();
    controller.insert("kind".into(), toml::Value::String(space.controller.clone()));
    controller.insert("preset".into(), toml::Value::String(space.preset.clone()));
    controller.insert("params".into(), toml::Value::try_from(&c.params)?);
    t.insert("controller".into(), toml::Value::Table(controller));
    let head = format!(
        "# Best candidate ({}) of `cpsloop search --space {} --budget {} --search-seed {}`:\n# {}\n",
        c.index, args.space, args.budget, args.search_seed, describe(c)
    );
    Ok(head + &toml::to_string_pretty(&t)?)
}

pub fn run(args: SearchArgs) -> Result<ExitCode> {
    let space = load_space(&args.space)?;
    let mut opts = args.scenario.opts();
    opts.preset = Some(space.preset.clone());
    opts.controller = Some(
        space
            .controller
            .parse::<ControllerKind>()
            .with_context(|| format!("search space controller `{}`", space.controller))?,
    );
    let loaded = opts.load()?;
    let n = loaded.scenario.plant.order;
    let r = args.radius;
    let states = Starts::cube_grid(n, args.grid, r)?;
    let screen = screen_starts(n, args.grid, args.no_screen);
    let targets = Targets {
        tx_target: args.tx_target,
        band_target: args.band_target,
        ..Targets::default()
    };
    let bench = Bench {
        loaded: &loaded,
        states: &states,
        screen: &screen,
        targets,
    };
    let start = space.start(&loaded.scenario.controller.params)?;
    let cfg = SearchConfig {
        budget: args.budget.max(1),
        seed: args.search_seed,
        explore: args.explore,
        jobs: args.jobs.unwrap_or_else(default_jobs).max(1),
    };
    let started = std::time::Instant::now();
    let pb = bar(cfg.budget as u64);
    let cands = search(&bench, &space, &start, &cfg, &|c, b| {
        tracing::info!(index = c.index, score = c.score, "{}", describe(c));
        pb.set_message(format!("best {:.3}", b.score));
        pb.inc(1);
    })?;
    pb.finish_and_clear();
    ensure_dir(&args.out)?;
    write_atomic(
        &args.out.join("search.csv"),
        csv_text(&space, &cands)?.as_bytes(),
    )?;
    let Some(b) = best(&cands) else {
        anyhow::bail!("no candidate of {} could run (see search.csv)", cands.len());
    };
    write_atomic(
        &args.out.join("best.toml"),
        best_toml(&space, &args, &loaded.scenario.attack, b)?.as_bytes(),
    )?;
    let how = format!(
        "{} candidates ({} % exploration, seed {}), each on a {g}×{g} grid of x(0) over [−{r}, {r}]², attack `{}`; {:.0} s on {} threads.",
        cands.len(), (100.0 * cfg.explore).round(), cfg.seed, loaded.scenario.attack,
        started.elapsed().as_secs_f64(), cfg.jobs, g = args.grid
    );
    let md = search_md(&space, &how, &cands, b)?;
    write_atomic(&args.out.join("search.md"), md.as_bytes())?;
    print!("{md}");
    println!(
        "wrote {0}/search.md, search.csv and best.toml",
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The screening starts (indices into the grid): the box's corners, edge midpoints and centre
/// (the hardest starts first); none where the plant is not planar or `--no-screen`.
fn screen_starts(n: usize, g: usize, no_screen: bool) -> Vec<usize> {
    let axis = [0, g / 2, g.saturating_sub(1)];
    if n == 2 && !no_screen {
        axis.iter()
            .flat_map(|&i| axis.iter().map(move |&j| i * g + j))
            .collect()
    } else {
        Vec::new()
    }
}

/// search.md: how the search ran (`how`), its start and best candidates, parameter by parameter.
fn search_md(space: &Space, how: &str, cands: &[Candidate], b: &Candidate) -> Result<String> {
    let mut md = String::new();
    writeln!(md, "# Search `{}`\n\n{}\n", space.name, space.description)?;
    writeln!(md, "{how}\n")?;
    writeln!(md, "Start (candidate 0): {}\n", describe(&cands[0]))?;
    writeln!(
        md,
        "Best (candidate {}, score {:.4}, targets met: {}): {}\n",
        b.index,
        b.score,
        b.met,
        describe(b)
    )?;
    writeln!(
        md,
        "| parameter | range | start | best |\n|---|---|---:|---:|"
    )?;
    for (i, p) in space.params.iter().enumerate() {
        writeln!(
            md,
            "| `{}` | {} … {}{} | {:.4} | {:.4} |",
            p.key,
            p.lo,
            p.hi,
            if p.log { " (log)" } else { "" },
            cands[0].values[i],
            b.values[i]
        )?;
    }
    Ok(md)
}
