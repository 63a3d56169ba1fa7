//! The compiled components of a profile and what each does at one step. Components with a
//! memory (replay, delay) or a random stream (random scale, DoS) own fixed-size state that
//! was allocated when the profile was compiled.

use cpsloop_common::expr::Expr;
use cpsloop_common::profile::{DelayChannel, Window};
use cpsloop_common::rng::SplitMix64;
use cpsloop_common::MAX_ORDER;

use crate::profile::X_SLOT;
use crate::ring::{FrameLog, FrameRing};
use crate::CommandOut;

/// What a custom component sees of one step.
#[derive(Debug, Clone, Copy)]
pub struct StepView<'a> {
    /// The step k.
    pub step: u64,
    /// t_k = k · dt.
    pub t: f64,
    /// The true state x (n entries) the plant sent at this step.
    pub x: &'a [f64],
}

/// An attack component written in Rust, placed in a profile next to the built-in ones
/// ([`crate::CompiledProfile::push_custom`]). It runs after the profile's built-in components,
/// in the order pushed, on both channels; the defaults leave a channel alone. Like the
/// built-ins it must not allocate per step and must be deterministic (draw randomness from a
/// seeded generator of its own), or lockstep runs stop being reproducible. It is not checked
/// against Assumption 1.
pub trait CustomComponent: std::fmt::Debug + Send + Sync {
    /// The sensor channel: transforms `out` (x̌ so far, n entries).
    fn on_sensor(&mut self, step: &StepView<'_>, out: &mut [f64]) {
        let _ = (step, out);
    }

    /// The command channel: transforms what is carried on to the plant (the command v so
    /// far, the injection ϱ_u, whether the frame is dropped). May be called more than once
    /// per step in realtime mode.
    fn on_command(&mut self, step: &StepView<'_>, out: &mut CommandOut) {
        let _ = (step, out);
    }

    /// A copy of this component in its current state (profiles are cloned before a run).
    fn clone_box(&self) -> Box<dyn CustomComponent>;
}

impl Clone for Box<dyn CustomComponent> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// The step a value table describes.
fn view(n: usize, t: f64, values: &[f64]) -> StepView<'_> {
    StepView {
        step: values[1] as u64,
        t,
        x: &values[X_SLOT..X_SLOT + n],
    }
}

fn active(window: &Option<Window>, t: f64) -> bool {
    window.is_none_or(|w| w.contains(t))
}

/// One compiled component.
#[derive(Debug, Clone)]
pub enum Component {
    /// x̌_i = (1 + a_i) x_i (Assumption 1).
    SensorScale {
        /// a_i(t, x), one compiled expression per state.
        a: Vec<Expr>,
        /// Where the component acts (None: the whole run).
        window: Option<Window>,
    },
    /// x̌_i += b_i.
    SensorBias {
        /// b_i(t, x), one compiled expression per state.
        b: Vec<Expr>,
        /// Where the component acts (None: the whole run).
        window: Option<Window>,
    },
    /// x̌_i = (1 + a_i) x_i, a_i uniform in [lo, hi] drawn every `hold` steps.
    RandomScale {
        /// Lower end of the uniform draw of a_i.
        lo: f64,
        /// Upper end of the uniform draw of a_i.
        hi: f64,
        /// Steps each draw is held.
        hold: u64,
        /// Where the component acts (None: the whole run).
        window: Option<Window>,
        /// The component's seeded random stream.
        rng: SplitMix64,
        /// The a_i of the current draw.
        a: [f64; MAX_ORDER],
        /// Steps since the last draw (None: nothing drawn yet).
        age: Option<u64>,
    },
    /// Records during `record`, replays cyclically during `play`.
    Replay {
        /// When the frames are recorded.
        record: Window,
        /// When the recorded frames are sent instead of the live ones.
        play: Window,
        /// The recorded frames.
        log: FrameLog,
        /// Frames played so far.
        played: usize,
    },
    /// Holds frames back by `steps`.
    Delay {
        /// Sample steps the frames are held back.
        steps: usize,
        /// The channel delayed.
        channel: DelayChannel,
        /// Where the component acts (None: the whole run).
        window: Option<Window>,
        /// The frames held back.
        ring: FrameRing,
        /// Step of the newest command in `ring` (command delays may see a step twice).
        newest_step: Option<u64>,
    },
    /// Drops command frames with `probability` inside the window.
    Dos {
        /// Probability that a command frame is dropped.
        probability: f64,
        /// Where the component acts (None: the whole run).
        window: Option<Window>,
        /// The component's seeded random stream.
        rng: SplitMix64,
        /// Whether the current step's command frame is dropped (drawn once per step).
        drop_now: bool,
    },
    /// ϱ_u += rho.
    ActuatorInject {
        /// ϱ_u as a compiled expression of t, step, x1..xn and v.
        rho: Box<Expr>,
        /// Where the component acts (None: the whole run).
        window: Option<Window>,
    },
    /// A component written in Rust ([`CustomComponent`]).
    Custom(Box<dyn CustomComponent>),
}

