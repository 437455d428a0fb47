//! The integration tests of `wake`, one binary (one link) for all of them.

mod attitude;
mod averaging;
mod biot_savart;
#[path = "../common/mod.rs"]
mod common;
mod params;
mod pattern;
mod symmetry;
