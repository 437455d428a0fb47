//! refuel services: the bus runtime, the participant loop, the services and the launcher.
//!
//! A service is one [`Participant`](runtime::participant::Participant) struct plus one
//! registration line in a [`Registry`](runtime::registry::Registry); the binary hands its
//! registry to [`cli::main_with`], which spawns the same binary for every role.
#![warn(missing_docs)]

pub mod cli;
pub mod fault;
pub mod launcher;
pub mod paper;
pub mod physics;
pub mod report;
pub mod runtime;
pub mod scenario;

/// The product's services (the physics services of issue 6 register here).
#[must_use]
pub fn product_registry() -> runtime::registry::Registry {
    let mut r = runtime::registry::Registry::new();
    physics::register(&mut r);
    r
}
