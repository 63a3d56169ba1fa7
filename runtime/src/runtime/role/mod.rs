//! The three roles, each a pure per-step type around one library with its loop policy (reject
//! a bad input and hold, count rejections) and what it reads from and writes into frames. The
//! runner drives them identically in `sim` and in the role processes.

mod attacker;
mod controller;
mod plant;

pub use attacker::{ActuatorOut, AttackerRole, SwapAccepted, SwapAt};
pub use controller::ControllerRole;
pub use plant::{PlantRole, PlantStop};
