//! Why a recording cannot be read: one line naming the file and what is wrong.

use std::path::PathBuf;

/// Why a recording cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file cannot be read.
    #[error("reading {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file does not start with the MCAP magic bytes.
    #[error("{path}: not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// The MCAP is corrupt or ends early.
    #[error(
        "{path}: corrupt or truncated MCAP after {messages} messages: {error} (a recording \
         whose writer was killed is read up to its last complete chunk with `--partial`)"
    )]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// Messages read before the problem.
        messages: u64,
        /// What the MCAP reader found.
        error: mcap::McapError,
    },
    /// A CRC does not match, or a record runs past the end of the file.
    #[error(
        "{path}: damaged recording: {damage}; nothing in it is trusted (`--partial` reads the \
         {} whole bytes before it)",
        damage.whole_until
    )]
    Damaged {
        /// The file.
        path: PathBuf,
        /// Where and what.
        damage: crate::integrity::Damage,
    },
    /// A partial read found no step that every role's telemetry reached.
    #[error("{path}: no whole step to read ({why})")]
    NothingWhole {
        /// The file.
        path: PathBuf,
        /// Why the file ends early.
        why: String,
    },
    /// A message does not decode as its channel's message type.
    #[error("{path}: message {sequence} on {topic} is not a valid {topic} message: {error}")]
    Message {
        /// The file.
        path: PathBuf,
        /// The message's topic.
        topic: String,
        /// Its sequence number on that topic.
        sequence: u32,
        /// Why it does not decode.
        error: serde_json::Error,
    },
    /// A metadata record every cpsloop recording has is missing.
    #[error("{path}: no `{name}` metadata: not a cpsloop recording")]
    NoMetadata {
        /// The file.
        path: PathBuf,
        /// The missing record's name.
        name: &'static str,
    },
    /// The messages contradict each other (e.g. a step missing from a channel).
    #[error("{path}: {what}")]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// What is inconsistent.
        what: String,
    },
    /// A value of the file is not one a cpsloop recording can hold (the order n, a step
    /// count, a time, a channel): the field, its value and what is allowed.
    #[error("{path}: {field} is {value}; allowed: {allowed}")]
    Refused {
        /// The file.
        path: PathBuf,
        /// The field (a metadata key, or a message field with its channel).
        field: String,
        /// Its value, as read (shortened).
        value: String,
        /// What is allowed.
        allowed: String,
    },
}

impl ReadError {
    /// A [`ReadError::Refused`] of `path`; `value` is shortened to one line of at most 40
    /// characters (a file can hold anything there).
    pub fn refused(
        path: &std::path::Path,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self::Refused {
            path: path.to_path_buf(),
            field: field.into(),
            value: shown(&value.to_string()),
            allowed: allowed.into(),
        }
    }
}

/// `v` on one line, at most 40 characters (escaped, and cut with `…`).
fn shown(v: &str) -> String {
    let escaped: String = v.escape_debug().collect();
    match escaped.char_indices().nth(40) {
        Some((at, _)) => format!("{}…", &escaped[..at]),
        None => escaped,
    }
}
