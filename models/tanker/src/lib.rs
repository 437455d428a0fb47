//! KC-135R tanker: 6-DOF plant (Eqs. 1-4), trim, gain-scheduled LQR+integral autopilot, racetrack commands.
//!
//! A pure library: no IPC, no clock, no I/O in the step path (the data file is read, or
//! embedded, at construction).
//! - [`params`]: [`params::TankerParams`] from `data/aircraft/kc135r.toml` (S/C/E-tagged numbers).
//! - [`plant`]: state, input, Eqs. (1)-(4), RK4 step, [`plant::motion`] for the receiver and the wake.
//! - [`trim`]: straight level and level-turn trim by Newton on the full model.
//! - [`linearise`]: central-difference linear model on the fed-back states.
//! - [`autopilot`]: LQI on (V, h, psi_dot) at the paper's four points, scheduled bilinearly.
//! - [`turn`]: the three cases' filtered yaw-rate steps, switched off after 180 deg.
//! - [`design`]: the design dump behind `refuel design tanker [--json]`.
//! - [`sim`]: the closed loop (plant + autopilot + turn command) and its trace.
//!
//! Per step: [`sim::ClosedLoop::step`] (or [`autopilot::Autopilot::command`], [`plant::step`],
//! [`autopilot::Autopilot::advance`], [`turn::TurnCommand::advance`]) allocate nothing.
#![warn(missing_docs)]

pub mod autopilot;
pub mod design;
pub mod linearise;
pub mod params;
pub mod plant;
pub mod sim;
pub mod trim;
pub mod turn;
