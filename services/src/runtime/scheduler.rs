//! The scheduler process: virtual time k, step boundaries, watchdog, dead peers.
//!
//! Hello and init go stage by stage (tick every role of the stage, wait until each acks).
//! Steps go in windows ([`crate::runtime::dataflow`]): at a boundary k the scheduler binds
//! the lanes and releases step k with a horizon; the participants run in dataflow order and
//! release the following steps themselves until the horizon, or until the scheduler takes
//! the gate back for a swap, a refusal, a shadow or the recorder. A fault (reported by a
//! participant, a step not completed in time, a dead node, a signal) holds virtual time at
//! the step in flight: every remaining role gets an abort tick (the recorder records the
//! completed steps and flushes), and the run ends naming role, step and reason.
//!
//! Role table changes (issue 7), each logged as a [`RoleEvent`] in `<run>/events.jsonl`:
//! - swap: a process of a higher epoch says hello unsolicited (`refuel swap`); at the next
//!   step boundary the role is bound to it and the old process gets a stop tick of its own
//!   epoch. The new process's first step is a takeover from the mailboxes.
//! - restart (`[run] on_crash = "restart"`): a dead bound process (seen by the dead-node
//!   watch within [`DEAD_WATCH_PERIOD`] plus one listing, or by its replacement's hello while
//!   its pid is gone) holds step k until the launcher's replacement says hello (bounded by
//!   `connect_timeout_s`); it is then ticked for step k again, which it re-runs (or only
//!   restores, if its predecessor had sent step k's output).
//! - shadow / promote: a shadow is ticked beside the role and waited for, never bound; a
//!   candidate bound while a shadow runs is its promotion, and the shadow stops.

use crate::fault::{Fault, FaultKind};
use crate::runtime::bus::{self, BusIsolation};
use crate::runtime::control::send_tick;
use crate::runtime::dataflow::{Dataflow, FlowPlan, RECORDER_LAG};
use crate::runtime::shadow::SHADOW_HELLO;
use crate::runtime::wait::{AckCountdown, Doorbell, Waiter};
use crate::scenario::OnCrash;
use crate::scenario::Scenario;
use iceoryx2::node::NodeView;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use refuel_schema::control::{
    ack_service, phase, read_text, status, tick_service, wake_service, Ack, Tick, ALL_EPOCHS,
    SCHEDULER_WAKE_SERVICE,
};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Set by SIGTERM; checked while waiting.
pub static TERMINATE: AtomicBool = AtomicBool::new(false);

extern "C" fn on_terminate(_: libc::c_int) {
    TERMINATE.store(true, Ordering::SeqCst);
}

/// Installs the SIGTERM handler (and ignores SIGINT: the launcher owns Ctrl-C).
pub fn install_signal_handlers() {
    // SAFETY: the handler only stores to an atomic.
    unsafe {
        libc::signal(
            libc::SIGTERM,
            on_terminate as *const () as libc::sighandler_t,
        );
        libc::signal(libc::SIGINT, libc::SIG_IGN);
    }
}

/// The binding of a role to the process that serves it (a swap rebinds it at a step boundary).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RoleBinding {
    /// Role name.
    pub role: String,
    /// Service name (`recorder` for the recorder).
    pub service: String,
    /// Stage index (the recorder: one past the last).
    pub stage: usize,
    /// Pid of the bound participant (from its hello).
    pub pid: u64,
    /// Binding epoch: 0 at start, +1 per rebinding.
    pub epoch: u32,
}

struct Slot {
    binding: RoleBinding,
    ticks: Publisher<ipc::Service, Tick, ()>,
    acks: Subscriber<ipc::Service, Ack, ()>,
    bell: Doorbell<ipc::Service>,
    done: bool,
    /// A process of a higher epoch that said hello and waits for the next step boundary
    /// (a swap candidate): (epoch, pid).
    candidate: Option<(u32, u64)>,
    /// A process of a higher epoch that failed its hello: (epoch, pid, why).
    refused: Option<(u32, u64, String)>,
    /// A shadow that said hello and waits for the next step boundary: (epoch, pid).
    shadow_candidate: Option<(u32, u64)>,
    /// The shadow ticked with this role (see `runtime/shadow.rs`).
    shadow: Option<ShadowSlot>,
    /// This step's barrier has counted the role (and its shadow) as done.
    counted: bool,
    /// The lane's ack-message count when the ack queue was last looked at.
    acks_seen: u64,
}

/// A shadow process beside a role.
struct ShadowSlot {
    epoch: u32,
    pid: u64,
    done: bool,
    /// Why it ended (fault or death); it is dropped at the next boundary.
    ended: Option<String>,
}

