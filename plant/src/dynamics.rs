//! Mode dynamics f_{σ,i}(x̄_i) of model (1): the paper's section-IV example natively, or user
//! expressions compiled once.

use cpsloop_common::expr::{state_var_names, Expr};
use cpsloop_common::scenario::PlantModelSpec;
use cpsloop_common::MAX_ORDER;

use crate::error::PlantError;

/// Value table of the expressions: `[t, x1, .., xn]` (entries past n + 1 unused).
pub type VarTable = [f64; MAX_ORDER + 1];

/// Builds the value table `[t, x1, .., x_MAX]` for state `x`.
pub fn var_table(t: f64, x: &[f64; MAX_ORDER]) -> VarTable {
    let mut v = [0.0; MAX_ORDER + 1];
    v[0] = t;
    v[1..].copy_from_slice(x);
    v
}

/// Variable names `["t", "x1", .., "xn"]` matching [`VarTable`].
pub fn var_names(n: usize) -> Vec<String> {
    std::iter::once("t".to_string())
        .chain(state_var_names(n))
        .collect()
}

/// The mode dynamics f_{σ,i} of model (1).
#[derive(Debug, Clone)]
pub enum Dynamics {
    /// Section IV (n = 2, M = 2), reading the subscripts as f_{σ,i}:
    /// σ=1: f_1 = x1 sin x1, f_2 = x2 cos x1; σ=2: f_1 = x1 cos x1, f_2 = x1 x2 + x2 sin x1.
    Paper,
    /// `modes[s][i]` = f_{s+1,i+1}(t, x1..x_{i+1}).
    Expr {
        /// One list of n compiled expressions per mode.
        modes: Vec<Vec<Expr>>,
    },
}

impl Dynamics {
    /// Compiles the model for order n. f_{σ,i} may read only t and x1..x_i (strict feedback):
    /// each is compiled against the prefix `[t, x1, .., xi]` of the value table.
    pub fn new(spec: &PlantModelSpec, n: usize) -> Result<Self, PlantError> {
        match spec {
            PlantModelSpec::Paper if n == 2 => Ok(Self::Paper),
            PlantModelSpec::Paper => Err(PlantError::Model(format!(
                "the paper model has order 2, not {n}; use kind = \"expr\""
            ))),
            PlantModelSpec::Expr { modes } => {
                if modes.is_empty() {
                    return Err(PlantError::Model("at least one mode is needed".into()));
                }
                let names = var_names(n);
                let vars: Vec<&str> = names.iter().map(String::as_str).collect();
                let mut compiled = Vec::with_capacity(modes.len());
                for (s, fs) in modes.iter().enumerate() {
                    if fs.len() != n {
                        return Err(PlantError::Model(format!(
                            "mode {} has {} expressions, the order is {n}",
                            s + 1,
                            fs.len()
                        )));
                    }
                    let mut row = Vec::with_capacity(n);
                    for (i, text) in fs.iter().enumerate() {
                        let e = Expr::compile(text, &vars[..i + 2]).map_err(|source| {
                            PlantError::ModelExpr {
                                mode: s + 1,
                                state: i + 1,
                                source,
                            }
                        })?;
                        row.push(e);
                    }
                    compiled.push(row);
                }
                Ok(Self::Expr { modes: compiled })
            }
        }
    }

    /// Number of modes M.
    pub fn modes(&self) -> usize {
        match self {
            Self::Paper => 2,
            Self::Expr { modes } => modes.len(),
        }
    }

