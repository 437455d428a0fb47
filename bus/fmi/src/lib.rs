//! Loads and runs FMI 2.0 and FMI 3.0 co-simulation FMUs.
//!
//! [`Fmu::load`] unpacks a `.fmu` archive into a temporary directory, parses its
//! `modelDescription.xml` into a [`ModelDescription`], loads the platform binary and
//! instantiates one co-simulation instance; [`Fmu::initialize`], [`Fmu::do_step`] and the
//! typed getters and setters then drive it. [`read_description`] and
//! [`ModelDescription::check_start`] check an FMU and its start values as `load` and
//! [`Fmu::set_start`] do, with the same errors, without running any of the FMU's code
//! (nothing is unpacked, loaded or instantiated). The FMI function types are declared by hand
//! in `ffi.rs` after the FMI 2.0.x and 3.0.x standards (no C headers are needed).
//!
//! This crate knows nothing of the lockstep bus; the bus wraps it.

mod description;
mod error;
mod ffi;
mod fmu;

pub use description::{
    Causality, FmiVersion, ModelDescription, Scalar, UnsupportedVariable, VarType, Variability,
    Variable,
};
pub use error::FmuError;
pub use fmu::{read_description, Fmu};
