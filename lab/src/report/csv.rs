//! Reading `trajectory.csv` by its header names (see `cpsloop_common::telemetry::csv_header`).
//! The order n is derived from the header (x1..xn); only the columns the figures need are kept.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// Why a trajectory file could not be read.
#[derive(Debug, Error)]
pub enum CsvError {
    /// The file cannot be read.
    #[error("reading {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is empty.
    #[error("{}: empty file (no header line)", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The header lacks a column the figures need.
    #[error("{}: header has no column `{column}` (header: {header})", path.display())]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column.
        column: String,
        /// The header line.
        header: String,
    },
    /// The header has no state columns.
    #[error("{}: header has no state columns x1, x2, … (n ≥ 2 expected)", path.display())]
    NoStates {
        /// The file.
        path: PathBuf,
    },
    /// A line has another number of fields than the header.
    #[error("{}: line {line}: {found} fields, the header has {expected}", path.display())]
    FieldCount {
        /// The file.
        path: PathBuf,
        /// The line number (1-based).
        line: usize,
        /// Fields on the line.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// A field is not a number.
    #[error("{}: line {line}, column `{column}`: `{value}` is not a number", path.display())]
    BadNumber {
        /// The file.
        path: PathBuf,
        /// The line number (1-based).
        line: usize,
        /// The column.
        column: String,
        /// The field as written.
        value: String,
    },
    /// The file has a header and no data.
    #[error("{}: no data rows after the header", path.display())]
    NoRows {
        /// The file.
        path: PathBuf,
    },
}

/// The signals of one run the figures draw, one entry per recorded step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// System order n (from the header).
    pub n: usize,
    /// t_k of each row.
    pub t: Vec<f64>,
    /// σ(t_k), the mode in force.
    pub sigma: Vec<f64>,
    /// `x[i]` is x_{i+1}(t).
    pub x: Vec<Vec<f64>>,
    /// `xa[i]` is x̌_{i+1}(t), the attacked measurement.
    pub xa: Vec<Vec<f64>>,
    /// The command v in force.
    pub v: Vec<f64>,
    /// The actuator output u_s.
    pub u_s: Vec<f64>,
    /// True where the step transmitted (an ETM event).
    pub event: Vec<bool>,
    /// `theta[i]` is Θ̂_{i+1}.
    pub theta: Vec<Vec<f64>>,
    /// φ̂_1 of the disturbance observer (55).
    pub phi_hat1: Vec<f64>,
    /// Υ̂_1 of the disturbance observer (56).
    pub upsilon1: Vec<f64>,
    /// h_1 = ž_n − ξ_1 (48).
    pub h1: Vec<f64>,
}

impl Trajectory {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there is no row.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Times t_k of the steps that transmitted (ETM events).
    pub fn event_times(&self) -> Vec<f64> {
        self.t
            .iter()
            .zip(&self.event)
            .filter_map(|(&t, &e)| e.then_some(t))
            .collect()
    }
}

