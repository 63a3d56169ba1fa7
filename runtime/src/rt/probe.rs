//! The wake-up floor of this machine (`cpsloop rtcheck`), like `cyclictest`: threads at the
//! loop's policy and priority sleep to the absolute end of each period, as a role's step
//! thread does, and record how late they woke. A wake-up later than `period − work` is a
//! period the loop could not have met (its step path takes `work`).
//!
//! Only [`run`] sleeps; the options' checks ([`ProbeOpts::validate`]), the tally of
//! lateness ([`Tally`]) and the report ([`ProbeReport`]) are pure.

use std::sync::{mpsc, Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use super::deadline::{lateness, period_end};
use super::sched::{self, RtRequest, SchedError, Scheduling};
use super::sleep::{sleep_until, tight_timer_slack};
use crate::placement::{allowed_cpus, pin_this_thread};

mod report;
mod tally;

pub use report::{ProbeReport, Setup};
pub use tally::Tally;

/// The step path of the loop a wake-up must leave room for, when none is given.
pub const DEFAULT_WORK: Duration = Duration::from_micros(100);
/// The highest `--rate` (a 10 µs period: below it the probe measures its own overhead).
pub const MAX_RATE_HZ: f64 = 100_000.0;
/// The longest `--seconds` (a day).
pub const MAX_SECONDS: f64 = 86_400.0;
/// The most probe threads.
pub const MAX_THREADS: usize = 1024;

/// What to probe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeOpts {
    /// Wake-ups per second of each thread (the loop's step rate).
    pub rate_hz: f64,
    /// How long to probe.
    pub seconds: f64,
    /// The policy and priority of the probe threads (the loop's `--rt-priority`).
    pub rt: RtRequest,
    /// How many probe threads (None: one per CPU this thread may use, each pinned to it).
    pub threads: Option<usize>,
    /// The loop's step path: a wake-up later than `period − work` is a missed period.
    pub work: Duration,
}

impl Default for ProbeOpts {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            seconds: 10.0,
            rt: RtRequest::Auto,
            threads: None,
            work: DEFAULT_WORK,
        }
    }
}

