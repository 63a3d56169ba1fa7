//! Naming the role that hangs: the end of a chain of roles that waited on each other
//! (lockstep), or the role whose telemetry fell silent while the plant ran on (realtime).

use std::time::{Duration, Instant};

use super::supervisor::RoleGroup;
use crate::RoleName;

/// How long the launcher waits for the peer a failed role waited on to give up too.
/// Roles waiting on one stalled peer time out within milliseconds of each other.
const STALL_CHAIN_GRACE: Duration = Duration::from_millis(500);

/// Names the role that stopped making progress, given the first role that gave up waiting
/// (`first`). A role waiting on a stalled peer times out within moments of the others, so
/// the launcher follows whom each waited on until it reaches one that does not exit: that one
/// hangs (its kernel state is added, e.g. stopped). A peer that failed on its own is named
/// with its own reason.
pub(super) fn name_the_stalled(children: &mut RoleGroup, first: usize) -> String {
    let first_why = children[first].failure();
    let mut seen = vec![children[first].role];
    let mut peer = children[first].stalled_peer();
    let until = Instant::now() + STALL_CHAIN_GRACE;
    while let Some(p) = peer {
        let Some(i) = children.iter().position(|c| c.role == p.name()) else {
            break;
        };
        if seen.contains(&children[i].role) {
            break; // they waited on each other: no single culprit
        }
        seen.push(children[i].role);
        // A stopped process will not exit: no need to wait for it.
        while children[i].poll().is_none() && !children[i].is_stopped() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(5));
        }
        let c = &mut children[i];
        match c.poll() {
            None => {
                let state = c
                    .proc_state()
                    .map(|s| format!(" (its process is {s})"))
                    .unwrap_or_default();
                return format!("the {} stopped making progress{state}: {first_why}", c.role);
            }
            Some(st) if !st.success() => match c.stalled_peer() {
                Some(next) => peer = Some(next),
                None => return format!("{}; then {first_why}", c.failure()),
            },
            Some(_) => break,
        }
    }
    first_why
}

/// Realtime: the attacker or controller whose telemetry stopped for `silence` while the plant
/// (the loop's clock) went on; nobody waits on the controller in realtime (it answers only
/// on events), so its silence is the only sign it hangs.
///
/// The controller hears only from the attacker, so a controller falls silent with a silent
/// attacker: then the attacker is named, unless only the controller's process is stopped.
pub(super) fn silent_role(
    seen: &[(RoleName, Instant); 3],
    silence: Duration,
    stopped: impl Fn(RoleName) -> bool,
) -> Option<(RoleName, Duration)> {
    let quiet = |role: RoleName| {
        seen.iter()
            .find(|(r, _)| *r == role)
            .map(|(_, t)| t.elapsed())
    };
    // A plant that is stopped or silent itself is named by the no-progress check: the others
    // fall silent because it does (realtime telemetry comes in batches of ≈ 20 ms, so the
    // plant's last batch may have arrived after the attacker's).
    if stopped(RoleName::Plant) || quiet(RoleName::Plant)? > silence {
        return None;
    }
    let attacker = quiet(RoleName::Attacker)?;
    let controller = quiet(RoleName::Controller)?;
    let attacker_silent = attacker > silence / 2 || stopped(RoleName::Attacker);
    if attacker > silence || (controller > silence && attacker_silent) {
        if stopped(RoleName::Controller) && !stopped(RoleName::Attacker) {
            return Some((RoleName::Controller, controller));
        }
        return Some((RoleName::Attacker, attacker));
    }
    (controller > silence).then_some((RoleName::Controller, controller))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seen(attacker_ms: u64, controller_ms: u64) -> [(RoleName, Instant); 3] {
        let now = Instant::now();
        let ago = |ms| now.checked_sub(Duration::from_millis(ms)).unwrap_or(now);
        [
            (RoleName::Plant, now),
            (RoleName::Attacker, ago(attacker_ms)),
            (RoleName::Controller, ago(controller_ms)),
        ]
    }

    #[test]
    fn a_silent_attacker_is_named_before_the_controller_it_silences() {
        let s = Duration::from_millis(1000);
        let none = |_| false;
        let name = |r: Option<(RoleName, Duration)>| r.map(|(role, _)| role);
        assert_eq!(name(silent_role(&seen(10, 10), s, none)), None);
        assert_eq!(
            name(silent_role(&seen(10, 1500), s, none)),
            Some(RoleName::Controller)
        );
        // The controller went quiet a moment before the attacker: it only echoes the attacker.
        assert_eq!(
            name(silent_role(&seen(900, 1100), s, none)),
            Some(RoleName::Attacker)
        );
        assert_eq!(
            name(silent_role(&seen(1500, 1500), s, none)),
            Some(RoleName::Attacker)
        );
        // A stopped plant silences both: not theirs to be named for.
        let plant_stopped = |r| r == RoleName::Plant;
        assert_eq!(name(silent_role(&seen(1500, 1500), s, plant_stopped)), None);
        // Unless it is the controller whose process is stopped.
        let controller_stopped = |r| r == RoleName::Controller;
        assert_eq!(
            name(silent_role(&seen(1500, 1500), s, controller_stopped)),
            Some(RoleName::Controller)
        );
    }
}
