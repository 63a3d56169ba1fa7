//! The Unix datagram transport: one `SOCK_DGRAM` socket per channel, each frame one datagram
//! of its raw bytes (copied into the kernel and out again; the baseline a zero-copy transport
//! has to beat). A channel is either a connected pair ([`pair`], one process) or a receiver
//! bound at a path and a sender connected to it ([`UdsRx::bind`], [`UdsTx::connect`]).
//! Receivers never block in `try_recv`; with the `event` strategy [`FrameRx::block`] waits in
//! `poll(2)` until a datagram is readable.

use std::cell::Cell;
use std::io::ErrorKind;
use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use rustix::event::{poll, PollFd, PollFlags, Timespec};

use super::{FrameRx, FrameTx};
use crate::ipc::shutdown::Shutdown;

/// Frames that travel as their raw bytes.
///
/// # Safety
/// Implementors are `#[repr(C)]` plain data without padding (checked below) whose fields are
/// integers and floats, so every byte pattern of the right length is a valid value.
pub unsafe trait Wire: Copy {}

// SAFETY: u64/f64/u32 fields only, explicit `_pad`, sizes asserted equal to the field sums.
unsafe impl Wire for SensorFrame {}
// SAFETY: as above.
unsafe impl Wire for CommandFrame {}
// SAFETY: as above.
unsafe impl Wire for ActuatorFrame {}

const _: () = assert!(std::mem::size_of::<SensorFrame>() == 3 * 8 + 4 * 4 + 8 * 8 + 5 * 8);
const _: () = assert!(std::mem::size_of::<CommandFrame>() == 3 * 8 + 2 * 4 + 5 * 8);
const _: () = assert!(std::mem::size_of::<ActuatorFrame>() == 4 * 8 + 2 * 4 + 5 * 8);

fn as_bytes<T: Wire>(frame: &T) -> &[u8] {
    // SAFETY: `frame` is a live T; T has no padding (Wire), so all size_of::<T>() bytes are
    // initialised; the slice borrows `frame`.
    unsafe {
        std::slice::from_raw_parts((frame as *const T).cast::<u8>(), std::mem::size_of::<T>())
    }
}

fn from_bytes<T: Wire>(bytes: &[u8]) -> Option<T> {
    (bytes.len() == std::mem::size_of::<T>()).then(|| {
        // SAFETY: exactly size_of::<T>() readable bytes; any bit pattern is a valid T (Wire);
        // read_unaligned needs no alignment.
        unsafe { std::ptr::read_unaligned(bytes.as_ptr().cast::<T>()) }
    })
}

/// Largest frame a receiver reads (every frame type fits).
const MAX_FRAME: usize = 1024;

/// One channel in this process: a sender and a receiver connected to each other.
pub fn pair<T: Wire>(name: &'static str) -> Result<(UdsTx, UdsRx<T>)> {
    let (a, b) = UnixDatagram::pair().context("creating a datagram socket pair")?;
    let rx = UdsRx::new(b, PathBuf::from(name), false)?;
    Ok((UdsTx { sock: a, name }, rx))
}

/// Sending side of a channel (blocks while the receiver's queue is full).
pub struct UdsTx {
    sock: UnixDatagram,
    name: &'static str,
}

