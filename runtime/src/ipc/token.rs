//! The run token: 16 random bytes, written as 32 hex digits, that a launcher makes for each run.
//!
//! The launcher hands it to its roles in their environment ([`RUN_TOKEN_ENV`]); each role's
//! iceoryx2 node name ends in it (`cpsloop/<id>/<role>@<token>`), so a role can tell the
//! peers its launcher started from any other process on the same services. The hot-swap
//! service asks every request for it; `cpsloop attack set` reads it from the loop's token file
//! (mode 0600, [`token_path`]). What it protects and what it cannot is in docs/security.md.

use std::fs::OpenOptions;
use std::io::{Read, Write};
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::TOKEN_BYTES;

use super::RUN_DIR;

/// Environment variable that carries the run token from a launcher to its roles.
pub const RUN_TOKEN_ENV: &str = "CPSLOOP_RUN_TOKEN";

/// Largest token file read (a token is 32 bytes and a newline).
const TOKEN_FILE_MAX: u64 = 256;

/// A run token (32 lowercase hex digits).
#[derive(Clone, PartialEq, Eq)]
pub struct RunToken(String);

impl std::fmt::Debug for RunToken {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("RunToken(…)")
    }
}

impl RunToken {
    /// A fresh token from the kernel's random source.
    pub fn generate() -> Result<Self> {
        let mut raw = [0u8; TOKEN_BYTES / 2];
        std::fs::File::open("/dev/urandom")
            .and_then(|mut f| f.read_exact(&mut raw))
            .context("reading /dev/urandom for the run token")?;
        Ok(Self(raw.iter().map(|b| format!("{b:02x}")).collect()))
    }

    /// A token from its text; `what` names where it came from in the error.
    pub fn parse(text: &str, what: &str) -> Result<Self> {
        let t = text.trim();
        if t.len() != TOKEN_BYTES || !t.bytes().all(|b| b.is_ascii_hexdigit()) {
            bail!("{what}: not a run token (expected {TOKEN_BYTES} hex digits)");
        }
        Ok(Self(t.to_ascii_lowercase()))
    }

    /// The token a launcher gave this process, if it was started by one.
    pub fn from_env() -> Result<Option<Self>> {
        match std::env::var(RUN_TOKEN_ENV) {
            Ok(t) => Self::parse(&t, RUN_TOKEN_ENV).map(Some),
            Err(std::env::VarError::NotPresent) => Ok(None),
            Err(e) => bail!("{RUN_TOKEN_ENV}: {e}"),
        }
    }

    /// The token as 32 hex digits.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The token as a frame carries it.
    pub fn to_bytes(&self) -> [u8; TOKEN_BYTES] {
        let mut out = [0u8; TOKEN_BYTES];
        out.copy_from_slice(self.0.as_bytes());
        out
    }

    /// Whether `bytes` (from a frame) is this token; takes the same time whatever they hold.
    pub fn matches(&self, bytes: &[u8; TOKEN_BYTES]) -> bool {
        self.0
            .as_bytes()
            .iter()
            .zip(bytes)
            .fold(0u8, |acc, (a, b)| acc | (a ^ b))
            == 0
    }
}

/// Where the token of loop `loop_id` is kept while the loop runs (mode 0600).
pub fn token_path(loop_id: &str) -> PathBuf {
    Path::new(RUN_DIR).join(format!("cpsloop-{loop_id}.token"))
}

/// A token file, removed when dropped.
#[derive(Debug)]
pub struct TokenFile {
    path: PathBuf,
}

impl TokenFile {
    /// Writes `token` to `path` with mode 0600 (replacing a file left there by an earlier run).
    pub fn write(path: &Path, token: &RunToken) -> Result<Self> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        match std::fs::remove_file(path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("replacing {}", path.display())),
        }
        let mut f = OpenOptions::new()
            .write(true)
            .create_new(true)
            .mode(0o600)
            .open(path)
            .with_context(|| format!("creating the token file {}", path.display()))?;
        writeln!(f, "{}", token.as_str())
            .and_then(|()| crate::output::sync_file(&f))
            .with_context(|| format!("writing the token file {}", path.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
        })
    }

    /// The path of the token file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for TokenFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Reads a token file, refusing one that others than its owner can read or that is not a
/// regular file.
pub fn read_token_file(path: &Path) -> Result<RunToken> {
    use std::os::unix::fs::MetadataExt;
    let meta = std::fs::metadata(path)
        .with_context(|| format!("reading the token file {}", path.display()))?;
    if !meta.is_file() || meta.len() > TOKEN_FILE_MAX {
        bail!("{}: not a token file", path.display());
    }
    if meta.mode() & 0o077 != 0 {
        bail!(
            "{}: mode {:o}, readable by others: a token file must be 0600",
            path.display(),
            meta.mode() & 0o777
        );
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the token file {}", path.display()))?;
    RunToken::parse(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_random_hex_and_round_trip_through_a_0600_file() {
        let a = RunToken::generate().expect("token");
        let b = RunToken::generate().expect("token");
        assert_ne!(a, b);
        assert_eq!(a.as_str().len(), TOKEN_BYTES);
        assert!(a.matches(&a.to_bytes()));
        assert!(!a.matches(&b.to_bytes()));
        assert!(!a.matches(&[0; TOKEN_BYTES]));
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("t.token");
        let file = TokenFile::write(&path, &a).expect("write");
        assert_eq!(read_token_file(&path).expect("read"), a);
        drop(file);
        assert!(!path.exists(), "removed when dropped");
    }

    #[test]
    fn bad_tokens_and_open_files_are_refused() {
        assert!(RunToken::parse("abc", "x").is_err());
        assert!(RunToken::parse(&"g".repeat(TOKEN_BYTES), "x").is_err());
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("open.token");
        std::fs::write(&path, "0".repeat(TOKEN_BYTES)).expect("write");
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644)).expect("chmod");
        let e = read_token_file(&path).unwrap_err().to_string();
        assert!(e.contains("must be 0600"), "{e}");
    }
}
