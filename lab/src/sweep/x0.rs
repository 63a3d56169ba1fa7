//! The sweep's x(0) options: a box with uniform draws or a regular grid, or tiny
//! perturbations of the scenario's x(0). Parsing and validation only; no runs.

use thiserror::Error;

use crate::ensemble::{Starts, StartsError, MAX_STARTS};

/// Why the x(0) options cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum X0Error {
    /// A box is not `LO:HI` or `LO1,LO2,…:HI1,HI2,…` of finite numbers.
    #[error(
        "--{option} {value:?}: expected LO:HI (every axis) or LO1,LO2,…:HI1,HI2,… \
         (one finite number per state, LO ≤ HI), e.g. -2:2 or -2,-1:2,1"
    )]
    BadBox {
        /// The option.
        option: &'static str,
        /// Its value.
        value: String,
    },
    /// A box has LO > HI on some axis.
    #[error("--{option} {value:?}: LO{axis} = {lo} is above HI{axis} = {hi}")]
    Inverted {
        /// The option.
        option: &'static str,
        /// Its value.
        value: String,
        /// The axis, 1-based.
        axis: usize,
        /// LO of that axis.
        lo: f64,
        /// HI of that axis.
        hi: f64,
    },
    /// A count or a perturbation is out of range.
    #[error("--{option} {value}: {allowed}")]
    BadValue {
        /// The option.
        option: &'static str,
        /// Its value.
        value: String,
        /// What is accepted.
        allowed: String,
    },
    /// The options do not go together (the text says which).
    #[error("{0}")]
    Combination(String),
    /// The ensemble cannot be built.
    #[error(transparent)]
    Starts(#[from] StartsError),
    /// A box has another number of axes than the plant has states.
    #[error(
        "--{option}: {got} values for a plant of order {n} (give one, for every axis, or {n})"
    )]
    Order {
        /// The option.
        option: &'static str,
        /// Axes given.
        got: usize,
        /// The plant order n.
        n: usize,
    },
}

/// A box of initial states; a corner of one value applies to every axis.
#[derive(Debug, Clone, PartialEq)]
pub struct X0Box {
    /// The lower corner (one value: every axis).
    pub lo: Vec<f64>,
    /// The upper corner (one value: every axis).
    pub hi: Vec<f64>,
}

