//! The live view under connections that trickle their WebSocket handshake: they hold no
//! client slot and no thread (each handshake has a deadline for the whole of it), so an
//! honest client is still served and the run ends at once after its last step.

use std::io::Write;
use std::net::{SocketAddr, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::foxglove::client::{connect, live_run, read_until_closed, subscribe};

/// The start of a Foxglove client's handshake request, sent one byte at a time.
const REQUEST: &[u8] = b"GET / HTTP/1.1\r\nHost: localhost\r\nUpgrade: websocket\r\n\
Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\
Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";

/// A connection that sends its handshake one byte every `every`, and connects again when
/// the server closes it, until `stop`.
fn trickler(addr: SocketAddr, every: Duration, stop: Arc<AtomicBool>) -> JoinHandle<u64> {
    std::thread::spawn(move || {
        let mut connections = 0;
        while !stop.load(Ordering::Relaxed) {
            let Ok(mut s) = TcpStream::connect(addr) else {
                std::thread::sleep(every);
                continue;
            };
            connections += 1;
            for b in REQUEST {
                if stop.load(Ordering::Relaxed) || s.write_all(&[*b]).is_err() {
                    break;
                }
                std::thread::sleep(every);
            }
        }
        connections
    })
}

#[test]
fn trickling_handshakes_neither_keep_an_honest_client_out_nor_hold_the_run() {
    let _machine = crate::support::sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    // It waits for a subscriber before its first step.
    let run = live_run("fox-trickle", &out, "3000", &[]);
    let stop = Arc::new(AtomicBool::new(false));
    let tricklers: Vec<_> = (0..40)
        .map(|_| trickler(run.addr, Duration::from_millis(200), Arc::clone(&stop)))
        .collect();
    // Every trickler is connected and mid-handshake before the honest client comes.
    std::thread::sleep(Duration::from_millis(500));
    let (mut ws, channels) = connect(run.addr);
    let subs = subscribe(&mut ws, &channels, &["/telemetry/plant"]);
    let got = read_until_closed(&mut ws, &subs);
    let closed = Instant::now();
    let stdout = run.finish();
    let took = closed.elapsed();
    stop.store(true, Ordering::Relaxed);
    let connections: u64 = tricklers.into_iter().map(|t| t.join().unwrap()).sum();
    println!("trickling: the run exited {took:?} after the live view closed; {connections} trickling connections");
    assert!(!got.is_empty(), "the honest client got the loop's frames");
    assert!(stdout.contains("foxglove: 1 clients"), "{stdout}");
    // Generous: only a run held by the trickling connections misses it.
    assert!(
        took < Duration::from_secs(5),
        "the run exited {took:?} after its last step"
    );
}
