//! Changes of the role table, made at step boundaries: refused candidates stopped, shadows
//! started and dropped, candidates bound (a swap, a promotion, a restart between steps), and
//! the restart of a role whose process died inside a step (policy `restart`).

use super::dead_watch::pid_alive;
use super::events::{unix_ns, EventKind, RoleEvent};
use super::roles::{Candidate, Proc, ShadowSlot, ShadowState};
use super::signals::terminated;
use super::Scheduler;
use crate::app::registry::SCHEDULER;
use crate::base::fault::{Fault, FaultKind};
use crate::scenario::OnCrash;
use crate::transport::control::{phase, send_tick};
use std::time::{Duration, Instant};

impl Scheduler {
    fn event(&self, kind: EventKind, i: usize, old: Proc, new: Proc, reason: String) -> RoleEvent {
        RoleEvent {
            kind,
            role: self.slots[i].binding.role.clone(),
            step: 0,
            old_epoch: old.epoch,
            old_pid: old.pid,
            new_epoch: new.epoch,
            new_pid: new.pid,
            reason,
            seen_unix_ns: unix_ns(),
            bound_unix_ns: 0,
        }
    }

    fn bound_proc(&self, i: usize) -> Proc {
        let b = &self.slots[i].binding;
        Proc {
            epoch: b.epoch,
            pid: b.pid,
        }
    }

