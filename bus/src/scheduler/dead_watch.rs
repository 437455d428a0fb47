//! Dead-peer watch: a thread checks every bound pid every [`DEAD_WATCH_PERIOD`]
//! (`kill(pid, 0)`: the launcher reaps its children within 2 ms) and lists the run's iceoryx2
//! nodes every [`NODE_LIST_PERIOD`] and at once when a pid is gone (a listing costs about a
//! millisecond of CPU, too much for every 20 ms: it was 9 % of a run). It publishes a dead
//! role (index + 1, and the dead process's pid) in atomics, which the scheduler reads while
//! it waits (no allocation in its loop). The watch goes on after a report: the scheduler
//! clears it when it has dealt with the death (a restart), and each death is reported once.
//! A dead node's resources are not removed here (see [`crate::base::isolation::BusIsolation::config`]):
//! a lagging recorder still reads the samples it sent.

use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Period of the dead-peer watch's pid check.
pub const DEAD_WATCH_PERIOD: Duration = Duration::from_millis(20);

/// Period of the dead-peer watch's iceoryx2 node listing (also run when a pid is gone).
pub const NODE_LIST_PERIOD: Duration = Duration::from_millis(500);

pub use crate::platform::procfs::pid_alive;

/// The watch thread and what it reports.
pub(crate) struct DeadWatch {
    dead: Arc<AtomicUsize>,
    dead_pid: Arc<AtomicU64>,
    /// The pid bound to each role (0 until its hello).
    pids: Arc<Vec<AtomicU64>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// Lists the dead nodes of the run: each whose name is in `roles` and whose pid was not
/// reported before is reported (index + 1 and pid) while no report is pending.
fn report_dead(
    config: &iceoryx2::config::Config,
    roles: &[String],
    dead: &AtomicUsize,
    dead_pid: &AtomicU64,
    reported: &mut Vec<u64>,
) {
    let _ = Node::<ipc::Service>::list(config, |state| {
        if let NodeState::Dead(view) = state {
            let role = view
                .details()
                .as_ref()
                .and_then(|d| roles.iter().position(|r| r == d.name().as_str()));
            let pid = view
                .id()
                .pid::<ipc::Service>()
                .map_or(0, |p| p.value() as u64);
            if let Some(i) = role {
                if dead.load(Ordering::Acquire) == 0 && !reported.contains(&pid) {
                    reported.push(pid);
                    dead_pid.store(pid, Ordering::Relaxed);
                    dead.store(i + 1, Ordering::Release);
                }
            }
        }
        CallbackProgression::Continue
    });
}

impl DeadWatch {
    /// Starts the watch over the nodes named after `roles` (index order).
    pub(crate) fn start(config: iceoryx2::config::Config, roles: Vec<String>) -> Self {
        let dead = Arc::new(AtomicUsize::new(0));
        let dead_pid = Arc::new(AtomicU64::new(0));
        let pids: Arc<Vec<AtomicU64>> = Arc::new(roles.iter().map(|_| AtomicU64::new(0)).collect());
        let stop = Arc::new(AtomicBool::new(false));
        let (d, p, b, s) = (dead.clone(), dead_pid.clone(), pids.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            let mut next_list = Instant::now();
            let mut reported = Vec::new();
            while !s.load(Ordering::Relaxed) {
                let gone = b.iter().enumerate().find_map(|(i, pid)| {
                    let pid = pid.load(Ordering::Relaxed);
                    (pid != 0 && !pid_alive(pid)).then_some((i, pid))
                });
                if let Some((i, pid)) = gone {
                    if d.load(Ordering::Acquire) == 0 && !reported.contains(&pid) {
                        reported.push(pid);
                        p.store(pid, Ordering::Relaxed);
                        d.store(i + 1, Ordering::Release);
                    }
                }
                if gone.is_some() || Instant::now() >= next_list {
                    report_dead(&config, &roles, &d, &p, &mut reported);
                    next_list = Instant::now() + NODE_LIST_PERIOD;
                }
                std::thread::sleep(DEAD_WATCH_PERIOD);
            }
        });
        Self {
            dead,
            dead_pid,
            pids,
            stop,
            thread: Some(thread),
        }
    }

    /// Role `i` is now served by `pid` (its death is watched from now on).
    pub(crate) fn bind(&self, i: usize, pid: u64) {
        self.pids[i].store(pid, Ordering::Relaxed);
    }

    /// Index of a dead role and the dead process's pid, if any.
    pub(crate) fn dead(&self) -> Option<(usize, u64)> {
        let i = self.dead.load(Ordering::Acquire).checked_sub(1)?;
        Some((i, self.dead_pid.load(Ordering::Relaxed)))
    }

    /// The reported death is dealt with; report the next.
    pub(crate) fn clear(&self) {
        self.dead.store(0, Ordering::Release);
    }
}

impl Drop for DeadWatch {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
