//! The integration tests of `receiver`, one binary (one link) for all of them.

mod closed_loop;
mod envelope;
mod fuel_flow;
mod relative_vs_inertial;
