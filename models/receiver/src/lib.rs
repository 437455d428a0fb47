//! ICE tailless receiver: relative-motion 6-DOF (Eqs. 5-8), actuators, gain-scheduled
//! LQR+integral in three allocation cases.
//!
//! - [`params`]: [`params::ReceiverParams`] from `data/aircraft/ice.toml`.
//! - [`actuators`]: rate- and position-limited servos, first-order engine.
//! - [`aero`]: constant-derivative aerodynamic and thrust-vectoring loads.
//! - [`plant`]: Eqs. (5)-(8) relative to the tanker body frame B_T.
//! - [`trim`]: trim behind a straight or steadily turning tanker, and linearisation.
//! - [`design`]: LQR + integral design in the three allocation cases, design report.
//! - [`feedforward`]: the tanker-motion feedforward (static disturbance decoupling, issue 13).
//! - [`wake_channel`]: the feedforward's prediction of the wake's change with the tanker's motion.
//! - [`controller`]: the gain-scheduled controller with plain-data state.
//! - [`mod@reference`]: the C2 approach / stationkeeping / fly-away reference in B_T.
//! - [`sim`]: closed-loop simulation against a given tanker motion.
//!
//! Known limitations: constant derivatives, every one an estimate (no public ICE set);
//! the clamshell drag is quadratic in deflection (a smooth stand-in for |delta|);
//! servos are first order (design treats them as ideal); density follows ISA at the
//! receiver's altitude; wind is held constant over a plant step.
#![warn(missing_docs)]

pub mod actuators;
pub mod aero;
pub mod controller;
pub mod design;
pub mod feedforward;
pub mod params;
pub mod plant;
pub mod reference;
pub mod sim;
pub mod trim;
pub mod wake_channel;
