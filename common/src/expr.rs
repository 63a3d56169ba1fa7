//! User-written expressions (plant mode dynamics, disturbances, attack functions), compiled
//! once with exmex and evaluated per step without re-parsing or heap allocation.

use exmex::prelude::*;
use exmex::FlatEx;

mod check;
mod parse;
pub mod probe;

/// Most distinct variables one expression may use (they are bound on the stack).
pub const MAX_EXPR_VARS: usize = 24;
/// Longest expression accepted, in characters.
pub const MAX_EXPR_CHARS: usize = 4096;

/// Why an expression was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExprError {
    /// The text does not parse as an expression.
    #[error("syntax error in `{text}`{}: {message}", .position.map(|p| format!(" at character {}", p + 1)).unwrap_or_default())]
    Syntax {
        /// The expression as written.
        text: String,
        /// 0-based character index (shown 1-based).
        position: Option<usize>,
        /// What the parser objected to.
        message: String,
    },
    /// The expression reads a variable it may not use (e.g. x2 in f_{σ,1}, which strict feedback
    /// forbids).
    #[error("unknown variable `{name}` in `{text}`; allowed: {allowed}")]
    UnknownVariable {
        /// The expression as written.
        text: String,
        /// The variable it reads.
        name: String,
        /// The variables it may read, comma-separated.
        allowed: String,
    },
    /// The expression reads more than [`MAX_EXPR_VARS`] distinct variables.
    #[error("`{text}` uses more than {MAX_EXPR_VARS} variables")]
    TooManyVariables {
        /// The expression as written.
        text: String,
    },
    /// The expression is longer than [`MAX_EXPR_CHARS`] characters.
    #[error("expression of {chars} characters: at most {MAX_EXPR_CHARS}")]
    TooLong {
        /// Its length in characters.
        chars: usize,
    },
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
        let chars = text.chars().count();
        if chars > MAX_EXPR_CHARS {
            return Err(ExprError::TooLong { chars });
        }
        let syntax = |(position, message): (usize, String)| ExprError::Syntax {
            text: text.to_string(),
            position: Some(position),
            message,
        };
        if let Some(found) = check::locate_syntax_error(text) {
            return Err(syntax(found));
        }
        let normalised = parse::normalise(text).map_err(syntax)?;
        let flat = exmex::parse::<f64>(&normalised).map_err(|e| ExprError::Syntax {
            text: text.to_string(),
            position: None,
            message: e.msg().to_string(),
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

    /// The expression's source text, as compiled.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// True when the expression reads the variable `name`.
    pub fn uses(&self, name: &str) -> bool {
        self.flat.var_names().iter().any(|v| v == name)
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
    fn precedence_is_ordinary_maths() {
        // x1 = 3, x2 = 2, t = 0.5; values computed by hand.
        let vars = ["x1", "x2", "t"];
        let at = [3.0, 2.0, 0.5];
        let table: &[(&str, f64)] = &[
            ("-x1^2", -9.0),
            ("2^-1", 0.5),
            ("-2^2", -4.0),
            ("x1^-x2", 1.0 / 9.0),
            ("-(x1)^2", -9.0),
            ("(-x1)^2", 9.0),
            ("3*-x1^2", -27.0),
            ("-x1^2^2", -81.0),
            ("2^3^2", 512.0),
            ("x2^x2^-1", std::f64::consts::SQRT_2),
            ("-2^-2", -0.25),
            ("1 - x1^2", -8.0),
            ("--x1", 3.0),
            ("-+-x1", 3.0),
            ("2 - -x1^2", 11.0),
            ("x1 - x2 - 1", 0.0),
            ("12/x1/x2", 2.0),
            ("12/x1*x2", 8.0),
            ("x1 + x2 - 4", 1.0),
            ("-sin(t)^2", -(0.5f64.sin().powi(2))),
            ("sin(t)^2 + cos(t)^2", 1.0),
            ("-x1*x1", -9.0),
            ("2*x1^2/3", 6.0),
            ("min(x1, -x2^2) + max(1, 2)", -2.0),
            ("-atan2(0, -1)", -std::f64::consts::PI),
            ("1e1^-1", 0.1),
            ("x1^2e0", 9.0),
            ("-x1^2 + -x2^2", -13.0),
            ("(x1 - x2)^2*-1", -1.0),
            ("exp(-x2^2)", (-4.0f64).exp()),
            ("sqrt x1^2", 3.0),
        ];
        for (text, want) in table {
            let e = Expr::compile(text, &vars).unwrap_or_else(|e| panic!("{text}: {e}"));
            let got = e.eval(&at);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{text}: {got}, want {want}"
            );
        }
    }

    #[test]
    fn out_of_range_literals_and_long_expressions_are_refused() {
        let msg = Expr::compile("x1 + 1e400", &["x1"])
            .unwrap_err()
            .to_string();
        assert!(msg.contains("`1e400` is out of range"), "{msg}");
        assert!(!msg.contains("inf"), "{msg}");
        let long = "x1+".repeat(2000) + "1";
        assert!(matches!(
            Expr::compile(&long, &["x1"]),
            Err(ExprError::TooLong { chars: 6001 })
        ));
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
