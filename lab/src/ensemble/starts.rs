//! Sets of initial states x(0) for ensembles: a regular grid over a box, uniform random
//! draws in a box, or tiny perturbations of one nominal state. Pure and seeded.

use thiserror::Error;

/// Why a set of initial states cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StartsError {
    /// A vector has another number of entries than the plant has states.
    #[error("{what}: {got} values for a plant of order {n}")]
    Order {
        /// Which vector.
        what: &'static str,
        /// Its entries.
        got: usize,
        /// The plant order n.
        n: usize,
    },
    /// A value is not finite (or out of range).
    #[error("{what} = {value}: a finite number{allowed}")]
    Value {
        /// Which value.
        what: &'static str,
        /// The value.
        value: f64,
        /// What else is required of it (after "a finite number").
        allowed: &'static str,
    },
    /// A count is out of range.
    #[error("{what} = {value}: {allowed}")]
    Count {
        /// Which count.
        what: &'static str,
        /// The count.
        value: usize,
        /// The counts accepted.
        allowed: &'static str,
    },
}

/// How the initial states of an ensemble are chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum Starts {
    /// `points[i]` evenly spaced values of x_i from `lo[i]` to `hi[i]` (both included; one
    /// point sits at the middle), all combinations, x_1 varying slowest.
    Grid {
        /// Lower end of each axis.
        lo: Vec<f64>,
        /// Upper end of each axis.
        hi: Vec<f64>,
        /// Points on each axis.
        points: Vec<usize>,
    },
    /// `count` states drawn uniformly in the box [lo, hi].
    Uniform {
        /// Lower corner of the box.
        lo: Vec<f64>,
        /// Upper corner of the box.
        hi: Vec<f64>,
        /// Number of states.
        count: usize,
        /// Seed of the draws.
        seed: u64,
    },
    /// `count` states `centre + eps·u`, u uniform in [−1, 1]ⁿ (the first is `centre` itself).
    Perturb {
        /// The nominal state.
        centre: Vec<f64>,
        /// Largest perturbation of each entry.
        eps: f64,
        /// Number of states.
        count: usize,
        /// Seed of the draws.
        seed: u64,
    },
}

/// Most states one ensemble may hold (a 1000 × 1000 grid).
pub const MAX_STARTS: usize = 1_000_000;

fn check_vec(what: &'static str, v: &[f64], n: usize) -> Result<(), StartsError> {
    if v.len() != n {
        return Err(StartsError::Order {
            what,
            got: v.len(),
            n,
        });
    }
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(StartsError::Value {
            what,
            value,
            allowed: "",
        }),
        None => Ok(()),
    }
}

fn check_count(what: &'static str, count: usize) -> Result<(), StartsError> {
    if count == 0 || count > MAX_STARTS {
        return Err(StartsError::Count {
            what,
            value: count,
            allowed: "from 1 to 1000000",
        });
    }
    Ok(())
}

/// splitmix64: a tiny, well-mixed, seedable generator (the same numbers on every machine).
#[derive(Debug, Clone)]
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn axis(lo: f64, hi: f64, points: usize, j: usize) -> f64 {
    if points == 1 {
        0.5 * (lo + hi)
    } else {
        lo + (hi - lo) * j as f64 / (points - 1) as f64
    }
}

