//! The integration tests of `schema`, one binary (one link) for all of them.

mod cdr;
mod generated;
mod layout;
