//! A short text in a fixed buffer, for frames that carry a name (the profile in force).

#[cfg(feature = "ipc")]
use iceoryx2_bb_derive_macros::ZeroCopySend;
#[cfg(feature = "ipc")]
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// Longest profile name a frame carries, in bytes.
pub const NAME_BYTES: usize = 64;

/// A short UTF-8 text in a fixed buffer (zero-padded).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::NameBytes.v1")
)]
pub struct NameBytes {
    /// The UTF-8 bytes, zero after the end.
    pub bytes: [u8; NAME_BYTES],
}

impl Default for NameBytes {
    fn default() -> Self {
        Self {
            bytes: [0; NAME_BYTES],
        }
    }
}

impl NameBytes {
    /// `name` cut to the longest prefix of whole characters that fits.
    pub fn new(name: &str) -> Self {
        let mut out = Self::default();
        let len = fit(name, NAME_BYTES);
        out.bytes[..len].copy_from_slice(&name.as_bytes()[..len]);
        out
    }

    /// The text, up to the first zero byte ("" when it is not UTF-8).
    pub fn as_str(&self) -> &str {
        let len = self
            .bytes
            .iter()
            .position(|b| *b == 0)
            .unwrap_or(NAME_BYTES);
        std::str::from_utf8(&self.bytes[..len]).unwrap_or("")
    }
}

/// Longest prefix of `s` of at most `max` bytes that ends on a character boundary.
pub(super) fn fit(s: &str, max: usize) -> usize {
    let mut len = s.len().min(max);
    while !s.is_char_boundary(len) {
        len -= 1;
    }
    len
}
