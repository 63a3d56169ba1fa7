//! Compiles requested profiles in a thread of the attacker process, off the step path (a
//! large profile takes hundreds of milliseconds to check).

use std::sync::mpsc::{channel, Receiver, Sender, TryRecvError};
use std::thread::JoinHandle;

use anyhow::{Context, Result};
use cpsloop_attacker::{parse_profile, CompileContext, CompiledProfile};
use cpsloop_common::profile::AttackProfileSpec;

type Job = (String, CompileContext);
/// A compiled profile and the spec it was compiled from, or why it was refused.
pub type Outcome = Result<(CompiledProfile, AttackProfileSpec), String>;

/// The validation thread: one job at a time, in order.
pub struct Validator {
    jobs: Option<Sender<Job>>,
    results: Receiver<Outcome>,
    thread: Option<JoinHandle<()>>,
}

impl Validator {
    /// Starts the validation thread.
    pub fn spawn() -> Result<Self> {
        let (jobs, job_rx) = channel::<Job>();
        let (result_tx, results) = channel::<Outcome>();
        let thread = std::thread::Builder::new()
            .name("swap-validator".into())
            .spawn(move || {
                for (text, ctx) in job_rx {
                    let out = parse_profile(&text, "the requested profile")
                        .and_then(|spec| Ok((CompiledProfile::compile(&spec, &ctx)?, spec)))
                        .map_err(|e| e.to_string());
                    if result_tx.send(out).is_err() {
                        break;
                    }
                }
            })
            .context("starting the hot-swap validation thread")?;
        Ok(Self {
            jobs: Some(jobs),
            results,
            thread: Some(thread),
        })
    }

    /// Queues a profile's text for compilation for `ctx`.
    pub fn submit(&self, text: String, ctx: CompileContext) -> Result<()> {
        self.jobs
            .as_ref()
            .context("the hot-swap validation thread is gone")?
            .send((text, ctx))
            .ok()
            .context("the hot-swap validation thread is gone")
    }

    /// The next finished compilation, if one is ready (never blocks).
    pub fn try_result(&self) -> Option<Outcome> {
        match self.results.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                Some(Err("the hot-swap validation thread failed".into()))
            }
        }
    }
}

impl Drop for Validator {
    fn drop(&mut self) {
        // Closing the job channel ends the thread after its current job.
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compiles_off_the_callers_thread_and_reports_errors() {
        let v = Validator::spawn().expect("thread");
        let ctx = CompileContext {
            n: 2,
            dt: 0.001,
            horizon: 1.0,
            seed: 1,
        };
        v.submit("name = \"ok\"\n".into(), ctx).expect("submit");
        v.submit("name = \"b\"\n[[component]]\nkind = \"nope\"\n".into(), ctx)
            .expect("submit");
        let mut got = Vec::new();
        while got.len() < 2 {
            if let Some(r) = v.try_result() {
                got.push(r);
            }
            std::thread::yield_now();
        }
        assert_eq!(
            got[0].as_ref().map(|p| p.0.name.clone()),
            Ok("ok".to_string())
        );
        assert!(got[1].is_err());
    }
}
