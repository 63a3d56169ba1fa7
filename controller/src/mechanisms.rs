//! The ablation switches of the resilient scheme (`controller.params.mechanisms`): each false
//! switch replaces one named part of the paper's scheme (docs/EQUATIONS.md, "Mechanism
//! switches"). Every switch on is the paper's scheme, computed by exactly the same operations.

use cpsloop_common::preset::Mechanisms;
use cpsloop_common::scenario::EtmKind;

use crate::nussbaum::nussbaum;

/// The gain N(Φ) of (18)(78), or −|N(Φ)| (the stabilising direction known) with the
/// Nussbaum search switched off.
pub fn direction_gain(m: &Mechanisms, big_phi: f64) -> f64 {
    if m.nussbaum {
        nussbaum(big_phi)
    } else {
        -nussbaum(big_phi).abs()
    }
}

/// s = ψᵀψ as the laws use it: 0 with the fuzzy approximator switched off.
pub fn fuzzy_s(m: &Mechanisms, s: f64) -> f64 {
    if m.fuzzy {
        s
    } else {
        0.0
    }
}

/// The trigger strategy that runs: `time-regime` (every sample, (74) kept) with the event
/// trigger switched off, unless the strategy already transmits every sample.
pub fn strategy(m: &Mechanisms, etm: EtmKind) -> EtmKind {
    match etm {
        EtmKind::Time | EtmKind::TimeRegime => etm,
        _ if m.event_trigger => etm,
        _ => EtmKind::TimeRegime,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_scheme_is_unchanged_and_each_switch_replaces_its_part() {
        let on = Mechanisms::default();
        assert!(on.is_paper());
        assert_eq!(direction_gain(&on, 1.0), nussbaum(1.0));
        assert_eq!(fuzzy_s(&on, 0.3), 0.3);
        assert_eq!(strategy(&on, EtmKind::Switching), EtmKind::Switching);
        let off = Mechanisms {
            nussbaum: false,
            fuzzy: false,
            event_trigger: false,
            ..on
        };
        // N(1) > 0 is the destabilising sign here; known direction: −|N|.
        assert_eq!(direction_gain(&off, 1.0), -nussbaum(1.0));
        assert_eq!(direction_gain(&off, 3.0), nussbaum(3.0));
        assert_eq!(fuzzy_s(&off, 0.3), 0.0);
        assert_eq!(strategy(&off, EtmKind::Fixed), EtmKind::TimeRegime);
        assert_eq!(strategy(&off, EtmKind::Time), EtmKind::Time);
    }
}
