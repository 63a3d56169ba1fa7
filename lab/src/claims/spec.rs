//! The claims file: its TOML form, parsed with serde, and the rules a claim must keep.

use std::collections::HashSet;

use serde::Deserialize;
use thiserror::Error;

use super::compare::Tolerance;
use super::format::{placeholders, Format};

/// A claims file that cannot be used, naming the claim, the key, the value and what is allowed.
#[derive(Debug, Error)]
pub enum SpecError {
    /// Not TOML, or a key of the wrong type (the message names the key and line).
    #[error("the claims file does not parse: {0}")]
    Toml(toml::de::Error),
    /// A key whose value breaks a rule.
    #[error("claim `{id}`: `{key}` = {value} is not allowed: {allowed}")]
    Invalid {
        /// The claim's id.
        id: String,
        /// The key.
        key: &'static str,
        /// The value found, as written.
        value: String,
        /// What the key accepts.
        allowed: String,
    },
    /// Two claims with one id.
    #[error("claim id `{0}` appears twice (ids must be unique)")]
    Duplicate(String),
}

/// What a claim states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// One or more numbers, printed through `template`.
    #[default]
    Value,
    /// A whole Markdown table copied from a command's output; its numbers are compared one by
    /// one.
    Table,
    /// Numbers whose words attribute an effect to a cause ("because …"): must cite the
    /// ablation claims that show it.
    Attribution,
}

/// One documented value: a number, or `"none"` for a metric that does not exist (a median
/// over zero runs), or the text of a table claim.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Item {
    /// A number.
    Number(f64),
    /// `"none"`, or a table's text.
    Text(String),
}

