//! External disturbance d(x̄_n, t) on the last equation of model (1).

use cpsloop_common::expr::Expr;
use cpsloop_common::scenario::DisturbanceSpec;

use crate::dynamics::{var_names, VarTable};
use crate::error::PlantError;

/// The external disturbance d(t, x̄_n) on ẋ_n of model (1).
#[derive(Debug, Clone)]
pub enum Disturbance {
    /// No disturbance: d = 0.
    None,
    /// Section IV: d = 0.5 sin(x1 x2) sin(3t) (n = 2).
    Paper,
    /// d(t, x1..xn) (boxed: compiled once, keeps the enum small).
    Expr(Box<Expr>),
}

impl Disturbance {
    /// Builds d for order n: the paper's needs n = 2; an expression is compiled against [t,
    /// x1..xn].
    pub fn new(spec: &DisturbanceSpec, n: usize) -> Result<Self, PlantError> {
        match spec {
            DisturbanceSpec::None => Ok(Self::None),
            DisturbanceSpec::Paper if n == 2 => Ok(Self::Paper),
            DisturbanceSpec::Paper => Err(PlantError::Disturbance(format!(
                "the paper disturbance uses x1, x2: order 2 only, not {n}"
            ))),
            DisturbanceSpec::Expr { d } => {
                let names = var_names(n);
                let vars: Vec<&str> = names.iter().map(String::as_str).collect();
                Expr::compile(d, &vars)
                    .map(|e| Self::Expr(Box::new(e)))
                    .map_err(PlantError::DisturbanceExpr)
            }
        }
    }

    /// d for the value table `vars` = [t, x1..xn].
    pub fn eval(&self, vars: &VarTable) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Paper => 0.5 * (vars[1] * vars[2]).sin() * (3.0 * vars[0]).sin(),
            Self::Expr(e) => e.eval(vars),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::var_table;
    use cpsloop_common::MAX_ORDER;

    #[test]
    fn paper_none_and_expression_values() {
        let mut x = [0.0; MAX_ORDER];
        x[0] = 0.5;
        x[1] = -0.5;
        let vars = var_table(0.4, &x);
        // 0.5 sin(−0.25) sin(1.2) = 0.5 · (−0.24740395925452294) · 0.9320390859672263.
        let p = Disturbance::new(&DisturbanceSpec::Paper, 2).unwrap();
        assert!(
            (p.eval(&vars) - -0.11529508002412922).abs() < 1e-15,
            "{}",
            p.eval(&vars)
        );
        assert_eq!(
            Disturbance::new(&DisturbanceSpec::None, 2)
                .unwrap()
                .eval(&vars),
            0.0
        );
        let e = Disturbance::new(
            &DisturbanceSpec::Expr {
                d: "0.5*sin(x1*x2)*sin(3*t)".into(),
            },
            2,
        )
        .unwrap();
        assert!((e.eval(&vars) - p.eval(&vars)).abs() < 1e-15);
        assert!(matches!(
            Disturbance::new(&DisturbanceSpec::Paper, 3),
            Err(PlantError::Disturbance(_))
        ));
        let bad = DisturbanceSpec::Expr { d: "x3".into() };
        assert!(matches!(
            Disturbance::new(&bad, 2),
            Err(PlantError::DisturbanceExpr(_))
        ));
    }
}
