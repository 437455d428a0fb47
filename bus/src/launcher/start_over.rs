//! A start begun again (policy `restart`): the scheduler died before it released step 0.
//!
//! Its replacement cannot take the run over (which roles initialised is known nowhere), but
//! nothing is recorded yet either. So the replacement exits with [`START_OVER_EXIT`], and the
//! launcher ends every process of the run by pid, removes the run's iceoryx2 files and what
//! the start wrote (the record's header, a fault, the progress), and launches every process
//! again as at first (without an injected fault, like any replacement). The new start is the
//! first one's twin: the record is the undisturbed run's byte for byte. It counts against the
//! scheduler's restart budget (the death that led to it was counted), and the event log says
//! it happened (`start-over`, from the dead scheduler's pid to the new one's).

use crate::app::registry::SCHEDULER;
use crate::base::isolation::BusIsolation;
use crate::scheduler::events::{unix_ns, EventKind, EventLog, RoleEvent, EVENT_LOG};
use std::path::Path;

/// Exit code of a replacement scheduler whose predecessor died before step 0.
pub const START_OVER_EXIT: u8 = 75;

/// The scheduler death that made the start begin again.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct StartOver {
    /// Pid of the scheduler that died.
    pub(crate) old_pid: u64,
    /// How it ended.
    pub(crate) reason: String,
    /// When the launcher saw it end, ns since the Unix epoch.
    pub(crate) seen_unix_ns: u128,
}

/// Clears what the abandoned start left (every one of its processes is reaped): the run's
/// iceoryx2 files (claimed afresh), the record directory (made again, empty) and `written`,
/// the other files and directories of `out` a start writes (the fault, the progress).
pub(crate) fn clear_start(
    out: &Path,
    isolation: &BusIsolation,
    written: &[&str],
) -> std::io::Result<()> {
    isolation.remove_files();
    isolation.claim()?;
    let record = out.join("record");
    remove_if_present(&record)?;
    std::fs::create_dir_all(&record)?;
    for name in written {
        remove_if_present(&out.join(name))?;
    }
    Ok(())
}

fn remove_if_present(path: &Path) -> std::io::Result<()> {
    let removed = if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    };
    match removed {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// Appends the `start-over` event: from the dead scheduler to `new_pid`, the new start's.
pub(crate) fn log_start_over(out: &Path, why: &StartOver, new_pid: u32) {
    EventLog::new(Some(out.join(EVENT_LOG))).push(RoleEvent {
        kind: EventKind::StartOver,
        role: SCHEDULER.into(),
        step: 0,
        old_epoch: 0,
        old_pid: why.old_pid,
        new_epoch: 0,
        new_pid: u64::from(new_pid),
        reason: format!(
            "pid {} {} before step 0 was released: every process ended, the start begun again",
            why.old_pid, why.reason
        ),
        seen_unix_ns: why.seen_unix_ns,
        bound_unix_ns: unix_ns(),
    });
}
