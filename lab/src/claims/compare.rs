//! Documented against measured: tolerances, for numbers and for tables of numbers.

use serde::Deserialize;

use super::spec::Item;

/// How far a measured number may be from the documented one: |m − d| ≤ abs + rel·|d|.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Relative part.
    #[serde(default)]
    pub rel: f64,
    /// Absolute part.
    #[serde(default)]
    pub abs: f64,
}

/// Whether two numbers agree within a tolerance (equal non-finite values agree).
pub fn numbers_within(documented: f64, measured: f64, tol: Tolerance) -> bool {
    if documented == measured {
        return true;
    }
    (measured - documented).abs() <= tol.abs + tol.rel * documented.abs()
}

/// Whether a measured value agrees with the documented one: numbers within the tolerance,
/// `"none"` only with `"none"`, tables cell by cell ([`texts_within`]).
pub fn within(documented: &Item, measured: &Item, tol: Tolerance) -> bool {
    match (documented, measured) {
        (Item::Number(d), Item::Number(m)) => numbers_within(*d, *m, tol),
        (Item::Text(d), Item::Text(m)) => texts_within(d, m, tol),
        _ => false,
    }
}

/// A text split into its numbers and the text between them.
fn split_numbers(text: &str) -> (Vec<&str>, Vec<f64>) {
    let bytes = text.as_bytes();
    let mut words = Vec::new();
    let mut numbers = Vec::new();
    let (mut i, mut last) = (0, 0);
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let inside_word = i > 0 && (bytes[i - 1].is_ascii_alphabetic() || bytes[i - 1] == b'_');
        if !starts || inside_word {
            i += 1;
            continue;
        }
        let mut j = i + 1;
        while j < bytes.len() && (bytes[j].is_ascii_digit() || bytes[j] == b'.') {
            j += 1;
        }
        if j < bytes.len() && (bytes[j] == b'e' || bytes[j] == b'E') {
            let k = j + 1 + usize::from(matches!(bytes.get(j + 1), Some(b'-' | b'+')));
            if bytes.get(k).is_some_and(u8::is_ascii_digit) {
                j = k;
                while j < bytes.len() && bytes[j].is_ascii_digit() {
                    j += 1;
                }
            }
        }
        let token = text[i..j].trim_end_matches('.');
        match token.parse::<f64>() {
            Ok(x) => {
                words.push(&text[last..i]);
                numbers.push(x);
                last = i + token.len();
                i = last;
            }
            Err(_) => i = j,
        }
    }
    words.push(&text[last..]);
    (words, numbers)
}

/// Whether two texts are the same but for their numbers, and those agree within the
/// tolerance one by one.
pub fn texts_within(documented: &str, measured: &str, tol: Tolerance) -> bool {
    let (dw, dn) = split_numbers(documented.trim());
    let (mw, mn) = split_numbers(measured.trim());
    dw == mw && dn.len() == mn.len() && dn.iter().zip(&mn).all(|(d, m)| numbers_within(*d, *m, tol))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Tolerance = Tolerance {
        rel: 0.01,
        abs: 0.0,
    };

    #[test]
    fn numbers_within_relative_and_absolute_parts() {
        assert!(numbers_within(100.0, 100.9, TOL));
        assert!(!numbers_within(100.0, 101.1, TOL));
        let abs = Tolerance { rel: 0.0, abs: 2.0 };
        assert!(numbers_within(0.0, 2.0, abs) && !numbers_within(0.0, 2.1, abs));
        let none = Item::Text("none".into());
        assert!(within(&none, &none, TOL) && !within(&none, &Item::Number(1.0), TOL));
    }

    #[test]
    fn tables_compare_cell_by_cell() {
        let d = "| `tuned` | 209 | 0.0133 | 0/81 | 305 [209, 1316] |";
        assert!(texts_within(
            d,
            "| `tuned` | 210 | 0.0134 | 0/81 | 305 [209, 1316] |",
            TOL
        ));
        assert!(!texts_within(
            d,
            "| `tuned` | 250 | 0.0133 | 0/81 | 305 [209, 1316] |",
            TOL
        ));
        assert!(!texts_within(
            d,
            "| `paper` | 209 | 0.0133 | 0/81 | 305 [209, 1316] |",
            TOL
        ));
        assert!(!texts_within(
            d,
            "| `tuned` | 209 | diverged | 0/81 | 305 [209, 1316] |",
            TOL
        ));
        assert!(texts_within(
            "`eta1_0` = -1.965 → 0.0",
            "`eta1_0` = -1.965 → 0.0",
            TOL
        ));
        assert!(texts_within("mu1 1e-4.", "mu1 0.0001.", TOL));
    }
}