impl Starts {
    /// `points` per axis over the cube [−radius, radius]ⁿ (what `search` and `ablate` run
    /// every candidate from); Err names `--grid` or `--radius` when they are unusable.
    pub fn cube_grid(n: usize, points: usize, radius: f64) -> Result<Vec<Vec<f64>>, StartsError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(StartsError::Value {
                what: "--radius",
                value: radius,
                allowed: " > 0",
            });
        }
        check_count("--grid", points)?;
        Self::Grid {
            lo: vec![-radius; n],
            hi: vec![radius; n],
            points: vec![points; n],
        }
        .states(n)
    }

    /// The states, each of length n; Err names the bad setting.
    pub fn states(&self, n: usize) -> Result<Vec<Vec<f64>>, StartsError> {
        match self {
            Self::Grid { lo, hi, points } => {
                check_vec("x0 box low corner", lo, n)?;
                check_vec("x0 box high corner", hi, n)?;
                if points.len() != n {
                    return Err(StartsError::Order {
                        what: "grid points per axis",
                        got: points.len(),
                        n,
                    });
                }
                let total = points.iter().try_fold(1usize, |a, &p| a.checked_mul(p));
                check_count("grid points", total.unwrap_or(usize::MAX))?;
                let total = total.unwrap_or(0);
                let mut out = Vec::with_capacity(total);
                for mut flat in 0..total {
                    let mut x = vec![0.0; n];
                    for i in (0..n).rev() {
                        x[i] = axis(lo[i], hi[i], points[i], flat % points[i]);
                        flat /= points[i];
                    }
                    out.push(x);
                }
                Ok(out)
            }
            Self::Uniform {
                lo,
                hi,
                count,
                seed,
            } => {
                check_vec("x0 box low corner", lo, n)?;
                check_vec("x0 box high corner", hi, n)?;
                check_count("random starts", *count)?;
                let mut rng = SplitMix64::new(*seed);
                Ok((0..*count)
                    .map(|_| {
                        (0..n)
                            .map(|i| lo[i] + (hi[i] - lo[i]) * rng.next_f64())
                            .collect()
                    })
                    .collect())
            }
            Self::Perturb {
                centre,
                eps,
                count,
                seed,
            } => {
                check_vec("x0 (perturbation centre)", centre, n)?;
                if !eps.is_finite() || *eps < 0.0 {
                    return Err(StartsError::Value {
                        what: "perturbation size",
                        value: *eps,
                        allowed: " ≥ 0",
                    });
                }
                check_count("perturbed starts", *count)?;
                let mut rng = SplitMix64::new(*seed);
                let mut out = vec![centre.clone()];
                while out.len() < *count {
                    out.push(
                        centre
                            .iter()
                            .map(|c| c + eps * (2.0 * rng.next_f64() - 1.0))
                            .collect(),
                    );
                }
                Ok(out)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_includes_corners_and_varies_the_last_axis_fastest() {
        let g = Starts::Grid {
            lo: vec![-2.0, -1.0],
            hi: vec![2.0, 1.0],
            points: vec![3, 2],
        };
        let s = g.states(2).unwrap();
        assert_eq!(
            s,
            vec![
                vec![-2.0, -1.0],
                vec![-2.0, 1.0],
                vec![0.0, -1.0],
                vec![0.0, 1.0],
                vec![2.0, -1.0],
                vec![2.0, 1.0]
            ]
        );
        let one = Starts::Grid {
            lo: vec![0.0],
            hi: vec![1.0],
            points: vec![1],
        };
        assert_eq!(one.states(1).unwrap(), vec![vec![0.5]]);
    }

    #[test]
    fn random_sets_are_seeded_and_inside_their_box() {
        let u = |seed| Starts::Uniform {
            lo: vec![-1.0, 0.0],
            hi: vec![1.0, 3.0],
            count: 200,
            seed,
        };
        let a = u(7).states(2).unwrap();
        assert_eq!(a, u(7).states(2).unwrap());
        assert_ne!(a, u(8).states(2).unwrap());
        assert!(a
            .iter()
            .all(|x| (-1.0..1.0).contains(&x[0]) && (0.0..3.0).contains(&x[1])));
        let p = Starts::Perturb {
            centre: vec![0.5, -0.5],
            eps: 1e-9,
            count: 50,
            seed: 1,
        }
        .states(2)
        .unwrap();
        assert_eq!(p[0], vec![0.5, -0.5]);
        assert!(p.iter().all(|x| (x[0] - 0.5).abs() <= 1e-9));
        assert!(p[1] != p[0]);
    }

    #[test]
    fn bad_settings_name_what_is_wrong() {
        let e = Starts::Grid {
            lo: vec![0.0],
            hi: vec![1.0, 1.0],
            points: vec![2, 2],
        }
        .states(2)
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "x0 box low corner: 1 values for a plant of order 2"
        );
        let e = Starts::Perturb {
            centre: vec![0.0, 0.0],
            eps: f64::NAN,
            count: 3,
            seed: 0,
        }
        .states(2)
        .unwrap_err();
        assert!(e.to_string().starts_with("perturbation size = NaN"), "{e}");
        let e = Starts::Uniform {
            lo: vec![0.0, 0.0],
            hi: vec![1.0, 1.0],
            count: 0,
            seed: 0,
        }
        .states(2)
        .unwrap_err();
        assert!(e.to_string().contains("from 1 to 1000000"), "{e}");
    }
}
