//! ICE tailless receiver: relative-motion 6-DOF (Eqs. 5-8), actuators, gain-scheduled
//! LQR+integral in three allocation cases.
//!
//! - [`params`]: [`params::ReceiverParams`] from `data/aircraft/ice.toml`.
//! - [`actuators`]: rate- and position-limited servos, first-order engine.
//! - [`aero`]: constant-derivative aerodynamic and thrust-vectoring loads.
//! - [`plant`]: Eqs. (5)-(8) relative to the tanker body frame B_T.
#![warn(missing_docs)]

pub mod actuators;
pub mod aero;
pub mod controller;
pub mod design;
pub mod params;
pub mod plant;
pub mod reference;
pub mod sim;
pub mod trim;
