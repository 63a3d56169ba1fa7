//! `cpsloop claims render|check|update`: the docs' numbers from `docs/claims.toml`.
//!
//! `render` rewrites the claim markers of README.md and docs/*.md; `check` fails on a page
//! that differs from the rendered claims, an uncited "because", and (unless `--text-only`) a
//! rerun beyond a claim's tolerance; `update` reruns, writes the values, renders. The pure
//! parts are `cpsloop_lab::claims`; here the commands run and the files are written.

use std::collections::hash_map::Entry;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use cpsloop_lab::claims::format::render_values;
use cpsloop_lab::claims::lint::uncited_attributions;
use cpsloop_lab::claims::writeback::set_value;
use cpsloop_lab::claims::{
    extract, find_markers, item_of, parse_claims, parse_output, render_claim, render_page, within,
    Claim, ClaimsFile, Item,
};
use cpsloop_runtime::output::write_atomic;

/// The claims file, relative to the repository.
const CLAIMS: &str = "docs/claims.toml";

#[derive(Debug, Clone, Args)]
pub struct RootArg {
    /// The repository (default: the nearest folder upwards holding docs/claims.toml).
    #[arg(long, value_name = "DIR")]
    pub root: Option<PathBuf>,
}

#[derive(Debug, Clone, Args)]
pub struct Selection {
    /// Only the claims of the fast subset (`fast = true`).
    #[arg(long)]
    pub fast: bool,
    /// Only these claims (repeatable).
    #[arg(long, value_name = "ID")]
    pub only: Vec<String>,
}

#[derive(Debug, Clone, Subcommand)]
pub enum ClaimsAction {
    /// Rewrite every claim marker of README.md and docs/*.md from docs/claims.toml.
    Render(RootArg),
    /// Check the pages against the claims file, then rerun the claims' commands and fail on
    /// drift beyond a claim's tolerance.
    Check {
        #[command(flatten)]
        root: RootArg,
        #[command(flatten)]
        select: Selection,
        /// Only compare the pages with the claims file (no runs).
        #[arg(long)]
        text_only: bool,
    },
    /// Rerun the claims' commands, write the measured values into docs/claims.toml, then
    /// render the pages.
    Update {
        #[command(flatten)]
        root: RootArg,
        #[command(flatten)]
        select: Selection,
    },
}

