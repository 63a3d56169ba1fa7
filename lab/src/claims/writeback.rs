//! Measured values written back into the claims file's text, keeping everything else (its
//! comments, order and layout) as it was.

use thiserror::Error;

use super::spec::Item;

/// A claims file text that cannot take the value.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum WritebackError {
    /// No `[[claim]]` with this id.
    #[error("no claim `{0}` in the claims file")]
    NoClaim(String),
    /// A table text that a TOML literal string cannot hold.
    #[error("claim `{0}`: the measured text contains `'''`")]
    Unquotable(String),
}

/// A number as the claims file stores it: 8 significant digits, integers without `.0`.
pub fn number_toml(x: f64) -> String {
    if !x.is_finite() {
        return match x {
            x if x.is_nan() => "nan".to_string(),
            x if x > 0.0 => "inf".to_string(),
            _ => "-inf".to_string(),
        };
    }
    if x == x.trunc() && x.abs() < 1e15 {
        return format!("{}", x as i64);
    }
    let rounded: f64 = format!("{x:.7e}").parse().unwrap_or(x);
    format!("{rounded:?}")
}

/// The `value = …` line(s) for these values.
pub fn value_toml(id: &str, values: &[Item]) -> Result<String, WritebackError> {
    let item = |i: &Item| match i {
        Item::Number(x) => Ok(number_toml(*x)),
        Item::Text(t) if t.contains("'''") => Err(WritebackError::Unquotable(id.to_string())),
        Item::Text(t) if t.contains('\n') => Ok(format!("'''\n{}\n'''", t.trim_end())),
        Item::Text(t) => Ok(format!("{t:?}")),
    };
    let parts: Result<Vec<String>, _> = values.iter().map(item).collect();
    let parts = parts?;
    Ok(match parts.as_slice() {
        [one] => format!("value = {one}"),
        many => format!("value = [{}]", many.join(", ")),
    })
}

/// The line range of a claim's block: from its `[[claim]]` to the next table header.
fn block(lines: &[&str], id: &str) -> Option<(usize, usize)> {
    let id_line = format!("id = {id:?}");
    let starts: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].trim_start().starts_with('['))
        .chain(std::iter::once(lines.len()))
        .collect();
    starts.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        let is_claim = lines[a].trim() == "[[claim]]";
        (is_claim && lines[a..b].iter().any(|l| l.trim() == id_line)).then_some((a, b))
    })
}

/// How many lines a `value = …` starting at `lines[i]` spans (multi-line strings, arrays).
fn value_span(lines: &[&str], i: usize) -> usize {
    let rest = lines[i].split_once('=').map_or("", |(_, v)| v.trim());
    let closes = |from: usize, pat: &str| {
        (from..lines.len())
            .find(|&j| lines[j].contains(pat))
            .map_or(lines.len() - i, |j| j - i + 1)
    };
    if rest.starts_with("'''") && !rest[3..].contains("'''") {
        closes(i + 1, "'''")
    } else if rest.starts_with('[') && rest.matches('[').count() > rest.matches(']').count() {
        closes(i + 1, "]")
    } else {
        1
    }
}

/// The claims file text with the claim's `value` replaced (or added at the end of its block).
pub fn set_value(text: &str, id: &str, values: &[Item]) -> Result<String, WritebackError> {
    let lines: Vec<&str> = text.lines().collect();
    let (a, b) = block(&lines, id).ok_or_else(|| WritebackError::NoClaim(id.to_string()))?;
    let new = value_toml(id, values)?;
    let is_value = |l: &str| {
        l.trim_start()
            .strip_prefix("value")
            .is_some_and(|r| r.trim_start().starts_with('='))
    };
    let mut out: Vec<&str> = Vec::with_capacity(lines.len() + 1);
    out.extend_from_slice(&lines[..a]);
    match (a..b).find(|&i| is_value(lines[i])) {
        Some(i) => {
            out.extend_from_slice(&lines[a..i]);
            out.push(&new);
            out.extend_from_slice(&lines[i + value_span(&lines, i)..]);
        }
        None => {
            let mut end = b;
            while end > a + 1 && lines[end - 1].trim().is_empty() {
                end -= 1;
            }
            out.extend_from_slice(&lines[a..end]);
            out.push(&new);
            out.extend_from_slice(&lines[end..]);
        }
    }
    let mut s = out.join("\n");
    if text.ends_with('\n') {
        s.push('\n');
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "# c\n[[claim]]\nid = \"a\"\nvalue = '''\n| 1 |\n'''\nfast = true\n\n[[claim]]\nid = \"b\"\nrun = [\"sim\"]\n\n";

    #[test]
    fn replaces_multiline_values_and_adds_missing_ones() {
        let t = set_value(FILE, "a", &[Item::Text("| 2 |\n| 3 |".into())]).expect("a");
        assert!(
            t.contains("value = '''\n| 2 |\n| 3 |\n'''\nfast = true"),
            "{t}"
        );
        assert!(!t.contains("| 1 |"));
        let t = set_value(&t, "b", &[Item::Number(209.0), Item::Text("none".into())]).expect("b");
        assert!(
            t.ends_with("run = [\"sim\"]\nvalue = [209, \"none\"]\n\n"),
            "{t}"
        );
        assert_eq!(
            set_value(FILE, "c", &[]),
            Err(WritebackError::NoClaim("c".into()))
        );
    }

    #[test]
    fn numbers_keep_eight_digits() {
        assert_eq!(number_toml(0.013273050489454607), "0.01327305");
        assert_eq!(number_toml(7039.0), "7039");
        assert_eq!(number_toml(-0.6), "-0.6");
        assert_eq!(number_toml(123.456789012), "123.45679");
    }
}
