//! The pages' markers `<!-- claim:ID -->…<!-- /claim -->`: found, and rewritten.

use std::collections::HashMap;

use thiserror::Error;

/// The opening of a marker, before its id.
pub const OPEN: &str = "<!-- claim:";
/// The end of an opening marker, after its id.
const OPEN_END: &str = " -->";
/// The closing marker.
pub const CLOSE: &str = "<!-- /claim -->";

/// A page whose markers do not pair up, or that names an unknown claim.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum MarkerError {
    /// An opening marker without its `-->`, or without a closing marker before the next one.
    #[error("line {line}: marker `{id}` is not closed by `{CLOSE}`")]
    Unclosed {
        /// 1-based line of the opening marker.
        line: usize,
        /// The id, as far as it was read.
        id: String,
    },
    /// A closing marker with no opening one.
    #[error("line {line}: `{CLOSE}` without an opening `{OPEN}ID -->`")]
    Stray {
        /// 1-based line.
        line: usize,
    },
    /// A marker naming no claim of the claims file.
    #[error("line {line}: marker `{id}` names no claim in the claims file")]
    Unknown {
        /// 1-based line.
        line: usize,
        /// The id.
        id: String,
    },
}

/// One marker of a page.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Marker {
    /// The claim's id.
    pub id: String,
    /// 1-based line of the opening marker.
    pub line: usize,
    /// Byte range of what is between the markers.
    pub content: std::ops::Range<usize>,
}

impl Marker {
    /// What the page holds between the markers.
    pub fn text<'a>(&self, page: &'a str) -> &'a str {
        &page[self.content.clone()]
    }
}

fn line_of(text: &str, at: usize) -> usize {
    text[..at].matches('\n').count() + 1
}

/// Every marker of a page, in order.
pub fn find_markers(page: &str) -> Result<Vec<Marker>, MarkerError> {
    let mut out = Vec::new();
    let mut pos = 0;
    loop {
        let next_open = page[pos..].find(OPEN).map(|i| pos + i);
        let next_close = page[pos..].find(CLOSE).map(|i| pos + i);
        let open = match (next_open, next_close) {
            (None, None) => return Ok(out),
            (None, Some(c)) => {
                return Err(MarkerError::Stray {
                    line: line_of(page, c),
                })
            }
            (Some(o), Some(c)) if c < o => {
                return Err(MarkerError::Stray {
                    line: line_of(page, c),
                })
            }
            (Some(o), _) => o,
        };
        let line = line_of(page, open);
        let id_start = open + OPEN.len();
        let Some(id_len) = page[id_start..].find(OPEN_END) else {
            let id: String = page[id_start..].chars().take(40).collect();
            return Err(MarkerError::Unclosed { line, id });
        };
        let id = page[id_start..id_start + id_len].trim().to_string();
        let start = id_start + id_len + OPEN_END.len();
        let close = page[start..].find(CLOSE).map(|i| start + i);
        let reopen = page[start..].find(OPEN).map(|i| start + i);
        let end = match (close, reopen) {
            (Some(c), Some(r)) if r < c => return Err(MarkerError::Unclosed { line, id }),
            (Some(c), _) => c,
            (None, _) => return Err(MarkerError::Unclosed { line, id }),
        };
        out.push(Marker {
            id,
            line,
            content: start..end,
        });
        pos = end + CLOSE.len();
    }
}

/// The page with every marker's content replaced by its claim's rendered text.
pub fn render_page(page: &str, rendered: &HashMap<String, String>) -> Result<String, MarkerError> {
    let markers = find_markers(page)?;
    let mut out = String::with_capacity(page.len());
    let mut pos = 0;
    for m in &markers {
        let Some(text) = rendered.get(&m.id) else {
            return Err(MarkerError::Unknown {
                line: m.line,
                id: m.id.clone(),
            });
        };
        out.push_str(&page[pos..m.content.start]);
        out.push_str(text);
        pos = m.content.end;
    }
    out.push_str(&page[pos..]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAGE: &str =
        "a <!-- claim:tx -->209<!-- /claim --> b\n<!-- claim:t -->\n|x|\n<!-- /claim -->\n";

    #[test]
    fn finds_markers_with_lines_and_contents() {
        let m = find_markers(PAGE).expect("markers");
        assert_eq!(m.len(), 2);
        assert_eq!(
            (m[0].id.as_str(), m[0].line, m[0].text(PAGE)),
            ("tx", 1, "209")
        );
        assert_eq!(
            (m[1].id.as_str(), m[1].line, m[1].text(PAGE)),
            ("t", 2, "\n|x|\n")
        );
    }

    #[test]
    fn renders_and_rejects_unknown_ids() {
        let mut r = HashMap::new();
        r.insert("tx".to_string(), "210".to_string());
        r.insert("t".to_string(), "\n|y|\n".to_string());
        let out = render_page(PAGE, &r).expect("renders");
        assert!(out.contains("-->210<!--") && out.contains("|y|"));
        assert_eq!(render_page(&out, &r).as_deref(), Ok(out.as_str()));
        r.remove("t");
        assert!(matches!(
            render_page(PAGE, &r),
            Err(MarkerError::Unknown { line: 2, .. })
        ));
    }

    #[test]
    fn unpaired_markers_are_errors() {
        let e = find_markers("x <!-- claim:a -->1 <!-- claim:b -->2<!-- /claim -->");
        assert!(matches!(e, Err(MarkerError::Unclosed { line: 1, .. })));
        assert!(matches!(
            find_markers("1<!-- /claim -->"),
            Err(MarkerError::Stray { .. })
        ));
        assert!(matches!(
            find_markers("<!-- claim:a -->1"),
            Err(MarkerError::Unclosed { .. })
        ));
    }
}
