//! The hot-swap frames: a request for a new attack profile (`cpsloop attack set|status` →
//! attacker) and the attacker's answer.

#[cfg(feature = "ipc")]
use iceoryx2_bb_derive_macros::ZeroCopySend;
#[cfg(feature = "ipc")]
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

use super::name::fit;
use super::NameBytes;

/// Largest profile text a hot-swap request carries, in bytes.
pub const PROFILE_TEXT_BYTES: usize = 16384;
/// Length of a run token in a frame (ASCII hex digits).
pub const TOKEN_BYTES: usize = 32;
/// Largest answer text of a hot-swap response, in bytes.
pub const SWAP_MESSAGE_BYTES: usize = 1024;

/// When a requested swap takes effect: [`SWAP_AT_NEXT`] (the next step the attacker
/// processes), [`SWAP_AT_STEP`] (`at_step`), [`SWAP_AT_TIME`] (first step with t ≥ `at_t`).
pub const SWAP_AT_NEXT: u32 = 0;
/// [`SWAP_AT_STEP`]: at the step `at_step`.
pub const SWAP_AT_STEP: u32 = 1;
/// [`SWAP_AT_TIME`]: at the first step with t ≥ `at_t`.
pub const SWAP_AT_TIME: u32 = 2;
/// Not a swap: asks for the profile in force and the pending swaps (`cpsloop attack status`).
pub const SWAP_STATUS: u32 = 3;

/// Hot-swap request (`cpsloop attack set` → attacker): the profile's TOML text itself, so the
/// attacker validates exactly what the client read.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::ProfileRequest.v1")
)]
pub struct ProfileRequest {
    /// The step the swap takes effect at, for [`SWAP_AT_STEP`].
    pub at_step: u64,
    /// The time the swap takes effect at, for [`SWAP_AT_TIME`].
    pub at_t: f64,
    /// When the swap takes effect: [`SWAP_AT_NEXT`], [`SWAP_AT_STEP`], [`SWAP_AT_TIME`] or
    /// [`SWAP_STATUS`].
    pub at_kind: u32,
    /// Bytes of `text` in use.
    pub len: u32,
    /// The run's token (see the README's "Security model"): a request without it is refused.
    pub token: [u8; TOKEN_BYTES],
    /// The profile's TOML text, zero-padded.
    pub text: [u8; PROFILE_TEXT_BYTES],
}

impl ProfileRequest {
    /// None when `text` is longer than [`PROFILE_TEXT_BYTES`].
    pub fn new(
        text: &str,
        at_kind: u32,
        at_step: u64,
        at_t: f64,
        token: [u8; TOKEN_BYTES],
    ) -> Option<Self> {
        if text.len() > PROFILE_TEXT_BYTES {
            return None;
        }
        let mut r = Self {
            at_step,
            at_t,
            at_kind,
            len: text.len() as u32,
            token,
            text: [0; PROFILE_TEXT_BYTES],
        };
        r.text[..text.len()].copy_from_slice(text.as_bytes());
        Some(r)
    }

    /// The profile text (an error when it is not UTF-8 or its length is out of range).
    pub fn text(&self) -> Result<&str, std::str::Utf8Error> {
        let len = (self.len as usize).min(PROFILE_TEXT_BYTES);
        std::str::from_utf8(&self.text[..len])
    }
}

/// Hot-swap answer (attacker → client).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::ProfileResponse.v1")
)]
pub struct ProfileResponse {
    /// The step from which the new profile is in force (when accepted).
    pub step: u64,
    /// Its time t = step · dt.
    pub t: f64,
    /// 1 accepted, 0 refused (then `message` says why).
    pub accepted: u32,
    /// Index the profile has in the trajectory's `profile` column (fixed when accepted).
    pub index: u32,
    /// Bytes of `message` in use.
    pub len: u32,
    /// Index of the swap pending at the same step that this one replaced (0: none; the launch
    /// profile, index 0, is never pending).
    pub replaced: u32,
    /// Name of the profile it replaced.
    pub replaced_name: NameBytes,
    /// The attacker's answer text (why it refused, or what is in force), zero-padded.
    pub message: [u8; SWAP_MESSAGE_BYTES],
}

impl ProfileResponse {
    /// An answer; `message` is cut to [`SWAP_MESSAGE_BYTES`] on a character boundary.
    pub fn new(accepted: bool, step: u64, t: f64, index: u32, message: &str) -> Self {
        let len = fit(message, SWAP_MESSAGE_BYTES);
        let mut r = Self {
            step,
            t,
            accepted: accepted as u32,
            index,
            len: len as u32,
            replaced: 0,
            replaced_name: NameBytes::default(),
            message: [0; SWAP_MESSAGE_BYTES],
        };
        r.message[..len].copy_from_slice(&message.as_bytes()[..len]);
        r
    }

    /// The answer text ("(not UTF-8)" when it is not).
    pub fn message(&self) -> &str {
        let len = (self.len as usize).min(SWAP_MESSAGE_BYTES);
        std::str::from_utf8(&self.message[..len]).unwrap_or("(not UTF-8)")
    }
}

/// An accepted hot swap as the attacker announces it to recorders (attacker → `cpsloop
/// record --loop`), so that a recording of a loop started elsewhere holds the text of every
/// profile swapped in.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("cpsloop::SwapNotice.v1")
)]
pub struct SwapNotice {
    /// The step from which the profile is in force.
    pub step: u64,
    /// Its index in the trajectory's `profile` column.
    pub index: u32,
    /// Bytes of `text` in use.
    pub len: u32,
    /// The profile's TOML text, as the client sent it, zero-padded.
    pub text: [u8; PROFILE_TEXT_BYTES],
}

impl SwapNotice {
    /// None when `text` is longer than [`PROFILE_TEXT_BYTES`].
    pub fn new(index: u32, step: u64, text: &str) -> Option<Self> {
        if text.len() > PROFILE_TEXT_BYTES {
            return None;
        }
        let mut n = Self {
            step,
            index,
            len: text.len() as u32,
            text: [0; PROFILE_TEXT_BYTES],
        };
        n.text[..text.len()].copy_from_slice(text.as_bytes());
        Some(n)
    }

    /// The profile text (an error when it is not UTF-8 or its length is out of range).
    pub fn text(&self) -> Result<&str, std::str::Utf8Error> {
        let len = (self.len as usize).min(PROFILE_TEXT_BYTES);
        std::str::from_utf8(&self.text[..len])
    }
}
