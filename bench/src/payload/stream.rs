//! The payload sweep over Unix stream sockets (`SOCK_STREAM`): one connection per channel,
//! frames of a fixed length back to back, so no framing is needed. A datagram socket cannot
//! carry these frames: a datagram must fit the sender's socket buffer, which an unprivileged
//! process cannot raise above `net.core.wmem_max` (208 KiB by default), so 256 KiB and 1 MiB
//! frames fail with `EMSGSIZE`; a stream moves any size, in as many kernel copies as its
//! buffers need.
//!
//! The receiver binds a listener at `dir/name` and accepts its one sender on its first
//! receive; reads are non-blocking and resume where they stopped, so the wait strategy polls
//! between them exactly as for the datagram floor. Writes block until the kernel took the
//! whole frame.

use std::io::{ErrorKind, Read, Write};
use std::mem::MaybeUninit;
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};

use super::frame::{consume, produce, Head};
use super::hops::{BlobRx, BlobTx};
use super::wait::Pace;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::WaitError;
use cpsloop_runtime::wait::poll_until;

/// Sending side: the frame is produced in a reusable buffer, then written.
pub(crate) struct StreamTx {
    sock: UnixStream,
    buf: Vec<MaybeUninit<u8>>,
    name: &'static str,
}

impl StreamTx {
    /// Connects to the receiver listening at `dir/name`, retrying until it listens.
    pub(crate) fn connect(
        dir: &Path,
        name: &'static str,
        bytes: usize,
        timeout: Duration,
        shutdown: &Shutdown,
    ) -> Result<Self> {
        let path = dir.join(name);
        let what = format!("a listener at {}", path.display());
        let every = Duration::from_millis(1);
        let sock = poll_until(
            &what,
            timeout,
            every,
            Some(shutdown),
            || match UnixStream::connect(&path) {
                Ok(s) => Ok(Some(s)),
                Err(e)
                    if matches!(e.kind(), ErrorKind::NotFound | ErrorKind::ConnectionRefused) =>
                {
                    Ok(None)
                }
                Err(e) => Err(e).with_context(|| format!("connecting to {}", path.display())),
            },
        )?;
        Ok(Self {
            sock,
            buf: vec![MaybeUninit::uninit(); bytes],
            name,
        })
    }
}

impl BlobTx for StreamTx {
    fn send(&mut self, head: &Head) -> Result<()> {
        let frame = produce(&mut self.buf, head);
        self.sock
            .write_all(frame)
            .with_context(|| format!("writing a frame on {}", self.name))
    }
}

/// Receiving side: reads into a reusable buffer, then consumes the frame there.
pub(crate) struct StreamRx {
    listener: UnixListener,
    path: PathBuf,
    sock: Option<UnixStream>,
    buf: Vec<u8>,
    filled: usize,
    pace: Pace,
}

impl StreamRx {
    /// Listens at `dir/name` (replacing a stale socket file there).
    pub(crate) fn bind(dir: &Path, name: &str, bytes: usize, pace: &Pace) -> Result<Self> {
        let path = dir.join(name);
        if path.exists() {
            std::fs::remove_file(&path)
                .with_context(|| format!("removing the stale socket {}", path.display()))?;
        }
        let listener =
            UnixListener::bind(&path).with_context(|| format!("binding {}", path.display()))?;
        listener
            .set_nonblocking(true)
            .with_context(|| format!("making {} non-blocking", path.display()))?;
        Ok(Self {
            listener,
            path,
            sock: None,
            buf: vec![0; bytes],
            filled: 0,
            pace: pace.clone(),
        })
    }

    /// Accepts the sender, or reads what has arrived; a whole frame when it is complete.
    fn try_once(&mut self) -> Result<Option<Head>> {
        let path = &self.path;
        let Some(sock) = self.sock.as_mut() else {
            match self.listener.accept() {
                Ok((s, _)) => {
                    s.set_nonblocking(true)
                        .with_context(|| format!("making {} non-blocking", path.display()))?;
                    self.sock = Some(s);
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => {}
                Err(e) => {
                    return Err(e).with_context(|| format!("accepting on {}", path.display()))
                }
            }
            return Ok(None);
        };
        loop {
            match sock.read(&mut self.buf[self.filled..]) {
                Ok(0) => anyhow::bail!("the sender on {} closed its end", path.display()),
                Ok(n) => {
                    self.filled += n;
                    if self.filled == self.buf.len() {
                        self.filled = 0;
                        return consume(&self.buf, self.buf.len()).map(Some);
                    }
                }
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::Interrupted) => {
                    return Ok(None)
                }
                Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
            }
        }
    }
}

impl Drop for StreamRx {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

impl BlobRx for StreamRx {
    fn recv(&mut self, what: &'static str) -> Result<Head, WaitError> {
        let pace = self.pace.clone();
        pace.wait_for(what, || self.try_once())
    }
}
