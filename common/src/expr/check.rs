//! Locates syntax errors exmex reports without a position: characters that can never appear,
//! unbalanced parentheses, operators without an operand, empty parentheses.

/// Characters an expression may contain besides letters, digits and whitespace.
const PUNCTUATION: &str = "+-*/^()._,{}";

/// (0-based character index, message) of the first syntax error found, if any.
pub fn locate_syntax_error(text: &str) -> Option<(usize, String)> {
    let chars: Vec<char> = text.chars().collect();
    if chars.iter().all(|c| c.is_whitespace()) {
        return Some((0, "empty expression".into()));
    }
    if let Some(i) = chars
        .iter()
        .position(|c| !(c.is_alphanumeric() || c.is_whitespace() || PUNCTUATION.contains(*c)))
    {
        return Some((i, format!("unexpected character `{}`", chars[i])));
    }
    let mut open: Vec<usize> = Vec::new();
    // The previous significant character (None: start of the expression).
    let mut prev: Option<(usize, char)> = None;
    for (i, &c) in chars.iter().enumerate() {
        if c.is_whitespace() {
            continue;
        }
        let after_operand_gap = matches!(prev, None | Some((_, '(' | ',')));
        match c {
            '(' => open.push(i),
            ')' => {
                if open.pop().is_none() {
                    return Some((i, "`)` without a matching `(`".into()));
                }
                if let Some((p, pc)) = prev {
                    if pc == '(' {
                        return Some((p, "empty parentheses `()`".into()));
                    }
                    if is_operator(pc) {
                        return Some((p, format!("operator `{pc}` has no right operand")));
                    }
                }
            }
            '*' | '/' | '^' => {
                if after_operand_gap {
                    return Some((i, format!("operator `{c}` has no left operand")));
                }
                if let Some((_, pc)) = prev.filter(|(_, pc)| is_operator(*pc)) {
                    return Some((i, format!("operator `{c}` right after `{pc}`")));
                }
            }
            _ => {}
        }
        prev = Some((i, c));
    }
    if let Some((p, pc)) = prev.filter(|(_, pc)| is_operator(*pc)) {
        return Some((p, format!("operator `{pc}` has no right operand")));
    }
    if let Some(&p) = open.first() {
        return Some((p, "`(` is never closed".into()));
    }
    None
}

fn is_operator(c: char) -> bool {
    matches!(c, '+' | '-' | '*' | '/' | '^')
}
