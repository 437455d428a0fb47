//! KC-135R tanker: 6-DOF plant (Eqs. 1-4), trim, gain-scheduled LQR+integral autopilot, racetrack commands.
//!
//! A pure library: no IPC, no clock, no I/O in the step path.
//! - [`params`]: [`params::TankerParams`] from `data/aircraft/kc135r.toml`.
//! - [`plant`]: state, input, Eqs. (1)-(4), RK4 step, [`plant::motion`] for the receiver and the wake.
//! - [`trim`]: straight level and level-turn trim by Newton on the full model.
#![warn(missing_docs)]

pub mod autopilot;
pub mod design;
pub mod linearise;
pub mod params;
pub mod plant;
pub mod sim;
pub mod trim;
pub mod turn;
