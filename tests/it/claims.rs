//! `cpsloop claims`: the docs' numbers agree with docs/claims.toml, a hand edit fails naming
//! the claim, an uncited "because" fails, and a rerun that drifts fails naming both values.

use std::path::{Path, PathBuf};

use crate::support::cpsloop;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A copy of what `claims` reads: README.md, docs/*.md and docs/claims.toml.
fn copy_of_docs() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().expect("temp dir");
    std::fs::create_dir(tmp.path().join("docs")).expect("docs/");
    std::fs::copy(repo().join("README.md"), tmp.path().join("README.md")).expect("README.md");
    for e in std::fs::read_dir(repo().join("docs")).expect("docs/ lists") {
        let path = e.expect("entry").path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_string();
        if name.ends_with(".md") || name == "claims.toml" {
            std::fs::copy(&path, tmp.path().join("docs").join(&name)).expect("copy");
        }
    }
    tmp
}

fn claims(args: &[&str], root: &Path) -> (bool, String, String) {
    let root = root.to_string_lossy();
    let mut all = vec!["claims"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--root", &root]);
    let o = cpsloop(&all);
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (o.status.success(), text(&o.stdout), text(&o.stderr))
}

/// The page text with the content of the first marker of `id` replaced.
fn edit_marker(page: &str, id: &str, new: &str) -> String {
    let open = format!("<!-- claim:{id} -->");
    let start = page.find(&open).expect("the page has the marker") + open.len();
    let end = start + page[start..].find("<!-- /claim -->").expect("closed");
    format!("{}{new}{}", &page[..start], &page[end..])
}

#[test]
fn the_docs_agree_with_the_claims_file() {
    let (ok, out, err) = claims(&["check", "--text-only"], &repo());
    assert!(ok, "stdout: {out}\nstderr: {err}");
    assert!(out.contains("claims check: ok"), "{out}");
}

#[test]
fn a_number_edited_by_hand_fails_naming_the_claim_and_render_restores_it() {
    let tmp = copy_of_docs();
    let page = tmp.path().join("docs/REPRODUCTION.md");
    let text = std::fs::read_to_string(&page).expect("page");
    std::fs::write(&page, edit_marker(&text, "point-tuned-tx", "264")).expect("write");
    let (ok, _, err) = claims(&["check", "--text-only"], tmp.path());
    assert!(!ok, "a hand edit must fail: {err}");
    assert!(
        err.contains("point-tuned-tx") && err.contains("docs/REPRODUCTION.md:"),
        "{err}"
    );
    assert!(err.contains("\"264\""), "names the documented value: {err}");
    let (ok, out, err) = claims(&["render"], tmp.path());
    assert!(ok, "{out}{err}");
    assert_eq!(std::fs::read_to_string(&page).expect("page"), text);
    let (ok, _, err) = claims(&["check", "--text-only"], tmp.path());
    assert!(ok, "{err}");
}

#[test]
fn an_attribution_without_a_cited_ablation_fails() {
    let tmp = copy_of_docs();
    let page = tmp.path().join("docs/research.md");
    let text = std::fs::read_to_string(&page).expect("page");
    let open = "<!-- claim:tour-tuned-diverged -->";
    let at = text.find(open).expect("marker");
    let edited = format!("{}because of the observer, {}", &text[..at], &text[at..]);
    std::fs::write(&page, edited).expect("write");
    let (ok, _, err) = claims(&["check", "--text-only"], tmp.path());
    assert!(!ok, "an uncited because must fail");
    assert!(
        err.contains("tour-tuned-diverged") && err.contains("cites"),
        "{err}"
    );
}

const ONE_CLAIM: &str = r#"
[[claim]]
id = "short-tx"
run = ["sim", "--steps", "2000", "--no-trajectory", "--out", "{out}"]
file = "summary.json"
metric = "transmissions"
format = "int"
fast = true
"#;

#[test]
fn update_measures_and_check_reruns_and_names_a_drift() {
    let tmp = tempfile::tempdir().expect("temp dir");
    std::fs::create_dir(tmp.path().join("docs")).expect("docs/");
    let claims_file = tmp.path().join("docs/claims.toml");
    std::fs::write(&claims_file, ONE_CLAIM).expect("claims");
    let readme = tmp.path().join("README.md");
    std::fs::write(
        &readme,
        "It sends <!-- claim:short-tx -->?<!-- /claim --> times.\n",
    )
    .expect("page");
    let (ok, out, err) = claims(&["update", "--fast"], tmp.path());
    assert!(ok, "{out}{err}");
    let page = std::fs::read_to_string(&readme).expect("page");
    assert!(!page.contains("-->?<!--"), "rendered: {page}");
    let (ok, out, err) = claims(&["check", "--fast"], tmp.path());
    assert!(ok, "{out}{err}");
    // A documented value far from what the command measures: the rerun fails.
    let text = std::fs::read_to_string(&claims_file).expect("claims");
    let start = text.find("value = ").expect("value written");
    let end = start + text[start..].find('\n').unwrap_or(text.len() - start);
    std::fs::write(
        &claims_file,
        format!("{}value = 99999{}", &text[..start], &text[end..]),
    )
    .expect("w");
    let (ok, _, _) = claims(&["render"], tmp.path());
    assert!(ok);
    let (ok, _, err) = claims(&["check"], tmp.path());
    assert!(!ok, "a drift must fail");
    assert!(
        err.contains("short-tx") && err.contains("README.md:1") && err.contains("99999"),
        "{err}"
    );
}
