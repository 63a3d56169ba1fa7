//! Values checked where they are parsed, so that a bad one is refused before anything of a
//! run starts: a number of seconds, and input files (scenarios, attack profiles) that are
//! regular files of a bounded size (`/dev/zero` or a FIFO would otherwise be read forever).

use std::path::{Path, PathBuf};

pub use cpsloop_runtime::input::{read_input, MAX_INPUT_BYTES};

/// `--timeout SECONDS` (and every other wait in seconds): a finite number above 0.
pub fn parse_seconds(arg: &str) -> Result<f64, String> {
    match arg.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => Err(format!(
            "`{arg}`: a finite positive number of seconds (e.g. 10 or 0.5)"
        )),
    }
}

/// `--scenario FILE`: a file [`read_input`] reads.
pub fn parse_scenario_path(arg: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(arg);
    read_input(&p)?;
    Ok(p)
}

/// `--attack NAME|FILE`: a value that names a file (it has a `/` or ends in `.toml`) and
/// exists as given must be one [`read_input`] reads; a built-in name, or a file found beside
/// the scenario, is resolved when the scenario loads.
pub fn parse_attack(arg: &str) -> Result<String, String> {
    let p = Path::new(arg);
    let names_a_file = arg.contains('/') || arg.ends_with(".toml");
    if names_a_file && std::fs::symlink_metadata(p).is_ok() {
        read_input(p)?;
    }
    Ok(arg.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_are_finite_and_positive() {
        assert_eq!(parse_seconds("2.5"), Ok(2.5));
        for bad in [
            "nan", "NaN", "inf", "-inf", "infinity", "0", "-1", "", "ten",
        ] {
            let e = parse_seconds(bad).unwrap_err();
            assert!(
                e.contains("finite positive number of seconds"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn endless_and_huge_inputs_are_refused_naming_the_file() {
        let e = read_input(Path::new("/dev/zero")).unwrap_err();
        assert!(
            e.starts_with("/dev/zero: not a regular file") && e.contains("1 MiB"),
            "{e}"
        );
        let dir = std::env::temp_dir().join(format!("cpsloop-cli-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let big = dir.join("big.toml");
        std::fs::write(&big, vec![b'#'; MAX_INPUT_BYTES as usize + 1]).unwrap();
        let e = read_input(&big).unwrap_err();
        assert!(e.contains("big.toml: larger than 1 MiB"), "{e}");
        let fine = dir.join("fine.toml");
        std::fs::write(&fine, "steps = 10\n").unwrap();
        assert_eq!(read_input(&fine).as_deref(), Ok("steps = 10\n"));
        assert!(parse_attack("paper").is_ok() && parse_attack("no/such.toml").is_ok());
        assert!(parse_attack(dir.to_str().unwrap()).is_err(), "a folder");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
