//! Number literals in scientific notation (`1e12`, `2.5E-3`), which exmex does not parse, are
//! rewritten to their plain decimal form before compiling (the value is unchanged: Rust prints
//! an f64 in the shortest form that reads back to the same number).

use std::borrow::Cow;

/// `text` with every `<mantissa>e<exponent>` literal written out in decimal.
pub fn expand_exponents(text: &str) -> Cow<'_, str> {
    let b = text.as_bytes();
    let mut out = String::new();
    let mut copied = 0;
    let mut i = 0;
    while i < b.len() {
        let starts_number = (b[i].is_ascii_digit()
            || (b[i] == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0
                || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'));
        if !starts_number {
            i += 1;
            continue;
        }
        let start = i;
        while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
            i += 1;
        }
        let mut j = i;
        if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
            j += 1;
            if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                j += 1;
            }
            let digits = j;
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            let ends_word = j >= b.len() || !(b[j].is_ascii_alphanumeric() || b[j] == b'_');
            if j > digits && ends_word {
                if let Ok(v) = text[start..j].parse::<f64>() {
                    out.push_str(&text[copied..start]);
                    out.push_str(&format!("{v}"));
                    copied = j;
                    i = j;
                }
            }
        }
    }
    if copied == 0 {
        Cow::Borrowed(text)
    } else {
        out.push_str(&text[copied..]);
        Cow::Owned(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rewrites_scientific_literals_only() {
        assert_eq!(expand_exponents("1e12 + x1"), "1000000000000 + x1");
        assert_eq!(expand_exponents("2.5E-3*t"), "0.0025*t");
        assert_eq!(expand_exponents("x1e2 + 3"), "x1e2 + 3");
        assert_eq!(expand_exponents("sin(t) + e"), "sin(t) + e");
        assert_eq!(expand_exponents("1.5e+2"), "150");
        assert_eq!(expand_exponents("3e"), "3e");
        assert!(matches!(expand_exponents("0.3*cos(t)"), Cow::Borrowed(_)));
    }
}
