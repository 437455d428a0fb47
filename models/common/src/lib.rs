//! Shared, pure building blocks of the refuel models: no IPC, no clock, no I/O.
//!
//! Every plant crate (`refuel-tanker`, `refuel-receiver`, `refuel-wake`) builds on these:
//! - [`atmosphere`]: ISA troposphere.
//! - [`frames`]: rotations between I (NED), body and wind frames, named `r_<to>_<from>`.
//! - [`integrate`]: the fixed-step RK4 used by every plant.
//! - [`numerics`]: central-difference Jacobians and the Newton trim solver.
//! - [`mass`]: mass, inertia and c.g. as fuel is taken on or given away.
//! - [`motion`]: [`motion::TankerMotion`], the tanker state the receiver and the wake consume.
//! - [`control`]: continuous algebraic Riccati equation, LQR with integral action,
//!   bilinear gain scheduling and command filters.
//! - [`data_file`]: keys located in a TOML data file (line and dotted key, for errors), and
//!   the finiteness check every data file passes.
#![warn(missing_docs)]

pub mod atmosphere;
pub mod control;
pub mod data_file;
pub mod frames;
pub mod integrate;
pub mod mass;
pub mod motion;
pub mod motion_builders;
pub mod numerics;

/// Standard gravitational acceleration, m/s^2 (ISO 80000-3).
pub const G0: f64 = 9.806_65;