/// Dead-peer watch: a thread checks every bound pid every [`DEAD_WATCH_PERIOD`]
/// (`kill(pid, 0)`: the launcher reaps its children within 2 ms) and lists the run's iceoryx2
/// nodes every [`NODE_LIST_PERIOD`] and at once when a pid is gone (a listing costs about a
/// millisecond of CPU, too much for every 20 ms: it was 9 % of a run). It publishes a dead
/// role (index + 1, and the dead process's pid) in atomics, which the scheduler reads while
/// it waits (no allocation in its loop). The watch goes on after a report: the scheduler
/// clears it when it has dealt with the death (a restart), and each death is reported once.
struct DeadWatch {
    dead: Arc<AtomicUsize>,
    dead_pid: Arc<AtomicU64>,
    /// The pid bound to each role (0 until its hello).
    pids: Arc<Vec<AtomicU64>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// Lists the dead nodes of the run: for each whose name is in `roles` and while no report is
/// pending, reports it (index + 1 and pid) and removes its stale resources; other dead nodes
/// are removed at once.
fn report_dead(
    config: &iceoryx2::config::Config,
    roles: &[String],
    dead: &AtomicUsize,
    dead_pid: &AtomicU64,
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
            match role {
                Some(i) if dead.load(Ordering::Acquire) == 0 => {
                    dead_pid.store(pid, Ordering::Relaxed);
                    dead.store(i + 1, Ordering::Release);
                    let _ = view.try_remove_stale_resources();
                }
                Some(_) => {}
                None => {
                    let _ = view.try_remove_stale_resources();
                }
            }
        }
        CallbackProgression::Continue
    });
}

/// Steps the participants release themselves between two scheduler boundaries, unless set
/// otherwise ([`Scheduler::set_window`]): a swap, a refusal or a shadow waits at most this
/// many steps, or a check period, for its boundary.
pub const FREE_RUN_WINDOW: u64 = 128;

/// Wall time a step window may span in a paced run: the clock is met at window boundaries,
/// so a window runs ahead of it by at most this much.
pub const PACED_WINDOW_WALL: Duration = Duration::from_millis(20);

/// The step window of a run paced at `pace` virtual seconds per wall second with step
/// `dt_s`: as many steps as [`PACED_WINDOW_WALL`] of wall time holds, at least 1.
#[must_use]
pub fn paced_window(pace: f64, dt_s: f64) -> u64 {
    ((PACED_WINDOW_WALL.as_secs_f64() * pace / dt_s).floor() as u64).clamp(1, FREE_RUN_WINDOW)
}

/// Period of the dead-peer watch's pid check.
pub const DEAD_WATCH_PERIOD: Duration = Duration::from_millis(20);

/// Period of the dead-peer watch's iceoryx2 node listing (also run when a pid is gone).
pub const NODE_LIST_PERIOD: Duration = Duration::from_millis(500);

