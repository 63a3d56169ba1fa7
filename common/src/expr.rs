//! User-written expressions (plant mode dynamics, disturbances, attack functions), compiled
//! once with exmex and evaluated per step without re-parsing or heap allocation.

use exmex::prelude::*;
use exmex::FlatEx;

mod check;
mod literals;

/// Most distinct variables one expression may use (they are bound on the stack).
pub const MAX_EXPR_VARS: usize = 24;

/// Why an expression was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExprError {
    #[error("syntax error in `{text}`{}: {message}", .position.map(|p| format!(" at character {}", p + 1)).unwrap_or_default())]
    Syntax {
        text: String,
        /// 0-based character index (shown 1-based).
        position: Option<usize>,
        message: String,
    },
    #[error("unknown variable `{name}` in `{text}`; allowed: {allowed}")]
    UnknownVariable {
        text: String,
        name: String,
        allowed: String,
    },
    #[error("`{text}` uses more than {MAX_EXPR_VARS} variables")]
    TooManyVariables { text: String },
}

/// A compiled expression whose variables are bound to positions of a caller's value table.
#[derive(Debug, Clone)]
pub struct Expr {
    text: String,
    flat: FlatEx<f64>,
    /// For each exmex variable (exmex orders them alphabetically), its slot in the value table.
    slots: Vec<usize>,
}

impl Expr {
    /// Compiles `text`; every variable must be one of `vars` (whose order defines the value
    /// table passed to [`Expr::eval`]).
    pub fn compile(text: &str, vars: &[&str]) -> Result<Self, ExprError> {
        if let Some((position, message)) = check::locate_syntax_error(text) {
            return Err(ExprError::Syntax {
                text: text.to_string(),
                position: Some(position),
                message,
            });
        }
        let flat = exmex::parse::<f64>(&literals::expand_exponents(text)).map_err(|e| {
            ExprError::Syntax {
                text: text.to_string(),
                position: None,
                message: e.msg().to_string(),
            }
        })?;
        if flat.var_names().len() > MAX_EXPR_VARS {
            return Err(ExprError::TooManyVariables {
                text: text.to_string(),
            });
        }
        let mut slots = Vec::with_capacity(flat.var_names().len());
        for name in flat.var_names() {
            match vars.iter().position(|v| v == name) {
                Some(i) => slots.push(i),
                None => {
                    return Err(ExprError::UnknownVariable {
                        text: text.to_string(),
                        name: name.clone(),
                        allowed: vars.join(", "),
                    })
                }
            }
        }
        Ok(Self {
            text: text.to_string(),
            flat,
            slots,
        })
    }

    /// Evaluates with `values[i]` bound to `vars[i]` of [`Expr::compile`]. Returns NaN if the
    /// table is too short (callers check finiteness of what they publish).
    pub fn eval(&self, values: &[f64]) -> f64 {
        let mut buf = [0.0f64; MAX_EXPR_VARS];
        for (b, &slot) in buf.iter_mut().zip(&self.slots) {
            match values.get(slot) {
                Some(v) => *b = *v,
                None => return f64::NAN,
            }
        }
        self.flat.eval(&buf[..self.slots.len()]).unwrap_or(f64::NAN)
    }

    pub fn text(&self) -> &str {
        &self.text
    }
}

/// Variable names `x1..xn`.
pub fn state_var_names(n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("x{i}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binds_variables_by_name_not_alphabet() {
        // exmex sorts variables alphabetically (x10 < x2); binding must not care.
        let names: Vec<String> = std::iter::once("t".to_string())
            .chain(state_var_names(10))
            .collect();
        let vars: Vec<&str> = names.iter().map(String::as_str).collect();
        let e = Expr::compile("x2 - 10*x10 + t", &vars).unwrap();
        let mut values = vec![0.0; 11];
        values[0] = 0.5; // t
        values[2] = 3.0; // x2
        values[10] = 1.0; // x10
        assert_eq!(e.eval(&values), 3.0 - 10.0 + 0.5);
    }

    #[test]
    fn scientific_notation_is_accepted() {
        let e = Expr::compile("1e12 + 2.5E-3*x1", &["x1"]).unwrap();
        assert_eq!(e.eval(&[2.0]), 1e12 + 2.5e-3 * 2.0);
        assert_eq!(
            e.text(),
            "1e12 + 2.5E-3*x1",
            "errors and records show what the user wrote"
        );
    }

    #[test]
    fn paper_expression_evaluates() {
        let e = Expr::compile("cos(t)*x1*sin(x2)", &["t", "x1", "x2"]).unwrap();
        let v = e.eval(&[0.3, 0.5, -0.5]);
        assert!((v - 0.3f64.cos() * 0.5 * (-0.5f64).sin()).abs() < 1e-15);
    }

    #[test]
    fn rejects_unknown_variable_and_bad_syntax() {
        match Expr::compile("x1 + y", &["t", "x1"]) {
            Err(ExprError::UnknownVariable { name, .. }) => assert_eq!(name, "y"),
            other => panic!("{other:?}"),
        }
        for (text, at) in [
            ("x1 + $", 5),
            ("sin(x1", 3),
            ("x1 + (t))", 8),
            ("x1 * * t", 5),
            ("x1 +", 3),
            ("2*()", 2),
            ("", 0),
            ("π + $", 4),
        ] {
            match Expr::compile(text, &["x1", "t"]) {
                Err(ExprError::Syntax { position, .. }) => {
                    assert_eq!(position, Some(at), "{text}")
                }
                other => panic!("{text}: {other:?}"),
            }
        }
        let msg = Expr::compile("sin(x1", &["x1"]).unwrap_err().to_string();
        assert!(msg.contains("at character 4"), "{msg}");
        assert!(Expr::compile("x1^-2 + -t*(+x1)", &["x1", "t"]).is_ok());
    }
}
