//! lockstep-fmi against our own test FMUs and FMPy, plus broken FMUs made here.
//!
//! The test FMUs are written for these tests from the models' equations and the FMI 2.0 and
//! 3.0 standards: tests/c/models.c (BouncingBall, Dahlquist, Feedthrough, Stair, VanDerPol,
//! each for FMI 2.0 and 3.0; forward Euler with a fixed internal step of 1e-3 s),
//! tests/c/failing.c (an FMI 2.0 FMU that fails on request), tests/c/fmi_types.h (our own
//! declarations of the FMI C types and functions) and tests/c/<Model>/FMI2.xml, FMI3.xml and
//! tests/c/failing.xml (the modelDescription.xml files). tests/c/build.sh OUTDIR builds them
//! (once per run, into CARGO_TARGET_TMPDIR/test-fmus; see support.rs).

mod bad;
mod compare;
mod describe;
mod fixtures;
mod state;
mod support;
