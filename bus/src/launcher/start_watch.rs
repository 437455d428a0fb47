//! The launcher's watch over the start of a run (policy `restart`): a service process stopped
//! (SIGSTOP, a debugger) for longer than the connect deadline before the first step is ended,
//! so that it is replaced like one that died (the scheduler cannot end it: it learns a
//! process's pid from its hello). From the first step on, the stage deadlines see a hang.

use crate::platform::procfs::pid_stopped;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How often the processes' states are read.
const CHECK_PERIOD: Duration = Duration::from_millis(100);

/// Stopped processes before the first step, and since when.
pub(crate) struct StartWatch {
    out: PathBuf,
    bound: Duration,
    stopped_since: BTreeMap<u32, Instant>,
    next_check: Instant,
    started: bool,
}

impl StartWatch {
    /// Watches the start of the run in `out`: a process stopped for longer than `bound` is
    /// overdue.
    pub(crate) fn new(out: &std::path::Path, bound: Duration) -> Self {
        Self {
            out: out.to_path_buf(),
            bound,
            stopped_since: BTreeMap::new(),
            next_check: Instant::now(),
            started: false,
        }
    }

    /// The pids of `pids` stopped for longer than the bound while the run has not begun its
    /// first step (checked every [`CHECK_PERIOD`]).
    pub(crate) fn overdue(&mut self, pids: impl Iterator<Item = u32>) -> Vec<u32> {
        let now = Instant::now();
        if self.started || now < self.next_check {
            return Vec::new();
        }
        self.next_check = now + CHECK_PERIOD;
        if crate::base::progress::Progress::read(&self.out).is_some() {
            self.started = true;
            return Vec::new();
        }
        let mut overdue = Vec::new();
        for pid in pids {
            if pid_stopped(pid) {
                let since = *self.stopped_since.entry(pid).or_insert(now);
                if now.duration_since(since) > self.bound {
                    overdue.push(pid);
                }
            } else {
                self.stopped_since.remove(&pid);
            }
        }
        overdue
    }
}
