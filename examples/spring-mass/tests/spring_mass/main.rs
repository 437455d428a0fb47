//! The integration tests of `spring-mass`, one binary (one link) for all of them.

mod declared_topics;
mod foreign_participants;
mod generated;
mod installed_package;