/// One or several of a key (`metric = "a"` or `metric = ["a", "b"]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<T> OneOrMany<T> {
    fn into_vec(self) -> Vec<T> {
        match self {
            OneOrMany::One(t) => vec![t],
            OneOrMany::Many(v) => v,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    defaults: RawDefaults,
    #[serde(default)]
    claim: Vec<RawClaim>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDefaults {
    tolerance: Option<Tolerance>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawClaim {
    id: String,
    #[serde(default)]
    kind: Kind,
    run: Vec<String>,
    file: Option<String>,
    metric: OneOrMany<String>,
    value: Option<OneOrMany<Item>>,
    format: Option<String>,
    template: Option<String>,
    scale: Option<f64>,
    tolerance: Option<Tolerance>,
    #[serde(default)]
    fast: bool,
    #[serde(default)]
    cites: Vec<String>,
    note: Option<String>,
}

/// A validated claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// Unique id (`[a-z0-9-]`), the name in the pages' markers.
    pub id: String,
    /// What the claim states.
    pub kind: Kind,
    /// The arguments of `cpsloop` that produce it; `{out}` stands for a fresh output folder.
    pub run: Vec<String>,
    /// The output file read, relative to `{out}`; `None`: the command's stdout (JSON).
    pub file: Option<String>,
    /// One path into the output per value ([`super::metric::extract`]).
    pub metrics: Vec<String>,
    /// The values last measured (`None` until `cpsloop claims update` measured them).
    pub value: Option<Vec<Item>>,
    /// How each number is printed.
    pub format: Format,
    /// The text around the numbers, `{}` for each in order.
    pub template: String,
    /// Factor applied to each measured number (a fraction of 81 starts × 81 = a count).
    pub scale: f64,
    /// How far a rerun may drift from `value`.
    pub tolerance: Tolerance,
    /// In the fast subset (`claims check --fast`).
    pub fast: bool,
    /// Ids of the claims (ablations) that show an attribution.
    pub cites: Vec<String>,
    /// Free text: what the number is, why its command is what it is.
    pub note: Option<String>,
}

/// The parsed claims file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimsFile {
    /// Every claim.
    pub claims: Vec<Claim>,
}

impl ClaimsFile {
    /// The claim of an id.
    pub fn get(&self, id: &str) -> Option<&Claim> {
        self.claims.iter().find(|c| c.id == id)
    }
}

fn invalid(id: &str, key: &'static str, value: impl std::fmt::Debug, allowed: &str) -> SpecError {
    SpecError::Invalid {
        id: id.to_string(),
        key,
        value: format!("{value:?}"),
        allowed: allowed.to_string(),
    }
}

/// Parses and validates a claims file's text.
pub fn parse_claims(text: &str) -> Result<ClaimsFile, SpecError> {
    let raw: RawFile = toml::from_str(text).map_err(SpecError::Toml)?;
    let default_tol = raw.defaults.tolerance.unwrap_or_default();
    let mut seen = HashSet::new();
    let mut claims = Vec::with_capacity(raw.claim.len());
    for rc in raw.claim {
        if !seen.insert(rc.id.clone()) {
            return Err(SpecError::Duplicate(rc.id));
        }
        claims.push(validate(rc, default_tol)?);
    }
    check_cites(&claims)?;
    Ok(ClaimsFile { claims })
}

fn validate(rc: RawClaim, default_tol: Tolerance) -> Result<Claim, SpecError> {
    let id = rc.id;
    let id_ok = !id.is_empty()
        && id
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
    if !id_ok {
        return Err(invalid(&id, "id", &id, "lowercase letters, digits and `-`"));
    }
    match rc.run.first().map(String::as_str) {
        None => {
            return Err(invalid(
                &id,
                "run",
                &rc.run,
                "the arguments of a cpsloop command",
            ))
        }
        Some("claims") => return Err(invalid(&id, "run", &rc.run, "any command but `claims`")),
        Some(_) => {}
    }
    let metrics = rc.metric.into_vec();
    if metrics.is_empty() || metrics.iter().any(|m| m.trim().is_empty()) {
        return Err(invalid(
            &id,
            "metric",
            &metrics,
            "one or more non-empty paths",
        ));
    }
    let format = match rc.format.as_deref() {
        None => Format::Sig(3),
        Some(f) => Format::parse(f).ok_or_else(|| invalid(&id, "format", f, Format::ALLOWED))?,
    };
    let template = rc
        .template
        .unwrap_or_else(|| default_template(metrics.len()));
    if rc.kind != Kind::Table && placeholders(&template) != metrics.len() {
        let allowed = format!("one `{{}}` per metric ({})", metrics.len());
        return Err(invalid(&id, "template", &template, &allowed));
    }
    let value = rc.value.map(OneOrMany::into_vec);
    check_value(&id, rc.kind, metrics.len(), value.as_deref())?;
    let tolerance = rc.tolerance.unwrap_or(default_tol);
    if !(tolerance.rel >= 0.0 && tolerance.abs >= 0.0) {
        return Err(invalid(&id, "tolerance", tolerance, "rel and abs ≥ 0"));
    }
    let scale = rc.scale.unwrap_or(1.0);
    if !scale.is_finite() || scale == 0.0 {
        return Err(invalid(&id, "scale", scale, "a finite non-zero number"));
    }
    if rc.kind == Kind::Attribution && rc.cites.is_empty() {
        return Err(invalid(
            &id,
            "cites",
            &rc.cites,
            "an attribution cites ≥ 1 claim",
        ));
    }
    Ok(Claim {
        id,
        kind: rc.kind,
        run: rc.run,
        file: rc.file,
        metrics,
        value,
        format,
        template,
        scale,
        tolerance,
        fast: rc.fast,
        cites: rc.cites,
        note: rc.note,
    })
}

fn default_template(n: usize) -> String {
    match n {
        3 => "{} [{}, {}]".to_string(),
        _ => vec!["{}"; n].join(", "),
    }
}

fn check_value(id: &str, kind: Kind, n: usize, value: Option<&[Item]>) -> Result<(), SpecError> {
    let Some(v) = value else { return Ok(()) };
    if kind == Kind::Table {
        if n != 1 || !matches!(v, [Item::Text(_)]) {
            return Err(invalid(
                id,
                "value",
                v,
                "a table claim has one metric and one text",
            ));
        }
        return Ok(());
    }
    if v.len() != n {
        return Err(invalid(
            id,
            "value",
            v,
            &format!("{n} values, one per metric"),
        ));
    }
    match v.iter().find(|i| matches!(i, Item::Text(t) if t != "none")) {
        Some(bad) => Err(invalid(id, "value", bad, "numbers, or \"none\"")),
        None => Ok(()),
    }
}

fn check_cites(claims: &[Claim]) -> Result<(), SpecError> {
    for c in claims {
        for cited in &c.cites {
            if cited == &c.id || !claims.iter().any(|o| &o.id == cited) {
                return Err(invalid(
                    &c.id,
                    "cites",
                    cited,
                    "ids of other claims in this file",
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: &str = r#"
[defaults]
tolerance = { rel = 0.01 }

[[claim]]
id = "tuned-tx"
run = ["sim", "--out", "{out}"]
file = "summary.json"
metric = "transmissions"
value = 209
format = "int"
fast = true
"#;

    #[test]
    fn parses_a_claim_with_defaults() {
        let f = parse_claims(ONE).expect("parses");
        let c = f.get("tuned-tx").expect("claim");
        assert_eq!(c.value, Some(vec![Item::Number(209.0)]));
        assert_eq!(c.format, Format::Int);
        assert_eq!(c.template, "{}");
        assert_eq!(c.tolerance.rel, 0.01);
        assert!(c.fast);
    }

    #[test]
    fn errors_name_the_key_and_what_is_allowed() {
        let bad = ONE.replace("format = \"int\"", "format = \"roman\"");
        let e = parse_claims(&bad).expect_err("bad format").to_string();
        assert!(
            e.contains("tuned-tx") && e.contains("format") && e.contains("roman"),
            "{e}"
        );
        assert!(e.contains("sig:N"), "{e}");
        let bad = ONE.replace("value = 209", "value = [1, 2]");
        let e = parse_claims(&bad).expect_err("two values").to_string();
        assert!(e.contains("`value`") && e.contains("1 values"), "{e}");
        let bad = format!("{ONE}\n{}", &ONE[ONE.find("[[claim]]").unwrap_or(0)..]);
        assert!(matches!(parse_claims(&bad), Err(SpecError::Duplicate(_))));
        let bad = ONE.replace("fast = true", "fast = true\nspeed = 1");
        assert!(parse_claims(&bad)
            .expect_err("unknown key")
            .to_string()
            .contains("speed"));
    }

    #[test]
    fn attributions_must_cite_existing_claims() {
        let attr = ONE.replace("fast = true", "kind = \"attribution\"");
        let e = parse_claims(&attr).expect_err("no cites").to_string();
        assert!(e.contains("cites"), "{e}");
        let attr = ONE.replace("fast = true", "kind = \"attribution\"\ncites = [\"nope\"]");
        assert!(parse_claims(&attr)
            .expect_err("unknown")
            .to_string()
            .contains("nope"));
    }

    #[test]
    fn three_metrics_default_to_median_and_range() {
        let t = ONE
            .replace(
                "metric = \"transmissions\"",
                "metric = [\"a\", \"b\", \"c\"]",
            )
            .replace("value = 209", "value = [1, 2, \"none\"]");
        let f = parse_claims(&t).expect("parses");
        assert_eq!(f.claims[0].template, "{} [{}, {}]");
    }
}