    /// Writes f_{σ,i}, i = 1..n, into `f[..n]` for the value table `vars` = [t, x1..xn].
    /// A mode outside 1..=M gives NaN (caught as a non-finite state).
    pub fn eval(&self, mode: u32, n: usize, vars: &VarTable, f: &mut [f64; MAX_ORDER]) {
        match self {
            Self::Paper => {
                let (x1, x2) = (vars[1], vars[2]);
                let (f1, f2) = match mode {
                    1 => (x1 * x1.sin(), x2 * x1.cos()),
                    2 => (x1 * x1.cos(), x1 * x2 + x2 * x1.sin()),
                    _ => (f64::NAN, f64::NAN),
                };
                f[0] = f1;
                f[1] = f2;
            }
            Self::Expr { modes } => match (mode as usize).checked_sub(1).and_then(|s| modes.get(s))
            {
                Some(row) => {
                    for (fi, e) in f.iter_mut().zip(row).take(n) {
                        *fi = e.eval(vars);
                    }
                }
                None => f[..n].fill(f64::NAN),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x1: f64, x2: f64) -> VarTable {
        let mut x = [0.0; MAX_ORDER];
        x[0] = x1;
        x[1] = x2;
        var_table(0.7, &x)
    }

    #[test]
    fn paper_values_match_hand_computed() {
        let d = Dynamics::new(&PlantModelSpec::Paper, 2).unwrap();
        let mut f = [0.0; MAX_ORDER];
        // x = (0.5, −0.5): sin 0.5 = 0.479425538604203, cos 0.5 = 0.8775825618903728.
        d.eval(1, 2, &at(0.5, -0.5), &mut f);
        assert!((f[0] - 0.2397127693021015).abs() < 1e-15, "{}", f[0]);
        assert!((f[1] - -0.4387912809451864).abs() < 1e-15, "{}", f[1]);
        d.eval(2, 2, &at(0.5, -0.5), &mut f);
        assert!((f[0] - 0.4387912809451864).abs() < 1e-15, "{}", f[0]);
        // x1 x2 + x2 sin x1 = −0.25 − 0.2397127693021015.
        assert!((f[1] - -0.4897127693021015).abs() < 1e-15, "{}", f[1]);
        // x = (π/2, 2): sin = 1, cos = 0.
        let h = std::f64::consts::FRAC_PI_2;
        d.eval(1, 2, &at(h, 2.0), &mut f);
        assert!((f[0] - h).abs() < 1e-15 && f[1].abs() < 1e-15);
        d.eval(2, 2, &at(h, 2.0), &mut f);
        assert!(f[0].abs() < 1e-15 && (f[1] - (2.0 * h + 2.0)).abs() < 1e-14);
        d.eval(3, 2, &at(h, 2.0), &mut f);
        assert!(f[0].is_nan());
    }

    #[test]
    fn expressions_follow_the_paper_and_enforce_strict_feedback() {
        let spec = PlantModelSpec::Expr {
            modes: vec![
                vec!["x1*sin(x1)".into(), "x2*cos(x1)".into()],
                vec!["x1*cos(x1)".into(), "x1*x2 + x2*sin(x1)".into()],
            ],
        };
        let e = Dynamics::new(&spec, 2).unwrap();
        let p = Dynamics::new(&PlantModelSpec::Paper, 2).unwrap();
        assert_eq!(e.modes(), 2);
        let (mut fe, mut fp) = ([0.0; MAX_ORDER], [0.0; MAX_ORDER]);
        for (x1, x2) in [(0.5, -0.5), (-1.3, 2.2), (3.0, 0.1)] {
            for m in 1..=2 {
                e.eval(m, 2, &at(x1, x2), &mut fe);
                p.eval(m, 2, &at(x1, x2), &mut fp);
                assert!((fe[0] - fp[0]).abs() < 1e-14 && (fe[1] - fp[1]).abs() < 1e-14);
            }
        }
        // f_{1,1} may not read x2; wrong counts and the paper model at n = 3 are errors.
        let bad = PlantModelSpec::Expr {
            modes: vec![vec!["x2".into(), "x1".into()]],
        };
        assert!(matches!(
            Dynamics::new(&bad, 2),
            Err(PlantError::ModelExpr {
                mode: 1,
                state: 1,
                ..
            })
        ));
        let short = PlantModelSpec::Expr {
            modes: vec![vec!["x1".into()]],
        };
        assert!(matches!(
            Dynamics::new(&short, 2),
            Err(PlantError::Model(_))
        ));
        assert!(matches!(
            Dynamics::new(&PlantModelSpec::Expr { modes: vec![] }, 2),
            Err(PlantError::Model(_))
        ));
        assert!(matches!(
            Dynamics::new(&PlantModelSpec::Paper, 3),
            Err(PlantError::Model(_))
        ));
    }
}