    pub(super) fn log_event(&mut self, event: RoleEvent) {
        eprintln!(
            "{} scheduler: {} of `{}` at step {}: pid {} (epoch {}) -> pid {} (epoch {}){}",
            self.names,
            event.kind.as_str(),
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
        self.events.push(event);
    }

    /// At the boundary before step k: stops refused candidates, starts and drops shadows,
    /// binds waiting candidates (the old process gets a stop tick of its own epoch and exits
    /// cleanly). Allocates nothing when no candidate waits.
    pub(super) fn rebind_at_boundary(&mut self, k: u64) -> Result<(), Fault> {
        for i in 0..self.slots.len() {
            if self.slots[i].candidates.is_empty() && self.slots[i].shadow.is_none() {
                continue;
            }
            let pending = std::mem::take(&mut self.slots[i].candidates);
            let (binds, others): (Vec<Candidate>, Vec<Candidate>) = pending
                .into_iter()
                .partition(|c| matches!(c, Candidate::Bind(_)));
            for c in others
                .iter()
                .filter(|c| matches!(c, Candidate::Refused(..)))
            {
                let Candidate::Refused(p, why) = c else {
                    continue;
                };
                let slot = &self.slots[i];
                let _ = send_tick(&slot.ticks, k, phase::STOP, p.epoch)
                    .map_err(|e| e.to_string())
                    .and_then(|()| slot.bell.ring().map_err(|e| e.to_string()));
                self.flow.sent_tick(i);
                let mut event =
                    self.event(EventKind::Refused, i, self.bound_proc(i), *p, why.clone());
                event.step = k;
                self.log_event(event);
            }
            for c in &others {
                let Candidate::Shadow(p) = c else { continue };
                let mut event = self.event(
                    EventKind::Shadow,
                    i,
                    self.bound_proc(i),
                    *p,
                    format!("{} swap --shadow", self.names),
                );
                event.step = k;
                event.bound_unix_ns = event.seen_unix_ns;
                self.slots[i].shadow = Some(ShadowSlot {
                    proc: *p,
                    done: true,
                    state: ShadowState::Running,
                });
                self.log_event(event);
            }
            if let Some(ShadowState::Ended(why)) =
                self.slots[i].shadow.as_ref().map(|s| s.state.clone())
            {
                let sh = self.slots[i].shadow.take().expect("checked");
                let mut event =
                    self.event(EventKind::ShadowEnded, i, sh.proc, self.bound_proc(i), why);
                event.step = k;
                self.log_event(event);
            }
            for c in binds {
                let Candidate::Bind(new) = c else { continue };
                if k > 0 {
                    // The retired process's samples leave the bus with it: the recorder,
                    // which may lag, records every step before the boundary first.
                    self.wait_recorded(k - 1)?;
                }
                self.bind_candidate(i, k, new)?;
            }
        }
        Ok(())
    }

    /// Binds role `i` to `new` at the boundary before step k.
    fn bind_candidate(&mut self, i: usize, k: u64, new: Proc) -> Result<(), Fault> {
        let seen = unix_ns();
        let old = self.bound_proc(i);
        let slot = &mut self.slots[i];
        // A candidate bound while a shadow runs is its promotion: the shadow stops.
        let promoted = slot.shadow.take();
        if let Some(sh) = &promoted {
            let _ = send_tick(&slot.ticks, k, phase::STOP, sh.proc.epoch);
            self.flow.sent_tick(i);
        }
        send_tick(&slot.ticks, k, phase::STOP, old.epoch)
            .map_err(|e| e.to_string())
            .and_then(|()| slot.bell.ring().map_err(|e| e.to_string()))
            .map_err(|e| Fault::new(&slot.binding.role, k, FaultKind::Transport(e)))?;
        self.flow.sent_tick(i);
        slot.binding.epoch = new.epoch;
        slot.binding.pid = new.pid;
        self.watch.bind(i, new.pid);
        self.stale.push((old.pid, k));
        let (kind, reason) = if !pid_alive(old.pid) {
            (
                EventKind::Restart,
                format!("pid {} died between steps", old.pid),
            )
        } else if let Some(sh) = &promoted {
            (
                EventKind::Promote,
                format!(
                    "{} swap --promote: the configuration of shadow pid {}, from the live state",
                    self.names, sh.proc.pid
                ),
            )
        } else {
            (EventKind::Swap, format!("{} swap", self.names))
        };
        let mut event = self.event(kind, i, old, new, reason);
        event.step = k;
        event.seen_unix_ns = seen;
        event.bound_unix_ns = unix_ns();
        self.log_event(event);
        Ok(())
    }

    /// Binds role `i` to the replacement (`epoch`, `pid`) whose hello came while the run
    /// starts (its predecessor died before its hello or the init; policy `restart`).
    pub(super) fn bind_at_hello(&mut self, i: usize, epoch: u32, pid: u64) {
        let old = self.bound_proc(i);
        let slot = &mut self.slots[i];
        slot.binding.epoch = epoch;
        slot.binding.pid = pid;
        slot.done = true;
        if old.pid != 0 {
            self.stale.push((old.pid, 0));
        }
        let new = self.bound_proc(i);
        let reason = "died before the first step".to_string();
        let mut event = self.event(EventKind::Restart, i, old, new, reason);
        event.bound_unix_ns = event.seen_unix_ns;
        self.log_event(event);
    }

    /// Restarts role `d` after its process died at step k (policy `restart`): waits for
    /// the hello of a higher epoch (the launcher spawned it), binds it, and, if the role had
    /// not acknowledged step k, lets it run step k (its first step is a takeover, see
    /// [`crate::step::stepper::Stepper::takeover`]).
    /// The recorder (the last slot) is restarted in a step or in the stop: its replacement
    /// continues the record and records every completed step from its predecessor's last. A
    /// participant restarted in the stop (every step completed) is only bound: the stop
    /// reaches it with the others' (see `Scheduler::stop_all`); one restarted in the init
    /// gets the init tick from the barrier.
    pub(super) fn recover(&mut self, d: usize, k: u64, ph: u32, cause: Fault) -> Result<(), Fault> {
        let recorder = d + 1 == self.slots.len();
        let phase_ok = ph != phase::HELLO && ph != phase::ABORT;
        if self.on_crash != OnCrash::Restart || !phase_ok {
            return Err(cause);
        }
        let seen = unix_ns();
        let deadline = Instant::now() + self.connect_timeout;
        let old = self.bound_proc(d);
        let noted_before = self.slots[d].candidates.len();
        let new = loop {
            let slot = &mut self.slots[d];
            if let Some(c) = slot.take_bind_candidate() {
                break c;
            }
            while let Ok(Some(ack)) = slot.acks.receive() {
                slot.note_candidate(ack.payload());
            }
            if let Some(Candidate::Refused(p, why)) = slot.candidates
                [noted_before.min(slot.candidates.len())..]
                .iter()
                .find(|c| matches!(c, Candidate::Refused(..)))
            {
                return Err(Fault::new(
                    &slot.binding.role,
                    k,
                    FaultKind::Reported(format!("its replacement (pid {}) failed: {why}", p.pid)),
                ));
            }
            if slot.has_bind_candidate() {
                continue;
            }
            if terminated() {
                return Err(Fault::new(SCHEDULER, k, FaultKind::Interrupted));
            }
            // SAFETY: getppid has no preconditions.
            if unsafe { libc::getppid() } != self.parent {
                return Err(Fault::new(
                    SCHEDULER,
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
        self.stale.push((old.pid, k));
        let slot = &mut self.slots[d];
        slot.binding.epoch = new.epoch;
        slot.binding.pid = new.pid;
        self.watch.bind(d, new.pid);
        if recorder {
            // It records the completed steps it finds; the stop is its own tick.
            if ph == phase::STOP {
                send_tick(&slot.ticks, k, phase::STOP, new.epoch).map_err(|e| {
                    Fault::new(&slot.binding.role, k, FaultKind::Transport(e.to_string()))
                })?;
                self.flow.sent_tick(d);
            }
            slot.bell.ring().map_err(|e| {
                Fault::new(&slot.binding.role, k, FaultKind::Transport(e.to_string()))
            })?;
        } else if ph == phase::STEP && !self.flow.acked(d, k, false) {
            // Step k is released already: binding the lane lets the replacement run it.
            self.flow.bind(d, new.epoch, slot.owing_shadow());
            slot.bell.ring().map_err(|e| {
                Fault::new(&slot.binding.role, k, FaultKind::Transport(e.to_string()))
            })?;
        }
        let mut event = self.event(EventKind::Restart, d, old, new, format!("{cause}"));
        event.step = k;
        event.seen_unix_ns = seen;
        event.bound_unix_ns = unix_ns();
        self.log_event(event);
        Ok(())
    }
}
