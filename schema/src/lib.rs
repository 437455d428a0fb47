//! refuel's bus samples: the physics topics of the paper's simulation, declared with
//! [`lockstep::topic!`] (struct, field table, layout hash in the type name), and the lists the
//! generated C header and Python module are made from.
//!
//! The iceoryx2 type name is `refuel::<Name>/v<N>/<hash16>`; `tests/layout.rs` recomputes the
//! hash from the table and fails when the literal is stale.
#![warn(missing_docs)]

pub mod physics;
pub mod products;
