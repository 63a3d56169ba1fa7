//! The controller role of cpsloop: the paper's event-triggered adaptive finite-time resilient
//! controller (section III, [`resilient`]; its parts switchable for ablation, [`mechanisms`]),
//! the sign-keeping extension beyond the paper ([`signed`]) or the non-resilient baseline
//! ([`baseline`]), followed by an event trigger ([`event_trigger`]).
//!
//! [`Controller::step`] takes the attacked state x̌ of one sample, computes ν (77), lets the
//! trigger decide whether to transmit, and returns the [`ControllerRecord`] of the sample
//! (signals before the states are advanced), then advances every internal state by one explicit
//! Euler step of dt. A step that fails (non-finite input, or a non-finite ν or new state)
//! returns an error and changes nothing. No allocation, I/O or clock per step.
#![warn(missing_docs)]

pub mod adaptive;
pub mod baseline;
pub mod command_filter;
pub mod compensating;
pub mod error;
pub mod event_trigger;
pub mod fuzzy;
pub mod mechanisms;
pub mod nussbaum;
pub mod observer;
pub mod odd_power;
pub mod params;
pub mod resilient;
pub mod signed;

use cpsloop_common::preset::ControllerParams;
use cpsloop_common::scenario::{ControllerKind, EtmKind};
use cpsloop_common::telemetry::ControllerRecord;

pub use error::ControllerError;

use baseline::BaselineScheme;
use event_trigger::EventTrigger;
use fuzzy::FuzzyBasis;
use params::Gains;
use resilient::ResilientScheme;
use signed::StepNLaw;

/// One evaluated sample of a scheme: its record (without step/v/event), ν, and the states it
/// would have after the Euler step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation<S> {
    /// The sample's record, without step, v and event (the trigger fills those in).
    pub(crate) record: ControllerRecord,
    /// ν, the control law (77) (the baseline's α_n).
    pub(crate) nu: f64,
    /// The states after one Euler step of dt.
    pub(crate) next: S,
}

#[derive(Debug, Clone, PartialEq)]
enum Scheme {
    Resilient(ResilientScheme),
    Baseline(BaselineScheme),
}

/// The controller: a scheme (resilient or baseline) glued to an event trigger.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    n: usize,
    scheme: Scheme,
    trigger: EventTrigger,
}

impl Controller {
    /// A controller for a plant of order n (2..=MAX_ORDER) sampled every dt seconds (internal
    /// states integrated by explicit Euler at dt). Checks the parameter lengths for n.
    pub fn new(
        params: &ControllerParams,
        kind: ControllerKind,
        etm: EtmKind,
        n: usize,
        dt: f64,
    ) -> Result<Self, ControllerError> {
        let gains = Gains::new(params, n, dt)?;
        let fuzzy = FuzzyBasis::new(&params.fuzzy)?;
        let scheme = match kind {
            ControllerKind::Paper => Scheme::Resilient(ResilientScheme::new(gains, fuzzy)),
            ControllerKind::Signed => {
                Scheme::Resilient(ResilientScheme::with_law(gains, fuzzy, StepNLaw::Signed))
            }
            ControllerKind::Baseline | ControllerKind::BaselineTuned => {
                Scheme::Baseline(BaselineScheme::new(gains, fuzzy))
            }
        };
        Ok(Self {
            n,
            scheme,
            trigger: EventTrigger::new(mechanisms::strategy(&params.mechanisms, etm), &params.etm),
        })
    }

    /// One sample: x̌ (attacked state, len n) at step k. Computes ν (77) with the (74) regime of
    /// the command in force, lets the event trigger decide, returns the record of this sample
    /// (internal signals before the update; `v` is the command in force after the trigger,
    /// `event` = 1 if it transmitted), then advances all internal states by one Euler step.
    /// On any error nothing changes.
    pub fn step(
        &mut self,
        step: u64,
        x_attacked: &[f64],
    ) -> Result<ControllerRecord, ControllerError> {
        if x_attacked.len() != self.n {
            return Err(ControllerError::InputLength {
                step,
                len: x_attacked.len(),
                expected: self.n,
            });
        }
        if let Some((index, &value)) = x_attacked.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ControllerError::NonFiniteInput { step, index, value });
        }
        let bad = |signal| ControllerError::NonFiniteOutput { step, signal };
        let mut trigger = self.trigger;
        let mut record = match &mut self.scheme {
            Scheme::Resilient(s) => {
                let ev = s.evaluate(x_attacked, trigger.regime()).map_err(bad)?;
                s.commit(ev.next);
                ev.record
            }
            Scheme::Baseline(s) => {
                let ev = s.evaluate(x_attacked).map_err(bad)?;
                s.commit(ev.next);
                ev.record
            }
        };
        let event = trigger.update(record.nu);
        self.trigger = trigger;
        record.step = step;
        record.v = trigger.command();
        record.event = u32::from(event);
        Ok(record)
    }

    /// v, the command currently in force (last transmitted; 0 before the first step).
    pub fn command(&self) -> f64 {
        self.trigger.command()
    }

    /// Number of transmissions (ETM events) so far.
    pub fn transmissions(&self) -> u64 {
        self.trigger.transmissions()
    }

    /// Plant order n.
    pub fn order(&self) -> usize {
        self.n
    }
}

#[cfg(test)]
mod tests;
