//! Input files (scenarios, attack profiles) read as regular files of a bounded size: a path
//! that names `/dev/zero`, a FIFO or a huge file (a scenario recorded in a hostile recording
//! may name any path as its profile) is refused instead of read forever.

use std::io::Read;
use std::path::Path;

/// The largest scenario or profile file read (the built-in ones are a few kB).
pub const MAX_INPUT_BYTES: u64 = 1 << 20;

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

#[cfg(test)]
mod tests {
    use crate::load::ScenarioOpts;

    /// A scenario file (e.g. one a recording holds) that names an endless file as its
    /// profile is refused, naming the file, instead of read forever.
    #[test]
    fn a_scenario_naming_an_endless_profile_is_refused() {
        let dir = std::env::temp_dir().join(format!("cpsloop-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("scenario.toml");
        std::fs::write(&file, "attack = \"/dev/zero\"\n").unwrap();
        let e = ScenarioOpts {
            scenario: Some(file.clone()),
            ..Default::default()
        }
        .load()
        .unwrap_err();
        let e = format!("{e:#}");
        assert!(e.contains("/dev/zero: not a regular file"), "{e}");
        let e = ScenarioOpts {
            scenario: Some("/dev/zero".into()),
            ..Default::default()
        }
        .load()
        .unwrap_err();
        let e = format!("{e:#}");
        assert!(
            e.contains("reading scenario file /dev/zero: not a regular file"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