/// Reads a trajectory file.
pub fn read_trajectory(path: &Path) -> Result<Trajectory, CsvError> {
    let text = std::fs::read_to_string(path).map_err(|source| CsvError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_trajectory(&text, path)
}

/// Column indices of what is kept.
struct Columns {
    t: usize,
    sigma: usize,
    x: Vec<usize>,
    xa: Vec<usize>,
    v: usize,
    u_s: usize,
    event: usize,
    theta: Vec<usize>,
    phi_hat1: usize,
    upsilon1: usize,
    h1: usize,
}

impl Columns {
    fn find(header: &[&str], path: &Path) -> Result<Self, CsvError> {
        let n = (1..)
            .take_while(|i| header.contains(&format!("x{i}").as_str()))
            .count();
        if n < 2 {
            return Err(CsvError::NoStates {
                path: path.to_path_buf(),
            });
        }
        let col = |name: &str| {
            header
                .iter()
                .position(|h| *h == name)
                .ok_or_else(|| CsvError::MissingColumn {
                    path: path.to_path_buf(),
                    column: name.to_string(),
                    header: header.join(","),
                })
        };
        let cols = |prefix: &str| -> Result<Vec<usize>, CsvError> {
            (1..=n).map(|i| col(&format!("{prefix}{i}"))).collect()
        };
        Ok(Self {
            t: col("t")?,
            sigma: col("sigma")?,
            x: cols("x")?,
            xa: cols("xa")?,
            v: col("v")?,
            u_s: col("u_s")?,
            event: col("event")?,
            theta: cols("theta")?,
            phi_hat1: col("phi_hat1")?,
            upsilon1: col("upsilon1")?,
            h1: col("h1")?,
        })
    }
}

/// Parses the text of a trajectory file (`path` only names it in errors).
pub fn parse_trajectory(text: &str, path: &Path) -> Result<Trajectory, CsvError> {
    let mut lines = text.lines().enumerate();
    let Some((_, header_line)) = lines.next() else {
        return Err(CsvError::Empty {
            path: path.to_path_buf(),
        });
    };
    let header: Vec<&str> = header_line.split(',').map(str::trim).collect();
    let c = Columns::find(&header, path)?;
    let n = c.x.len();
    let mut tr = Trajectory {
        n,
        x: vec![Vec::new(); n],
        xa: vec![Vec::new(); n],
        theta: vec![Vec::new(); n],
        ..Trajectory::default()
    };
    let mut fields: Vec<&str> = Vec::with_capacity(header.len());
    for (idx, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let line_no = idx + 1;
        fields.clear();
        fields.extend(line.split(','));
        if fields.len() != header.len() {
            return Err(CsvError::FieldCount {
                path: path.to_path_buf(),
                line: line_no,
                found: fields.len(),
                expected: header.len(),
            });
        }
        let num = |i: usize| -> Result<f64, CsvError> {
            let s = fields[i].trim();
            s.parse::<f64>().map_err(|_| CsvError::BadNumber {
                path: path.to_path_buf(),
                line: line_no,
                column: header[i].to_string(),
                value: s.to_string(),
            })
        };
        tr.t.push(num(c.t)?);
        tr.sigma.push(num(c.sigma)?);
        for i in 0..n {
            tr.x[i].push(num(c.x[i])?);
            tr.xa[i].push(num(c.xa[i])?);
            tr.theta[i].push(num(c.theta[i])?);
        }
        tr.v.push(num(c.v)?);
        tr.u_s.push(num(c.u_s)?);
        tr.event.push(num(c.event)? != 0.0);
        tr.phi_hat1.push(num(c.phi_hat1)?);
        tr.upsilon1.push(num(c.upsilon1)?);
        tr.h1.push(num(c.h1)?);
    }
    if tr.is_empty() {
        return Err(CsvError::NoRows {
            path: path.to_path_buf(),
        });
    }
    Ok(tr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_common::telemetry::{csv_header, write_csv_row, TrajectoryRow};

    fn file(n: usize, rows: usize) -> String {
        let mut s = format!("{}\n", csv_header(n));
        for k in 0..rows {
            let mut r = TrajectoryRow::default();
            r.plant.step = k as u64;
            r.plant.t = k as f64 * 0.5;
            r.plant.mode = 1 + (k % 2) as u32;
            r.plant.x[0] = k as f64;
            r.plant.x[n - 1] = -(k as f64);
            r.attack.x_attacked[0] = 2.0 * k as f64;
            r.controller.v = 3.0;
            r.controller.event = (k % 3 == 0) as u32;
            r.controller.theta[n - 1] = 0.8;
            r.controller.h1 = 0.25;
            write_csv_row(&mut s, n, &r);
        }
        s
    }

    #[test]
    fn reads_the_written_format_for_any_order() {
        for n in 2..=4 {
            let tr = parse_trajectory(&file(n, 5), Path::new("t.csv")).unwrap();
            assert_eq!(tr.n, n);
            assert_eq!(tr.len(), 5);
            assert_eq!(tr.t[3], 1.5);
            assert_eq!(tr.sigma[..2], [1.0, 2.0]);
            assert_eq!(tr.x[0][4], 4.0);
            assert_eq!(tr.x[n - 1][4], -4.0);
            assert_eq!(tr.xa[0][2], 4.0);
            assert_eq!(tr.theta[n - 1][1], 0.8);
            assert_eq!(tr.h1[0], 0.25);
            assert_eq!(tr.event_times(), vec![0.0, 1.5]);
        }
    }

    #[test]
    fn errors_name_the_file_and_the_column() {
        let text = file(2, 2).replacen("phi_hat1", "phi_hatX", 1);
        let e = parse_trajectory(&text, Path::new("dir/trajectory.csv")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("dir/trajectory.csv"), "{msg}");
        assert!(msg.contains("`phi_hat1`"), "{msg}");

        let mut text = file(2, 2);
        text = text.replacen("\n0,0,1,", "\n0,zero,1,", 1);
        let msg = parse_trajectory(&text, Path::new("a.csv"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("line 2, column `t`"), "{msg}");
        assert!(msg.contains("`zero`"), "{msg}");

        let msg = parse_trajectory("step,t,sigma\n", Path::new("a.csv"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("no state columns"), "{msg}");
        let msg = parse_trajectory("", Path::new("a.csv"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("empty"), "{msg}");
        let header_only = format!("{}\n", csv_header(2));
        assert!(matches!(
            parse_trajectory(&header_only, Path::new("a.csv")),
            Err(CsvError::NoRows { .. })
        ));
        let short = format!("{}\n1,2\n", csv_header(2));
        assert!(matches!(
            parse_trajectory(&short, Path::new("a.csv")),
            Err(CsvError::FieldCount { line: 2, .. })
        ));
    }
}
