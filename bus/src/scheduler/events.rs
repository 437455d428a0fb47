//! Role events: every change of the role table during a run (a swap, a restart, a refused
//! candidate, a shadow, a promotion), written as one JSON line to `<run>/events.jsonl` as it
//! happens; the launcher, `swap` and the manifest read them back.

use serde::{Deserialize, Serialize};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// File of the run directory the scheduler appends its role events to.
pub const EVENT_LOG: &str = "events.jsonl";

/// What changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EventKind {
    /// A candidate took the role over at a step boundary (a swap request).
    Swap,
    /// A replacement took the role over after its process died.
    Restart,
    /// A candidate could not build its role; the old process keeps it.
    Refused,
    /// A shadow started beside the role.
    Shadow,
    /// A shadow ended (it faulted or died); the role is untouched.
    ShadowEnded,
    /// A candidate took the role over from its shadow.
    Promote,
    /// The scheduler died before step 0: every process was ended and the run started again
    /// (`new_pid`: the new scheduler, bound when the new start was launched).
    StartOver,
}

impl EventKind {
    /// The spelling in the event log.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Swap => "swap",
            Self::Restart => "restart",
            Self::Refused => "refused",
            Self::Shadow => "shadow",
            Self::ShadowEnded => "shadow-ended",
            Self::Promote => "promote",
            Self::StartOver => "start-over",
        }
    }

    /// True if the role is bound to the event's new process from the event's step on.
    #[must_use]
    pub fn binds(self) -> bool {
        matches!(
            self,
            Self::Swap | Self::Restart | Self::Promote | Self::StartOver
        )
    }
}

/// A change of the role table, as written to the event log.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RoleEvent {
    /// What changed.
    pub kind: EventKind,
    /// Role.
    pub role: String,
    /// Step boundary: the new process runs step `step` first (for `refused`: the step the
    /// refusal was seen at).
    pub step: u64,
    /// Epoch of the process bound before.
    pub old_epoch: u32,
    /// Pid of the process bound before.
    pub old_pid: u64,
    /// Epoch of the new process.
    pub new_epoch: u32,
    /// Pid of the new process.
    pub new_pid: u64,
    /// Why (the refusal message, or what died).
    pub reason: String,
    /// Wall clock when the scheduler saw the death or the candidate, ns since the Unix epoch.
    pub seen_unix_ns: u128,
    /// Wall clock when the new binding took effect, ns since the Unix epoch.
    pub bound_unix_ns: u128,
}

/// Wall clock now, ns since the Unix epoch (event times only; never in a record).
#[must_use]
pub fn unix_ns() -> u128 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos())
}

/// The events of a run so far, and the file they go to.
#[derive(Debug, Default)]
pub struct EventLog {
    path: Option<PathBuf>,
    events: Vec<RoleEvent>,
}

impl EventLog {
    /// A log appending each event to `path` as it happens (None: kept in memory only).
    #[must_use]
    pub fn new(path: Option<PathBuf>) -> Self {
        Self {
            path,
            events: Vec::new(),
        }
    }

    /// Records an event (a failed append is reported on stderr: the run goes on).
    pub fn push(&mut self, event: RoleEvent) {
        if let Some(path) = &self.path {
            let line = serde_json::to_string(&event).unwrap_or_default();
            let appended = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)
                .and_then(|mut f| writeln!(f, "{line}"));
            if let Err(e) = appended {
                eprintln!("scheduler: cannot append to {}: {e}", path.display());
            }
        }
        self.events.push(event);
    }

    /// Every event so far.
    #[must_use]
    pub fn events(&self) -> &[RoleEvent] {
        &self.events
    }
}

/// The role events of the run in `run_dir` (`events.jsonl`), oldest first.
#[must_use]
pub fn read_events(run_dir: &Path) -> Vec<RoleEvent> {
    std::fs::read_to_string(run_dir.join(EVENT_LOG))
        .map(|t| {
            t.lines()
                .filter_map(|l| serde_json::from_str(l).ok())
                .collect()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_round_trip_through_the_log_with_their_kinds_spelled_as_before() {
        let dir = std::env::temp_dir().join(format!("lockstep-events-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let _ = std::fs::remove_file(dir.join(EVENT_LOG));
        let mut log = EventLog::new(Some(dir.join(EVENT_LOG)));
        let kinds = [
            EventKind::Swap,
            EventKind::Restart,
            EventKind::Refused,
            EventKind::Shadow,
            EventKind::ShadowEnded,
            EventKind::Promote,
        ];
        for (i, kind) in kinds.into_iter().enumerate() {
            log.push(RoleEvent {
                kind,
                role: "controller".into(),
                step: i as u64,
                old_epoch: 0,
                old_pid: 10,
                new_epoch: 1,
                new_pid: 11,
                reason: String::new(),
                seen_unix_ns: 1,
                bound_unix_ns: 2,
            });
        }
        let text = std::fs::read_to_string(dir.join(EVENT_LOG)).unwrap();
        for kind in kinds {
            assert!(
                text.contains(&format!("\"kind\":\"{}\"", kind.as_str())),
                "{text}"
            );
        }
        assert_eq!(read_events(&dir), log.events());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
