//! The size of the built `cpsloop` command and of its three role binaries, as bench.json
//! reports them (the role binaries are what each loop process maps).

use std::path::Path;

use serde::{Deserialize, Serialize};

/// The command's and the role binaries' names, in the folder of the running `cpsloop`.
pub(crate) const NAMES: [&str; 4] = [
    "cpsloop",
    "cpsloop-plant",
    "cpsloop-attacker",
    "cpsloop-controller",
];

/// One built binary's size on disk.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct BinarySize {
    /// The binary's file name.
    pub name: String,
    /// Its size on disk.
    pub bytes: u64,
}

/// The sizes of [`NAMES`] found in `dir` (a missing binary is left out), and whether this
/// build has the Zenoh transport (it decides most of a role binary's size).
pub(crate) fn sizes(dir: &Path) -> Vec<BinarySize> {
    NAMES
        .iter()
        .filter_map(|name| {
            let meta = std::fs::metadata(dir.join(name)).ok()?;
            Some(BinarySize {
                name: (*name).into(),
                bytes: meta.len(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_read_from_the_folder_and_missing_ones_left_out() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("cpsloop"), vec![0u8; 1234]).unwrap();
        std::fs::write(dir.path().join("cpsloop-plant"), vec![0u8; 56]).unwrap();
        let got = sizes(dir.path());
        assert_eq!(
            got,
            [
                BinarySize {
                    name: "cpsloop".into(),
                    bytes: 1234
                },
                BinarySize {
                    name: "cpsloop-plant".into(),
                    bytes: 56
                }
            ]
        );
    }
}