fn numbers(text: &str) -> Option<Vec<f64>> {
    text.split(',')
        .map(|v| v.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect()
}

impl X0Box {
    /// `LO:HI` or `LO1,LO2:HI1,HI2` as given to `--option`.
    pub fn parse(option: &'static str, text: &str) -> Result<Self, X0Error> {
        let bad = || X0Error::BadBox {
            option,
            value: text.to_string(),
        };
        let (lo, hi) = text.split_once(':').ok_or_else(bad)?;
        let (lo, hi) = (numbers(lo).ok_or_else(bad)?, numbers(hi).ok_or_else(bad)?);
        if lo.len() != hi.len() {
            return Err(bad());
        }
        if let Some(i) = (0..lo.len()).find(|&i| lo[i] > hi[i]) {
            return Err(X0Error::Inverted {
                option,
                value: text.to_string(),
                axis: i + 1,
                lo: lo[i],
                hi: hi[i],
            });
        }
        Ok(Self { lo, hi })
    }

    /// The corners for a plant of order n (a one-value box repeated on every axis).
    pub fn corners(&self, option: &'static str, n: usize) -> Result<(Vec<f64>, Vec<f64>), X0Error> {
        match self.lo.len() {
            1 => Ok((vec![self.lo[0]; n], vec![self.hi[0]; n])),
            k if k == n => Ok((self.lo.clone(), self.hi.clone())),
            got => Err(X0Error::Order { option, got, n }),
        }
    }

    /// `[-2, 2] on every axis` or `x1 ∈ [-2, 2], x2 ∈ [-1, 1]`.
    pub fn describe(&self) -> String {
        if self.lo.len() == 1 {
            return format!("[{}, {}] on every axis", self.lo[0], self.hi[0]);
        }
        (0..self.lo.len())
            .map(|i| format!("x{} ∈ [{}, {}]", i + 1, self.lo[i], self.hi[i]))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// How each grid cell's initial states are chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum X0Spec {
    /// `samples` states uniform in the box, drawn with `seed`.
    Uniform {
        /// The box.
        bx: X0Box,
        /// Number of states.
        samples: usize,
        /// Seed of the draws.
        seed: u64,
    },
    /// `per_axis` evenly spaced values on every axis of the box, all combinations.
    Grid {
        /// The box.
        bx: X0Box,
        /// Values per axis.
        per_axis: usize,
    },
    /// The scenario's x(0) and `samples − 1` states within ±eps of it on every axis.
    Perturb {
        /// Largest perturbation of each entry.
        eps: f64,
        /// Number of states.
        samples: usize,
        /// Seed of the draws.
        seed: u64,
    },
}

/// The x(0) options as given on the command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct X0Options {
    /// `--x0-box`: the box of the starts.
    pub x0_box: Option<String>,
    /// `--x0-grid`: values per axis of a regular grid in the box.
    pub x0_grid: Option<usize>,
    /// `--perturb`: perturbations of the scenario's x(0) within ±EPS.
    pub perturb: Option<f64>,
    /// `--samples`: starts per cell.
    pub samples: Option<usize>,
    /// `--mc-seed`: seed of the random draws.
    pub mc_seed: u64,
}

fn count(option: &'static str, v: usize) -> Result<usize, X0Error> {
    if v == 0 || v > MAX_STARTS {
        return Err(X0Error::BadValue {
            option,
            value: v.to_string(),
            allowed: format!("from 1 to {MAX_STARTS}"),
        });
    }
    Ok(v)
}

impl X0Options {
    /// The ensemble these options ask for; None when no x(0) option is given (one run per
    /// grid cell from the scenario's x(0)).
    pub fn spec(&self) -> Result<Option<X0Spec>, X0Error> {
        let combo = |m: &str| Err(X0Error::Combination(m.to_string()));
        match (&self.x0_box, self.x0_grid, self.perturb, self.samples) {
            (None, None, None, None) => Ok(None),
            (Some(_), _, Some(_), _) => combo(
                "--x0-box and --perturb exclude each other: a box of starts, or \
                 perturbations of the scenario's x0",
            ),
            (_, Some(_), Some(_), _) => combo("--x0-grid and --perturb exclude each other"),
            (_, Some(_), _, Some(_)) => combo(
                "--x0-grid and --samples exclude each other: a grid has N^n starts, \
                 --samples draws N at random",
            ),
            (Some(b), Some(g), None, None) => Ok(Some(X0Spec::Grid {
                bx: X0Box::parse("x0-box", b)?,
                per_axis: count("x0-grid", g)?,
            })),
            (None, Some(_), None, None) => combo("--x0-grid N needs --x0-box LO:HI (the box)"),
            (Some(b), None, None, Some(n)) => Ok(Some(X0Spec::Uniform {
                bx: X0Box::parse("x0-box", b)?,
                samples: count("samples", n)?,
                seed: self.mc_seed,
            })),
            (Some(_), None, None, None) => {
                combo("--x0-box needs --samples N (uniform draws) or --x0-grid N (N per axis)")
            }
            (None, None, Some(eps), Some(n)) => {
                if !eps.is_finite() || eps < 0.0 {
                    return Err(X0Error::BadValue {
                        option: "perturb",
                        value: eps.to_string(),
                        allowed: "a finite number ≥ 0".into(),
                    });
                }
                Ok(Some(X0Spec::Perturb {
                    eps,
                    samples: count("samples", n)?,
                    seed: self.mc_seed,
                }))
            }
            (None, None, Some(_), None) => combo("--perturb EPS needs --samples N"),
            (None, None, None, Some(_)) => combo(
                "--samples N needs --x0-box LO:HI (uniform draws) or --perturb EPS \
                 (around the scenario's x0)",
            ),
        }
    }
}

impl X0Spec {
    /// The starts of a cell whose scenario has x(0) = `nominal` (its length is the order).
    pub fn starts(&self, nominal: &[f64]) -> Result<Starts, X0Error> {
        let n = nominal.len();
        Ok(match self {
            Self::Uniform { bx, samples, seed } => {
                let (lo, hi) = bx.corners("x0-box", n)?;
                Starts::Uniform {
                    lo,
                    hi,
                    count: *samples,
                    seed: *seed,
                }
            }
            Self::Grid { bx, per_axis } => {
                let (lo, hi) = bx.corners("x0-box", n)?;
                let total = (0..n).try_fold(1usize, |a, _| a.checked_mul(*per_axis));
                if total.is_none_or(|t| t > MAX_STARTS) {
                    return Err(X0Error::BadValue {
                        option: "x0-grid",
                        value: per_axis.to_string(),
                        allowed: format!("at most {MAX_STARTS} starts in all (N^{n})"),
                    });
                }
                Starts::Grid {
                    lo,
                    hi,
                    points: vec![*per_axis; n],
                }
            }
            Self::Perturb { eps, samples, seed } => Starts::Perturb {
                centre: nominal.to_vec(),
                eps: *eps,
                count: *samples,
                seed: *seed,
            },
        })
    }

    /// One line naming the ensemble, for tables and titles.
    pub fn describe(&self) -> String {
        match self {
            Self::Uniform { bx, samples, seed } => {
                format!("{samples} x(0) uniform in {} (seed {seed})", bx.describe())
            }
            Self::Grid { bx, per_axis } => {
                format!(
                    "x(0) on a grid of {per_axis} per axis over {}",
                    bx.describe()
                )
            }
            Self::Perturb { eps, samples, seed } => format!(
                "the scenario's x(0) and {} perturbations of it within ±{eps} (seed {seed})",
                samples - 1
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(b: Option<&str>, g: Option<usize>, p: Option<f64>, n: Option<usize>) -> X0Options {
        X0Options {
            x0_box: b.map(str::to_string),
            x0_grid: g,
            perturb: p,
            samples: n,
            mc_seed: 5,
        }
    }

    #[test]
    fn boxes_parse_with_one_or_n_values() {
        let b = X0Box::parse("x0-box", "-2:2").unwrap();
        assert_eq!(
            b.corners("x0-box", 3).unwrap(),
            (vec![-2.0; 3], vec![2.0; 3])
        );
        let b = X0Box::parse("x0-box", " -2, -1 : 2,1e0").unwrap();
        assert_eq!(
            b.corners("x0-box", 2).unwrap(),
            (vec![-2.0, -1.0], vec![2.0, 1.0])
        );
        let e = b.corners("x0-box", 3).unwrap_err();
        assert!(
            e.to_string().contains("2 values for a plant of order 3"),
            "{e}"
        );
        for bad in ["-2", "a:2", "-2,1:2", "1:nan", ""] {
            let e = X0Box::parse("x0-box", bad).unwrap_err();
            assert!(e.to_string().starts_with("--x0-box"), "{bad}: {e}");
        }
        let e = X0Box::parse("x0-box", "0,3:1,2").unwrap_err();
        assert!(e.to_string().contains("LO2 = 3 is above HI2 = 2"), "{e}");
    }

    #[test]
    fn options_choose_one_ensemble() {
        assert_eq!(opts(None, None, None, None).spec().unwrap(), None);
        assert!(matches!(
            opts(Some("-1:1"), None, None, Some(4)).spec().unwrap(),
            Some(X0Spec::Uniform {
                samples: 4,
                seed: 5,
                ..
            })
        ));
        let g = opts(Some("-1:1"), Some(3), None, None)
            .spec()
            .unwrap()
            .unwrap();
        let s = g.starts(&[0.5, -0.5]).unwrap();
        assert_eq!(s.states(2).unwrap().len(), 9);
        let p = opts(None, None, Some(1e-12), Some(3))
            .spec()
            .unwrap()
            .unwrap();
        let s = p.starts(&[0.5, -0.5]).unwrap().states(2).unwrap();
        assert_eq!(s[0], vec![0.5, -0.5]);
        assert_eq!(s.len(), 3);
    }

    #[test]
    fn bad_combinations_name_the_options() {
        let msg = |o: X0Options| o.spec().unwrap_err().to_string();
        assert!(msg(opts(Some("-1:1"), None, None, None)).contains("--samples"));
        assert!(msg(opts(None, Some(3), None, None)).contains("needs --x0-box"));
        assert!(msg(opts(None, None, None, Some(3))).contains("--samples N needs"));
        assert!(msg(opts(None, None, Some(0.1), None)).contains("--perturb EPS needs"));
        assert!(msg(opts(Some("-1:1"), None, Some(0.1), Some(2))).contains("exclude"));
        assert!(msg(opts(Some("-1:1"), Some(2), None, Some(2))).contains("exclude"));
        assert!(msg(opts(None, None, Some(-1.0), Some(2))).starts_with("--perturb -1"));
        assert!(msg(opts(Some("-1:1"), None, None, Some(0))).starts_with("--samples 0"));
        let big = opts(Some("-1:1"), Some(2000), None, None)
            .spec()
            .unwrap()
            .unwrap();
        let e = big.starts(&[0.0, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("--x0-grid 2000"), "{e}");
    }
}
