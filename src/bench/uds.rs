//! The same bare 4-hop loop over Unix domain datagram sockets (the baseline a zero-copy
//! transport has to beat): each receiver binds one socket per channel, each sender connects to
//! it; every frame is copied into the kernel and out again.
//!
//! Waiting mirrors `crate::ipc::wait`: `event` blocks in `recv` (≤ 50 ms at a time, then checks
//! the timeout and shutdown), `spin` polls a non-blocking socket, `hybrid` polls with
//! `yield_now` and then with 50 µs sleeps.

use std::io::ErrorKind;
use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};

use super::hops::{self, FrameRx, FrameTx, PlantOutcome};
use super::Role;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::{WaitError, WaitStrategy, Waiter};

/// Frames that travel as their raw bytes.
///
/// # Safety
/// Implementors are `#[repr(C)]` plain data without padding (checked below) whose fields are
/// integers and floats, so every byte pattern of the right length is a valid value.
unsafe trait Wire: Copy {}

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

/// The socket path of a channel in the loop's socket folder.
fn socket(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}

/// Sending side: an unbound socket connected to the receiver's path.
struct UdsTx {
    sock: UnixDatagram,
    name: &'static str,
}

impl UdsTx {
    /// Connects to `dir/name`, retrying until the receiver has bound it.
    fn connect(
        dir: &Path,
        name: &'static str,
        timeout: Duration,
        shutdown: &Shutdown,
    ) -> Result<Self> {
        let path = socket(dir, name);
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

/// Receiving side: a socket bound at `dir/name` (removed again on drop).
struct UdsRx {
    sock: UnixDatagram,
    path: PathBuf,
    waiter: Waiter,
    timeout: Duration,
}

const EVENT_SLICE: Duration = Duration::from_millis(50);

impl UdsRx {
    fn bind(dir: &Path, name: &str, waiter: &Waiter, timeout: Duration) -> Result<Self> {
        let path = socket(dir, name);
        if path.exists() {
            std::fs::remove_file(&path)
                .with_context(|| format!("removing the stale socket {}", path.display()))?;
        }
        let sock =
            UnixDatagram::bind(&path).with_context(|| format!("binding {}", path.display()))?;
        if waiter.strategy == WaitStrategy::Event {
            sock.set_read_timeout(Some(EVENT_SLICE))?;
        } else {
            sock.set_nonblocking(true)?;
        }
        Ok(Self {
            sock,
            path,
            waiter: waiter.clone(),
            timeout,
        })
    }

    /// One datagram if any (Ok(None) when the socket would block or timed out).
    fn try_recv<T: Wire>(&self, buf: &mut [u8]) -> Result<Option<T>, WaitError> {
        match self.sock.recv(buf) {
            Ok(n) => from_bytes(&buf[..n]).map(Some).ok_or_else(|| {
                WaitError::Transport(anyhow!(
                    "datagram of {n} bytes on {}, expected {}",
                    self.path.display(),
                    std::mem::size_of::<T>()
                ))
            }),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                ) =>
            {
                Ok(None)
            }
            Err(e) => Err(WaitError::Transport(
                anyhow::Error::new(e).context(format!("receiving on {}", self.path.display())),
            )),
        }
    }
}

impl Drop for UdsRx {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

impl<T: Wire> FrameRx<T> for UdsRx {
    fn recv(&self, what: &'static str) -> Result<T, WaitError> {
        let mut buf = [0u8; 256];
        let started = Instant::now();
        let check = || -> Result<(), WaitError> {
            if self.waiter.shutdown.requested() {
                return Err(WaitError::Shutdown);
            }
            if started.elapsed() > self.timeout {
                return Err(WaitError::Timeout {
                    what,
                    after: self.timeout,
                });
            }
            Ok(())
        };
        let mut polls: u32 = 0;
        loop {
            if let Some(f) = self.try_recv(&mut buf)? {
                return Ok(f);
            }
            match self.waiter.strategy {
                // The blocking recv itself waited up to EVENT_SLICE.
                WaitStrategy::Event => check()?,
                WaitStrategy::Spin => {
                    std::hint::spin_loop();
                    polls = polls.wrapping_add(1);
                    if polls % 4096 == 0 {
                        check()?;
                    }
                }
                WaitStrategy::Hybrid => {
                    let yields = self.waiter.yields;
                    if polls < yields {
                        std::thread::yield_now();
                    } else {
                        std::thread::sleep(Duration::from_micros(50));
                    }
                    polls = polls.saturating_add(1);
                    if polls % 256 == 0 || polls > yields {
                        check()?;
                    }
                }
            }
        }
    }
}

/// One floor role process over Unix datagram sockets in `dir`.
pub fn run_role(
    role: Role,
    dir: &Path,
    wait: WaitStrategy,
    steps: u64,
    timeout: Duration,
    shutdown: Shutdown,
) -> Result<Option<PlantOutcome>> {
    let waiter = Waiter::new(wait, shutdown.clone());
    let sd = &shutdown;
    match role {
        Role::Plant => {
            let rx = UdsRx::bind(dir, "actuator", &waiter, timeout)?;
            let tx = UdsTx::connect(dir, "sensor-true", timeout, sd)?;
            hops::plant(&tx, &rx, steps).map(Some)
        }
        Role::Attacker => {
            let rx_true = UdsRx::bind(dir, "sensor-true", &waiter, timeout)?;
            let rx_cmd = UdsRx::bind(dir, "command", &waiter, timeout)?;
            let tx_att = UdsTx::connect(dir, "sensor-attacked", timeout, sd)?;
            let tx_act = UdsTx::connect(dir, "actuator", timeout, sd)?;
            hops::attacker(&rx_true, &tx_att, &rx_cmd, &tx_act)?;
            Ok(None)
        }
        Role::Controller => {
            let rx = UdsRx::bind(dir, "sensor-attacked", &waiter, timeout)?;
            let tx = UdsTx::connect(dir, "command", timeout, sd)?;
            hops::controller(&rx, &tx)?;
            Ok(None)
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
    fn the_floor_loop_runs_over_sockets_in_threads() {
        let dir = tempfile::tempdir().expect("temp dir");
        let steps = 200;
        for wait in [WaitStrategy::Event, WaitStrategy::Hybrid] {
            let d = dir.path().to_path_buf();
            let t = Duration::from_secs(10);
            let spawn = |role: Role| {
                let d = d.clone();
                std::thread::spawn(move || run_role(role, &d, wait, steps, t, Shutdown::never()))
            };
            let c = spawn(Role::Controller);
            let a = spawn(Role::Attacker);
            let p = spawn(Role::Plant);
            let out = p
                .join()
                .expect("plant thread")
                .expect("plant")
                .expect("plant outcome");
            assert!(a
                .join()
                .expect("attacker thread")
                .expect("attacker")
                .is_none());
            assert!(c
                .join()
                .expect("controller thread")
                .expect("controller")
                .is_none());
            assert_eq!(out.latency.count, steps);
            assert_eq!(out.hops.attacker_to_plant.count, steps);
        }
    }
}