impl DeadWatch {
    fn start(config: iceoryx2::config::Config, roles: Vec<String>) -> Self {
        let dead = Arc::new(AtomicUsize::new(0));
        let dead_pid = Arc::new(AtomicU64::new(0));
        let pids: Arc<Vec<AtomicU64>> = Arc::new(roles.iter().map(|_| AtomicU64::new(0)).collect());
        let stop = Arc::new(AtomicBool::new(false));
        let (d, p, b, s) = (dead.clone(), dead_pid.clone(), pids.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            let mut next_list = Instant::now();
            while !s.load(Ordering::Relaxed) {
                let gone = b.iter().enumerate().find_map(|(i, pid)| {
                    let pid = pid.load(Ordering::Relaxed);
                    (pid != 0 && !pid_alive(pid)).then_some((i, pid))
                });
                if let Some((i, pid)) = gone {
                    if d.load(Ordering::Acquire) == 0 && p.load(Ordering::Relaxed) != pid {
                        p.store(pid, Ordering::Relaxed);
                        d.store(i + 1, Ordering::Release);
                    }
                }
                if gone.is_some() || Instant::now() >= next_list {
                    report_dead(&config, &roles, &d, &p);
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
    fn bind(&self, i: usize, pid: u64) {
        self.pids[i].store(pid, Ordering::Relaxed);
    }

    /// Index of a dead role and the dead process's pid, if any.
    fn dead(&self) -> Option<(usize, u64)> {
        let i = self.dead.load(Ordering::Acquire).checked_sub(1)?;
        Some((i, self.dead_pid.load(Ordering::Relaxed)))
    }

    /// The reported death is dealt with; report the next.
    fn clear(&self) {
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

/// The scheduler's state: role table and ports.
pub struct Scheduler {
    slots: Vec<Slot>,
    stages: Vec<Vec<usize>>,
    waiter: Waiter<ipc::Service>,
    countdown: AckCountdown,
    flow: Dataflow<ipc::Service>,
    /// Steps the participants may release after a boundary (1: the scheduler releases each).
    window: u64,
    /// The horizon of the step window in flight.
    horizon: u64,
    watch: DeadWatch,
    stage_timeout: Duration,
    connect_timeout: Duration,
    n_steps: u64,
    stepping_time: Duration,
    parent: libc::pid_t,
    on_crash: OnCrash,
    event_log: Option<std::path::PathBuf>,
    events: Vec<RoleEvent>,
    _node: Node<ipc::Service>,
}

/// A change of the role table during the run: a swap, a restart after a crash, a refused
/// candidate. Written as one JSON line to the event log (`<run>/events.jsonl`) as it happens.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct RoleEvent {
    /// `swap`, `restart` or `refused`.
    pub kind: String,
    /// Role.
    pub role: String,
    /// Step boundary: the new process runs step `step` first (for `refused`: the step the
    /// refusal was seen at).
    pub step: u64,
    /// Epoch and pid of the process bound before.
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

fn unix_ns() -> u128 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos())
}

impl Scheduler {
    /// Creates the scheduler of a scenario: one tick/ack/bell per role plus the recorder.
    pub fn new(scenario: &Scenario, isolation: &BusIsolation) -> Result<Self, String> {
        let config = isolation.config()?;
        let node = bus::create_node::<ipc::Service>("scheduler", &config)?;
        let wait = scenario.run.wait;
        let mut slots = Vec::new();
        let mut stages = Vec::new();
        let mut add = |role: &str, service: &str, stage: usize| -> Result<usize, String> {
            slots.push(Slot {
                binding: RoleBinding {
                    role: role.into(),
                    service: service.into(),
                    stage,
                    pid: 0,
                    epoch: 0,
                },
                ticks: bus::publisher(&node, &tick_service(role), true)?,
                acks: bus::subscriber(&node, &ack_service(role), true)?,
                bell: Doorbell::new(&node, wait, &wake_service(role))?,
                done: false,
                candidate: None,
                refused: None,
                shadow_candidate: None,
                shadow: None,
                counted: false,
                acks_seen: 0,
            });
            Ok(slots.len() - 1)
        };
        for (s, stage) in scenario.stages.iter().enumerate() {
            let ids = stage
                .iter()
                .map(|r| add(r, &scenario.roles[r].service, s))
                .collect::<Result<Vec<_>, _>>()?;
            stages.push(ids);
        }
        stages.push(vec![add("recorder", "recorder", scenario.stages.len())?]);
        // The step barrier: every role at once, in dataflow order (the recorder follows
        // outside it, see `runtime::dataflow`).
        stages.push((0..slots.len() - 1).collect());
        let waiter = Waiter::new(&node, wait, scenario.run.tuning, SCHEDULER_WAKE_SERVICE)?;
        let countdown = AckCountdown::open(&node, wait)?;
        let flow = Dataflow::open(&node, wait, FlowPlan::for_scheduler(scenario)?)?;
        let watch = DeadWatch::start(
            config,
            slots.iter().map(|s| s.binding.role.clone()).collect(),
        );
        Ok(Self {
            slots,
            stages,
            waiter,
            countdown,
            flow,
            window: FREE_RUN_WINDOW,
            horizon: 0,
            watch,
            stage_timeout: scenario.run.stage_timeout,
            connect_timeout: scenario.run.connect_timeout,
            n_steps: scenario.run.n_steps,
            stepping_time: Duration::ZERO,
            // SAFETY: getppid has no preconditions.
            parent: unsafe { libc::getppid() },
            on_crash: scenario.run.on_crash,
            event_log: None,
            events: Vec::new(),
            _node: node,
        })
    }

    /// Steps the participants release between two scheduler boundaries (at least 1; see
    /// [`paced_window`] for a paced run: the clock is met at the boundaries).
    pub fn set_window(&mut self, steps: u64) {
        self.window = steps.max(1);
    }

    /// Appends every role event to `path` as a JSON line when it happens.
    pub fn set_event_log(&mut self, path: std::path::PathBuf) {
        self.event_log = Some(path);
    }

    /// The role events of the run so far.
    #[must_use]
    pub fn events(&self) -> &[RoleEvent] {
        &self.events
    }

    fn log_event(&mut self, event: RoleEvent) {
        eprintln!(
            "refuel scheduler: {} of `{}` at step {}: pid {} (epoch {}) -> pid {} (epoch {}){}",
            event.kind,
            event.role,
            event.step,
            event.old_pid,
            event.old_epoch,
            event.new_pid,
            event.new_epoch,
            if event.reason.is_empty() {
                String::new()
            } else {
                format!(": {}", event.reason)
            }
        );
        if let Some(path) = &self.event_log {
            use std::io::Write;
            let line = serde_json::to_string(&event).unwrap_or_default();
            let _ = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)
                .and_then(|mut f| writeln!(f, "{line}"));
        }
        self.events.push(event);
    }

    /// At the boundary before step k: logs refused candidates, binds waiting candidates
    /// (the old process gets a stop tick of its own epoch and exits cleanly). Allocates
    /// nothing when no candidate waits.
    fn rebind_at_boundary(&mut self, k: u64) -> Result<(), Fault> {
        for i in 0..self.slots.len() {
            if let Some((epoch, pid, why)) = self.slots[i].refused.take() {
                let slot = &self.slots[i];
                let _ =
                    send_tick(&slot.ticks, k, phase::STOP, epoch).and_then(|()| slot.bell.ring());
                self.flow.sent_tick(i);
                let b = &self.slots[i].binding;
                let event = RoleEvent {
                    kind: "refused".into(),
                    role: b.role.clone(),
                    step: k,
                    old_epoch: b.epoch,
                    old_pid: b.pid,
                    new_epoch: epoch,
                    new_pid: pid,
                    reason: why,
                    seen_unix_ns: unix_ns(),
                    bound_unix_ns: 0,
                };
                self.log_event(event);
            }
            if let Some((epoch, pid)) = self.slots[i].shadow_candidate.take() {
                let b = &self.slots[i].binding;
                let event = RoleEvent {
                    kind: "shadow".into(),
                    role: b.role.clone(),
                    step: k,
                    old_epoch: b.epoch,
                    old_pid: b.pid,
                    new_epoch: epoch,
                    new_pid: pid,
                    reason: "refuel swap --shadow".into(),
                    seen_unix_ns: unix_ns(),
                    bound_unix_ns: unix_ns(),
                };
                self.slots[i].shadow = Some(ShadowSlot {
                    epoch,
                    pid,
                    done: true,
                    ended: None,
                });
                self.log_event(event);
            }
            if let Some(why) = self.slots[i].shadow.as_ref().and_then(|s| s.ended.clone()) {
                let sh = self.slots[i].shadow.take().expect("checked");
                let b = &self.slots[i].binding;
                let event = RoleEvent {
                    kind: "shadow-ended".into(),
                    role: b.role.clone(),
                    step: k,
                    old_epoch: sh.epoch,
                    old_pid: sh.pid,
                    new_epoch: b.epoch,
                    new_pid: b.pid,
                    reason: why,
                    seen_unix_ns: unix_ns(),
                    bound_unix_ns: 0,
                };
                self.log_event(event);
            }
            if self.slots[i].candidate.is_some() && k > 0 {
                // The retired process's samples leave the bus with it: the recorder, which
                // may lag, records every step before the boundary first.
                self.wait_recorded(k - 1)?;
            }
            if let Some((epoch, pid)) = self.slots[i].candidate.take() {
                let seen = unix_ns();
                let slot = &mut self.slots[i];
                // A candidate bound while a shadow runs is its promotion: the shadow stops.
                let promoted = slot.shadow.take();
                if let Some(sh) = &promoted {
                    let _ = send_tick(&slot.ticks, k, phase::STOP, sh.epoch);
                    self.flow.sent_tick(i);
                }
                let (old_epoch, old_pid) = (slot.binding.epoch, slot.binding.pid);
                send_tick(&slot.ticks, k, phase::STOP, old_epoch)
                    .and_then(|()| slot.bell.ring())
                    .map_err(|e| Fault::new(&slot.binding.role, k, FaultKind::Transport(e)))?;
                self.flow.sent_tick(i);
                slot.binding.epoch = epoch;
                slot.binding.pid = pid;
                self.watch.bind(i, pid);
                let kind = if !pid_alive(old_pid) {
                    "restart"
                } else if promoted.is_some() {
                    "promote"
                } else {
                    "swap"
                };
                let event = RoleEvent {
                    kind: kind.into(),
                    role: slot.binding.role.clone(),
                    step: k,
                    old_epoch,
                    old_pid,
                    new_epoch: epoch,
                    new_pid: pid,
                    reason: match (kind, &promoted) {
                        ("swap", _) => "refuel swap".into(),
                        ("promote", Some(sh)) => {
                            format!("refuel swap --promote: state of shadow pid {}", sh.pid)
                        }
                        _ => format!("pid {old_pid} died between steps"),
                    },
                    seen_unix_ns: seen,
                    bound_unix_ns: unix_ns(),
                };
                self.log_event(event);
            }
        }
        Ok(())
    }

    /// Restarts role `d` after its process died at step k (policy `restart`): waits for
    /// the hello of a higher epoch (the launcher spawned it), binds it, and, if the role was
    /// in the stage in flight and had not acknowledged, ticks it again (its first step is a
    /// takeover, see [`crate::runtime::stepper::Stepper::takeover`]).
    fn recover(&mut self, d: usize, k: u64, ph: u32, cause: Fault) -> Result<(), Fault> {
        if self.on_crash != OnCrash::Restart || d + 1 == self.slots.len() || ph != phase::STEP {
            return Err(cause);
        }
        let seen = unix_ns();
        let deadline = Instant::now() + self.connect_timeout;
        let (old_epoch, old_pid) = (self.slots[d].binding.epoch, self.slots[d].binding.pid);
        let (epoch, pid) = loop {
            let slot = &mut self.slots[d];
            if let Some(c) = slot.candidate.take() {
                break c;
            }
            while let Ok(Some(ack)) = slot.acks.receive() {
                if ack.phase == phase::HELLO && ack.epoch > old_epoch && ack.epoch != ALL_EPOCHS {
                    if ack.status != status::OK {
                        return Err(Fault::new(
                            &slot.binding.role,
                            k,
                            FaultKind::Reported(format!(
                                "its replacement (pid {}) failed: {}",
                                ack.pid,
                                read_text(&ack.message)
                            )),
                        ));
                    }
                    slot.candidate = Some((ack.epoch, ack.pid));
                }
            }
            if slot.candidate.is_some() {
                continue;
            }
            if TERMINATE.load(Ordering::SeqCst) {
                return Err(Fault::new("scheduler", k, FaultKind::Interrupted));
            }
            if unsafe { libc::getppid() } != self.parent {
                return Err(Fault::new(
                    "scheduler",
                    k,
                    FaultKind::Reported("the launcher is gone".into()),
                ));
            }
            if Instant::now() > deadline {
                return Err(Fault::new(
                    &slot.binding.role,
                    k,
                    FaultKind::Reported(format!(
                        "died ({cause}) and no replacement said hello within {} s",
                        self.connect_timeout.as_secs_f64()
                    )),
                ));
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        self.watch.clear();
        let slot = &mut self.slots[d];
        slot.binding.epoch = epoch;
        slot.binding.pid = pid;
        self.watch.bind(d, pid);
        if !self.flow.acked(d, k, false) {
            // Step k is released already: binding the lane lets the replacement run it.
            let shadow = slot.shadow.as_ref().filter(|s| !s.done).map(|s| s.epoch);
            self.flow.bind(d, epoch, shadow);
            slot.bell
                .ring()
                .map_err(|e| Fault::new(&slot.binding.role, k, FaultKind::Transport(e)))?;
        }
        let event = RoleEvent {
            kind: "restart".into(),
            role: slot.binding.role.clone(),
            step: k,
            old_epoch,
            old_pid,
            new_epoch: epoch,
            new_pid: pid,
            reason: format!("{cause}"),
            seen_unix_ns: seen,
            bound_unix_ns: unix_ns(),
        };
        self.log_event(event);
        Ok(())
    }

    /// Wall time of the last run from init to the end of the last step.
    #[must_use]
    pub fn stepping_time(&self) -> Duration {
        self.stepping_time
    }

    /// The role table.
    #[must_use]
    pub fn bindings(&self) -> Vec<RoleBinding> {
        self.slots.iter().map(|s| s.binding.clone()).collect()
    }

    /// Runs hello, init, every step and stop. On a fault, aborts every role and returns it.
    pub fn run(&mut self) -> Result<u64, Fault> {
        self.run_probed(&mut |_| {})
    }

    /// As [`Scheduler::run`], calling `probe(k)` at the start of every step k (tests use it
    /// to count allocations in the steady state).
    pub fn run_probed(&mut self, probe: &mut dyn FnMut(u64)) -> Result<u64, Fault> {
        let result = self.run_phases(probe);
        if result.is_err() {
            self.abort_all();
        }
        result
    }

    fn run_phases(&mut self, probe: &mut dyn FnMut(u64)) -> Result<u64, Fault> {
        self.hello()?;
        let stepping = Instant::now();
        let all: Vec<usize> = (0..self.slots.len()).collect();
        let step_group = self.stages.len() - 1;
        for stage in 0..step_group {
            self.barrier(stage, 0, phase::INIT)?;
        }
        let mut k = 0;
        while k < self.n_steps {
            probe(k);
            if TERMINATE.load(Ordering::Relaxed) {
                return Err(Fault::new("scheduler", k, FaultKind::Interrupted));
            }
            self.rebind_at_boundary(k)?;
            self.wait_for_recorder(k)?;
            // The participants release the steps of the window themselves (see
            // `runtime::dataflow`); the scheduler is back at its boundary.
            self.horizon = (k + self.window).min(self.n_steps);
            self.barrier(step_group, k, phase::STEP)?;
            let boundary = self.flow.completed_steps().max(k + 1);
            for j in k + 1..boundary {
                probe(j);
            }
            k = boundary;
        }
        self.stepping_time = stepping.elapsed();
        self.tick_and_wait(&all, self.n_steps, phase::STOP, self.stage_timeout)?;
        Ok(self.n_steps)
    }

    /// Waits for every role's hello, repeating the hello tick until each answers.
    fn hello(&mut self) -> Result<(), Fault> {
        let deadline = Instant::now() + self.connect_timeout;
        loop {
            let mut all_done = true;
            for (i, slot) in self.slots.iter_mut().enumerate() {
                if slot.done {
                    continue;
                }
                while let Ok(Some(ack)) = slot.acks.receive() {
                    if ack.epoch != slot.binding.epoch {
                        continue;
                    }
                    if ack.phase == phase::HELLO {
                        if ack.status != status::OK {
                            return Err(Fault::new(
                                &slot.binding.role,
                                0,
                                FaultKind::Reported(read_text(&ack.message).to_string()),
                            ));
                        }
                        slot.binding.pid = ack.pid;
                        slot.done = true;
                        break;
                    }
                }
                if !slot.done {
                    all_done = false;
                    let _ = send_tick(&slot.ticks, 0, phase::HELLO, slot.binding.epoch);
                    self.flow.sent_tick(i);
                    let _ = slot.bell.ring();
                }
            }
            if all_done {
                for (i, slot) in self.slots.iter().enumerate() {
                    self.watch.bind(i, slot.binding.pid);
                    slot.bell.connect();
                }
                self.flow.connect();
                return Ok(());
            }
            if Instant::now() > deadline {
                let missing = self
                    .slots
                    .iter()
                    .find(|s| !s.done)
                    .map_or("?", |s| s.binding.role.as_str());
                return Err(Fault::new(
                    missing,
                    0,
                    FaultKind::Reported(format!(
                        "did not connect within {} s",
                        self.connect_timeout.as_secs_f64()
                    )),
                ));
            }
            if TERMINATE.load(Ordering::SeqCst) {
                return Err(Fault::new("scheduler", 0, FaultKind::Interrupted));
            }
            if let Some((d, _)) = self.watch.dead() {
                return Err(Fault::new(
                    &self.slots[d].binding.role,
                    0,
                    FaultKind::Dead("its iceoryx2 node is dead before it said hello".into()),
                ));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    fn barrier(&mut self, stage: usize, k: u64, ph: u32) -> Result<(), Fault> {
        let ids = std::mem::take(&mut self.stages[stage]);
        let window = ph == phase::STEP;
        let mut result = self.send_ticks(&ids, k, ph);
        if result.is_ok() {
            result = loop {
                match self.wait_acks(&ids, k, ph, self.stage_timeout, window) {
                    Err(f) if matches!(f.kind, FaultKind::Dead(_)) => {
                        let d = self.slots.iter().position(|s| s.binding.role == f.role);
                        // The stage's ids are back in place while the role is restarted.
                        self.stages[stage] = ids.clone();
                        let r = match d {
                            Some(d) => self.recover(d, f.step, ph, f),
                            None => Err(f),
                        };
                        self.stages[stage] = Vec::new();
                        if let Err(f) = r {
                            break Err(f);
                        }
                    }
                    other => break other,
                }
            };
        }
        self.stages[stage] = ids;
        result
    }

    /// Before releasing step k: the recorder may lag [`RECORDER_LAG`] steps at most (its
    /// subscribers hold that many samples); waits until it has recorded step k - lag.
    fn wait_for_recorder(&mut self, k: u64) -> Result<(), Fault> {
        match k.checked_sub(RECORDER_LAG) {
            Some(due) => self.wait_recorded(due),
            None => Ok(()),
        }
    }

    /// Waits until the recorder has recorded step `due`.
    fn wait_recorded(&mut self, due: u64) -> Result<(), Fault> {
        let Some(rec) = self.flow.recorder_lane() else {
            return Ok(());
        };
        if self.flow.acked(rec, due, false) {
            return Ok(());
        }
        let k = due;
        self.flow
            .wake_recorder()
            .map_err(|e| Fault::new("recorder", k, FaultKind::Transport(e)))?;
        let slot = &mut self.slots[rec];
        slot.done = false;
        slot.counted = false;
        self.wait_acks(&[rec], due, phase::STEP, self.stage_timeout, false)
    }

    fn tick_and_wait(
        &mut self,
        ids: &[usize],
        k: u64,
        ph: u32,
        timeout: Duration,
    ) -> Result<(), Fault> {
        self.send_ticks(ids, k, ph)?;
        self.wait_acks(ids, k, ph, timeout, false)
    }

    fn send_ticks(&mut self, ids: &[usize], k: u64, ph: u32) -> Result<(), Fault> {
        if ph == phase::STEP {
            let shadows = ids
                .iter()
                .filter(|&&i| {
                    self.slots[i]
                        .shadow
                        .as_ref()
                        .is_some_and(|s| s.ended.is_none())
                })
                .count();
            self.countdown.arm((ids.len() + shadows) as u32);
        }
        for &i in ids {
            let slot = &mut self.slots[i];
            slot.done = false;
            slot.counted = false;
            if let Some(sh) = slot.shadow.as_mut() {
                sh.done = ph == phase::STOP || sh.ended.is_some();
            }
            if ph == phase::STEP {
                // A step is released in the lanes, not by a tick message (below).
                let shadow = slot.shadow.as_ref().filter(|s| !s.done).map(|s| s.epoch);
                self.flow.bind(i, slot.binding.epoch, shadow);
                continue;
            }
            let epoch = if ph == phase::STOP {
                ALL_EPOCHS
            } else {
                slot.binding.epoch
            };
            send_tick(&slot.ticks, k, ph, epoch)
                .map_err(|e| Fault::new(&slot.binding.role, k, FaultKind::Transport(e)))?;
            self.flow.sent_tick(i);
            slot.bell
                .ring()
                .map_err(|e| Fault::new(&slot.binding.role, k, FaultKind::Transport(e)))?;
        }
        if ph == phase::STEP {
            // Wakes whoever's inputs are there; the rest are woken by their last producer.
            self.flow
                .ticked(k, self.horizon)
                .map_err(|e| Fault::new("scheduler", k, FaultKind::Transport(e)))?;
        }
        Ok(())
    }

    /// Waits until every role of `ids` that has not acknowledged yet does. With `window` (a
    /// step released with a horizon): until the participants have completed every step they
    /// released (the boundary, at the horizon or earlier when a swap, a refusal or a shadow
    /// waits for one); the deadline then bounds the time without a completed step.
    fn wait_acks(
        &mut self,
        ids: &[usize],
        k: u64,
        ph: u32,
        timeout: Duration,
        window: bool,
    ) -> Result<(), Fault> {
        let deadline = std::cell::Cell::new(Instant::now() + timeout);
        let progress = std::cell::Cell::new(self.flow.completed_steps());
        let stalled = std::cell::Cell::new(false);
        let slots = &mut self.slots;
        let watch = &self.watch;
        let flow = &self.flow;
        let parent = self.parent;
        let mut pending = ids.iter().filter(|&&i| !slots[i].counted).count();
        let poll_slots = std::cell::RefCell::new(slots);
        // Every ack queue is also looked at in the first poll of every 64th step (and of any
        // other phase) and every check period: a process without a lane (its scenario did not
        // load) announces nothing there.
        let drain_all = std::cell::Cell::new(ph != phase::STEP || k.is_multiple_of(64));
        // The step time is held at: in a window, the first one not completed (the record
        // holds every step before it).
        let now_step = || {
            if window {
                flow.completed_steps().max(k)
            } else {
                k
            }
        };
        self.waiter.wait(
            || {
                let drain = drain_all.replace(false);
                let mut slots = poll_slots.borrow_mut();
                if window {
                    return poll_window(flow, &mut slots, ids, k, drain, stalled.replace(false));
                }
                for &i in ids {
                    let slot = &mut slots[i];
                    if slot.counted {
                        continue;
                    }
                    read_acks(flow, i, slot, drain, k, |slot, ack, shadow| {
                        if shadow {
                            if let Some(sh) = slot.shadow.as_mut() {
                                sh.done |= ack.phase == ph && ack.step == k;
                            }
                            return Ok(());
                        }
                        if ack.phase == phase::HELLO {
                            return Ok(());
                        }
                        if ack.phase != ph || ack.step != k {
                            return Err(Fault::new(&slot.binding.role, k, FaultKind::Reported(format!(
                                "acknowledged phase {} of step {}, expected phase {ph} of step {k}", ack.phase, ack.step))));
                        }
                        slot.done = true;
                        Ok(())
                    })?;
                    if ph == phase::STEP {
                        slot.done |= flow.acked(i, k, false);
                        if let Some(sh) = slot.shadow.as_mut().filter(|s| !s.done) {
                            sh.done = flow.acked(i, k, true);
                        }
                    }
                    if slot.done && slot.shadow.as_ref().is_none_or(|s| s.done) {
                        slot.counted = true;
                        pending -= 1;
                    }
                }
                Ok((pending == 0).then_some(()))
            },
            || {
                drain_all.set(true);
                let k = now_step();
                if window {
                    let c = flow.completed_steps();
                    if c != progress.replace(c) {
                        deadline.set(Instant::now() + timeout);
                    } else {
                        stalled.set(true);
                    }
                }
                let mut slots = poll_slots.borrow_mut();
                for &i in ids {
                    if let Some(sh) = slots[i].shadow.as_mut().filter(|s| !s.done && !pid_alive(s.pid)) {
                        sh.ended = Some(format!("pid {} died", sh.pid));
                        sh.done = true;
                    }
                }
                let slots = &*slots;
                let waiting = ids
                    .iter()
                    .map(|&i| (i, &slots[i]))
                    .find(|(i, s)| if window { !flow.acked(*i, k, false) } else { !s.done })
                    .map(|(_, s)| s);
                let role = waiting.map_or("scheduler", |s| s.binding.role.as_str());
                if TERMINATE.load(Ordering::SeqCst) {
                    return Err(Fault::new("scheduler", k, FaultKind::Interrupted));
                }
                if unsafe { libc::getppid() } != parent {
                    return Err(Fault::new("scheduler", k, FaultKind::Reported("the launcher is gone".into())));
                }
                // iceoryx2 removes a dead node when a new node is created, so a replacement
                // may clear the evidence before the watch lists it: a candidate's hello while
                // the bound pid is gone is a death too (the launcher reaps before it spawns).
                if let Some(d) = ids.iter().map(|&i| &slots[i]).find(|s| {
                    !s.done && s.candidate.is_some() && !pid_alive(s.binding.pid)
                }) {
                    return Err(Fault::new(&d.binding.role, k, FaultKind::Dead(format!(
                        "pid {} is gone and a replacement said hello", d.binding.pid))));
                }
                if let Some((i, pid)) = watch.dead() {
                    let d = &slots[i];
                    if pid != d.binding.pid {
                        // A process of the role that was not bound (a candidate) died.
                        watch.clear();
                    } else if ph == phase::STOP && d.done {
                        // It acknowledged the stop and exited.
                    } else {
                        return Err(Fault::new(&d.binding.role, k, FaultKind::Dead(format!(
                            "its iceoryx2 node is dead; pid {}", d.binding.pid))));
                    }
                }
                if Instant::now() > deadline.get() {
                    return Err(Fault::new(role, k, FaultKind::Deadline { deadline_s: timeout.as_secs_f64() }));
                }
                Ok(())
            },
        )
    }

    /// Sends an abort tick to every role (the recorder flushes) and waits briefly for acks.
    fn abort_all(&mut self) {
        for (i, slot) in self.slots.iter_mut().enumerate() {
            slot.done = false;
            let _ = send_tick(&slot.ticks, 0, phase::ABORT, ALL_EPOCHS);
            self.flow.sent_tick(i);
            let _ = slot.bell.ring();
        }
        let deadline = Instant::now() + Duration::from_secs(1);
        let recorder = self.slots.len() - 1;
        while Instant::now() < deadline {
            while let Ok(Some(ack)) = self.slots[recorder].acks.receive() {
                if ack.phase == phase::ABORT {
                    self.slots[recorder].done = true;
                }
            }
            if self.slots[recorder].done {
                return;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}

/// An ack of another epoch: a hello of a higher epoch is a candidate (or a refusal, if the
/// process could not build its role); anything else of another epoch is ignored.
/// Reads role `i`'s ack messages, when its lane says some came or with `drain` (a process
/// without a lane announces nothing): a shadow's fault ends the shadow (it is done), another
/// epoch's message is a candidate's, a fault of the bound process is returned, held at its step
/// (not before `k`); every other message goes to `on_ok` (true: the shadow's).
fn read_acks(
    flow: &Dataflow<ipc::Service>,
    i: usize,
    slot: &mut Slot,
    drain: bool,
    k: u64,
    mut on_ok: impl FnMut(&mut Slot, &Ack, bool) -> Result<(), Fault>,
) -> Result<(), Fault> {
    if !(flow.acks_pending(i, &mut slot.acks_seen) || drain) {
        return Ok(());
    }
    while let Ok(Some(sample)) = slot.acks.receive() {
        let ack = *sample.payload();
        if let Some(sh) = slot.shadow.as_mut().filter(|s| s.epoch == ack.epoch) {
            if ack.status != status::OK {
                sh.ended = Some(format!("faulted: {}", read_text(&ack.message)));
                sh.done = true;
            } else {
                on_ok(slot, &ack, true)?;
            }
        } else if ack.epoch != slot.binding.epoch {
            note_candidate(slot, &ack);
        } else if ack.status != status::OK {
            return Err(Fault::new(
                &slot.binding.role,
                ack.step.max(k),
                FaultKind::Reported(read_text(&ack.message).to_string()),
            ));
        } else {
            on_ok(slot, &ack, false)?;
        }
    }
    Ok(())
}

/// One poll of a step window (see [`Scheduler::wait_acks`]): reads the role's messages
/// (faults, candidates, shadows), asks for an early boundary when one is wanted, and returns
/// once every released step is completed and nobody releases further. `stalled` (no step
/// completed for a check period): if every role has acknowledged the step in flight but it
/// is not completed (a shadow ended; a count went wrong), the scheduler completes it.
fn poll_window(
    flow: &Dataflow<ipc::Service>,
    slots: &mut [Slot],
    ids: &[usize],
    k0: u64,
    drain: bool,
    stalled: bool,
) -> Result<Option<()>, Fault> {
    for &i in ids {
        // A step's acks are lane words; a message here is a fault, a hello or a shadow's.
        read_acks(flow, i, &mut slots[i], drain, k0, |_, _, _| Ok(()))?;
    }
    let (released, horizon) = flow.released();
    let completed = flow.completed_steps();
    let wanted = (completed >= released && flow.declined(released))
        || ids.iter().any(|&i| {
            let s = &slots[i];
            s.candidate.is_some()
                || s.refused.is_some()
                || s.shadow_candidate.is_some()
                || s.shadow.as_ref().is_some_and(|sh| sh.ended.is_some())
        });
    let (released, horizon) = if wanted && horizon > released {
        let r = flow.take_control();
        (r, r)
    } else {
        (released, horizon)
    };
    if completed >= released && released >= horizon {
        return Ok(Some(()));
    }
    let step = released.saturating_sub(1);
    let all_in = ids.iter().all(|&i| {
        flow.acked(i, step, false)
            && slots[i]
                .shadow
                .as_ref()
                .is_none_or(|s| s.ended.is_some() || flow.acked(i, step, true))
    });
    if stalled && completed < released && all_in && flow.take_control() == released {
        flow.completed(step)
            .map_err(|e| Fault::new("scheduler", step, FaultKind::Transport(e)))?;
        return Ok(Some(()));
    }
    Ok(None)
}

fn note_candidate(slot: &mut Slot, ack: &Ack) {
    if ack.phase != phase::HELLO || ack.epoch <= slot.binding.epoch || ack.epoch == ALL_EPOCHS {
        return;
    }
    if ack.status == status::OK && read_text(&ack.message).starts_with(SHADOW_HELLO) {
        slot.shadow_candidate = Some((ack.epoch, ack.pid));
    } else if ack.status == status::OK {
        slot.candidate = Some((ack.epoch, ack.pid));
    } else {
        slot.refused = Some((ack.epoch, ack.pid, read_text(&ack.message).to_string()));
    }
}

/// Whether process `pid` exists (a zombie counts; the launcher reaps its children at once).
fn pid_alive(pid: u64) -> bool {
    // SAFETY: signal 0 only checks that the pid exists.
    pid != 0 && unsafe { libc::kill(pid as libc::pid_t, 0) } == 0
}
