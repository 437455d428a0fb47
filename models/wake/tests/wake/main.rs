//! The integration tests of `wake`, one binary (one link) for all of them.

#[path = "../common/mod.rs"]
mod common;
mod attitude;
mod averaging;
mod biot_savart;
mod params;
mod pattern;
mod symmetry;
