//! Where a role's frame key comes from ([`super::auth::FrameKey`]): a key file
//! (`--key-file PATH`, made by `cpsloop keygen PATH`: 32 random bytes as 64 hex digits, mode
//! 0600) for roles started by hand, or else the run token a launcher hands the roles it
//! starts ([`RUN_TOKEN_ENV`](crate::ipc::token::RUN_TOKEN_ENV)). A network channel without either is refused ([`KeyError::None`]).

use std::fs::OpenOptions;
use std::io::{Read, Write};
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::Path;

use super::auth::FrameKey;
use crate::ipc::token::RunToken;

/// Bytes of a key file's secret.
pub const SECRET_BYTES: usize = 32;
/// Largest key file read (64 hex digits and a newline).
const KEY_FILE_MAX: u64 = 256;

/// A frame key that could not be had.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// A network channel, but neither a key file nor a launcher's run token.
    #[error(
        "a network transport needs a frame key: start the roles with `cpsloop run` (it keys \
         them with its run token) or give every role --key-file PATH, one file made by \
         `cpsloop keygen PATH` and copied to each host (mode 0600)"
    )]
    None,
    /// A key file that others than its owner may read or write.
    #[error(
        "--key-file {path}: mode {mode:o}, open to others: a key file must be 0600 (chmod 600 {path})"
    )]
    Mode {
        /// The file.
        path: String,
        /// Its permission bits.
        mode: u32,
    },
    /// A key file that is not one (wrong size or text).
    #[error("--key-file {path}: not a key file (expected {} hex digits, as `cpsloop keygen` writes)", SECRET_BYTES * 2)]
    Format {
        /// The file.
        path: String,
    },
    /// `keygen` onto a file that exists.
    #[error("{path} exists: refusing to overwrite a key file (remove it first)")]
    Exists {
        /// The file.
        path: String,
    },
    /// A file that could not be read or written.
    #[error("{what} {path}: {source}")]
    Io {
        /// What was done.
        what: &'static str,
        /// The file.
        path: String,
        /// The system's reason.
        source: std::io::Error,
    },
    /// A run token in the environment that is not one.
    #[error("{0:#}")]
    Token(anyhow::Error),
}

fn io<'a>(what: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> KeyError + 'a {
    move |source| KeyError::Io {
        what,
        path: path.display().to_string(),
        source,
    }
}

/// Writes a fresh key file at `path` (mode 0600), refusing to replace one.
pub fn generate(path: &Path) -> Result<(), KeyError> {
    let mut raw = [0u8; SECRET_BYTES];
    std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut raw))
        .map_err(io("reading", Path::new("/dev/urandom")))?;
    let text: String = raw.iter().map(|b| format!("{b:02x}")).collect();
    let mut f = OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(path)
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::AlreadyExists => KeyError::Exists {
                path: path.display().to_string(),
            },
            _ => io("creating", path)(e),
        })?;
    writeln!(f, "{text}")
        .and_then(|()| crate::output::sync_file(&f))
        .map_err(io("writing", path))
}

/// The frame key of the key file at `path`, refusing one open to others or not a key file.
pub fn read(path: &Path) -> Result<FrameKey, KeyError> {
    let shown = || path.display().to_string();
    let meta = std::fs::metadata(path).map_err(io("reading --key-file", path))?;
    if !meta.is_file() || meta.len() > KEY_FILE_MAX {
        return Err(KeyError::Format { path: shown() });
    }
    if meta.mode() & 0o077 != 0 {
        return Err(KeyError::Mode {
            path: shown(),
            mode: meta.mode() & 0o777,
        });
    }
    let text = std::fs::read_to_string(path).map_err(io("reading --key-file", path))?;
    let hex = text.trim();
    if hex.len() != SECRET_BYTES * 2 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(KeyError::Format { path: shown() });
    }
    let mut secret = [0u8; SECRET_BYTES];
    for (i, b) in secret.iter_mut().enumerate() {
        *b = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16)
            .map_err(|_| KeyError::Format { path: shown() })?;
    }
    Ok(FrameKey::derive(&secret))
}

/// The frame key of a role: its key file's when given, else its launcher's run token's.
pub fn resolve(key_file: Option<&Path>) -> Result<FrameKey, KeyError> {
    if let Some(path) = key_file {
        return read(path);
    }
    match RunToken::from_env().map_err(KeyError::Token)? {
        Some(token) => Ok(FrameKey::derive(token.as_str().as_bytes())),
        None => Err(KeyError::None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn keygen_writes_a_0600_key_once_and_read_refuses_an_open_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("loop.key");
        generate(&path).unwrap();
        let meta = std::fs::metadata(&path).unwrap();
        assert_eq!(meta.mode() & 0o777, 0o600);
        let key = read(&path).unwrap();
        assert_eq!(read(&path).unwrap(), key, "the same file, the same key");
        let e = generate(&path).unwrap_err().to_string();
        assert!(e.contains("refusing to overwrite"), "{e}");
        assert_eq!(read(&path).unwrap(), key, "not overwritten");

        let other = dir.path().join("other.key");
        generate(&other).unwrap();
        assert_ne!(read(&other).unwrap(), key, "a fresh secret each time");

        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
        let e = read(&path).unwrap_err().to_string();
        assert!(e.contains("mode 640") && e.contains("must be 0600"), "{e}");
        assert!(!e.contains('\n'), "one line: {e}");

        let bad = dir.path().join("bad.key");
        std::fs::write(&bad, "not hex\n").unwrap();
        std::fs::set_permissions(&bad, std::fs::Permissions::from_mode(0o600)).unwrap();
        assert!(matches!(read(&bad), Err(KeyError::Format { .. })));
    }

    #[test]
    fn without_a_key_the_error_says_how_to_get_one() {
        let e = KeyError::None.to_string();
        assert!(
            e.contains("cpsloop keygen") && e.contains("--key-file") && !e.contains('\n'),
            "{e}"
        );
    }
}
