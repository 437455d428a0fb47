//! The scheduler process: virtual time k, stage barriers, stamps, watchdog, dead peers.
//!
//! Per step k and stage s: tick every role of s, then wait until each acks (a barrier).
//! The recorder is the last stage. A fault (reported by a participant, a missed deadline,
//! a dead node, a signal) holds virtual time at k: every remaining role gets an abort tick
//! (the recorder flushes what it has), and the run ends naming role, step and reason.

use crate::fault::{Fault, FaultKind};
use crate::runtime::bus::{self, BusIsolation};
use crate::runtime::control::send_tick;
use crate::runtime::wait::{Doorbell, Waiter};
use crate::scenario::Scenario;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use refuel_schema::control::{
    ack_service, phase, read_text, status, tick_service, wake_service, Ack, Tick, ALL_EPOCHS,
    SCHEDULER_WAKE_SERVICE,
};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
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
}

/// Dead-peer watch: a thread lists the run's iceoryx2 nodes every
/// [`DEAD_WATCH_PERIOD`] and publishes the first role whose node is dead (index + 1) in
/// an atomic, which the scheduler reads while it waits (no allocation in its loop).
struct DeadWatch {
    dead: Arc<AtomicUsize>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// Period of the dead-peer watch.
pub const DEAD_WATCH_PERIOD: Duration = Duration::from_millis(20);

impl DeadWatch {
    fn start(config: iceoryx2::config::Config, roles: Vec<String>) -> Self {
        let dead = Arc::new(AtomicUsize::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let (d, s) = (dead.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            while !s.load(Ordering::Relaxed) {
                let names = bus::dead_roles(&config);
                if let Some(i) = roles.iter().position(|r| names.contains(r)) {
                    d.store(i + 1, Ordering::Release);
                    return;
                }
                std::thread::sleep(DEAD_WATCH_PERIOD);
            }
        });
        Self {
            dead,
            stop,
            thread: Some(thread),
        }
    }

    /// Index of a dead role, if any.
    fn dead(&self) -> Option<usize> {
        self.dead.load(Ordering::Acquire).checked_sub(1)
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
    watch: DeadWatch,
    stage_timeout: Duration,
    connect_timeout: Duration,
    n_steps: u64,
    stepping_time: Duration,
    parent: libc::pid_t,
    _node: Node<ipc::Service>,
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
        let waiter = Waiter::new(&node, wait, scenario.run.tuning, SCHEDULER_WAKE_SERVICE)?;
        let watch = DeadWatch::start(
            config,
            slots.iter().map(|s| s.binding.role.clone()).collect(),
        );
        Ok(Self {
            slots,
            stages,
            waiter,
            watch,
            stage_timeout: scenario.run.stage_timeout,
            connect_timeout: scenario.run.connect_timeout,
            n_steps: scenario.run.n_steps,
            stepping_time: Duration::ZERO,
            // SAFETY: getppid has no preconditions.
            parent: unsafe { libc::getppid() },
            _node: node,
        })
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
        for stage in 0..self.stages.len() {
            self.barrier(stage, 0, phase::INIT)?;
        }
        for k in 0..self.n_steps {
            probe(k);
            if TERMINATE.load(Ordering::Relaxed) {
                return Err(Fault::new("scheduler", k, FaultKind::Interrupted));
            }
            for stage in 0..self.stages.len() {
                self.barrier(stage, k, phase::STEP)?;
            }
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
            for slot in &mut self.slots {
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
                    let _ = slot.bell.ring();
                }
            }
            if all_done {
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
            if let Some(d) = self.watch.dead() {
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
        let result = self.tick_and_wait(&ids, k, ph, self.stage_timeout);
        self.stages[stage] = ids;
        result
    }

    fn tick_and_wait(
        &mut self,
        ids: &[usize],
        k: u64,
        ph: u32,
        timeout: Duration,
    ) -> Result<(), Fault> {
        for &i in ids {
            let slot = &mut self.slots[i];
            slot.done = false;
            let epoch = if ph == phase::STOP {
                ALL_EPOCHS
            } else {
                slot.binding.epoch
            };
            send_tick(&slot.ticks, k, ph, epoch)
                .and_then(|()| slot.bell.ring())
                .map_err(|e| Fault::new(&slot.binding.role, k, FaultKind::Transport(e)))?;
        }
        let deadline = Instant::now() + timeout;
        let slots = &mut self.slots;
        let watch = &self.watch;
        let parent = self.parent;
        let mut pending = ids.len();
        let poll_slots = std::cell::RefCell::new(slots);
        self.waiter.wait(
            || {
                let mut slots = poll_slots.borrow_mut();
                for &i in ids {
                    let slot = &mut slots[i];
                    if slot.done {
                        continue;
                    }
                    while let Ok(Some(ack)) = slot.acks.receive() {
                        if ack.phase == phase::HELLO || ack.epoch != slot.binding.epoch {
                            continue;
                        }
                        if ack.status != status::OK {
                            return Err(Fault::new(&slot.binding.role, k, FaultKind::Reported(read_text(&ack.message).to_string())));
                        }
                        if ack.phase != ph || ack.step != k {
                            return Err(Fault::new(&slot.binding.role, k, FaultKind::Reported(format!(
                                "acknowledged phase {} of step {}, expected phase {ph} of step {k}", ack.phase, ack.step))));
                        }
                        slot.done = true;
                        pending -= 1;
                        break;
                    }
                }
                Ok((pending == 0).then_some(()))
            },
            || {
                let slots = poll_slots.borrow();
                let waiting = ids.iter().map(|&i| &slots[i]).find(|s| !s.done);
                let role = waiting.map_or("scheduler", |s| s.binding.role.as_str());
                if TERMINATE.load(Ordering::SeqCst) {
                    return Err(Fault::new("scheduler", k, FaultKind::Interrupted));
                }
                if unsafe { libc::getppid() } != parent {
                    return Err(Fault::new("scheduler", k, FaultKind::Reported("the launcher is gone".into())));
                }
                if let Some(d) = watch.dead().map(|i| &slots[i]) {
                    return Err(Fault::new(&d.binding.role, k, FaultKind::Dead(format!(
                        "its iceoryx2 node is dead; pid {}", d.binding.pid))));
                }
                if Instant::now() > deadline {
                    return Err(Fault::new(role, k, FaultKind::Deadline { deadline_s: timeout.as_secs_f64() }));
                }
                Ok(())
            },
        )
    }

    /// Sends an abort tick to every role (the recorder flushes) and waits briefly for acks.
    fn abort_all(&mut self) {
        for slot in &mut self.slots {
            slot.done = false;
            let _ = send_tick(&slot.ticks, 0, phase::ABORT, ALL_EPOCHS);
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
