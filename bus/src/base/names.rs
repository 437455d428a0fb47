//! The application's namespace: every name the bus gives a run carries it (the prefix of its
//! iceoryx2 files and shared-memory objects, its control services, its messages), so that
//! two applications on one machine never meet, and nothing in the bus names an application.

/// The role of the scheduler process (no scenario role may take it).
pub const SCHEDULER: &str = "scheduler";
/// The role of the recorder process (no scenario role may take it).
pub const RECORDER: &str = "recorder";

use std::path::PathBuf;

/// An application's name on the bus: 1 to 16 characters of `a-z`, `0-9` and `-`, starting
/// with a letter (it becomes part of file and service names, and of socket paths that hold
/// at most 107 bytes; see [`crate::base::isolation::BusIsolation::fresh`]).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Namespace(String);

/// A namespace that is not a valid name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("namespace `{0}` is not 1 to 16 characters of a-z, 0-9 and `-` starting with a letter")]
pub struct NamespaceError(pub String);

impl Namespace {
    /// The namespace `name`.
    pub fn new(name: &str) -> Result<Self, NamespaceError> {
        let ok = (1..=16).contains(&name.len())
            && name.starts_with(|c: char| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
        if ok {
            Ok(Self(name.to_string()))
        } else {
            Err(NamespaceError(name.to_string()))
        }
    }

    /// The name.
    #[must_use]
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// Control service on which the scheduler ticks `role` (hello, init, stop, abort).
    #[must_use]
    pub fn tick_service(&self, role: &str) -> String {
        format!("{}/tick/{role}", self.0)
    }

    /// Control service on which the processes of `role` answer the scheduler.
    #[must_use]
    pub fn ack_service(&self, role: &str) -> String {
        format!("{}/ack/{role}", self.0)
    }

    /// Wake name (event service and doorbell word) of the processes of `role`.
    #[must_use]
    pub fn wake_service(&self, role: &str) -> String {
        format!("{}/wake/{role}", self.0)
    }

    /// Wake name of the scheduler.
    #[must_use]
    pub fn scheduler_wake(&self) -> String {
        self.wake_service(SCHEDULER)
    }

    /// Directory under which the user's runs keep their iceoryx2 root paths and launcher
    /// claims (`/tmp/<name>-<uid>`, owner-only).
    #[must_use]
    pub fn iceoryx2_base(&self) -> PathBuf {
        // SAFETY: geteuid has no preconditions.
        let uid = unsafe { libc::geteuid() };
        PathBuf::from(format!("/tmp/{}-{uid}", self.0))
    }
}

impl std::fmt::Display for Namespace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_carry_the_namespace_and_bad_names_are_refused() {
        let ns = Namespace::new("my-sim2").unwrap();
        assert_eq!(ns.tick_service("plant"), "my-sim2/tick/plant");
        assert_eq!(ns.ack_service("plant"), "my-sim2/ack/plant");
        assert_eq!(ns.wake_service("plant"), "my-sim2/wake/plant");
        assert_eq!(ns.scheduler_wake(), "my-sim2/wake/scheduler");
        // SAFETY: geteuid has no preconditions.
        let uid = unsafe { libc::geteuid() };
        assert_eq!(
            ns.iceoryx2_base(),
            PathBuf::from(format!("/tmp/my-sim2-{uid}"))
        );
        for bad in ["", "Sim", "2sim", "a/b", "a_b", "abcdefghijklmnopq"] {
            assert_eq!(
                Namespace::new(bad),
                Err(NamespaceError(bad.to_string())),
                "{bad:?}"
            );
        }
    }
}
