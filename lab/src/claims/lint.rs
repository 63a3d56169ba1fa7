//! Attributions must cite evidence: a sentence that says "because" next to a claim's
//! marker is an attribution, and that claim must cite the claims (ablations) that show it.

use super::markers::Marker;
use super::spec::ClaimsFile;

/// The words that make a sentence an attribution.
pub const ATTRIBUTION_WORDS: [&str; 2] = ["because", "due to"];

/// The sentence around a byte range: from after the previous sentence end (". ", a blank
/// line or a table row's end) to the next.
pub fn sentence_around(page: &str, range: std::ops::Range<usize>) -> &str {
    let before = &page[..range.start];
    let start = [". ", "\n\n", "|\n", "| "]
        .iter()
        .filter_map(|p| before.rfind(p).map(|i| i + p.len()))
        .max()
        .unwrap_or(0);
    let after = &page[range.end..];
    let end = [". ", ".\n", "\n\n", " |"]
        .iter()
        .filter_map(|p| after.find(p))
        .min()
        .map_or(page.len(), |i| range.end + i);
    &page[start..end]
}

/// The markers of a page that sit in an attribution sentence in which no claim cites anything
/// (a sentence that says "because" needs at least one claim with `cites`).
pub fn uncited_attributions<'m>(
    page: &str,
    markers: &'m [Marker],
    claims: &ClaimsFile,
) -> Vec<&'m Marker> {
    let sentence = |m: &Marker| sentence_around(page, m.content.clone()).as_ptr() as usize;
    let cites = |m: &Marker| claims.get(&m.id).is_some_and(|c| !c.cites.is_empty());
    markers
        .iter()
        .filter(|m| {
            let s = sentence_around(page, m.content.clone()).to_lowercase();
            let attributes = ATTRIBUTION_WORDS.iter().any(|w| s.contains(w));
            let same = |o: &&Marker| sentence(o) == sentence(m);
            attributes && !markers.iter().filter(same).any(cites)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::{find_markers, parse_claims};
    use super::*;

    const CLAIMS: &str = "[[claim]]\nid = \"a\"\nrun = [\"sim\"]\nmetric = \"x\"\n\n[[claim]]\nid = \"b\"\nrun = [\"sim\"]\nmetric = \"x\"\nkind = \"attribution\"\ncites = [\"a\"]\n";

    #[test]
    fn because_needs_a_cited_claim() {
        let claims = parse_claims(CLAIMS).expect("claims");
        let page = "It wins. The band is <!-- claim:a -->1<!-- /claim --> because of the observer. \
                    It is <!-- claim:b -->2<!-- /claim --> because of γ, <!-- claim:a -->1<!-- /claim -->. Plain <!-- claim:a -->1<!-- /claim -->.";
        let markers = find_markers(page).expect("markers");
        let bad = uncited_attributions(page, &markers, &claims);
        assert_eq!(bad.len(), 1);
        assert_eq!(bad[0].id, "a");
        assert!(sentence_around(page, markers[0].content.clone()).starts_with("The band"));
    }
}
