//! The mechanism ablation as tables: a summary (which change moves what, attack by attack)
//! and one table per attack with the paired ratios; and as CSV.

use super::mechanisms::MechCell;
use super::table::sig;
use crate::ensemble::PairedRatio;

/// A change in the fraction diverged this large counts as beyond the ensemble's spread.
pub const DIVERGED_SHIFT: f64 = 0.1;

fn ratio_cell(p: &PairedRatio) -> String {
    match p.ratio {
        Some(d) => format!("{} [{}, {}]", sig(d.median), sig(d.p10), sig(d.p90)),
        None => "–".into(),
    }
}

/// A label as a Markdown table cell: `|` escaped (the Nussbaum row's −|N(Φ_i)|).
fn esc(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The short verdict of a cell: which of divergence, band and transmissions moved beyond the
/// spread (↑ up, ↓ down), or `·` when none did.
pub fn verdict(c: &MechCell) -> String {
    let mut v = Vec::new();
    let dd = c.stats.frac_diverged - c.reference_frac_diverged;
    if dd >= DIVERGED_SHIFT {
        v.push(format!("div ↑{:.0} %", 100.0 * dd));
    } else if dd <= -DIVERGED_SHIFT {
        v.push(format!("div ↓{:.0} %", -100.0 * dd));
    }
    let arrow = |s: i8, what: &str, p: &PairedRatio| match (s, p.ratio) {
        (1, Some(d)) => Some(format!("{what} ×{}", sig(d.median))),
        (-1, Some(d)) => Some(format!("{what} ×{}", sig(d.median))),
        _ => None,
    };
    v.extend(arrow(c.band.shift(), "band", &c.band));
    v.extend(arrow(c.transmissions.shift(), "tx", &c.transmissions));
    if v.is_empty() {
        "·".into()
    } else {
        v.join(", ")
    }
}

/// The Markdown: a summary table (variants × attacks, verdicts) and one detailed table per
/// attack. `cells` come attack by attack, variant by variant (the first the reference).
pub fn mechanisms_markdown(intro: &str, cells: &[MechCell]) -> String {
    let mut attacks: Vec<&str> = Vec::new();
    let mut variants: Vec<(&str, &str)> = Vec::new();
    for c in cells {
        if !attacks.contains(&c.attack.as_str()) {
            attacks.push(&c.attack);
        }
        if !variants.iter().any(|(v, _)| *v == c.variant) {
            variants.push((&c.variant, &c.replaces));
        }
    }
    let mut out = format!("{intro}\n\n## Which change moves what\n\n| variant | replaces |");
    for a in &attacks {
        out += &format!(" {a} |");
    }
    out += &format!("\n|---|---|{}\n", "---|".repeat(attacks.len()));
    for (v, replaces) in variants.iter().skip(1) {
        out += &format!("| {} | {} |", esc(v), esc(replaces));
        for a in &attacks {
            let cell = cells.iter().find(|c| c.variant == *v && c.attack == *a);
            out += &format!(" {} |", cell.map_or("–".into(), verdict));
        }
        out += "\n";
    }
    for a in &attacks {
        out += &format!(
            "\n### {a}\n\n| variant | diverged | band median [p10, p90] | band ratio, paired \
             | tx median | tx ratio, paired | within band |\n|---|---:|---|---|---:|---|---:|\n"
        );
        for c in cells.iter().filter(|c| c.attack == *a) {
            let s = &c.stats;
            let band = s.band.map_or("–".into(), |d| {
                format!("{} [{}, {}]", sig(d.median), sig(d.p10), sig(d.p90))
            });
            out += &format!(
                "| {} | {}/{} | {band} | {} | {} | {} | {:.0} % |\n",
                esc(&c.variant),
                s.diverged,
                s.runs,
                ratio_cell(&c.band),
                s.transmissions.map_or("–".into(), |d| sig(d.median)),
                ratio_cell(&c.transmissions),
                100.0 * s.frac_band_within
            );
        }
    }
    out
}

/// mechanisms.csv: one line per (attack, variant).
pub fn mechanisms_csv(cells: &[MechCell]) -> String {
    let mut out = String::from(
        "attack,variant,replaces,runs,diverged,frac_diverged,reference_frac_diverged,\
         band_median,band_ratio_pairs,band_ratio_median,band_ratio_p10,band_ratio_p90,\
         tx_median,tx_ratio_median,tx_ratio_p10,tx_ratio_p90,frac_band_within\n",
    );
    let o = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    let q = |v: &str| format!("\"{}\"", v.replace('"', "\"\""));
    for c in cells {
        let s = &c.stats;
        let (b, t) = (c.band.ratio, c.transmissions.ratio);
        out += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            q(&c.attack),
            q(&c.variant),
            q(&c.replaces),
            s.runs,
            s.diverged,
            s.frac_diverged,
            c.reference_frac_diverged,
            o(s.band.map(|d| d.median)),
            c.band.pairs,
            o(b.map(|d| d.median)),
            o(b.map(|d| d.p10)),
            o(b.map(|d| d.p90)),
            o(s.transmissions.map(|d| d.median)),
            o(t.map(|d| d.median)),
            o(t.map(|d| d.p10)),
            o(t.map(|d| d.p90)),
            s.frac_band_within
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::esc;

    #[test]
    fn a_pipe_in_a_label_does_not_split_the_table_cell() {
        assert_eq!(
            esc("Nussbaum gain → known direction −|N(Φ_i)|"),
            "Nussbaum gain → known direction −\\|N(Φ_i)\\|"
        );
        assert_eq!(esc("(6)"), "(6)");
    }
}