pub fn run(action: ClaimsAction) -> Result<ExitCode> {
    match action {
        ClaimsAction::Render(r) => {
            let repo = Repo::open(r.root)?;
            repo.render()?;
            Ok(ExitCode::SUCCESS)
        }
        ClaimsAction::Check {
            root,
            select,
            text_only,
        } => {
            let repo = Repo::open(root.root)?;
            let mut failures = repo.check_text()?;
            if !text_only {
                failures += repo.check_runs(&select)?;
            }
            if failures > 0 {
                eprintln!("claims check: {failures} failure(s)");
                return Ok(ExitCode::FAILURE);
            }
            println!("claims check: ok");
            Ok(ExitCode::SUCCESS)
        }
        ClaimsAction::Update { root, select } => {
            let repo = Repo::open(root.root)?;
            repo.update(&select)?;
            Repo::open(Some(repo.root))?.render()?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The repository's claims file and pages.
struct Repo {
    root: PathBuf,
    claims_text: String,
    claims: ClaimsFile,
    /// (relative path, text) of README.md and docs/*.md.
    pages: Vec<(String, String)>,
}

fn find_root(given: Option<PathBuf>) -> Result<PathBuf> {
    if let Some(r) = given {
        return Ok(r);
    }
    let cwd = std::env::current_dir().context("reading the current directory")?;
    cwd.ancestors()
        .find(|d| d.join(CLAIMS).is_file())
        .map(Path::to_path_buf)
        .with_context(|| format!("no {CLAIMS} in {} or above (use --root)", cwd.display()))
}

fn read_pages(root: &Path) -> Result<Vec<(String, String)>> {
    let mut names = vec!["README.md".to_string()];
    let docs = root.join("docs");
    let mut md: Vec<String> = std::fs::read_dir(&docs)
        .with_context(|| format!("listing {}", docs.display()))?
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    md.sort();
    names.extend(md);
    names
        .into_iter()
        .filter(|n| root.join(n).is_file())
        .map(|n| {
            let text =
                std::fs::read_to_string(root.join(&n)).with_context(|| format!("reading {n}"))?;
            Ok((n, text))
        })
        .collect()
}

impl Repo {
    fn open(root: Option<PathBuf>) -> Result<Repo> {
        let root = find_root(root)?;
        let path = root.join(CLAIMS);
        let claims_text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let claims =
            parse_claims(&claims_text).with_context(|| format!("in {}", path.display()))?;
        let pages = read_pages(&root)?;
        Ok(Repo {
            root,
            claims_text,
            claims,
            pages,
        })
    }

    /// Where each claim appears: id → ["page:line", …].
    fn places(&self) -> Result<HashMap<String, Vec<String>>> {
        let mut places: HashMap<String, Vec<String>> = HashMap::new();
        for (name, text) in &self.pages {
            for m in find_markers(text).with_context(|| format!("in {name}"))? {
                places
                    .entry(m.id)
                    .or_default()
                    .push(format!("{name}:{}", m.line));
            }
        }
        Ok(places)
    }

    fn rendered(&self) -> HashMap<String, String> {
        let claims = self.claims.claims.iter();
        claims
            .filter_map(|c| render_claim(c).map(|r| (c.id.clone(), r)))
            .collect()
    }

    fn render(&self) -> Result<()> {
        let rendered = self.rendered();
        let mut changed = 0;
        for (name, text) in &self.pages {
            let new = render_page(text, &rendered).with_context(|| {
                format!("rendering {name} (a claim without a value needs `cpsloop claims update`)")
            })?;
            if &new != text {
                write_atomic(&self.root.join(name), new.as_bytes())
                    .with_context(|| format!("writing {name}"))?;
                println!("rendered {name}");
                changed += 1;
            }
        }
        println!("claims render: {changed} page(s) changed");
        Ok(())
    }

    /// The pages against the claims file: the number of failures, each printed.
    fn check_text(&self) -> Result<usize> {
        let rendered = self.rendered();
        let mut failures = 0;
        for (name, text) in &self.pages {
            let markers = find_markers(text).with_context(|| format!("in {name}"))?;
            for m in &markers {
                let place = format!("{name}:{}", m.line);
                let Some(claim) = self.claims.get(&m.id) else {
                    eprintln!("{place}: marker `{}` names no claim in {CLAIMS}", m.id);
                    failures += 1;
                    continue;
                };
                match rendered.get(&claim.id) {
                    None => eprintln!("{place}: claim `{}` has no value yet (run `cpsloop claims update --only {}`)", claim.id, claim.id),
                    Some(r) if r == m.text(text) => continue,
                    Some(r) => eprintln!(
                        "{place}: claim `{}`: the page says {:?}, {CLAIMS} renders {:?} (edited by hand? `cpsloop claims render` rewrites it)",
                        claim.id, m.text(text).trim(), r.trim()
                    ),
                }
                failures += 1;
            }
            for m in uncited_attributions(text, &markers, &self.claims) {
                eprintln!(
                    "{name}:{}: claim `{}` sits in a \"because\" sentence but cites no ablation (kind = \"attribution\", cites = [...])",
                    m.line, m.id
                );
                failures += 1;
            }
        }
        Ok(failures)
    }

    fn selected(&self, select: &Selection) -> Result<Vec<&Claim>> {
        for id in &select.only {
            if self.claims.get(id).is_none() {
                bail!("--only {id}: no such claim in {CLAIMS}");
            }
        }
        Ok(self
            .claims
            .claims
            .iter()
            .filter(|c| !select.fast || c.fast)
            .filter(|c| select.only.is_empty() || select.only.contains(&c.id))
            .collect())
    }

    /// Reruns the selected claims; the number of claims that drifted, each printed.
    fn check_runs(&self, select: &Selection) -> Result<usize> {
        let claims = self.selected(select)?;
        let measured = measure(&self.root, &claims, |_| Ok(()))?;
        let places = self.places()?;
        let mut drifted = 0;
        for c in &claims {
            let m = &measured[&c.id];
            let ok = c.value.as_ref().is_some_and(|d| {
                d.len() == m.len() && d.iter().zip(m).all(|(d, m)| within(d, m, c.tolerance))
            });
            if !ok {
                let documented = render_claim(c).unwrap_or_else(|| "(no value)".into());
                let at = places.get(&c.id).map_or("no page".into(), |p| p.join(", "));
                eprintln!(
                    "claim `{}` ({at}): documented {:?}, measured {:?} (tolerance rel {}, abs {})",
                    c.id,
                    documented.trim(),
                    render_values(c, m).trim(),
                    c.tolerance.rel,
                    c.tolerance.abs
                );
                drifted += 1;
            }
        }
        println!("reran {} claim(s): {drifted} drifted", claims.len());
        Ok(drifted)
    }

    /// Reruns the selected claims and writes each command's values into the claims file as
    /// soon as it has run (a later failure keeps what was measured).
    fn update(&self, select: &Selection) -> Result<()> {
        let claims = self.selected(select)?;
        let mut text = self.claims_text.clone();
        let path = self.root.join(CLAIMS);
        measure(&self.root, &claims, |measured| {
            for (id, values) in measured {
                text = set_value(&text, id, values)
                    .with_context(|| format!("writing claim `{id}`"))?;
            }
            parse_claims(&text).context("the updated claims file no longer parses")?;
            write_atomic(&path, text.as_bytes()).with_context(|| format!("writing {CLAIMS}"))
        })?;
        println!("updated {} claim(s) in {CLAIMS}", claims.len());
        Ok(())
    }
}

/// Runs each distinct command of the claims once, handing each command's measured values
/// (id, values) to `done`; id → measured values.
fn measure(
    root: &Path,
    claims: &[&Claim],
    mut done: impl FnMut(&[(String, Vec<Item>)]) -> Result<()>,
) -> Result<HashMap<String, Vec<Item>>> {
    let mut by_run: BTreeMap<&[String], Vec<&Claim>> = BTreeMap::new();
    for c in claims {
        by_run.entry(c.run.as_slice()).or_default().push(c);
    }
    // Resolved once: a rebuild that replaces the executable mid-run does not change it.
    let exe = std::env::current_exe().context("finding the cpsloop executable")?;
    let total = by_run.len();
    let started = Instant::now();
    let mut out = HashMap::new();
    for (k, (args, group)) in by_run.into_iter().enumerate() {
        let dir = std::env::temp_dir().join(format!("cpsloop-claims-{}-{k}", std::process::id()));
        let result = run_one(&exe, root, &dir, args, &group);
        let _ = std::fs::remove_dir_all(&dir);
        let result = result?;
        done(&result)?;
        out.extend(result);
        eprintln!(
            "[{}/{total}] cpsloop {} ({:.1} s so far)",
            k + 1,
            args.join(" "),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(out)
}

/// Runs one command in a fresh output folder and extracts every metric its claims read.
fn run_one(
    exe: &Path,
    root: &Path,
    dir: &Path,
    args: &[String],
    group: &[&Claim],
) -> Result<Vec<(String, Vec<Item>)>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let out_dir = dir.join("out");
    let args: Vec<String> = args
        .iter()
        .map(|a| a.replace("{out}", &out_dir.to_string_lossy()))
        .collect();
    let output = Command::new(exe)
        .args(&args)
        .current_dir(root)
        .env("RUST_LOG", "error")
        .stdin(Stdio::null())
        .output()
        .with_context(|| format!("starting {} {}", exe.display(), args.join(" ")))?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(5).collect();
        bail!(
            "`cpsloop {}` failed ({}): {}",
            args.join(" "),
            output.status,
            tail.into_iter().rev().collect::<Vec<_>>().join("\n")
        );
    }
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let mut parsed: HashMap<Option<&str>, serde_json::Value> = HashMap::new();
    let mut values = Vec::with_capacity(group.len());
    for c in group {
        let file = c.file.as_deref();
        let root_value = match parsed.entry(file) {
            Entry::Occupied(e) => e.into_mut(),
            Entry::Vacant(e) => e
                .insert(read_output(&out_dir, file, &stdout).with_context(|| {
                    format!("claim `{}` of `cpsloop {}`", c.id, args.join(" "))
                })?),
        };
        let items: Result<Vec<Item>> = c
            .metrics
            .iter()
            .map(|m| {
                Ok(item_of(
                    &extract(root_value, m).with_context(|| format!("claim `{}`", c.id))?,
                    c.scale,
                ))
            })
            .collect();
        values.push((c.id.clone(), items?));
    }
    Ok(values)
}

/// One output of a command, parsed: `file` in its output folder, or its stdout.
fn read_output(out_dir: &Path, file: Option<&str>, stdout: &str) -> Result<serde_json::Value> {
    let Some(f) = file else {
        return Ok(parse_output("stdout.json", stdout)?);
    };
    let text = std::fs::read_to_string(out_dir.join(f)).with_context(|| format!("reading {f}"))?;
    Ok(parse_output(f, &text)?)
}
