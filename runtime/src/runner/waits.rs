//! The frames each role's runner waits for, by name: the same port numbers, peers and words
//! in the real runners and in the bench's floor roles, so a stall reads the same in both.

use super::Wait;
use crate::RoleName;

/// The attacker waits for the plant's true-state frames on its port 0.
pub const TRUE_STATE: Wait = Wait::Frame {
    port: 0,
    what: "true-state frames from the plant",
    peer: RoleName::Plant,
};

/// The attacker waits for the controller's commands on its port 1.
pub const COMMAND: Wait = Wait::Frame {
    port: 1,
    what: "commands from the controller",
    peer: RoleName::Controller,
};

/// The controller waits for the attacker's attacked-state frames on its port 0.
pub const ATTACKED_STATE: Wait = Wait::Frame {
    port: 0,
    what: "attacked-state frames from the attacker",
    peer: RoleName::Attacker,
};

/// The plant waits for the attacker's actuator frames on its port 0.
pub const ACTUATOR: Wait = Wait::Frame {
    port: 0,
    what: "actuator frames from the attacker",
    peer: RoleName::Attacker,
};

/// The plant's first wait in lockstep: the loop closing.
pub const FIRST_ACTUATOR: Wait = Wait::Frame {
    port: 0,
    what: "the first actuator frame (the loop closing)",
    peer: RoleName::Attacker,
};
