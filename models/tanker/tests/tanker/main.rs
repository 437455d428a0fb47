//! The integration tests of `tanker`, one binary (one link) for all of them.

mod envelope;
mod issue_3;
