//! How a claim's values are printed in the pages.

use super::spec::{Claim, Item, Kind};

/// The printed form of one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Rounded to an integer: `7039`.
    Int,
    /// N significant digits, trailing zeros kept, never an exponent: `0.0040`, `141`.
    Sig(u8),
    /// N decimals: `1.876`.
    Fix(u8),
    /// A fraction as a whole percentage: 0.49 → `49`.
    Pct,
    /// 0 → `false`, anything else → `true`.
    Bool,
}

impl Format {
    /// What `format` accepts, for error messages.
    pub const ALLOWED: &'static str =
        "\"int\", \"sig:N\" or \"fix:N\" (N = 1..9), \"pct\", \"bool\"";

    /// Parses `int`, `sig:N`, `fix:N`, `pct`, `bool`.
    pub fn parse(s: &str) -> Option<Format> {
        let digits = |d: &str| d.parse::<u8>().ok().filter(|d| (1..=9).contains(d));
        match s.split_once(':') {
            None => match s {
                "int" => Some(Format::Int),
                "pct" => Some(Format::Pct),
                "bool" => Some(Format::Bool),
                _ => None,
            },
            Some(("sig", d)) => digits(d).map(Format::Sig),
            Some(("fix", d)) => digits(d).map(Format::Fix),
            Some(_) => None,
        }
    }

    /// One number printed.
    pub fn number(self, x: f64) -> String {
        if !x.is_finite() {
            return x.to_string();
        }
        match self {
            Format::Int => format!("{:.0}", x.round() + 0.0),
            Format::Fix(d) => format!("{:.*}", d as usize, x),
            Format::Pct => format!("{:.0}", (x * 100.0).round() + 0.0),
            Format::Bool => (x != 0.0).to_string(),
            Format::Sig(s) => sig(x, s),
        }
    }
}

fn sig(x: f64, s: u8) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    let magnitude = x.abs().log10().floor() as i32;
    let decimals = i32::from(s) - 1 - magnitude;
    if decimals >= 0 {
        let text = format!("{:.*}", decimals as usize, x);
        // Rounding may add a digit (0.0999 → 0.100 at 2 digits): drop the extra decimal.
        let digits = text.chars().filter(char::is_ascii_digit).count();
        let leading = text
            .chars()
            .filter(|c| c.is_ascii_digit())
            .take_while(|&c| c == '0')
            .count();
        if digits - leading > usize::from(s) && decimals > 0 {
            return format!("{:.*}", decimals as usize - 1, x);
        }
        text
    } else {
        let unit = 10f64.powi(-decimals);
        format!("{:.0}", (x / unit).round() * unit)
    }
}

/// One value printed: a number by its format, `"none"` as `–`.
pub fn item(f: Format, i: &Item) -> String {
    match i {
        Item::Number(x) => f.number(*x),
        Item::Text(t) if t == "none" => "–".to_string(),
        Item::Text(t) => t.clone(),
    }
}

/// The number of `{}` in a template.
pub fn placeholders(template: &str) -> usize {
    template.matches("{}").count()
}

/// Fills a template's `{}` in order.
pub fn fill(template: &str, parts: &[String]) -> String {
    let mut out = String::with_capacity(template.len() + 16 * parts.len());
    let mut rest = template;
    let mut parts = parts.iter();
    while let Some(at) = rest.find("{}") {
        out.push_str(&rest[..at]);
        if let Some(p) = parts.next() {
            out.push_str(p);
        }
        rest = &rest[at + 2..];
    }
    out.push_str(rest);
    out
}

/// What a claim's marker holds for these values (a table between blank lines of its own).
pub fn render_values(claim: &Claim, values: &[Item]) -> String {
    if claim.kind == Kind::Table {
        let text = values
            .first()
            .map(|v| item(claim.format, v))
            .unwrap_or_default();
        return format!("\n{}\n", text.trim_end());
    }
    let parts: Vec<String> = values.iter().map(|v| item(claim.format, v)).collect();
    fill(&claim.template, &parts)
}

/// What a claim's marker holds, from its documented value; `None` before it was measured.
pub fn render_claim(claim: &Claim) -> Option<String> {
    claim.value.as_deref().map(|v| render_values(claim, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits_keep_zeros_and_avoid_exponents() {
        assert_eq!(sig(0.0039481, 2), "0.0039");
        assert_eq!(sig(0.004, 2), "0.0040");
        assert_eq!(sig(0.013273, 3), "0.0133");
        assert_eq!(sig(141.2, 3), "141");
        assert_eq!(sig(141.2, 2), "140");
        assert_eq!(sig(0.0999, 2), "0.10");
        assert_eq!(sig(-0.6, 2), "-0.60");
        assert_eq!(sig(0.0, 3), "0");
    }

    #[test]
    fn formats_parse_and_print() {
        assert_eq!(Format::parse("fix:3"), Some(Format::Fix(3)));
        assert_eq!(Format::parse("sig:0"), None);
        assert_eq!(Format::parse("exp"), None);
        assert_eq!(Format::Int.number(208.6), "209");
        assert_eq!(Format::Int.number(-0.2), "0");
        assert_eq!(Format::Pct.number(0.49), "49");
        assert_eq!(Format::Fix(3).number(1.87649), "1.876");
        assert_eq!(Format::Bool.number(1.0), "true");
    }

    #[test]
    fn templates_fill_in_order() {
        let parts = ["498".to_string(), "229".to_string(), "1431".to_string()];
        assert_eq!(fill("{} [{}, {}]", &parts), "498 [229, 1431]");
        assert_eq!(placeholders("{} / 81"), 1);
        assert_eq!(item(Format::Int, &Item::Text("none".into())), "–");
    }
}