impl UdsTx {
    /// Connects to the receiver bound at `dir/name`, retrying until it has bound it.
    pub fn connect(
        dir: &Path,
        name: &'static str,
        timeout: Duration,
        shutdown: &Shutdown,
    ) -> Result<Self> {
        let path = dir.join(name);
        let sock = UnixDatagram::unbound().context("creating a datagram socket")?;
        let started = Instant::now();
        loop {
            match sock.connect(&path) {
                Ok(()) => return Ok(Self { sock, name }),
                Err(e)
                    if matches!(e.kind(), ErrorKind::NotFound | ErrorKind::ConnectionRefused) =>
                {
                    if shutdown.requested() {
                        bail!(
                            "termination requested while connecting to {}",
                            path.display()
                        );
                    }
                    if started.elapsed() > timeout {
                        bail!("{} was not bound within {timeout:?}", path.display());
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
                Err(e) => {
                    return Err(e).with_context(|| format!("connecting to {}", path.display()))
                }
            }
        }
    }
}

impl<T: Wire> FrameTx<T> for UdsTx {
    fn send(&self, frame: &T) -> Result<()> {
        let bytes = as_bytes(frame);
        let sent = self
            .sock
            .send(bytes)
            .with_context(|| format!("sending on {}", self.name))?;
        if sent != bytes.len() {
            bail!(
                "short datagram on {}: {sent} of {} bytes",
                self.name,
                bytes.len()
            );
        }
        Ok(())
    }
}

/// Receiving side of a channel; a frame taken to answer [`FrameRx::has_pending`] is kept for
/// the next [`FrameRx::try_recv`].
pub struct UdsRx<T> {
    sock: UnixDatagram,
    /// The bound path (removed on drop) or the channel's name (a pair).
    path: PathBuf,
    bound: bool,
    pending: Cell<Option<T>>,
}

impl<T: Wire> UdsRx<T> {
    fn new(sock: UnixDatagram, path: PathBuf, bound: bool) -> Result<Self> {
        sock.set_nonblocking(true)
            .with_context(|| format!("making {} non-blocking", path.display()))?;
        Ok(Self {
            sock,
            path,
            bound,
            pending: Cell::new(None),
        })
    }

    /// Binds `dir/name` (replacing a stale socket file there).
    pub fn bind(dir: &Path, name: &str) -> Result<Self> {
        let path = dir.join(name);
        if path.exists() {
            std::fs::remove_file(&path)
                .with_context(|| format!("removing the stale socket {}", path.display()))?;
        }
        let sock =
            UnixDatagram::bind(&path).with_context(|| format!("binding {}", path.display()))?;
        Self::new(sock, path, true)
    }

    /// One datagram from the socket if any is queued.
    fn read(&self) -> Result<Option<T>> {
        let mut buf = [0u8; MAX_FRAME];
        match self.sock.recv(&mut buf) {
            Ok(n) => from_bytes(&buf[..n]).map(Some).with_context(|| {
                format!(
                    "datagram of {n} bytes on {}, expected {}",
                    self.path.display(),
                    std::mem::size_of::<T>()
                )
            }),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::Interrupted) => {
                Ok(None)
            }
            Err(e) => Err(e).with_context(|| format!("receiving on {}", self.path.display())),
        }
    }
}

impl<T> Drop for UdsRx<T> {
    fn drop(&mut self) {
        if self.bound {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

impl<T: Wire> FrameRx<T> for UdsRx<T> {
    fn try_recv(&self) -> Result<Option<T>> {
        match self.pending.take() {
            Some(f) => Ok(Some(f)),
            None => self.read(),
        }
    }

    fn has_pending(&self) -> Result<bool> {
        if self.pending.get().is_none() {
            self.pending.set(self.read()?);
        }
        Ok(self.pending.get().is_some())
    }

    fn block(&self, slice: Duration) -> Result<bool> {
        if self.pending.get().is_some() {
            return Ok(true);
        }
        let timeout = Timespec::try_from(slice).context("a wait slice as a timespec")?;
        let mut fds = [PollFd::new(&self.sock, PollFlags::IN)];
        match poll(&mut fds, Some(&timeout)) {
            Ok(_) | Err(rustix::io::Errno::INTR) => Ok(true),
            Err(e) => Err(e).with_context(|| format!("waiting on {}", self.path.display())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_round_trip_through_their_bytes() {
        let mut f = SensorFrame {
            seq: 7,
            n: 2,
            flags: 1,
            ..Default::default()
        };
        f.x[1] = -0.25;
        f.stamps.controller_send = 99;
        let back: SensorFrame = from_bytes(as_bytes(&f)).expect("right length");
        assert_eq!(back, f);
        assert!(from_bytes::<SensorFrame>(&as_bytes(&f)[1..]).is_none());
    }

    #[test]
    fn a_pair_delivers_in_order_and_peeks_without_losing_a_frame() {
        let (tx, rx) = pair::<CommandFrame>("command").unwrap();
        assert!(!rx.has_pending().unwrap());
        assert_eq!(rx.try_recv().unwrap(), None);
        for seq in 0..3 {
            tx.send(&CommandFrame {
                seq,
                ..Default::default()
            })
            .unwrap();
        }
        assert!(rx.block(Duration::from_millis(10)).unwrap());
        assert!(rx.has_pending().unwrap());
        assert!(rx.has_pending().unwrap());
        let seqs: Vec<u64> = std::iter::from_fn(|| rx.try_recv().unwrap().map(|f| f.seq)).collect();
        assert_eq!(seqs, [0, 1, 2]);
    }
}