/// Options the probe cannot run with, or a probe thread that could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ProbeError {
    /// A `--rate` that is not a finite number of Hz above 0 and at most [`MAX_RATE_HZ`].
    #[error("--rate {0}: allowed a finite number of Hz above 0 and at most {MAX_RATE_HZ}")]
    Rate(f64),
    /// A `--seconds` that is not a finite duration above 0 and at most [`MAX_SECONDS`].
    #[error("--seconds {0}: allowed a finite number above 0 and at most {MAX_SECONDS}")]
    Seconds(f64),
    /// A `--threads` outside 1 to [`MAX_THREADS`].
    #[error("--threads {0}: allowed 1 to {MAX_THREADS} (default: one per CPU)")]
    Threads(usize),
    /// A duration shorter than one period.
    #[error(
        "--seconds {seconds} at --rate {rate_hz}: not one whole period; allowed a duration of \
         at least one period (1/rate)"
    )]
    NoPeriod {
        /// The `--seconds` given.
        seconds: f64,
        /// The `--rate` given.
        rate_hz: f64,
    },
    /// The policy or priority could not be applied to a probe thread.
    #[error(transparent)]
    Sched(#[from] SchedError),
    /// The CPUs this process may use could not be read.
    #[error("reading the CPUs this process may use")]
    Cpus(#[source] std::io::Error),
    /// A probe thread could not be pinned to its CPU.
    #[error("pinning a probe thread to CPU {cpu}")]
    Pin {
        /// The CPU.
        cpu: usize,
        /// The kernel's reason.
        #[source]
        source: std::io::Error,
    },
    /// A probe thread could not be started.
    #[error("starting a probe thread")]
    Spawn(#[source] std::io::Error),
    /// A probe thread panicked.
    #[error("a probe thread panicked")]
    Panicked,
}

impl ProbeOpts {
    /// The period and the number of periods each thread sleeps, or what is wrong.
    pub fn validate(&self) -> Result<(Duration, u64), ProbeError> {
        let rate_ok = self.rate_hz.is_finite() && self.rate_hz > 0.0;
        if !rate_ok || self.rate_hz > MAX_RATE_HZ {
            return Err(ProbeError::Rate(self.rate_hz));
        }
        let seconds_ok = self.seconds.is_finite() && self.seconds > 0.0;
        if !seconds_ok || self.seconds > MAX_SECONDS {
            return Err(ProbeError::Seconds(self.seconds));
        }
        if let Some(n) = self.threads.filter(|n| !(1..=MAX_THREADS).contains(n)) {
            return Err(ProbeError::Threads(n));
        }
        // Both bounded above: at most 8.64e9 periods, and a period of at least 10 µs.
        let periods = (self.rate_hz * self.seconds).round() as u64;
        if periods == 0 {
            return Err(ProbeError::NoPeriod {
                seconds: self.seconds,
                rate_hz: self.rate_hz,
            });
        }
        let period = Duration::from_nanos((1e9 / self.rate_hz).round() as u64);
        Ok((period, periods))
    }
}

/// A gate the probe threads wait at once set up: opened (measure) or shut (an error).
#[derive(Default)]
struct Gate {
    open: Mutex<Option<bool>>,
    changed: Condvar,
}

impl Gate {
    fn set(&self, go: bool) {
        let mut open = self.open.lock().unwrap_or_else(|p| p.into_inner());
        *open = Some(go);
        self.changed.notify_all();
    }

    fn wait(&self) -> bool {
        let mut open = self.open.lock().unwrap_or_else(|p| p.into_inner());
        loop {
            match *open {
                Some(go) => return go,
                None => open = self.changed.wait(open).unwrap_or_else(|p| p.into_inner()),
            }
        }
    }
}

/// Pins the calling probe thread (if `cpu`), applies the policy and a tight timer slack.
fn set_up(cpu: Option<usize>, rt: RtRequest) -> Result<(Scheduling, Option<String>), ProbeError> {
    if let Some(cpu) = cpu {
        pin_this_thread(cpu).map_err(|source| ProbeError::Pin { cpu, source })?;
    }
    let got = sched::apply(rt)?;
    tight_timer_slack();
    Ok(got)
}

/// Sleeps to the end of each of `periods` periods and records how late it woke.
fn measure(period: Duration, periods: u64, work: Duration) -> Tally {
    let mut tally = Tally::default();
    let start = Instant::now();
    for k in 0..periods {
        let deadline = period_end(start, period, k);
        // A signal ends a sleep early: sleep again until the deadline has passed.
        let woke = loop {
            sleep_until(deadline);
            let now = Instant::now();
            if now >= deadline {
                break now;
            }
        };
        tally.record(lateness(deadline, woke), work, period);
    }
    tally
}

/// Runs the probe: sets up every thread first, then lets them measure together.
pub fn run(opts: &ProbeOpts) -> Result<ProbeReport, ProbeError> {
    let (period, periods) = opts.validate()?;
    let cpus: Vec<Option<usize>> = match opts.threads {
        Some(n) => vec![None; n],
        None => allowed_cpus()
            .map_err(ProbeError::Cpus)?
            .into_iter()
            .map(Some)
            .collect(),
    };
    let gate = Arc::new(Gate::default());
    let (ready_tx, ready) = mpsc::channel();
    let mut threads = Vec::with_capacity(cpus.len());
    let mut failure = None;
    for (index, &cpu) in cpus.iter().enumerate() {
        let (gate, ready_tx, rt, work) = (gate.clone(), ready_tx.clone(), opts.rt, opts.work);
        let spawned = std::thread::Builder::new()
            .name(format!("rt-probe-{index}"))
            .spawn(move || {
                let setup = set_up(cpu, rt);
                let ok = setup.is_ok();
                let _ = ready_tx.send(setup);
                (ok && gate.wait()).then(|| measure(period, periods, work))
            });
        match spawned {
            Ok(t) => threads.push(t),
            Err(e) => {
                failure = Some(ProbeError::Spawn(e));
                break;
            }
        }
    }
    drop(ready_tx);
    let mut got: Vec<Scheduling> = Vec::new();
    let mut warning = None;
    for _ in 0..threads.len() {
        match ready.recv() {
            Ok(Ok((s, w))) => {
                if !got.contains(&s) {
                    got.push(s);
                }
                warning = warning.or(w);
            }
            Ok(Err(e)) => failure = failure.or(Some(e)),
            Err(_) => failure = failure.or(Some(ProbeError::Panicked)),
        }
    }
    gate.set(failure.is_none());
    let mut panicked = false;
    let mut tally = Tally::default();
    for t in threads {
        match t.join() {
            Ok(Some(t)) => tally.merge(&t),
            Ok(None) => {}
            Err(_) => panicked = true,
        }
    }
    if let Some(e) = failure {
        return Err(e);
    }
    if panicked {
        return Err(ProbeError::Panicked);
    }
    let scheduling: Vec<String> = got.iter().map(Scheduling::to_string).collect();
    let setup = Setup {
        threads: cpus.len(),
        pinned: opts.threads.is_none(),
        scheduling: scheduling.join(","),
        warning,
    };
    Ok(ProbeReport::new(opts, setup, &tally))
}

#[cfg(test)]
mod tests {
    use super::*;

    const US: Duration = Duration::from_micros(1);

    fn opts(rate_hz: f64, seconds: f64) -> ProbeOpts {
        ProbeOpts {
            rate_hz,
            seconds,
            rt: RtRequest::Priority(0),
            threads: Some(1),
            work: DEFAULT_WORK,
        }
    }

    #[test]
    fn a_short_probe_records_every_period() {
        let report = run(&opts(1000.0, 0.05)).expect("a probe at SCHED_OTHER");
        assert_eq!(report.periods, 50);
        assert_eq!(report.threads, 1);
        assert_eq!(report.scheduling, "other");
        assert_eq!(report.buckets.len(), 10);
        assert_eq!(report.buckets.iter().map(|(_, n)| n).sum::<u64>(), 50);
        assert!(report.over_budget <= report.periods);
        assert!(report.p50_ns <= report.p90_ns && report.p90_ns <= report.p99_ns);
        assert!(report.p99_ns <= report.p999_ns);
        let text = report.human();
        assert!(text.contains("periods 50"), "{text}");
        assert!(text.contains("<10us") && text.contains(">=5ms"), "{text}");
        let json = serde_json::to_string(&report).expect("json");
        assert!(json.contains("\"p999_ns\""), "{json}");
    }

    #[test]
    fn buckets_and_the_budget_are_counted_exactly() {
        let p = 1000 * US;
        let mut t = Tally::default();
        for late in [0, 9, 10, 99, 100, 899, 901, 4999, 5000, 70_000] {
            t.record(late * US, 100 * US, p);
        }
        let setup = Setup {
            threads: 1,
            pinned: false,
            scheduling: "other".into(),
            warning: None,
        };
        let mut merged = Tally::default();
        merged.merge(&t);
        let r = ProbeReport::new(&opts(1000.0, 0.01), setup, &merged);
        let counts: Vec<u64> = r.buckets.iter().map(|(_, n)| *n).collect();
        assert_eq!(counts, [2, 1, 0, 1, 1, 0, 2, 0, 1, 2]);
        assert_eq!(r.buckets[9].0, ">=5ms");
        // 901 µs + 100 µs of work is past a 1 ms period, and so is everything later.
        assert_eq!(r.over_budget, 4);
        assert_eq!(r.max_ns, 70_000_000);
        // The 5th of 10 wake-ups, within the histogram's 3 significant figures.
        assert!(r.p50_ns.abs_diff(100_000) <= 100, "{}", r.p50_ns);
        assert!(r.p999_ns.abs_diff(70_000_000) <= 70_000, "{}", r.p999_ns);
        assert!((r.mean_ns - 8_201_700.0).abs() < 1e-6, "{}", r.mean_ns);
        assert_eq!(r.periods, 10);
    }

    #[test]
    fn bad_options_name_the_option_and_what_is_allowed() {
        let cases = [
            (opts(0.0, 1.0), "--rate 0"),
            (opts(f64::NAN, 1.0), "--rate NaN"),
            (opts(200_000.0, 1.0), "at most 100000"),
            (opts(1000.0, -1.0), "--seconds -1"),
            (opts(1000.0, f64::INFINITY), "--seconds inf"),
            (opts(1000.0, 100_000.0), "at most 86400"),
            (opts(1.0, 0.1), "not one whole period"),
            (
                ProbeOpts {
                    threads: Some(0),
                    ..opts(1000.0, 1.0)
                },
                "--threads 0: allowed 1 to",
            ),
        ];
        for (o, want) in cases {
            let e = o.validate().expect_err(want).to_string();
            assert!(e.contains(want), "{want}: {e}");
        }
        assert_eq!(
            opts(1000.0, 0.05).validate().expect("valid"),
            (1000 * US, 50)
        );
    }
}
