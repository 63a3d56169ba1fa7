//! The three roles, each a pure per-step type around one library with its loop policy (reject
//! a bad input and hold, count rejections) and what it reads from and writes into frames. The
//! runner drives them identically in `sim` and in the role processes.

mod attacker;
mod controller;
mod plant;

pub use attacker::{ActuatorOut, AttackerRole, SwapAccepted, SwapAt};
pub use controller::ControllerRole;
pub use plant::{PlantRole, PlantStop};

/// The three roles of a loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoleName {
    /// The switched strict-feedback plant (model (1)).
    Plant,
    /// The deception attacker between the plant and the controller.
    Attacker,
    /// The resilient event-triggered controller.
    Controller,
}

impl RoleName {
    /// In the order the launcher starts them (the plant last: the loop starts with it).
    pub const ALL: [RoleName; 3] = [Self::Controller, Self::Attacker, Self::Plant];

    /// The role's name (`plant`, `attacker`, `controller`), as process and node names use it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Plant => "plant",
            Self::Attacker => "attacker",
            Self::Controller => "controller",
        }
    }
}

impl std::str::FromStr for RoleName {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "plant" => Ok(Self::Plant),
            "attacker" => Ok(Self::Attacker),
            "controller" => Ok(Self::Controller),
            other => Err(format!(
                "unknown role {other:?}: plant, attacker or controller"
            )),
        }
    }
}
