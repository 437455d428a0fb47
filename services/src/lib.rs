//! refuel: the paper's simulation on the lockstep bus. The physics services (thin adaptors of
//! the model crates), the paper's scenarios and post-run report, and the `refuel` command
//! line: the bus's verbs (`run`, `status`, `swap`) completed with the paper's own (`run` with
//! the paper's cases, `design`, `wake`).
//!
//! A service is one [`lockstep::Participant`] struct plus one registration line in
//! [`product_registry`]; the binary hands the registry to [`cli::app`], whose launcher spawns
//! the same binary for every role.
#![warn(missing_docs)]

pub mod cli;
pub mod paper;
pub mod physics;
pub mod report;
pub mod scene;

/// The product's services.
#[must_use]
pub fn product_registry() -> lockstep::Registry {
    let mut r = lockstep::Registry::new();
    physics::register(&mut r);
    r
}