impl Component {
    /// Start of step `step` at time t: draws this step's random numbers (exactly once per step).
    pub fn begin_step(&mut self, n: usize, t: f64) {
        match self {
            Self::RandomScale {
                lo,
                hi,
                hold,
                rng,
                a,
                age,
                ..
            } => {
                let due = age.is_none_or(|g| g + 1 >= *hold);
                if due {
                    for ai in a[..n].iter_mut() {
                        *ai = rng.uniform(*lo, *hi);
                    }
                    *age = Some(0);
                } else {
                    *age = age.map(|g| g + 1);
                }
            }
            Self::Dos {
                probability,
                window,
                rng,
                drop_now,
            } => {
                *drop_now =
                    active(window, t) && (*probability >= 1.0 || rng.next_f64() < *probability);
            }
            _ => {}
        }
    }

    /// The sensor channel: transforms `out` (x̌ so far) given the value table of this step.
    pub fn on_sensor(&mut self, n: usize, t: f64, values: &[f64], out: &mut [f64; MAX_ORDER]) {
        match self {
            Self::SensorScale { a, window } if active(window, t) => {
                for (o, e) in out.iter_mut().zip(a.iter()) {
                    *o *= 1.0 + e.eval(values);
                }
            }
            Self::SensorBias { b, window } if active(window, t) => {
                for (o, e) in out.iter_mut().zip(b.iter()) {
                    *o += e.eval(values);
                }
            }
            Self::RandomScale { window, a, .. } if active(window, t) => {
                for (o, ai) in out[..n].iter_mut().zip(a.iter()) {
                    *o *= 1.0 + ai;
                }
            }
            Self::Replay {
                record,
                play,
                log,
                played,
            } => {
                if record.contains(t) {
                    log.append(&out[..n]);
                }
                if play.contains(t) {
                    if let Some(f) = log.cyclic(*played) {
                        out[..n].copy_from_slice(f);
                        *played += 1;
                    }
                }
            }
            Self::Delay {
                steps,
                channel: DelayChannel::Sensor,
                window,
                ring,
                ..
            } => {
                ring.push(&out[..n]);
                if active(window, t) {
                    if let Some(f) = ring.back(*steps) {
                        out[..n].copy_from_slice(f);
                    }
                }
            }
            Self::Custom(c) => c.on_sensor(&view(n, t, values), &mut out[..n]),
            _ => {}
        }
    }

    /// The command channel at step `step`: transforms what is carried on (the forwarded
    /// command, ϱ_u, whether the frame is dropped). `values` holds v as sent by the
    /// controller; n is the plant's order.
    pub fn on_command(
        &mut self,
        n: usize,
        step: u64,
        t: f64,
        values: &[f64],
        out: &mut CommandOut,
    ) {
        match self {
            Self::ActuatorInject { rho: e, window } if active(window, t) => {
                out.rho_u += e.eval(values);
            }
            Self::Dos { drop_now, .. } => out.dropped |= *drop_now,
            Self::Delay {
                steps,
                channel: DelayChannel::Command,
                window,
                ring,
                newest_step,
            } => {
                if *newest_step == Some(step) {
                    ring.replace_newest(&[out.v]);
                } else {
                    ring.push(&[out.v]);
                    *newest_step = Some(step);
                }
                if active(window, t) {
                    if let Some(f) = ring.back(*steps) {
                        out.v = f[0];
                    }
                }
            }
            Self::Custom(c) => c.on_command(&view(n, t, values), out),
            _ => {}
        }
    }
}
