//! Floods a running loop's hot-swap service with valid requests (the run's token, a built-in
//! profile) from several clients, to measure what a flood costs the loop
//! (`docs/measure-swap-flood.sh` compares the loop's p50 with and without it).
//!
//! ```sh
//! cargo run --release --example swap_flood -- LOOP_ID [CLIENTS] [SECONDS] [idle]
//! ```
//!
//! With `idle`, the clients wake up exactly as often but send nothing: the machine load of
//! the flood without the requests, to tell the two costs apart.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context, Result};
use cpsloop_common::frames::{ProfileRequest, ProfileResponse, SWAP_AT_NEXT};
use cpsloop_runtime::swap::client::load_token;
use iceoryx2::prelude::*;

/// One client: sends a request, waits for its answer (at most 1 s), and again, until `until`.
fn flood(loop_id: &str, token: [u8; 32], until: Instant, answered: &AtomicUsize) -> Result<()> {
    let text = cpsloop_attacker::builtin::builtin_toml("paper").context("built-in profile")?;
    let node = NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| anyhow!("node: {e:?}"))?;
    let name = ServiceName::new(&format!("cpsloop/{loop_id}/control/profile"))
        .map_err(|e| anyhow!("service name: {e:?}"))?;
    let service = loop {
        match node
            .service_builder(&name)
            .request_response::<ProfileRequest, ProfileResponse>()
            .open()
        {
            Ok(s) => break s,
            Err(_) if Instant::now() < until => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(anyhow!("no swap service: {e:?}")),
        }
    };
    let client = service
        .client_builder()
        .create()
        .map_err(|e| anyhow!("client: {e:?}"))?;
    while Instant::now() < until {
        let req = ProfileRequest::new(text, SWAP_AT_NEXT, 0, 0.0, token).context("request")?;
        let Ok(pending) = client.send_copy(req) else {
            break;
        };
        let sent = Instant::now();
        while Instant::now() < until && sent.elapsed() < Duration::from_secs(1) {
            if let Ok(Some(_)) = pending.receive() {
                answered.fetch_add(1, Ordering::Relaxed);
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }
    Ok(())
}

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let loop_id = args
        .next()
        .context("usage: swap_flood LOOP_ID [CLIENTS] [SECONDS]")?;
    let clients: usize = args
        .next()
        .map_or(Ok(4), |a| a.parse())
        .context("CLIENTS")?;
    let seconds: f64 = args
        .next()
        .map_or(Ok(10.0), |a| a.parse())
        .context("SECONDS")?;
    let started = Instant::now();
    let until = started + Duration::from_secs_f64(seconds);
    // The token file appears when the launcher starts.
    let token = loop {
        match load_token(&loop_id, None) {
            Ok(t) => break t,
            Err(_) if Instant::now() < until => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(e),
        }
    };
    let answered = Arc::new(AtomicUsize::new(0));
    let threads: Vec<_> = (0..clients)
        .map(|_| {
            let (id, answered, token) = (loop_id.clone(), answered.clone(), token.to_bytes());
            std::thread::spawn(move || flood(&id, token, until, &answered))
        })
        .collect();
    for t in threads {
        t.join().map_err(|_| anyhow!("a client panicked"))??;
    }
    println!(
        "{} answers to {clients} clients in {:.1} s",
        answered.load(Ordering::Relaxed),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
