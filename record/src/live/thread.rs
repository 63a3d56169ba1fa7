//! A recorder on a thread of a role process (`cpsloop-plant --record FILE.mcap`): it lowers
//! its own priority (nice 10, this thread only), attaches to the role's loop as a `recorder`
//! node with the role's run token before the role joins the loop, and records until the loop
//! ends or the role does.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::sync_channel;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::token::RunToken;
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::Mode;

use super::attach::{attach, TokenSource};
use super::session::{record, Recorded, StopWhen};

/// Nice value of the recorder thread (the role's own threads keep theirs).
pub const RECORDER_NICE: i32 = cpsloop_runtime::priority::DEFAULT_RECORDER_NICE;

/// What a role's recorder thread records.
pub struct RoleRecording {
    /// The loop to record.
    pub loop_id: String,
    /// The role process's run token (None: started by hand).
    pub token: Option<RunToken>,
    /// The scenario options the role was started with (the recording's metadata).
    pub scenario: ScenarioOpts,
    /// Lockstep or realtime.
    pub mode: Mode,
    /// The MCAP file to write.
    pub out: PathBuf,
}

/// The running recorder thread of a role process.
pub struct RecorderThread {
    role_ended: Arc<AtomicBool>,
    handle: JoinHandle<Result<Recorded>>,
}

/// Starts the recorder thread; returns once it is attached to the loop (so it sees step 0).
pub fn spawn(r: RoleRecording) -> Result<RecorderThread> {
    let role_ended = Arc::new(AtomicBool::new(false));
    let flag = role_ended.clone();
    let (ready_tx, ready_rx) = sync_channel::<Result<(), String>>(1);
    let handle = std::thread::Builder::new()
        .name("recorder".into())
        .spawn(move || {
            cpsloop_runtime::priority::lower_this_thread(RECORDER_NICE, "recorder");
            let never = Shutdown::never();
            let attached = attach(
                &r.loop_id,
                TokenSource::Given(r.token),
                Duration::ZERO,
                &never,
            )
            .and_then(|att| r.scenario.load().map(|l| (att, l)));
            let (att, loaded) = match attached {
                Ok(a) => {
                    let _ = ready_tx.send(Ok(()));
                    a
                }
                Err(e) => {
                    let _ = ready_tx.send(Err(format!("{e:#}")));
                    return Err(e);
                }
            };
            let when = StopWhen {
                shutdown: never,
                duration: None,
                role_ended: Some(flag),
            };
            record(&att, &loaded, r.mode, r.out, &when, None)
        })
        .context("starting the recorder thread")?;
    match ready_rx.recv() {
        Ok(Ok(())) => Ok(RecorderThread { role_ended, handle }),
        Ok(Err(e)) => Err(anyhow!("--record: {e}")),
        Err(_) => Err(anyhow!(
            "--record: the recorder thread ended before it attached"
        )),
    }
}

impl RecorderThread {
    /// Tells the recorder the role ended, and waits for the recording to be finished.
    pub fn finish(self) -> Result<Recorded> {
        self.role_ended.store(true, Ordering::Release);
        self.handle
            .join()
            .map_err(|_| anyhow!("the recorder thread panicked"))?
    }
}
