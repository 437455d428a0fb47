//! Test-only fixture participants (never shipped by the product): a reference generator, a
//! PD controller and a double-integrator plant, on their own fixture topics. They prove the
//! bus; the physics of the paper lives in `models/`.
#![allow(dead_code)] // each test binary uses a part of it

pub mod fixtures;
pub mod harness;

pub use fixtures::registry;
