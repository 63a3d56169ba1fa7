//! Role adapters shared by the in-process `sim` and the role processes: each wraps one pure
//! library and adds the loop policy (reject a bad input and hold, count rejections), so both
//! loops execute exactly the same code per step.

mod attacker;
mod controller;
mod plant;

pub use attacker::{ActuatorOut, AttackerRole, SwapAccepted};
pub use controller::ControllerRole;
pub use plant::{PlantRole, PlantStop};
