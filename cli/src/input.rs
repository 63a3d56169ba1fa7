//! Values checked where they are parsed, so that a bad one is refused before anything of a
//! run starts: a number of seconds, and input files (scenarios, attack profiles) that are
//! regular files of a bounded size (`/dev/zero` or a FIFO would otherwise be read forever).

use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest scenario or profile file read (the built-in ones are a few kB).
pub const MAX_INPUT_BYTES: u64 = 1 << 20;

/// `--timeout SECONDS` (and every other wait in seconds): a finite number above 0.
pub fn parse_seconds(arg: &str) -> Result<f64, String> {
    match arg.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => Err(format!(
            "`{arg}`: a finite positive number of seconds (e.g. 10 or 0.5)"
        )),
    }
}

/// The text of input file `path`: a regular file of at most [`MAX_INPUT_BYTES`] in UTF-8.
/// The error names the file and what is allowed, on one line.
pub fn read_input(path: &Path) -> Result<String, String> {
    let shown = path.display();
    let allowed = "a regular TOML file of at most 1 MiB";
    let bad = |why: String| format!("{shown}: {why}; allowed: {allowed}");
    let meta = std::fs::metadata(path).map_err(|e| bad(e.to_string()))?;
    if !meta.is_file() {
        return Err(bad("not a regular file".into()));
    }
    let file = std::fs::File::open(path).map_err(|e| bad(e.to_string()))?;
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| bad(e.to_string()))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(bad("larger than 1 MiB".into()));
    }
    String::from_utf8(bytes).map_err(|_| bad("not UTF-8 text".into()))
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
